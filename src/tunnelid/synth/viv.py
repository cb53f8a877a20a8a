"""Virtual tunnel: vortex-induced vibration campaigns from a wake-oscillator model.

A spring-mounted rigid section (heave, the cross-wind dof) is coupled to two van der Pol wake
oscillators after Facchinetti, de Langre & Biolley (2004), "Coupling of structure and wake
oscillators in vortex-induced vibrations", J. Fluids Struct. 19, 123-140,
doi:10.1016/j.jfluidstructs.2003.12.004 (their Eqs. 1, 3 and the acceleration coupling, Eq. 8).
Two shedding mechanisms with different Strouhal numbers stand for the separate shedding of a
multi-box deck (the two lock-in ranges of the seed paper's Fig. 3, Messina):

    m ÿ + (2 m ω_n ζ_0 + c_2 |ẏ|) ẏ + ½ ρ U D c_a ẏ + k y = ¼ ρ U² D Σ_i C_L0,i q_i + F_b(t)
    q̈_i + ε Ω_i (q_i² − 1) q̇_i + Ω_i² q_i = (A/D) ÿ,          Ω_i = 2π St_i U / D

(c_a: the fluid damping of Facchinetti's r_f = γ Ω ρ D² written as ½ ρ U D c_a; F_b: a small
white buffeting force). The quadratic damping c_2 |ẏ| ẏ makes the structural damping depend on
amplitude: its equivalent linear damping ratio is ζ(A) = ζ_0 + ζ_1 A/D with
c_2 = 3π m ζ_1 / (4 D) (equivalent linearisation, 8/(3π) c_2 ω A = 2 m ω ζ_1 A/D).

Every run is integrated with a fixed-step RK4, vectorised over all runs of a sweep (one pass for
the up sweep from rest, one for the down sweep started from the state of the next higher speed).
The truth (:func:`true_viv_response`) comes from the simulation itself: the steady amplitude is
the mean of the state envelope sqrt(y² + (ẏ/ω_n)²) over the last third of the record, and a run is
locked when one wake oscillator runs at the structure's frequency (zero crossings of q_i and y).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from tunnelid.io.campaign_writer import SyntheticRun, write_campaign
from tunnelid.synth.imperfections import CLEAN, Imperfections, apply_imperfections

__all__ = [
    "VIV_LAB_CHANNELS",
    "VivCampaignSpec",
    "VivTruth",
    "simulate_viv",
    "simulate_decay",
    "write_viv_campaign",
    "true_viv_response",
    "true_lockin_ranges",
    "true_decay",
]

#: The virtual lab's channel map (heave in mm, opposite sign; time in ms).
VIV_LAB_CHANNELS = {
    "time": {"column": "t_ms", "unit": "ms"},
    "wind_speed": {"column": "U_pitot", "unit": "m/s"},
    "heave": {"column": "z_laser", "unit": "mm", "sign": -1},
}


@dataclass(frozen=True)
class VivCampaignSpec:
    """What the virtual tunnel builds (model scale, SI unless the name says otherwise).

    ``damping_ratios`` are the small-amplitude structural damping ratios ζ_0 of the
    configurations (one decay run and one or two sweeps each); ``damping_slope`` is ζ_1, the
    growth of the damping ratio per unit A/D.
    """

    chord: float = 0.45
    depth: float = 0.06
    span: float = 1.2
    mass_per_length: float = 3.0
    air_density: float = 1.20
    natural_frequency: float = 8.0
    damping_ratios: tuple = (0.00064, 0.0016, 0.0028)
    damping_slope: float = 0.004
    strouhal_numbers: tuple = (0.17, 0.085)
    lift_coefficients: tuple = (0.80, 0.20)
    wake_epsilon: float = 0.3
    wake_coupling: float = 12.0
    fluid_damping_coefficient: float = 0.5
    reduced_velocities: tuple = tuple(np.round(np.arange(4.0, 14.01, 0.5), 3))
    down_sweeps: tuple = (0,)            # indices of damping_ratios that also get a down sweep
    preroll_cycles: float = 120.0        # simulated before the record starts (not recorded)
    record_cycles: float = 300.0
    steps_per_cycle: int = 32
    sample_rate: float = 80.0
    buffeting_force_psd: float = 1e-5    # one-sided PSD of the white buffeting force [(N/m)²/Hz]
    sensor_noise: float = 2e-5           # laser noise [m]
    speed_noise: float = 0.01            # relative RMS of the pitot reading
    decay_amplitude_nondim: float = 0.15  # release amplitude of the decay runs, A/D
    decay_cycles: float = 250.0
    file_format: str = "parquet"
    seed: int = 0
    scruton_reference: str = "chord"
    single_precision: bool = False       # raw signals (not time) as 32-bit floats (smaller files)
    record_wind_speed: bool = True       # False: no pitot channel (the run log's wind_speed_m_s is used)
    unsettled_runs: tuple = ()           # run_ids recorded from rest, no pre-roll (a run cut before it settles)
    imperfections: Imperfections = CLEAN  # a dirty rig (tunnelid.synth.imperfections): hold, ambient tail, ...


@dataclass(frozen=True)
class VivTruth:
    """The generator's own steady state of every viv run."""

    run_ids: tuple
    configuration: np.ndarray      # index into damping_ratios
    sweep: tuple
    reduced_velocity: np.ndarray   # U / (f_n D)
    amplitude: np.ndarray          # steady amplitude [m]
    locked: np.ndarray             # bool
    mechanism: np.ndarray          # index of the locked wake oscillator, -1 when none


