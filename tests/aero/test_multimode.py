"""Multimode flutter: the sectional p-k is its one-node case; analytical truths of modal decks."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from tunnelid.aero.derivative_models import TheodorsenDerivatives
from tunnelid.aero.multimode import (
    ModalDeck, modal_aerodynamic_matrices, shape_products, solve_multimode, static_divergence,
    trapezoid_weights)
from tunnelid.aero.stability import (
    SectionalStructure, StructuralMode, aerodynamic_matrices, modal_deck, solve_pk)
from tunnelid.errors import OptionError

DATA = Path(__file__).resolve().parents[1] / "data"
#: IABSE TG3.1 Storebaelt section (Diana et al. 2020, Part 1), per unit length.
B, RHO, MASS, INERTIA = 31.0, 1.22, 22740.0, 2.47e6
SPAN = 1600.0


def iabse(zeta=0.003):
    return SectionalStructure(chord_m=B, air_density_kg_m3=RHO, mass_kg_per_m=MASS, inertia_kg_m2_per_m=INERTIA,
                              modes=(StructuralMode("heave", 0.100, zeta), StructuralMode("pitch", 0.278, zeta)))


def sine_deck(modes, nodes=41, scale=None):
    """A simply supported deck: modes = [(name, dof index, half-waves, frequency)], sine shapes."""
    x = np.linspace(0.0, SPAN, nodes)
    shapes = np.zeros((len(modes), nodes, 3))
    mass = []
    scale = scale or [1.0] * len(modes)
    for j, (_name, dof, waves, _f) in enumerate(modes):
        shapes[j, :, dof] = scale[j] * np.sin(waves * np.pi * x / SPAN)
        mass.append((INERTIA if dof == 1 else MASS) * SPAN / 2 * scale[j] ** 2)
    return ModalDeck(names=tuple(m[0] for m in modes), frequency_hz=[m[3] for m in modes],
                     damping_ratio=[0.003] * len(modes), generalized_mass=mass, x_m=x, shapes=shapes,
                     weights_m=trapezoid_weights(x), chord_m=B, air_density_kg_m3=RHO)


@pytest.fixture(scope="module")
def sectional():
    return solve_pk(iabse(), TheodorsenDerivatives(), wind_speeds=np.linspace(5.0, 150.0, 291))


def test_sectional_sweep_is_unchanged_by_the_multimode_refactor(sectional):
    """tunnelid 0.1's sectional p-k (tests/data) against the same case run through aero.multimode."""
    old = pd.read_csv(DATA / "pk_iabse_flat_plate_v0_1.csv")
    np.testing.assert_allclose(sectional.frequency_hz, old[["heave_frequency_hz", "pitch_frequency_hz"]], atol=1e-10)
    np.testing.assert_allclose(sectional.damping_ratio, old[["heave_damping_ratio", "pitch_damping_ratio"]],
                               atol=1e-10)
    # the values tunnelid 0.1 printed for this sweep
    assert sectional.flutter_speed_m_s == pytest.approx(77.47993798818435, rel=1e-12)
    assert sectional.flutter_frequency_hz == pytest.approx(0.1940045789989662, rel=1e-10)
    assert sectional.divergence_speed_m_s == pytest.approx(90.47709997358142, rel=1e-12)


def test_uniform_shapes_on_one_metre_give_the_sectional_result(sectional):
    """Two nodes 1 m apart carrying unit shapes: the modal matrices are the sectional ones."""
    shapes = np.zeros((2, 2, 3))
    shapes[0, :, 0] = 1.0
    shapes[1, :, 1] = 1.0
    deck = ModalDeck(names=("heave", "pitch"), frequency_hz=[0.1, 0.278], damping_ratio=[0.003, 0.003],
                     generalized_mass=[MASS, INERTIA], x_m=[0.0, 1.0], shapes=shapes,
                     weights_m=trapezoid_weights([0.0, 1.0]), chord_m=B, air_density_kg_m3=RHO)
    r = solve_multimode(deck, TheodorsenDerivatives(), wind_speeds=np.linspace(5.0, 150.0, 291))
    assert r.flutter_speed_m_s == pytest.approx(sectional.flutter_speed_m_s, rel=1e-9)
    np.testing.assert_allclose(r.damping_ratio, sectional.damping_ratio, atol=1e-9)


