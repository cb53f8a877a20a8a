"""Virtual tunnel: static-coefficient campaigns (fixed angles and slow pitch sweeps).

Each ``static`` run holds the model at a mean angle in a wind with a small turbulence; the loads
are the quasi-steady static loads q(t) B [C_D, C_L, B C_M](theta) of the instantaneous dynamic
pressure, plus coloured buffeting (a correlated record: its mean's standard error is far larger
than std/sqrt(N)) and white balance noise. A sweep run (``kind = static``, ``dof = pitch``, no
``frequency_hz``) turns the model slowly and continuously through a range of angles. The files
use the lab conventions of :mod:`tunnelid.synth.forced` (ms, degrees with the opposite sign, two
balances, N mm), so reading them back exercises the io layer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy import signal as sps

from tunnelid.io.campaign_writer import SyntheticRun, write_campaign
from tunnelid.synth.imperfections import CLEAN, Imperfections, dirty_runs

__all__ = ["PolynomialStaticCurves", "StaticCampaignSpec", "STATIC_LAB_CHANNELS",
           "write_static_campaign", "true_static_coefficients"]

#: Channel map of the virtual lab's static rig (pitch recorded as the model's angle).
STATIC_LAB_CHANNELS = {
    "time": {"column": "time_ms", "unit": "ms"},
    "wind_speed": {"column": "U_pitot", "unit": "m/s"},
    "pitch": {"column": "theta_enc", "unit": "deg", "sign": -1},
    "lift": {"columns": ["Fz_left", "Fz_right"], "unit": "N"},
    "drag": {"columns": ["Fx_left", "Fx_right"], "unit": "N"},
    "moment": {"columns": ["My_left", "My_right"], "unit": "N mm", "sign": -1},
}


@dataclass(frozen=True)
class PolynomialStaticCurves:
    """C(theta) = c0 + c1 theta + c2 theta² + c3 theta³ per coefficient (theta in rad).

    The default is a streamlined single-box deck like the seed's Storebaelt row of Table 1
    (K_L = 4.4, K_M = 1.2 per rad at 0 deg), with some curvature so that the slopes change
    with the angle.
    """

    CD: tuple = (0.080, 0.0, 0.60, 0.0)
    CL: tuple = (0.050, 4.40, 0.0, -25.0)
    CM: tuple = (0.015, 1.20, 0.0, -8.0)

    def values(self, theta) -> dict:
        """C_D, C_L, C_M of the polynomials at ``theta``.

        Parameters
        ----------
        theta : array_like
            Angle of attack. [rad]

        Returns
        -------
        dict
            ``CD``, ``CL``, ``CM`` at ``theta``. [-]
        """
        theta = np.asarray(theta, dtype=float)
        return {k: sum(c * theta**i for i, c in enumerate(getattr(self, k))) for k in ("CD", "CL", "CM")}

    def slopes(self, theta) -> dict:
        """Slopes dC/dtheta of the polynomials at ``theta``.

        Parameters
        ----------
        theta : array_like
            Angle of attack. [rad]

        Returns
        -------
        dict
            ``CD``, ``CL``, ``CM``: dC/dtheta at ``theta``. [1/rad]
        """
        theta = np.asarray(theta, dtype=float)
        return {k: sum(i * c * theta ** (i - 1) for i, c in enumerate(getattr(self, k)) if i > 0)
                for k in ("CD", "CL", "CM")}


@dataclass(frozen=True)
class StaticCampaignSpec:
    """What the virtual tunnel builds (model scale, SI unless the name says otherwise)."""

    curves: PolynomialStaticCurves = field(default_factory=PolynomialStaticCurves)
    angles_deg: tuple = tuple(float(a) for a in range(-6, 7))
    wind_speed: float = 10.0
    chord: float = 0.45
    span: float = 1.2
    air_density: float = 1.20
    duration: float = 30.0
    sample_rate: float = 200.0
    buffeting_coefficient_rms: float = 0.03   # RMS of C_L's buffeting (drag: half, moment: a quarter)
    turbulence_intensity: float = 0.02
    sensor_noise_n: float = 0.02              # RMS of each balance column's noise [N]
    sweep_range_deg: tuple | None = (-8.0, 8.0)  # None: no sweep run
    sweep_duration: float = 240.0
    body_axes: bool = False
    file_format: str = "csv"
    single_precision: bool = False
    seed: int = 0
    imperfections: Imperfections = CLEAN  # a dirty rig (tunnelid.synth.imperfections), applied to every run


def _coloured(rng, n, rms, corner, sample_rate):
    b, a = sps.butter(2, min(corner / (0.5 * sample_rate), 0.99))
    noise = sps.lfilter(b, a, rng.standard_normal(n + 2000))[2000:]
    return rms * noise / noise.std()


def true_static_coefficients(spec: StaticCampaignSpec = StaticCampaignSpec()) -> list[dict]:
    """The truth at each fixed angle of :func:`write_static_campaign`: C and dC/dtheta [1/rad].

    Parameters
    ----------
    spec : StaticCampaignSpec, optional
        The campaign specification.

    Returns
    -------
    list of dict
        mean_angle_deg [deg], CD, CL, CM [-] and dCD_dalpha, dCL_dalpha, dCM_dalpha [1/rad] per angle.
    """
    rows = []
    for angle in spec.angles_deg:
        theta = math.radians(angle)
        v, s = spec.curves.values(theta), spec.curves.slopes(theta)
        rows.append({"mean_angle_deg": angle, **{k: float(v[k]) for k in v},
                     **{f"d{k}_dalpha": float(s[k]) for k in s}})
    return rows


def _loads(spec, rng, theta, n):
    """Canonical per-span loads and wind speed for the instantaneous angle(s) theta."""
    corner = 0.5 * spec.wind_speed / spec.chord
    speed = spec.wind_speed * (1 + _coloured(rng, n, spec.turbulence_intensity, corner, spec.sample_rate))
    q = 0.5 * spec.air_density * speed**2
    q0 = 0.5 * spec.air_density * spec.wind_speed**2
    c = spec.curves.values(theta)
    rms = spec.buffeting_coefficient_rms
    noise = spec.sensor_noise_n / spec.span * math.sqrt(2)
    lift = q * spec.chord * c["CL"] + _coloured(rng, n, q0 * spec.chord * rms, corner, spec.sample_rate)
    drag = q * spec.chord * c["CD"] + _coloured(rng, n, q0 * spec.chord * rms / 2, corner, spec.sample_rate)
    moment = q * spec.chord**2 * c["CM"] + _coloured(rng, n, q0 * spec.chord**2 * rms / 4, corner,
                                                      spec.sample_rate)
    return {"wind_speed": speed, "lift": lift + noise * rng.standard_normal(n),
            "drag": drag + noise * rng.standard_normal(n),
            "moment": moment + noise * 0.05 * rng.standard_normal(n)}


def write_static_campaign(folder, spec: StaticCampaignSpec = StaticCampaignSpec()) -> Path:
    """Write a static campaign: one run per angle of ``spec.angles_deg`` and an optional sweep.

    Parameters
    ----------
    folder : str or Path
        Campaign folder to create.
    spec : StaticCampaignSpec, optional
        The campaign specification.

    Returns
    -------
    Path
        The campaign folder; :func:`true_static_coefficients` and ``spec.curves`` give the truth.
    """
    rng = np.random.default_rng(spec.seed)
    runs = []
    n = int(round(spec.duration * spec.sample_rate))
    t = np.arange(n) / spec.sample_rate
    share = lambda: float(np.clip(0.5 + 0.05 * rng.standard_normal(), 0.3, 0.7))  # noqa: E731
    for index, angle in enumerate(spec.angles_deg):
        theta = math.radians(angle)
        signals = {"time": t.copy(), "pitch": 2e-6 * rng.standard_normal(n), **_loads(spec, rng, theta, n)}
        s = share()
        run_id = f"S_{index + 1:02d}"
        runs.append(SyntheticRun(
            row={"run_id": run_id, "kind": "static", "file": f"data/{run_id}", "dof": "",
                 "frequency_hz": "", "mean_angle_deg": angle, "wind_speed_m_s": spec.wind_speed,
                 "model_config": "A"},
            signals=signals, shares={"lift": (s, 1 - s), "drag": (1 - s, s), "moment": (s, 1 - s)}))
    if spec.sweep_range_deg is not None:
        m = int(round(spec.sweep_duration * spec.sample_rate))
        ts = np.arange(m) / spec.sample_rate
        lo, hi = (math.radians(a) for a in spec.sweep_range_deg)
        theta = lo + (hi - lo) * ts / ts[-1]          # one slow ramp
        signals = {"time": ts, "pitch": theta + 2e-6 * rng.standard_normal(m), **_loads(spec, rng, theta, m)}
        s = share()
        runs.append(SyntheticRun(
            row={"run_id": "SW_01", "kind": "static", "file": "data/SW_01", "dof": "pitch",
                 "frequency_hz": "", "mean_angle_deg": 0.0, "wind_speed_m_s": spec.wind_speed,
                 "model_config": "A"},
            signals=signals, shares={"lift": (s, 1 - s), "drag": (1 - s, s), "moment": (s, 1 - s)}))
    settings = {
        "title": "Virtual tunnel: static coefficients of a streamlined box deck",
        "model": {"chord_m": spec.chord, "span_m": spec.span},
        "air": {"density_kg_m3": spec.air_density},
        "balance": {"axes": "body" if spec.body_axes else "wind"},
    }
    runs = dirty_runs(runs, spec.imperfections, default_kind="static")
    return write_campaign(folder, settings=settings, channels=STATIC_LAB_CHANNELS, runs=runs,
                          file_format=spec.file_format, single_precision=spec.single_precision)