def _quadratic_damping(spec: VivCampaignSpec) -> float:
    return 3.0 * math.pi * spec.mass_per_length * spec.damping_slope / (4.0 * spec.depth)


def _rk4(state, rhs, dt, steps, forcing, record_every, record_from):
    """Fixed-step RK4 of state (n_state, n_runs); returns the recorded states (n_rec, n_state, n_runs)."""
    records = []
    for step in range(steps):
        f = forcing[step] if forcing is not None else 0.0
        k1 = rhs(state, f)
        k2 = rhs(state + 0.5 * dt * k1, f)
        k3 = rhs(state + 0.5 * dt * k2, f)
        k4 = rhs(state + dt * k3, f)
        state = state + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if step + 1 >= record_from and (step + 1 - record_from) % record_every == 0:
            records.append(state.copy())
    return state, np.array(records)


def simulate_viv(spec: VivCampaignSpec, *, wind_speed, damping_ratio, initial_state=None, rng=None,
                 cycles=None, record_from_cycle=None):
    """Integrate the coupled section/wake-oscillator system for many runs at once.

    Parameters
    ----------
    wind_speed, damping_ratio : ndarray
        One value per run. [m/s], [-]
    initial_state : ndarray, optional
        (6, n_runs): y, ẏ, q1, q̇1, q2, q̇2 (default: at rest, wakes on their limit cycle).
    spec : VivCampaignSpec
        The section, wake oscillators and integration settings.
    rng : numpy.random.Generator, optional
        Random generator (seeded from ``spec.seed`` when None).
    cycles : float, optional
        Natural periods integrated (default: preroll plus record cycles of ``spec``).
    record_from_cycle : float, optional
        Natural periods integrated before recording starts (default: ``spec.preroll_cycles``).

    Returns
    -------
    time : ndarray
        Recorded sample times from the start of the record. [s]
    states : ndarray
        (n_samples, 6, n_runs).
    final : ndarray
        (6, n_runs), the state at the end.
    """
    rng = rng if rng is not None else np.random.default_rng(spec.seed)
    u = np.asarray(wind_speed, float)
    zeta = np.asarray(damping_ratio, float)
    n_runs = u.size
    m, d, rho = spec.mass_per_length, spec.depth, spec.air_density
    omega_n = 2 * math.pi * spec.natural_frequency
    k = m * omega_n**2
    c_lin = 2 * m * omega_n * zeta + 0.5 * rho * u * d * spec.fluid_damping_coefficient
    c2 = _quadratic_damping(spec)
    omegas = [2 * math.pi * st * u / d for st in spec.strouhal_numbers]
    lift = [0.25 * rho * u**2 * d * cl for cl in spec.lift_coefficients]
    eps, coupling = spec.wake_epsilon, spec.wake_coupling / d

    def rhs(s, f):
        y, v, q1, p1, q2, p2 = s
        acc = (lift[0] * q1 + lift[1] * q2 + f - (c_lin + c2 * np.abs(v)) * v - k * y) / m
        a1 = coupling * acc - eps * omegas[0] * (q1 * q1 - 1.0) * p1 - omegas[0] ** 2 * q1
        a2 = coupling * acc - eps * omegas[1] * (q2 * q2 - 1.0) * p2 - omegas[1] ** 2 * q2
        return np.array([v, acc, p1, a1, p2, a2])

    if initial_state is None:
        phase = rng.uniform(0, 2 * np.pi, (2, n_runs))
        initial_state = np.array([np.zeros(n_runs), np.zeros(n_runs),
                                  2 * np.cos(phase[0]), -2 * omegas[0] * np.sin(phase[0]),
                                  2 * np.cos(phase[1]), -2 * omegas[1] * np.sin(phase[1])])
    cycles = spec.preroll_cycles + spec.record_cycles if cycles is None else cycles
    record_from_cycle = spec.preroll_cycles if record_from_cycle is None else record_from_cycle
    dt_target = 1.0 / (spec.natural_frequency * spec.steps_per_cycle)
    record_every = max(1, int(round(1.0 / (spec.sample_rate * dt_target))))
    dt = 1.0 / (spec.sample_rate * record_every)
    steps = int(round(cycles / spec.natural_frequency / dt))
    record_from = int(round(record_from_cycle / spec.natural_frequency / dt))
    # (one-sided spectral density S: a force held over dt with variance S / (2 dt))
    forcing = math.sqrt(spec.buffeting_force_psd / (2 * dt)) * rng.standard_normal((steps, n_runs)) \
        if spec.buffeting_force_psd > 0 else None
    final, states = _rk4(np.asarray(initial_state, float), rhs, dt, steps, forcing, record_every, record_from)
    time = np.arange(len(states)) / spec.sample_rate
    return time, states, final


