"""Pipeline: the 18 flutter derivatives from forced-motion and tare runs (seed Eq. 4).

For each ``forced`` run: read it and its ``tare`` run, reduce both to phasors on their settled
windows (:mod:`tunnelid.signal.harmonic_run`), form load-per-motion transfer values, subtract the
tare's (scaled by (f/f_tare)² so that inertia cancels even when the two frequencies differ a
little), and identify the six derivatives of the moved dof
(:func:`tunnelid.aero.flutter_derivatives.fit_flutter_derivatives_harmonic`).
"""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from tunnelid.aero.flutter_derivatives import fit_flutter_derivatives_harmonic
from tunnelid.errors import CampaignError, DataError, OptionError
from tunnelid.io.campaign import load_run, read_campaign
from tunnelid.io.provenance import describe_inputs
from tunnelid.records.campaign import Campaign, RunInfo
from tunnelid.records.provenance import Provenance
from tunnelid.records.quality import QualityFinding, QualityReport
from tunnelid.signal.harmonic import aligned_harmonic_difference, difference, transfer
from tunnelid.signal.harmonic_run import HarmonicRecordError, reduce_harmonic_record

__all__ = ["FlutterOptions", "RunDerivatives", "FlutterDerivativeResult", "run", "TABLE_COLUMNS"]

TABLE_COLUMNS = ("run_id", "dof", "mean_angle_deg", "frequency_hz", "wind_speed_m_s", "reduced_velocity",
                 "K", "amplitude", "derivative", "value", "std_error")
LOADS = ("lift", "drag", "moment")
#: Below this mean wind speed a forced run counts as wind-off. [m/s]
MIN_WIND_SPEED = 0.5


@dataclass(frozen=True)
class FlutterOptions:
    """Options of the flutter-derivative pipeline.

    Attributes
    ----------
    harmonics : int
        Harmonics fitted per channel (2nd and 3rd: the non-linearity indicator). >= 1
    settle_tolerance : float
        Cycle amplitudes within this fraction of the plateau count as settled.
    frequency_tolerance : float
        Largest relative difference between runs.csv's frequency_hz and the measured one.
    tare_frequency_tolerance : float
        Largest relative difference between the forced and tare frequencies.
    distortion_threshold : float
        Harmonic content (2nd or 3rd over fundamental) above which quality.csv warns.
    blocks : int or None
        Blocks of the batch-means standard errors (None: a third of the cycles, 4 to 40).
    loads : tuple of str or None
        Loads to identify. None (default): every one of lift, drag and moment that the channel map
        has (a rig without a drag balance gives no P derivatives); a load named here but missing
        from the channel map is an error.
    workers : int
        Runs reduced at the same time (threads). The result does not depend on it.
    """

    harmonics: int = 3
    settle_tolerance: float = 0.03
    frequency_tolerance: float = 0.05
    tare_frequency_tolerance: float = 0.02
    distortion_threshold: float = 0.05
    blocks: int | None = None
    loads: tuple | None = None
    workers: int = 2

    def __post_init__(self):
        if not isinstance(self.workers, int) or self.workers < 1:
            raise OptionError(f"workers must be a whole number >= 1, got {self.workers!r}")
        if not isinstance(self.harmonics, int) or self.harmonics < 1:
            raise OptionError(f"harmonics must be a whole number >= 1, got {self.harmonics!r}")
        for name in ("settle_tolerance", "frequency_tolerance", "tare_frequency_tolerance", "distortion_threshold"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and 0 < value < 1):
                raise OptionError(f"{name} must be a fraction between 0 and 1, got {value!r}")
        if self.blocks is not None and (not isinstance(self.blocks, int) or self.blocks < 3):
            raise OptionError(f"blocks must be a whole number >= 3, got {self.blocks!r}")
        if self.loads is not None:
            bad = [load for load in self.loads if load not in LOADS]
            if bad or not self.loads:
                raise OptionError(f"loads must be some of {', '.join(LOADS)}, got {', '.join(map(str, self.loads))}")


