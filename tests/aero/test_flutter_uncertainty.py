"""The flutter speed's uncertainty: Monte Carlo against the linearised propagation (sectional case)."""

import numpy as np
import pytest

from tunnelid.aero.derivative_models import TableDerivatives
from tunnelid.aero.flutter_uncertainty import flutter_speed_uncertainty, point_covariance
from tunnelid.aero.stability import SectionalStructure, StructuralMode, solve_pk
from tunnelid.aero.theory import flat_plate_flutter_derivatives
from tunnelid.errors import OptionError

IABSE = SectionalStructure(chord_m=31.0, air_density_kg_m3=1.22, mass_kg_per_m=22740.0, inertia_kg_m2_per_m=2.47e6,
                           modes=(StructuralMode("heave", 0.100, 0.003), StructuralMode("pitch", 0.278, 0.003)))
VSTAR = np.linspace(4.0, 24.0, 11)


def plate_points(relative_error=0.03):
    d = flat_plate_flutter_derivatives(VSTAR)
    return {n: (VSTAR, d[n], relative_error * np.abs(d[n])) for n in d}


def flutter_speed(points, window=(60.0, 95.0)):
    table = TableDerivatives({n: (v, x) for n, (v, x, _se) in points.items()})
    return solve_pk(IABSE, table, wind_speeds=np.linspace(*window, 8)).flutter_speed_m_s


@pytest.mark.slow
def test_monte_carlo_agrees_with_the_linearised_propagation():
    """3 % standard error on every point: the Monte Carlo spread and the first-order spread agree
    (measured: 0.928 and 0.932 m/s, 1.2 % of U_f, at N = 60), and the shares of the variance name
    A3 (0.35), H3 (0.24), A2 (0.24) and A1 (0.15): the torsional stiffness and damping terms."""
    points = plate_points()
    nominal = flutter_speed(points)
    r = flutter_speed_uncertainty(points, flutter_speed, samples=60, seed=4, nominal_frequency_hz=0.194,
                                  chord_m=31.0)
    assert r.nominal_m_s == pytest.approx(nominal)
    assert r.no_flutter == 0
    assert 0.8 < r.mc_std_m_s / r.linear_std_m_s < 1.25
    assert abs(r.mc_mean_m_s - nominal) < 3 * r.mc_std_m_s / np.sqrt(60) + 0.002 * nominal
    assert r.mc_interval_m_s[0] < nominal < r.mc_interval_m_s[1]
    assert sum(r.variance_share.values()) == pytest.approx(1.0)
    top = sorted(r.variance_share, key=r.variance_share.get, reverse=True)[:4]
    assert "A2" in top
    # the gradient predicts the central difference of a one-sigma move of one point
    k = int(np.argmax(np.abs(r.gradient["A2"])))
    moves = []
    for sign in (1.0, -1.0):
        moved = {n: (v, np.array(x), se) for n, (v, x, se) in points.items()}
        moved["A2"][1][k] += sign * points["A2"][2][k]
        moves.append(flutter_speed(moved))
    central = (moves[0] - moves[1]) / 2
    assert central == pytest.approx(r.gradient["A2"][k] * points["A2"][2][k], rel=0.1)


def test_covariance_correlates_points_at_one_reduced_velocity_only():
    points = plate_points()
    names, index, sigma, cov = point_covariance(points, {("H1", "A1"): 0.5})
    i = names.index("H1") + 3
    j = names.index("A1") + 3
    assert cov[i, j] == pytest.approx(0.5 * sigma[i] * sigma[j])
    assert cov[i, j + 1] == 0.0
    with pytest.raises(OptionError, match="no standard errors"):
        flutter_speed_uncertainty(plate_points(0.0), flutter_speed, samples=10)