def simulate_decay(spec: VivCampaignSpec, *, damping_ratio: float, amplitude: float, cycles: float):
    """Wind-off free decay from rest at ``amplitude`` (closed RK4, same structural damping law).

    Returns time [s] and heave [m] sampled at ``spec.sample_rate``.

    Parameters
    ----------
    spec : VivCampaignSpec
        The section and integration settings.
    damping_ratio : float
        Small-amplitude structural damping ratio zeta_0. [-]
    amplitude : float
        Initial heave. [m]
    cycles : float
        Natural periods simulated.
    """
    m = spec.mass_per_length
    omega_n = 2 * math.pi * spec.natural_frequency
    k = m * omega_n**2
    c_lin = 2 * m * omega_n * damping_ratio
    c2 = _quadratic_damping(spec)

    def rhs(s, f):
        y, v = s
        return np.array([v, (-(c_lin + c2 * np.abs(v)) * v - k * y) / m])

    dt_target = 1.0 / (spec.natural_frequency * spec.steps_per_cycle)
    record_every = max(1, int(round(1.0 / (spec.sample_rate * dt_target))))
    dt = 1.0 / (spec.sample_rate * record_every)
    steps = int(round(cycles / spec.natural_frequency / dt))
    _, states = _rk4(np.array([amplitude, 0.0]), rhs, dt, steps, None, record_every, 0)
    states = np.vstack([[amplitude, 0.0], states])
    return np.arange(len(states)) / spec.sample_rate, states[:, 0]


def _zero_crossing_frequency(time, values):
    values = values - values.mean()
    up = np.nonzero((values[:-1] < 0) & (values[1:] >= 0))[0]
    if len(up) < 3:
        return 0.0
    # linear interpolation of the crossing instants
    t = time[up] - values[up] * (time[up + 1] - time[up]) / (values[up + 1] - values[up])
    return float((len(t) - 1) / (t[-1] - t[0]))