def test_symmetric_sine_pair_is_the_section_and_shape_scaling_changes_nothing(sectional):
    """heave and torsion on sin(pi x/L): G = L/2 = generalised mass per (m, I), exactly the section.
    Scaling a shape by c and its generalised mass by c² (another normalisation) changes nothing."""
    speeds = np.linspace(5.0, 150.0, 291)
    pair = [("h1", 0, 1, 0.100), ("t1", 1, 1, 0.278)]
    r = solve_multimode(sine_deck(pair), TheodorsenDerivatives(), wind_speeds=speeds)
    assert r.flutter_speed_m_s == pytest.approx(sectional.flutter_speed_m_s, rel=1e-9)
    assert r.critical_mode == "t1"
    scaled = solve_multimode(sine_deck(pair, scale=[3.7, 0.02]), TheodorsenDerivatives(), wind_speeds=speeds)
    assert scaled.flutter_speed_m_s == pytest.approx(r.flutter_speed_m_s, rel=1e-9)
    np.testing.assert_allclose(scaled.frequency_hz, r.frequency_hz, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(scaled.damping_ratio, r.damping_ratio, rtol=1e-7, atol=1e-9)


def test_orthogonal_shapes_do_not_couple_and_torsion_alone_diverges():
    """heave on sin(pi x/L) and torsion on sin(2 pi x/L) are orthogonal on the deck: no coupled
    flutter; the torsion mode diverges statically at sqrt(k_t / (½ rho B² K_M)), K_M = pi/2."""
    deck = sine_deck([("h1", 0, 1, 0.100), ("t2", 1, 2, 0.278)])
    r = solve_multimode(deck, TheodorsenDerivatives(), wind_speeds=np.linspace(5.0, 120.0, 116))
    assert r.flutter_speed_m_s is None
    u_div = np.sqrt(INERTIA * (2 * np.pi * 0.278) ** 2 / (0.5 * RHO * B**2 * np.pi / 2))
    assert static_divergence(deck, TheodorsenDerivatives()) == pytest.approx(u_div, rel=1e-4)
    assert r.static_divergence_speed_m_s == pytest.approx(u_div, rel=1e-4)


def test_branches_pass_through_a_frequency_crossing_without_swapping(sectional):
    """An antisymmetric heave mode at 0.2 Hz, orthogonal to the torsion mode whose frequency falls
    through 0.2 Hz on its way to flutter: each branch keeps its own (uncoupled) solution."""
    speeds = np.linspace(5.0, 100.0, 191)
    deck = sine_deck([("h1", 0, 1, 0.100), ("h2", 0, 2, 0.200), ("t1", 1, 1, 0.278)])
    r = solve_multimode(deck, TheodorsenDerivatives(), wind_speeds=speeds)
    pair = solve_multimode(sine_deck([("h1", 0, 1, 0.100), ("t1", 1, 1, 0.278)]), TheodorsenDerivatives(),
                           wind_speeds=speeds)
    alone = solve_multimode(sine_deck([("h2", 0, 2, 0.200)]), TheodorsenDerivatives(), wind_speeds=speeds)
    crossing = (r.frequency_hz[:, 2] - r.frequency_hz[:, 1])
    assert crossing[0] > 0 and crossing[-1] < 0                       # the frequencies do cross
    np.testing.assert_allclose(r.frequency_hz[:, [0, 2]], pair.frequency_hz, rtol=1e-7)
    np.testing.assert_allclose(r.damping_ratio[:, [0, 2]], pair.damping_ratio, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(r.frequency_hz[:, 1], alone.frequency_hz[:, 0], rtol=1e-7)
    assert r.flutter_speed_m_s == pytest.approx(sectional.flutter_speed_m_s, rel=1e-9)
    assert r.critical_mode == "t1"


def test_modal_matrices_of_unit_shapes_are_the_sectional_matrices():
    d = np.arange(1.0, 19.0)
    Ca, Ka = aerodynamic_matrices(d, chord_m=2.0, air_density_kg_m3=1.0, omega=3.0)
    G = shape_products(np.eye(3)[:, None, :], np.ones(1))
    Cm, Km = modal_aerodynamic_matrices(d, products=G, chord_m=2.0, air_density_kg_m3=1.0, omega=3.0)
    np.testing.assert_array_equal(Cm, Ca)
    np.testing.assert_array_equal(Km, Ka)
    assert modal_deck(iabse()).names == ("heave", "pitch")


def test_bad_decks_are_clear_errors():
    with pytest.raises(OptionError, match="strictly increasing"):
        trapezoid_weights([0.0, 0.0, 1.0])
    with pytest.raises(OptionError, match="shapes must be"):
        ModalDeck(names=("a",), frequency_hz=[0.1], damping_ratio=[0.0], generalized_mass=[1.0], x_m=[0.0, 1.0],
                  shapes=np.zeros((1, 3, 3)), weights_m=[0.5, 0.5], chord_m=1.0, air_density_kg_m3=1.2)
    with pytest.raises(OptionError, match="generalised masses"):
        ModalDeck(names=("a",), frequency_hz=[0.1], damping_ratio=[0.0], generalized_mass=[0.0], x_m=[0.0, 1.0],
                  shapes=np.zeros((1, 2, 3)), weights_m=[0.5, 0.5], chord_m=1.0, air_density_kg_m3=1.2)
