"""The radiation state-space fit (seed Eq. 7–10) on the real OpenFAST / IEA-15 WAMIT files.

Acceptance numbers of issue 6: IEA-15 with ≤ 60 states, R²(K) ≥ 0.99 on 0–2.5 rad/s and ≥ 0.97
on the whole file, stable and passive; the shipped IEA-15 .ss (60 states) measured the same way
gives 0.964 and 0.944; the four NREL 5 MW platforms reach R² ≥ 0.99 on every significant term.
The time-domain check against the convolution of seed Eq. 7 is in test_radiation_convolution.py.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from tunnelid.errors import DataError, OptionError
from tunnelid.hydro import radiation as rad
from tunnelid.io.openfast_ss import format_hydrodyn_ss, read_hydrodyn_ss
from tunnelid.io.wamit import read_wamit_1
from tunnelid.pipelines import radiation as pipeline

DATA = Path(__file__).parent.parent / "data" / "hydro"
IEA = DATA / "iea15_umaine_semi" / "IEA-15-240-RWT-UMaineSemi"
PLATFORMS = {
    "oc4_semi": DATA / "oc4_semi" / "marin_semi.1",
    "oc3_spar": DATA / "oc3_spar" / "spar.1",
    "iti_barge": DATA / "iti_barge" / "barge.1",
    "mit_tlp": DATA / "mit_tlp" / "tlpmit.1",
}


def _fit(path, **options):
    data = read_wamit_1(path)
    with warnings.catch_warnings():
        warnings.simplefilter("error", rad.FitTargetWarning)
        # the barge's A and B disagree (tested in test_radiation_convolution.py)
        warnings.simplefilter("ignore", rad.KramersKronigWarning)
        fit = rad.fit_radiation_frequency_domain(
            omega=data.omega, added_mass=data.added_mass, damping=data.damping,
            added_mass_infinite=data.added_mass_infinite, present=data.present, **options)
    return data, fit


@pytest.fixture(scope="module")
def iea():
    return _fit(IEA.with_suffix(".1"))


@pytest.fixture(scope="module", params=sorted(PLATFORMS))
def platform(request):
    return (request.param,) + _fit(PLATFORMS[request.param])


# ------------------------------------------------------------------------------ kernel, K(t)
def test_kernel_and_impulse_response_of_a_known_system():
    # K(s) = 2 Re-pair with pole p, residue r: B(ω) = Re K(iω), K(t) = 2 Re(r e^{pt})
    p, r = complex(-0.3, 1.2), complex(0.8, -0.2)
    omega = np.linspace(0.001, 60.0, 60000)
    s = 1j * omega
    k = r / (s - p) + np.conj(r) / (s - np.conj(p))
    t = np.array([0.5, 1.0, 3.0, 8.0])
    kt = rad.impulse_response(omega=omega, damping=k.real, time=t)
    exact = 2 * np.real(r * np.exp(p * t))
    assert kt == pytest.approx(exact, abs=2e-3 * abs(exact).max())


def test_infinite_added_mass_estimate_on_iea15(iea):
    data, _ = iea
    est = rad.estimate_infinite_added_mass(omega=data.omega, added_mass=data.added_mass,
                                           damping=data.damping,
                                           pairs=[(i, i) for i in range(6)])
    truth = np.diag(data.added_mass_infinite)
    assert np.diag(est) == pytest.approx(truth, rel=5e-3)


def test_significant_pairs_are_the_ones_the_shipped_iea15_model_fits(iea):
    data, fit = iea
    pairs = {(p.i + 1, p.j + 1) for p in fit.pairs}
    assert pairs == {(1, 1), (2, 2), (3, 3), (4, 4), (5, 5), (6, 6),
                     (1, 5), (5, 1), (2, 4), (4, 2)}


# ---------------------------------------------------------------------------- must-show IEA
def test_iea15_fit_meets_the_acceptance_numbers(iea):
    data, fit = iea
    assert fit.n_states <= 60
    assert min(p.r2_K for p in fit.pairs) >= 0.99
    assert min(p.r2_K_all for p in fit.pairs) >= 0.97
    assert fit.worst_r2 >= 0.99                       # A and B meet the target too
    assert fit.stable and fit.max_pole_real_part < 0
    assert fit.passive
    # passivity re-checked independently on a finer grid than the fit used
    grid = np.linspace(1e-3, 100.0, 20000)
    lam = rad.passivity_margin(fit.kernel_response(grid))
    scale = np.abs(np.einsum("kii->ki", fit.kernel)).max()
    assert lam.min() >= -1e-8 * scale


def test_shipped_iea15_ss_measured_the_same_way():
    data = read_wamit_1(IEA.with_suffix(".1"))
    ss = read_hydrodyn_ss(IEA.with_suffix(".ss"))
    assert ss.n_states == 60 and ss.states_per_dof == (14, 14, 6, 10, 10, 6)
    table = pipeline.evaluate_state_space(ss, data, bands=[(0.0, 2.5), (0.0, 5.0)])
    worst = table.groupby("band_hi")["r2_K"].min()
    assert worst[2.5] == pytest.approx(0.964, abs=5e-4)
    assert worst[5.0] == pytest.approx(0.944, abs=5e-4)
    info = pipeline.describe_state_space(ss, data)
    assert info["stable"]


def test_shipped_barge_ss_reproduces_the_barge_kernel_with_hydrodyn_sign():
    data = read_wamit_1(DATA / "iti_barge" / "barge.1")
    ss = read_hydrodyn_ss(DATA / "iti_barge" / "barge.ss")
    assert ss.n_states == 30 and ss.states_per_dof == (6, 6, 2, 6, 6, 4)
    table = pipeline.evaluate_state_space(ss, data, bands=[(0.0, 2.5)])
    # FDI-toolbox fit of 2013: 0.93 (heave) … 0.99 (surge); with the opposite sign R² < -2
    assert table["r2_K"].min() > 0.92
    flipped = type(ss)(a=ss.a, b=ss.b, c=-ss.c, enabled_dofs=ss.enabled_dofs,
                       states_per_dof=ss.states_per_dof)
    assert pipeline.evaluate_state_space(flipped, data, bands=[(0.0, 2.5)])["r2_K"].max() < -2


# ----------------------------------------------------------------------- the 5 MW platforms
def test_platform_fit_meets_target_stable_passive(platform):
    name, data, fit = platform
    assert min(p.r2_K for p in fit.pairs) >= 0.99, name
    assert fit.worst_r2 >= 0.99, name
    assert fit.stable and fit.passive, name
    # states are grouped by input dof; B has one nonzero column per block
    start = 0
    for j, n in enumerate(fit.states_per_dof):
        block = fit.b[start:start + n]
        assert np.all(np.delete(block, j, axis=1) == 0)
        start += n


def _velocity(t, seed=1):
    rng = np.random.default_rng(seed)
    freqs = np.linspace(0.1, 2.0, 80)
    v = np.zeros((t.size, 6))
    for j in range(6):
        phase = rng.uniform(0, 2 * np.pi, freqs.size)
        v[:, j] = np.cos(np.outer(t, freqs) + phase).sum(axis=1)
    return v * np.tanh(t / 50.0)[:, None]


def test_state_space_simulation_matches_scipy_lsim(iea):
    from scipy import signal

    _, fit = iea
    t = np.arange(0.0, 200.0, 0.1)
    v = _velocity(t, seed=4)
    ours = rad.radiation_force_state_space(a=fit.a, b=fit.b, c=fit.c, time=t, velocity=v)
    _, ref, _ = signal.lsim((fit.a, fit.b, fit.c, np.zeros((6, 6))), v, t, interp=True)
    assert ours == pytest.approx(ref, abs=1e-6 * np.abs(ref).max())


# ----------------------------------------------------------------------------- .ss round trip
def test_our_ss_reads_back_to_the_same_response(iea, tmp_path):
    data, fit = iea
    result_ss = pipeline.HydroDynStateSpace(a=fit.a, b=fit.b, c=fit.c, enabled_dofs=(True,) * 6,
                                            states_per_dof=fit.states_per_dof, header="test")
    path = tmp_path / "x.ss"
    path.write_text(format_hydrodyn_ss(result_ss))
    back = read_hydrodyn_ss(path)
    assert back.states_per_dof == fit.states_per_dof
    k0 = fit.kernel_response(data.omega)
    k1 = rad.state_space_kernel(back.a, back.b, back.c, data.omega)
    assert k1 == pytest.approx(k0, abs=1e-7 * np.abs(k0).max())


def test_truncated_ss_is_an_error(tmp_path):
    text = IEA.with_suffix(".ss").read_text().splitlines()
    path = tmp_path / "cut.ss"
    path.write_text("\n".join(text[:-3]) + "\n")
    with pytest.raises(DataError, match="matrix rows"):
        read_hydrodyn_ss(path)
    text[10] = " ".join(text[10].split()[:20])
    path.write_text("\n".join(text) + "\n")
    with pytest.raises(DataError, match="line 11"):
        read_hydrodyn_ss(path)


# ------------------------------------------------------------------------------- bad input
def _spar():
    return read_wamit_1(PLATFORMS["oc3_spar"])


def test_missing_infinite_added_mass_is_estimated_with_a_named_warning():
    data = _spar()
    with pytest.warns(rad.AddedMassEstimatedWarning):
        fit = rad.fit_radiation_frequency_domain(omega=data.omega, added_mass=data.added_mass,
                                                 damping=data.damping, present=data.present)
    assert fit.added_mass_infinite_estimated
    assert np.diag(fit.added_mass_infinite)[:5] == pytest.approx(
        np.diag(data.added_mass_infinite)[:5], rel=5e-3)
    assert min(p.r2_K for p in fit.pairs) > 0.98


def test_negative_diagonal_damping_warns():
    data = _spar()
    damping = data.damping.copy()
    damping[40:45, 2, 2] = -0.2 * damping[:, 2, 2].max()
    with pytest.warns(rad.NegativeDampingWarning, match="B_33"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", rad.FitTargetWarning)
            # the corrupted B no longer matches A (Kramers–Kronig): warned too, not checked here
            warnings.simplefilter("ignore", rad.KramersKronigWarning)
            rad.fit_radiation_frequency_domain(omega=data.omega, added_mass=data.added_mass,
                                               damping=damping, max_order=4,
                                               added_mass_infinite=data.added_mass_infinite)


def test_bad_options_and_nan():
    data = _spar()
    kw = dict(omega=data.omega, added_mass=data.added_mass, damping=data.damping,
              added_mass_infinite=data.added_mass_infinite)
    with pytest.raises(OptionError, match="band"):
        rad.fit_radiation_frequency_domain(**kw, band=(2.0, 1.0))
    with pytest.raises(OptionError, match="target"):
        rad.fit_radiation_frequency_domain(**kw, target=1.5)
    with pytest.raises(DataError, match="inside the band"):
        rad.fit_radiation_frequency_domain(**kw, band=(0.0, 0.2))
    bad = data.added_mass.copy()
    bad[3, 0, 0] = np.nan
    with pytest.raises(DataError, match="NaN"):
        rad.fit_radiation_frequency_domain(**{**kw, "added_mass": bad})



@pytest.mark.parametrize("option", [dict(kernel="panel"), dict(tolerance=2.0), dict(max_order=1),
                                    dict(tolerance=0.0)])
def test_a_bad_option_is_an_error_before_any_warning(option):
    # without A∞ the fit would warn (AddedMassEstimatedWarning) before fitting: a wrong option
    # must stop it first, with nothing warned
    data = _spar()
    damping = data.damping.copy()
    damping[:, 2, 2] = -abs(damping[:, 2, 2])          # would warn NegativeDampingWarning too
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with pytest.raises(OptionError):
            rad.fit_radiation_frequency_domain(omega=data.omega, added_mass=data.added_mass,
                                               damping=damping, **option)
    assert caught == []

def test_significance_rules_on_real_files():
    def pairs(path):
        d = read_wamit_1(path)
        k = rad.radiation_kernel(omega=d.omega, added_mass=d.added_mass, damping=d.damping,
                                 added_mass_infinite=d.added_mass_infinite)
        return {(i + 1, j + 1) for i, j in rad.significant_pairs(k, present=d.present)}, k, d

    spar, _, _ = pairs(PLATFORMS["oc3_spar"])
    assert (6, 6) not in spar and (5, 5) in spar        # axisymmetric: no yaw radiation
    semi, k, d = pairs(PLATFORMS["oc4_semi"])
    assert (5, 3) not in semi and (3, 5) not in semi     # |K53| >> |K35|: panel artefact
    # a file listing one triangle only is taken as symmetric
    present = d.present & np.triu(np.ones((6, 6), dtype=bool))
    upper = {(i + 1, j + 1) for i, j in rad.significant_pairs(k, present=present)}
    assert (1, 5) in upper and (5, 1) not in upper