def _steady(spec: VivCampaignSpec, time, states):
    """Steady amplitude and lock state of each run from the simulated states (last third)."""
    omega_n = 2 * math.pi * spec.natural_frequency
    tail = slice(2 * len(time) // 3, None)
    y, v = states[tail, 0, :], states[tail, 1, :]
    amplitude = np.sqrt(y**2 + (v / omega_n) ** 2).mean(axis=0)
    n_runs = states.shape[2]
    mechanism = np.full(n_runs, -1)
    for run in range(n_runs):
        f_y = _zero_crossing_frequency(time[tail], y[:, run])
        if abs(f_y / spec.natural_frequency - 1) > 0.05:
            continue
        for index, wake in enumerate((2, 4)):
            f_q = _zero_crossing_frequency(time[tail], states[tail, wake, run])
            if abs(f_q / f_y - 1) < 0.01:
                mechanism[run] = index
                break
    return amplitude, mechanism


@dataclass(frozen=True)
class _SimulatedRun:
    run_id: str
    configuration: int
    sweep: str
    reduced_velocity: float
    wind_speed: float
    time: np.ndarray
    heave: np.ndarray
    amplitude: float
    mechanism: int


def _sweep_runs(spec, sweep, configurations, speed_index, time, states, amplitude, mechanism):
    vr = np.asarray(spec.reduced_velocities, float)
    speeds = vr * spec.natural_frequency * spec.depth
    tag = "up" if sweep == "up" else "dn"
    return [_SimulatedRun(run_id=f"V{c + 1}_{tag}_{i + 1:02d}", configuration=int(c), sweep=sweep,
                          reduced_velocity=float(vr[i]), wind_speed=float(speeds[i]), time=time,
                          heave=states[:, 0, j], amplitude=float(amplitude[j]), mechanism=int(mechanism[j]))
            for j, (c, i) in enumerate(zip(configurations, speed_index))]


def _simulate_campaign(spec: VivCampaignSpec) -> list[_SimulatedRun]:
    """Every viv run of the campaign (up sweeps, then down sweeps), simulated."""
    rng = np.random.default_rng(spec.seed)
    vr = np.asarray(spec.reduced_velocities, float)
    speeds = vr * spec.natural_frequency * spec.depth
    zetas = np.asarray(spec.damping_ratios, float)
    n_speeds, n_conf = len(vr), len(zetas)
    conf_up = np.repeat(np.arange(n_conf), n_speeds)
    index_up = np.tile(np.arange(n_speeds), n_conf)
    time, states, final_up = simulate_viv(spec, wind_speed=speeds[index_up], damping_ratio=zetas[conf_up], rng=rng)
    runs = _sweep_runs(spec, "up", conf_up, index_up, time, states, *_steady(spec, time, states))
    if spec.down_sweeps:
        conf_down = np.repeat(np.asarray(spec.down_sweeps, int), n_speeds)
        index_down = np.tile(np.arange(n_speeds), len(spec.down_sweeps))
        # start from the state of the next higher speed of the up sweep (continuation)
        source = conf_down * n_speeds + np.minimum(index_down + 1, n_speeds - 1)
        time, states, _ = simulate_viv(spec, wind_speed=speeds[index_down], damping_ratio=zetas[conf_down],
                                       initial_state=final_up[:, source].copy(), rng=rng)
        runs += _sweep_runs(spec, "down", conf_down, index_down, time, states, *_steady(spec, time, states))
    by_id = {run.run_id: k for k, run in enumerate(runs)}
    for run_id in spec.unsettled_runs:
        if run_id not in by_id:
            raise ValueError(f"unsettled_runs: no run {run_id!r} in the campaign")
        old = runs[by_id[run_id]]
        time, states, _ = simulate_viv(spec, wind_speed=np.array([old.wind_speed]),
                                       damping_ratio=zetas[[old.configuration]], rng=rng,
                                       cycles=spec.record_cycles, record_from_cycle=0.0)
        amplitude, mechanism = _steady(spec, time, states)
        runs[by_id[run_id]] = _SimulatedRun(
            run_id=run_id, configuration=old.configuration, sweep=old.sweep, reduced_velocity=old.reduced_velocity,
            wind_speed=old.wind_speed, time=time, heave=states[:, 0, 0], amplitude=float(amplitude[0]),
            mechanism=int(mechanism[0]))
    return runs


def _truth(runs) -> VivTruth:
    mechanism = np.array([r.mechanism for r in runs])
    return VivTruth(run_ids=tuple(r.run_id for r in runs), configuration=np.array([r.configuration for r in runs]),
                    sweep=tuple(r.sweep for r in runs), reduced_velocity=np.array([r.reduced_velocity for r in runs]),
                    amplitude=np.array([r.amplitude for r in runs]), locked=mechanism >= 0, mechanism=mechanism)


def true_decay(spec: VivCampaignSpec) -> list[dict]:
    """The truth behind the decay runs: natural frequency, ζ_0 and ζ_1 of each configuration.

    Parameters
    ----------
    spec : VivCampaignSpec
        The campaign specification.

    Returns
    -------
    list of dict
        run_id, frequency_hz [Hz], damping_ratio [-] and damping slope per A/D [-] of each decay run.
    """
    return [{"run_id": f"D{c + 1}", "frequency_hz": spec.natural_frequency, "damping_ratio": z,
             "damping_slope_per_nondim_amplitude": spec.damping_slope}
            for c, z in enumerate(spec.damping_ratios)]


def true_viv_response(spec: VivCampaignSpec) -> VivTruth:
    """The generator's steady state of every viv run (same simulation as the campaign).

    Parameters
    ----------
    spec : VivCampaignSpec
        The campaign specification.

    Returns
    -------
    VivTruth
        Steady amplitude, frequency and lock-in of every viv run.
    """
    return _truth(_simulate_campaign(spec))


def true_lockin_ranges(truth: VivTruth, spec: VivCampaignSpec, *, configuration: int, sweep: str = "up") -> list[dict]:
    """Contiguous runs of locked speeds of one curve: onset, peak and end V_r and peak amplitude.

    Parameters
    ----------
    truth : VivTruth
        The generator's steady state (true_viv_response).
    spec : VivCampaignSpec
        The campaign specification (its depth D).
    configuration : int
        0-based index of the damping configuration.
    sweep : {"up", "down"}, optional
        Sweep direction of the curve.

    Returns
    -------
    list of dict
        Onset, end and peak reduced velocity [-], peak amplitude [m] and A/D [-] of each range.
    """
    select = (truth.configuration == configuration) & (np.array(truth.sweep) == sweep)
    vr, amp, locked = truth.reduced_velocity[select], truth.amplitude[select], truth.locked[select]
    order = np.argsort(vr)
    vr, amp, locked = vr[order], amp[order], locked[order]
    ranges, start = [], None
    for i, flag in enumerate(np.append(locked, False)):
        if flag and start is None:
            start = i
        elif not flag and start is not None:
            part = slice(start, i)
            peak = start + int(np.argmax(amp[part]))
            ranges.append({"onset_reduced_velocity": vr[start], "end_reduced_velocity": vr[i - 1],
                           "peak_reduced_velocity": vr[peak], "peak_amplitude": amp[peak],
                           "peak_amplitude_nondim": amp[peak] / spec.depth})
            start = None
    return ranges


def write_viv_campaign(folder, spec: VivCampaignSpec = VivCampaignSpec()):
    """Write a VIV campaign: per configuration one decay run and its viv sweep(s).

    Parameters
    ----------
    folder : str or Path
        Campaign folder to create.
    spec : VivCampaignSpec, optional
        The campaign specification.

    Returns
    -------
    (Path, VivTruth)
        The campaign folder and the generator's steady state of every viv run.
    """
    simulated = _simulate_campaign(spec)
    rng = np.random.default_rng(spec.seed + 1)
    runs = []
    for c, zeta in enumerate(spec.damping_ratios):
        t, y = simulate_decay(spec, damping_ratio=zeta, amplitude=spec.decay_amplitude_nondim * spec.depth,
                              cycles=spec.decay_cycles)
        signals = {"time": t, "heave": y + spec.sensor_noise * rng.standard_normal(len(t)),
                   "wind_speed": 0.02 * np.abs(rng.standard_normal(len(t)))}
        row = {"run_id": f"D{c + 1}", "kind": "decay", "file": f"data/D{c + 1}", "dof": "heave",
               "wind_speed_m_s": 0.0, "decay_run": "", "sweep": "", "configuration": f"C{c + 1}"}
        signals = apply_imperfections(signals, replace(spec.imperfections, seed=spec.imperfections.seed + c),
                                      kind="decay")
        runs.append(SyntheticRun(row=row, signals=signals))
    for sim in simulated:
        n = len(sim.time)
        signals = {"time": sim.time, "heave": sim.heave + spec.sensor_noise * rng.standard_normal(n),
                   "wind_speed": sim.wind_speed * (1 + spec.speed_noise * rng.standard_normal(n))}
        row = {"run_id": sim.run_id, "kind": "viv", "file": f"data/{sim.run_id}", "dof": "heave",
               "wind_speed_m_s": round(sim.wind_speed, 3), "decay_run": f"D{sim.configuration + 1}",
               "sweep": sim.sweep, "configuration": f"C{sim.configuration + 1}"}
        signals = apply_imperfections(signals, replace(spec.imperfections, seed=spec.imperfections.seed + 1000 + len(runs)),
                                      kind="viv")
        runs.append(SyntheticRun(row=row, signals=signals))
    settings = {
        "title": "Virtual tunnel: VIV of a twin-box section (two shedding mechanisms)",
        "model": {"chord_m": spec.chord, "span_m": spec.span, "depth_m": spec.depth,
                  "mass_kg_per_m": spec.mass_per_length},
        "air": {"density_kg_m3": spec.air_density},
        "viv": {"scruton_reference": spec.scruton_reference},
    }
    channels = dict(VIV_LAB_CHANNELS)
    if not spec.record_wind_speed:
        del channels["wind_speed"]
    folder = write_campaign(folder, settings=settings, channels=channels, runs=runs,
                            file_format=spec.file_format, single_precision=spec.single_precision)
    return Path(folder), _truth(simulated)
