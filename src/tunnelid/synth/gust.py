"""Virtual tunnel: active-turbulence (gust) campaigns through known admittances (seed Eq. 5).

A fixed section model sits in the flow of an active turbulence generator. At the deck axis the
turbulence has both components, u and w, with von Kármán spectra and a partial u-w correlation.
Tone runs add one vane frequency per run (u and w at the same frequency, in a ratio and phase
set by the vane mode: one run per frequency and mode); broadband runs have no tone
(``frequency_hz`` empty). The loads are seed Eq. 5 applied in the frequency domain to the
deck-axis turbulence, plus the mean static loads, a coloured "signature" buffeting unrelated to
u and w, and white balance noise. The probe sits ``probe_upstream_m`` upstream of the deck axis:
by Taylor's frozen turbulence it sees the gust earlier, u_probe(t) = u_deck(t + x_p / U).
The probes record total velocity (mean plus fluctuation) with their own noise. Written with
:func:`tunnelid.io.campaign_writer.write_campaign` in a lab's units (moment in N mm, sign flipped).
:func:`write_gust_static_campaign` adds the static runs of :mod:`tunnelid.synth.static` to the
same campaign (for chi_qs from the campaign's own static runs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
from scipy import signal as sps

from tunnelid.aero.admittance import LOADS, QuasiSteadyCoefficients, flat_plate_admittance, flat_plate_quasi_steady
from tunnelid.io.campaign_writer import SyntheticRun, write_campaign
from tunnelid.synth.imperfections import CLEAN, Imperfections, dirty_runs

__all__ = ["LAB_CHANNELS", "GUST_STATIC_LAB_CHANNELS", "GustCampaignSpec", "write_gust_campaign",
           "write_gust_static_campaign", "true_admittance", "tone_frequency"]

#: The virtual lab's channel map.
LAB_CHANNELS = {
    "time": {"column": "t", "unit": "s"},
    "wind_speed": {"column": "U_pitot", "unit": "m/s"},
    "u": {"column": "u_probe", "unit": "m/s"},
    "w": {"column": "w_probe", "unit": "m/s"},
    "drag": {"column": "Fx", "unit": "N"},
    "lift": {"column": "Fz", "unit": "N"},
    "moment": {"column": "My", "unit": "N mm", "sign": -1},
}


def _default_quasi_steady() -> QuasiSteadyCoefficients:
    return flat_plate_quasi_steady(mean_angle=math.radians(3.0))


@dataclass(frozen=True)
class GustCampaignSpec:
    """What the virtual tunnel builds (SI, model scale).

    ``admittance(frequency_hz) -> (nf, 3, 2)`` complex gives chi at the deck axis (None: the flat
    plate, chi_qs times the Sears function). ``tone_modes`` are (|U/W|, phase of U relative to W
    [deg]) of the vane modes; each tone frequency is run once per mode.
    """

    admittance: Callable | None = None
    quasi_steady: QuasiSteadyCoefficients = field(default_factory=_default_quasi_steady)
    mean_angle_deg: float = 3.0
    wind_speed: float = 10.0
    chord: float = 0.45
    span: float = 1.2
    air_density: float = 1.20
    sample_rate: float = 100.0
    tone_frequencies: tuple = (1.0, 3.0, 6.0)
    tone_modes: tuple = ((0.3, 40.0), (1.2, -70.0))
    tone_w_amplitude: float = 0.4            # [m/s]
    tone_duration: float = 40.0
    background_intensity: float = 0.01       # turbulence intensity under the tones
    broadband_runs: int = 1
    broadband_duration: float = 600.0
    intensity_u: float = 0.06
    intensity_w: float = 0.05
    length_scale: float = 0.3                # integral length scale of the generated turbulence [m]
    uw_correlation: float = -0.4             # share of w driven by u (coherent part)
    probe_upstream_m: float = 0.35
    buffeting_coefficient_rms: float = 0.002
    sensor_noise_n: float = 0.003            # per balance [N]
    probe_noise: float = 0.003               # [m/s]
    frequency_offset: float = 0.001          # actual / nominal - 1 of the vane drive
    file_format: str = "parquet"
    single_precision: bool = False           # 32-bit raw files (small sample data)
    write_quasi_steady_table: bool = True
    seed: int = 0
    imperfections: Imperfections = CLEAN  # a dirty rig (tunnelid.synth.imperfections), applied to every run

    def chi(self, frequency) -> np.ndarray:
        """The admittance of the virtual section (``admittance`` if given, else the flat plate).

        Parameters
        ----------
        frequency : array_like, shape (nf,)
            Frequencies. [Hz]

        Returns
        -------
        complex ndarray, shape (nf, 3, 2)
            chi, rows drag, lift, moment, columns u, w. [-]
        """
        if self.admittance is not None:
            return np.asarray(self.admittance(np.atleast_1d(frequency)), dtype=complex)
        return flat_plate_admittance(frequency=frequency, wind_speed=self.wind_speed, chord=self.chord,
                                     quasi_steady=self.quasi_steady)


def tone_frequency(spec: GustCampaignSpec, nominal: float) -> float:
    """The vane frequency actually driven for a nominal ``frequency_hz`` [Hz].

    Parameters
    ----------
    spec : GustCampaignSpec
        The campaign specification (its ``frequency_offset``).
    nominal : float
        Nominal ``frequency_hz`` of runs.csv. [Hz]

    Returns
    -------
    float
        Driven vane frequency. [Hz]
    """
    return nominal * (1.0 + spec.frequency_offset)


def true_admittance(spec: GustCampaignSpec, frequency) -> np.ndarray:
    """The truth behind :func:`write_gust_campaign` at ``frequency`` [Hz]: chi, shape (nf, 3, 2).

    Parameters
    ----------
    spec : GustCampaignSpec
        The campaign specification.
    frequency : array_like, shape (nf,)
        Frequencies. [Hz]

    Returns
    -------
    complex ndarray, shape (nf, 3, 2)
        chi, rows drag, lift, moment, columns u, w. [-]
    """
    return spec.chi(frequency)


def _von_karman(f, sigma, length, speed, component):
    x = f * length / speed
    if component == "u":
        s = 4 * length / speed / (1 + 70.8 * x**2) ** (5 / 6)
    else:
        s = 4 * length / speed * (1 + 755.2 * x**2) / (1 + 283.2 * x**2) ** (11 / 6)
    return sigma**2 * s


def _random_spectrum(rng, n, fs, density):
    """rfft coefficients of a Gaussian record of one-sided density ``density(f)``."""
    f = np.fft.rfftfreq(n, 1.0 / fs)
    amp = np.sqrt(density(f) * fs * n / 2.0)
    amp[0] = 0.0
    coeff = amp * (rng.standard_normal(len(f)) + 1j * rng.standard_normal(len(f))) / np.sqrt(2.0)
    if n % 2 == 0:
        coeff[-1] = coeff[-1].real * np.sqrt(2.0)
    return f, coeff


def _coloured_noise(rng, n, rms, corner, fs):
    b, a = sps.butter(2, min(corner / (0.5 * fs), 0.99))
    x = sps.lfilter(b, a, rng.standard_normal(n + 2000))[2000:]
    return rms * x / x.std()


def _gust_signals(spec: GustCampaignSpec, rng, duration: float, intensities, tone):
    fs, U = spec.sample_rate, spec.wind_speed
    n = int(round(duration * fs))
    t = np.arange(n) / fs
    iu, iw = intensities
    f, cu = _random_spectrum(rng, n, fs, lambda f: _von_karman(f, iu * U, spec.length_scale, U, "u"))
    _, cw_indep = _random_spectrum(rng, n, fs, lambda f: _von_karman(f, iw * U, spec.length_scale, U, "w"))
    rho = spec.uw_correlation
    cw = math.sqrt(1 - rho**2) * cw_indep + rho * (iw / iu) * cu
    chi = np.zeros((len(f), 3, 2), complex)
    chi[1:] = spec.chi(f[1:])
    chi[0] = spec.quasi_steady.admittance()
    q = 0.5 * spec.air_density * U**2
    scale = q * np.array([spec.chord, spec.chord, spec.chord**2]) / U
    tau = spec.probe_upstream_m / U
    shift = np.exp(2j * np.pi * f * tau)                 # probe sees the gust tau earlier
    irfft = lambda c: np.fft.irfft(c, n)                 # noqa: E731
    loads = {name: irfft(scale[i] * (chi[:, i, 0] * cu + chi[:, i, 1] * cw)) for i, name in enumerate(LOADS)}
    u_probe, w_probe = irfft(cu * shift), irfft(cw * shift)
    if tone is not None:
        frequency, ratio, phase_deg = tone
        omega = 2 * np.pi * frequency
        W = spec.tone_w_amplitude * np.exp(1j * rng.uniform(0, 2 * np.pi))
        Uc = ratio * np.exp(1j * math.radians(phase_deg)) * W
        chi_t = spec.chi(np.array([frequency]))[0]
        carrier = np.exp(1j * omega * t)
        for i, name in enumerate(LOADS):
            loads[name] = loads[name] + (scale[i] * (chi_t[i, 0] * Uc + chi_t[i, 1] * W) * carrier).real
        delay = np.exp(1j * omega * tau)
        u_probe = u_probe + (Uc * delay * carrier).real
        w_probe = w_probe + (W * delay * carrier).real
    cd, cl, cm = spec.quasi_steady.drag, spec.quasi_steady.lift, spec.quasi_steady.moment
    corner = 0.5 * U / spec.chord
    noise = spec.sensor_noise_n / spec.span
    bf = spec.buffeting_coefficient_rms
    signals = {
        "time": t,
        "wind_speed": U + 0.01 * rng.standard_normal(n),
        "u": U + u_probe + spec.probe_noise * rng.standard_normal(n),
        "w": w_probe + spec.probe_noise * rng.standard_normal(n),
        "drag": loads["drag"] + q * spec.chord * cd + _coloured_noise(rng, n, q * spec.chord * bf, corner, fs)
        + noise * rng.standard_normal(n),
        "lift": loads["lift"] + q * spec.chord * cl + _coloured_noise(rng, n, q * spec.chord * bf, corner, fs)
        + noise * rng.standard_normal(n),
        "moment": loads["moment"] + q * spec.chord**2 * cm
        + _coloured_noise(rng, n, q * spec.chord**2 * bf / 4, corner, fs) + 0.1 * noise * rng.standard_normal(n),
    }
    return signals


def _gust_runs(spec: GustCampaignSpec) -> list:
    rng = np.random.default_rng(spec.seed)
    runs = []
    base = {"kind": "gust", "mean_angle_deg": spec.mean_angle_deg, "wind_speed_m_s": spec.wind_speed}
    for fi, nominal in enumerate(spec.tone_frequencies):
        if nominal >= 0.5 * spec.sample_rate:
            raise ValueError(f"tone {nominal} Hz is above the Nyquist frequency")
        for mi, (ratio, phase) in enumerate(spec.tone_modes):
            run_id = f"G_T{fi + 1:02d}_{'AB'[mi] if mi < 2 else mi}"
            signals = _gust_signals(spec, rng, spec.tone_duration, (spec.background_intensity,) * 2,
                                    (tone_frequency(spec, nominal), ratio, phase))
            runs.append(SyntheticRun(row={"run_id": run_id, "file": f"data/{run_id}", "frequency_hz": nominal,
                                          "vane_mode": f"mode{mi + 1}", **base}, signals=signals))
    for bi in range(spec.broadband_runs):
        run_id = f"G_B{bi + 1:02d}"
        signals = _gust_signals(spec, rng, spec.broadband_duration, (spec.intensity_u, spec.intensity_w), None)
        runs.append(SyntheticRun(row={"run_id": run_id, "file": f"data/{run_id}", "frequency_hz": "",
                                      "vane_mode": "broadband", **base}, signals=signals))
    return runs


def _gust_settings(spec: GustCampaignSpec) -> dict:
    settings = {
        "title": "Virtual tunnel: active-turbulence gust campaign",
        "model": {"chord_m": spec.chord, "span_m": spec.span},
        "air": {"density_kg_m3": spec.air_density},
        "balance": {"axes": "wind"},
        "turbulence": {"probe_upstream_m": spec.probe_upstream_m},
    }
    if spec.write_quasi_steady_table:
        qs = spec.quasi_steady
        settings["quasi_steady"] = {"CD": qs.drag, "CL": qs.lift, "CM": qs.moment, "dCD_dalpha": qs.drag_slope,
                                    "dCL_dalpha": qs.lift_slope, "dCM_dalpha": qs.moment_slope}
    return settings


def write_gust_campaign(folder, spec: GustCampaignSpec = GustCampaignSpec()) -> Path:
    """Write a gust campaign: tone runs (per frequency and vane mode) and broadband runs.

    Parameters
    ----------
    folder : str or Path
        Campaign folder to create.
    spec : GustCampaignSpec, optional
        The campaign specification.

    Returns
    -------
    Path
        The campaign folder; :func:`true_admittance` and :func:`tone_frequency` give the truth.
    """
    return write_campaign(folder, settings=_gust_settings(spec), channels=LAB_CHANNELS, runs=dirty_runs(_gust_runs(spec), spec.imperfections, default_kind="gust"),
                          file_format=spec.file_format, single_precision=spec.single_precision)


#: The gust lab's channel map plus the static rig's pitch encoder (degrees, opposite sign).
GUST_STATIC_LAB_CHANNELS = {**LAB_CHANNELS, "pitch": {"column": "theta_enc", "unit": "deg", "sign": -1}}


def write_gust_static_campaign(folder, gust: GustCampaignSpec = GustCampaignSpec(), static=None) -> Path:
    """Write one campaign holding the gust runs of ``gust`` and the static runs of ``static``.

    The static runs are made by :func:`tunnelid.synth.static.write_static_campaign` (in a
    temporary folder), read back through :func:`tunnelid.io.campaign.load_run` and written
    again with the gust lab's channel map (:data:`GUST_STATIC_LAB_CHANNELS`), so that one
    campaign.toml serves both kinds of run. ``[quasi_steady]`` is written as ``gust`` says.

    Parameters
    ----------
    folder : path
    gust : GustCampaignSpec
        Its ``quasi_steady`` should be ``static.curves`` at ``gust.mean_angle_deg`` for the two
        sources of chi_qs to agree (the caller's choice: a test may make them differ).
    static : StaticCampaignSpec, optional
        Same chord, span and air density as ``gust`` (ValueError otherwise); None: its defaults
        with the gust model's geometry.

    Returns
    -------
    Path
        The campaign folder; the truth is :func:`true_admittance` and ``static.curves``.
    """
    import tempfile
    from dataclasses import replace

    from tunnelid.io.campaign import load_run, read_campaign
    from tunnelid.synth.static import StaticCampaignSpec, write_static_campaign

    if static is None:
        static = StaticCampaignSpec(chord=gust.chord, span=gust.span, air_density=gust.air_density)
    for name in ("chord", "span", "air_density"):
        if not math.isclose(getattr(static, name), getattr(gust, name), rel_tol=1e-12):
            raise ValueError(f"the static and gust specs must share {name}")
    if static.body_axes:
        raise ValueError("the combined campaign uses wind-axis balances (static.body_axes must be False)")
    runs = []
    with tempfile.TemporaryDirectory() as scratch:
        source = read_campaign(write_static_campaign(Path(scratch) / "static", replace(static, file_format="parquet")))
        for info in source.runs:
            run = load_run(source, info, signals=("wind_speed", "pitch", "drag", "lift", "moment"))
            row = {"run_id": info.run_id, "kind": info.kind, "file": f"data/{info.run_id}", "dof": info.dof or "",
                   "frequency_hz": "" if info.frequency_hz is None else info.frequency_hz,
                   "mean_angle_deg": info.mean_angle_deg, "wind_speed_m_s": info.wind_speed_m_s, **info.extra}
            runs.append(SyntheticRun(row=row, signals={k: run.data[k].to_numpy() for k in run.data.columns}))
    settings = _gust_settings(gust)
    settings["title"] = "Virtual tunnel: static and active-turbulence gust runs of one section"
    return write_campaign(folder, settings=settings, channels=GUST_STATIC_LAB_CHANNELS,
                          runs=runs + _gust_runs(gust), file_format=gust.file_format,
                          single_precision=gust.single_precision)
