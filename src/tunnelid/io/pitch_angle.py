"""Which angle a pitch channel records: the total angle of attack or the motion about the mean.

Labs do both (spec: "the record itself shows which"): an encoder on the model reads the total
angle, one on the actuator the motion about ``mean_angle_deg``. The reader needs to know, because
body-axis loads are rotated by the total angle; rotating by mean + channel when the channel already
holds the mean doubles the angle and turns lift into drag (at 4° the drag derivatives come out
50-75 % wrong).

The record says which: the channel's mean is the declared mean angle (total) or zero (relative).
The decision is taken only when it is unambiguous:

- ``|mean_angle_deg|`` is zero: both readings coincide (relative);
- otherwise the channel mean ``c`` must lie within a quarter of ``|mean_angle_deg|`` of one of the
  two candidates (0 or the declared angle), and the uncertainty of ``c`` (three batch-means
  standard errors over eight blocks: the motion's unfinished cycles, noise and drift) must be
  below that quarter too. Anything else is an error naming the run and both values — unless the
  campaign declares the convention (``[balance] pitch_is_total_angle``), in which case a
  declaration the data do not contradict is used, and one they contradict is an error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tunnelid.errors import DataError

__all__ = ["PitchAngleResolution", "resolve_pitch_angle", "MARGIN_FRACTION"]

#: The channel mean must be within this fraction of |mean_angle_deg| of a candidate. [-]
MARGIN_FRACTION = 0.25
_BLOCKS = 8


@dataclass(frozen=True)
class PitchAngleResolution:
    """How a run's pitch channel was read.

    Attributes
    ----------
    convention : {"total", "relative"}
        What the channel records.
    source : {"data", "declared", "coincide"}
        ``data``: resolved from the record; ``declared``: from campaign.toml, the record being
        ambiguous; ``coincide``: mean angle zero, both readings are the same.
    channel_mean_deg : float
        Mean of the pitch channel (canonical sign). [deg]
    declared_mean_deg : float
        ``mean_angle_deg`` of runs.csv. [deg]
    uncertainty_deg : float
        Batch-means standard error of the channel mean. [deg]
    margin_deg : float
        Largest distance of the channel mean from the chosen candidate. [deg]
    """

    convention: str
    source: str
    channel_mean_deg: float
    declared_mean_deg: float
    uncertainty_deg: float
    margin_deg: float

    @property
    def message(self) -> str:
        """One-line description for quality.csv and the CLI summary.

        Returns
        -------
        str
            What the pitch channel records and how that was decided.
        """
        how = {"data": "resolved from the record", "declared": "as declared in campaign.toml (record ambiguous)",
               "coincide": "mean angle 0: total and relative coincide"}[self.source]
        return (f"pitch channel reads the {self.convention} angle ({how}): channel mean "
                f"{self.channel_mean_deg:.3g} deg, runs.csv mean_angle_deg {self.declared_mean_deg:.3g}")


def _mean_and_uncertainty(pitch_rad: np.ndarray) -> tuple[float, float]:
    values = np.asarray(pitch_rad, dtype=float)
    values = values[np.isfinite(values)]
    if values.size < _BLOCKS:
        raise DataError("the pitch channel holds fewer than 8 numbers")
    mean = float(np.mean(values))
    blocks = np.array([np.mean(b) for b in np.array_split(values, _BLOCKS)])
    return math.degrees(mean), math.degrees(float(np.std(blocks, ddof=1) / math.sqrt(_BLOCKS)))


def resolve_pitch_angle(pitch_rad, *, mean_angle_deg: float, declared_total: bool | None,
                        run: str | None = None, file=None) -> PitchAngleResolution:
    """Decide whether a pitch channel records the total angle or the motion about the mean.

    Parameters
    ----------
    pitch_rad : array_like
        The pitch channel in SI and canonical sign (NaN dropouts ignored). [rad]
    mean_angle_deg : float
        The run's ``mean_angle_deg`` in runs.csv. [deg]
    declared_total : bool or None
        ``[balance] pitch_is_total_angle`` of campaign.toml, None when the campaign does not say.
    run : str, optional
        run_id, for the error message.
    file : str or path, optional
        Raw file, for the error message.

    Returns
    -------
    PitchAngleResolution
        The convention and the numbers it was decided on.

    Raises
    ------
    DataError
        The record contradicts the declaration, or (undeclared) fits neither reading unambiguously;
        the message names the run, the channel mean and the declared mean angle.
    """
    channel, uncertainty = _mean_and_uncertainty(pitch_rad)
    declared = float(mean_angle_deg)
    margin = MARGIN_FRACTION * abs(declared)

    def result(convention, source):
        return PitchAngleResolution(convention=convention, source=source, channel_mean_deg=channel,
                                    declared_mean_deg=declared, uncertainty_deg=uncertainty, margin_deg=margin)

    if declared == 0.0:
        return result("relative", "coincide")
    resolvable = 3 * uncertainty < margin
    is_total = resolvable and abs(channel - declared) <= margin
    is_relative = resolvable and abs(channel) <= margin
    where = dict(run=run, file=file, channel="pitch")
    values = (f"the pitch channel's mean is {channel:.4g} deg (± {uncertainty:.2g}), runs.csv says "
              f"mean_angle_deg = {declared:.4g}")
    if declared_total is not None:
        declared_name = "total" if declared_total else "relative"
        contradicted = (declared_total and is_relative) or (not declared_total and is_total)
        if contradicted:
            found = "relative" if declared_total else "total"
            raise DataError(f"[balance] pitch_is_total_angle = {str(declared_total).lower()} but {values}: the "
                            f"record reads the {found} angle", **where)
        return result(declared_name, "data" if (is_total or is_relative) else "declared")
    if is_total:
        return result("total", "data")
    if is_relative:
        return result("relative", "data")
    raise DataError(f"cannot tell whether the pitch channel reads the total angle or the motion about the mean: "
                    f"{values} (neither within {margin:.2g} deg); declare [balance] pitch_is_total_angle", **where)