@dataclass(frozen=True)
class RunDerivatives:
    """The derivatives of one forced run and how they were reduced."""

    run_id: str
    dof: str
    mean_angle_deg: float
    frequency_hz: float
    wind_speed_m_s: float
    reduced_velocity: float
    K: float
    amplitude: float
    values: dict
    std_errors: dict
    extra: dict


@dataclass(frozen=True)
class FlutterDerivativeResult(QualityReport):
    """Result of :func:`run`: derivatives per run, quality findings, provenance."""

    runs: tuple
    findings: tuple
    provenance: Provenance
    campaign_title: str = ""

    def to_frame(self) -> pd.DataFrame:
        """The tidy table of the spec (one row per derivative of each forced run), plus the
        runs.csv extra columns.

        Rows are ordered by mean angle, dof and reduced velocity (then run_id), so that V* never
        decreases within one derivative at one angle: the order ``tunnelid flutter`` expects.

        Returns
        -------
        DataFrame
            flutter_derivatives.csv, one row per derivative of each forced run.
        """
        rows = []
        ordered = sorted(self.runs, key=lambda r: (r.mean_angle_deg, ("heave", "pitch", "sway").index(r.dof),
                                                   r.reduced_velocity, r.run_id))
        for r in ordered:
            for name in sorted(r.values, key=_derivative_order):
                rows.append({
                    "run_id": r.run_id, "dof": r.dof, "mean_angle_deg": r.mean_angle_deg,
                    "frequency_hz": r.frequency_hz, "wind_speed_m_s": r.wind_speed_m_s,
                    "reduced_velocity": r.reduced_velocity, "K": r.K, "amplitude": r.amplitude,
                    "derivative": name, "value": r.values[name], "std_error": r.std_errors[name], **r.extra,
                })
        extras = sorted({k for r in self.runs for k in r.extra}, key=str)
        return pd.DataFrame(rows, columns=list(TABLE_COLUMNS) + extras)


def _derivative_order(name: str) -> tuple:
    return ("HAP".index(name[0]), int(name[1:]))


def _reduce(campaign: Campaign, info: RunInfo, options: FlutterOptions):
    run = load_run(campaign, info, signals=(info.dof, *options.loads), optional=("wind_speed",))
    loads = {name: run.signal(name) for name in options.loads}
    try:
        reduction = reduce_harmonic_record(run.time, run.signal(info.dof), loads, harmonics=options.harmonics,
                                           settle_tolerance=options.settle_tolerance, blocks=options.blocks,
                                           frequency_hint=info.frequency_hz)
    except HarmonicRecordError as error:
        raise DataError(str(error), file=str(run.path), run=info.run_id,
                        column=", ".join(campaign.channels[info.dof].columns)) from None
    part = slice(reduction.window.start, reduction.window.stop)
    if "wind_speed" in run.data.columns:
        wind_speed = float(np.mean(run.signal("wind_speed")[part]))
    else:
        wind_speed = info.wind_speed_m_s
    return run, reduction, wind_speed


def _check_nominal_frequency(info: RunInfo, measured: float, options: FlutterOptions, path) -> float | None:
    if info.frequency_hz is None:
        return None
    mismatch = abs(measured - info.frequency_hz) / info.frequency_hz
    if mismatch > options.frequency_tolerance:
        raise DataError(f"frequency_hz {info.frequency_hz:g} in runs.csv is far from the measured "
                        f"{measured:.4g} Hz ({mismatch:.1%} > {options.frequency_tolerance:.0%})",
                        file="runs.csv", run=info.run_id, line=info.line, column="frequency_hz")
    return mismatch


