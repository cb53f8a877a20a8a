"""Checks of a record against what its log and its physics say (pure functions, no I/O).

Each check returns the numbers it was decided on; the pipelines turn them into quality findings
or errors naming the run and both values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["ChannelLag", "inertial_channel_lag", "relative_mismatch"]


@dataclass(frozen=True)
class ChannelLag:
    """Lag of a load channel behind the motion channel, from a wind-off (tare) transfer.

    Attributes
    ----------
    phase : float
        Phase of the tare transfer from the real axis (negative: the load lags). [rad]
    phase_se : float
        Its standard error. [rad]
    lag : float
        Equivalent time lag tau = -phase / omega (positive: the load channel lags). [s]
    lag_se : float
        [s]
    significant : bool
        The phase is more than three standard errors from zero.
    """

    phase: float
    phase_se: float
    lag: float
    lag_se: float
    significant: bool


def inertial_channel_lag(value: complex, se_real: float, se_imag: float, *, frequency: float) -> ChannelLag | None:
    """The lag of a load channel behind the motion, from a wind-off transfer that is inertial.

    Wind-off, a rigidly driven model's load is its inertia, -m x'' = m omega² x: the transfer
    load/motion is real (0 or 180°). Any phase it shows is the relative lag of the two channels'
    conditioning (anti-alias filters, different amplifiers) — which the wind-on transfer carries
    too and which biases the derivatives' split between stiffness and damping terms.

    Parameters
    ----------
    value : complex
        Tare transfer H = load / motion at the forcing frequency. [load unit per motion unit]
    se_real, se_imag : float
        Standard errors of Re H and Im H.
    frequency : float
        Forcing frequency. [Hz]

    Returns
    -------
    ChannelLag or None
        None when |H| is under ten standard errors (no inertial load to measure a phase on).
    """
    magnitude = abs(value)
    se = math.hypot(se_real, se_imag)
    if not magnitude > 10 * se:
        return None
    aligned = value if value.real >= 0 else -value
    phase = float(np.angle(aligned))
    # the phase's error: the component of the error perpendicular to H, over |H|
    direction = aligned / magnitude
    phase_se = math.hypot(se_real * direction.imag, se_imag * direction.real) / magnitude
    omega = 2 * math.pi * frequency
    return ChannelLag(phase=phase, phase_se=phase_se, lag=-phase / omega, lag_se=phase_se / omega,
                      significant=abs(phase) > 3 * phase_se)


def relative_mismatch(logged: float | None, measured: float) -> float | None:
    """|measured - logged| / |logged|, or None when the log gives no value (or zero).

    Parameters
    ----------
    logged : float or None
        Value in runs.csv (frequency, amplitude, wind speed ...).
    measured : float
        Value the record shows (same unit).

    Returns
    -------
    float or None
        The relative difference [-].
    """
    if logged is None or logged == 0 or not math.isfinite(logged):
        return None
    return abs(measured - logged) / abs(logged)