def _quality(info: RunInfo, reduction, aero, options: FlutterOptions, mismatch, tare_reduction, tare_amp_ratio):
    findings = []

    def add(check, value, threshold, message, warn):
        findings.append(QualityFinding.of(info.run_id, check, value, threshold, message, warn))

    window = reduction.window
    add("settled_fraction", window.settled_fraction, 0.5, f"{window.cycles} settled cycles",
        window.settled_fraction < 0.5)
    add("cycles", window.cycles, 20, "whole cycles in the settled window", window.cycles < 20)
    if mismatch is not None:
        add("nominal_frequency_mismatch", mismatch, 0.01, "runs.csv frequency_hz against measured", mismatch > 0.01)
    fit = reduction.fit
    for k in range(2, options.harmonics + 1):
        ratio = float(fit.harmonic_ratio(k)[0])
        add(f"motion_harmonic_{k}", ratio, options.distortion_threshold,
            f"motion: |X{k}|/|X1|", ratio > options.distortion_threshold)
    x1 = fit.fundamental[0]
    tfit = tare_reduction.fit
    for index, load in enumerate(reduction.channels[1:], start=1):
        aero_amplitude = abs(aero.value[index - 1] * x1)
        snr = abs(aero.value[index - 1]) / max(math.hypot(aero.se_real[index - 1], aero.se_imag[index - 1]), 1e-300)
        add(f"snr_{load}", snr, 10.0, f"aerodynamic {load} transfer over its standard error", snr < 10)
        if snr < 3:
            continue  # no aerodynamic load to speak of: its harmonic content means nothing
        for k in range(2, options.harmonics + 1):
            # aerodynamic part of harmonic k: wind minus tare, the tare rotated onto the wind run's motion
            residual = abs(aligned_harmonic_difference(fit, tfit, channel=index, harmonic=k))
            ratio = residual / max(aero_amplitude, 1e-300)
            add(f"harmonic_{k}_{load}", ratio, options.distortion_threshold,
                f"aerodynamic {load}: harmonic {k} over fundamental", ratio > options.distortion_threshold)
    add("tare_amplitude_ratio", tare_amp_ratio, 0.1, "|tare motion| / |forced motion| - 1",
        abs(tare_amp_ratio) > 0.1)
    return findings


def _reduce_forced(campaign: Campaign, info: RunInfo, options: FlutterOptions):
    chord = campaign.require_model("chord_m", "span_m").chord_m
    density = campaign.require_density()
    tare_info = campaign.partner_run(info, column="tare_run", kind="tare")
    run, reduction, wind_speed = _reduce(campaign, info, options)
    if wind_speed is None:
        raise DataError("no wind speed: the channel map has no wind_speed and runs.csv no wind_speed_m_s",
                        file="runs.csv", run=info.run_id, line=info.line, column="wind_speed_m_s")
    if not wind_speed > MIN_WIND_SPEED:
        raise DataError(f"a forced run needs wind, its mean wind speed is {wind_speed:.3g} m/s",
                        file=str(run.path), run=info.run_id, column="wind_speed")
    mismatch = _check_nominal_frequency(info, reduction.frequency, options, run.path)
    tare_run, tare_reduction, tare_wind = _reduce(campaign, tare_info, options)
    if tare_wind is not None and tare_wind > MIN_WIND_SPEED:
        raise DataError(f"the tare run has wind ({tare_wind:.3g} m/s): a tare is recorded wind-off",
                        file=str(tare_run.path), run=tare_info.run_id, column="wind_speed")
    _check_nominal_frequency(tare_info, tare_reduction.frequency, options, tare_run.path)
    frequency_ratio = reduction.frequency / tare_reduction.frequency
    if abs(frequency_ratio - 1) > options.tare_frequency_tolerance:
        raise DataError(f"tare run '{tare_info.run_id}' moves at {tare_reduction.frequency:.4g} Hz, the forced run "
                        f"at {reduction.frequency:.4g} Hz: not the same motion", file="runs.csv", run=info.run_id,
                        line=info.line, column="tare_run")
    outputs = list(range(1, len(options.loads) + 1))
    wind_on = transfer(reduction.fit, input_channel=0, output_channels=outputs)
    wind_off = transfer(tare_reduction.fit, input_channel=0, output_channels=outputs)
    # inertial loads scale with omega^2: scaling the tare keeps them cancelling exactly
    aero = difference(wind_on, wind_off, scale=frequency_ratio**2)
    transfers = {load: (aero.value[i], aero.se_real[i], aero.se_imag[i]) for i, load in enumerate(options.loads)}
    estimate = fit_flutter_derivatives_harmonic(dof=info.dof, transfers=transfers, wind_speed=wind_speed,
                                                frequency=reduction.frequency, chord=chord, air_density=density)
    amplitude = float(abs(reduction.fit.fundamental[0]))
    tare_amp_ratio = abs(tare_reduction.fit.fundamental[0]) / amplitude - 1
    findings = _quality(info, reduction, aero, options, mismatch, tare_reduction, tare_amp_ratio)
    result = RunDerivatives(run_id=info.run_id, dof=info.dof, mean_angle_deg=info.mean_angle_deg,
                            frequency_hz=reduction.frequency, wind_speed_m_s=wind_speed,
                            reduced_velocity=estimate.reduced_velocity, K=estimate.K, amplitude=amplitude,
                            values=estimate.values, std_errors=estimate.std_errors, extra=dict(info.extra))
    return result, findings, (run.path, tare_run.path)


def run(campaign, options: FlutterOptions = FlutterOptions(), *, progress=None) -> FlutterDerivativeResult:
    """Identify the flutter derivatives of every forced run of a campaign.

    Parameters
    ----------
    campaign : Campaign or path
        A campaign (or its folder).
    options : FlutterOptions
    progress : callable, optional
        Called as ``progress(iterable, total=n)`` around the reduced runs (e.g. ``tqdm.tqdm``).

    Returns
    -------
    FlutterDerivativeResult
        ``.to_frame()`` is the tidy table ``flutter_derivatives.csv``.

    Raises
    ------
    CampaignError, ChannelError, DataError
        Naming the file, run, column or line at fault.
    """
    if not isinstance(campaign, Campaign):
        campaign = read_campaign(campaign)
    if options.loads is None:
        present = tuple(load for load in LOADS if load in campaign.channels)
        if not present:
            raise CampaignError("[channels] maps none of lift, drag, moment: no loads to identify",
                                file="campaign.toml")
        options = replace(options, loads=present)
    forced = campaign.runs_of_kind("forced")
    if not forced:
        raise CampaignError("the run log has no forced runs", file="runs.csv")
    paths = [campaign.root / "campaign.toml", campaign.root / "runs.csv"]
    known = {r.run_id for r in campaign.runs}
    for info in forced:
        files = [info.file] + ([campaign.run(info.tare_run).file] if info.tare_run in known else [])
        paths.extend(campaign.root / name for name in files if campaign.root / name not in paths)
    results, findings = [], []
    # two workers: reading Parquet and the numpy reductions release the GIL, so a second core
    # overlaps one run's reading with another's reduction; results come back in run-log order and
    # the first failing run's error is raised
    with ThreadPoolExecutor(max_workers=options.workers) as pool:
        reduced = pool.map(lambda info: _reduce_forced(campaign, info, options), forced)
        if progress is not None:
            reduced = progress(reduced, total=len(forced))
        for result, run_findings, _ in reduced:
            results.append(result)
            findings.extend(run_findings)
    provenance = Provenance(
        method="fit_flutter_derivatives_harmonic: least-squares phasors on settled whole cycles, "
               "batch-means standard errors, tare transfer subtracted (scaled by (f/f_tare)^2)",
        options={k: getattr(options, k) for k in options.__dataclass_fields__},
        # after the reduction: the raw files' digests were taken while their bytes were read
        inputs=describe_inputs(paths, root=campaign.root),
        extra={"campaign": {"title": campaign.title, "path": str(campaign.root)},
               "air_density_kg_m3": campaign.air_density_kg_m3},
    )
    return FlutterDerivativeResult(runs=tuple(results), findings=tuple(findings), provenance=provenance,
                                   campaign_title=campaign.title)
