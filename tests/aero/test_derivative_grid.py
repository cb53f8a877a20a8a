"""Derivatives on a common V* grid: the stability solver's interpolation, honest standard errors."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from tunnelid.aero.derivative_grid import resample_derivatives
from tunnelid.aero.derivative_models import TableDerivatives
from tunnelid.aero.notation import DERIVATIVES, convert_table
from tunnelid.aero.theory import flat_plate_flutter_derivatives
from tunnelid.cli.main import main
from tunnelid.errors import OptionError

LIFTING = ("H1", "H2", "H3", "H4", "A1", "A2", "A3", "A4")


def _theodorsen_points(vstar, relative_se=0.01):
    values = {n: np.array([float(flat_plate_flutter_derivatives(v)[n]) for v in vstar]) for n in LIFTING}
    return {n: (np.asarray(vstar, float), values[n], relative_se * np.abs(values[n]) + 1e-3) for n in LIFTING}


def test_grid_through_the_measured_points_returns_them():
    vstar = np.array([2.0, 4.0, 6.0, 8.0, 12.0, 16.0])
    points = _theodorsen_points(vstar)
    for method in ("pchip", "linear"):
        grid = resample_derivatives(points, vstar, method=method)
        for j, name in enumerate(grid.names):
            np.testing.assert_allclose(grid.values[:, j], points[name][1], rtol=1e-12)
            np.testing.assert_allclose(grid.std_errors[:, j], points[name][2], rtol=1e-9)


def test_values_are_what_the_stability_solver_reads():
    vstar = np.array([2.1, 3.9, 6.2, 8.05, 11.7, 15.9])
    points = _theodorsen_points(vstar)
    solver = TableDerivatives({n: (v, y) for n, (v, y, _) in points.items()})
    grid_v = np.linspace(2.1, 15.9, 37)
    grid = resample_derivatives(points, grid_v)
    reference = solver.values(grid_v)
    for j, name in enumerate(grid.names):
        np.testing.assert_allclose(grid.values[:, j], reference[:, DERIVATIVES.index(name)], rtol=1e-13)


def test_interpolation_follows_theodorsen_between_points():
    """Measured every 2 V*, read between: the flat plate's exact values within 0.5 % (|value| > 0.1).

    H4 is the exception, and it is the solver's too: K^2 H4 bends sharply below V* = 5, so read
    between V* = 2 and 4 it is 21 % off; from V* = 5 on it is within 1 % (docs/notation.md).
    """
    vstar = np.arange(2.0, 17.0, 2.0)
    grid_v = np.arange(3.0, 16.0, 2.0)
    grid = resample_derivatives(_theodorsen_points(vstar), grid_v)
    for j, name in enumerate(grid.names):
        exact = np.array([float(flat_plate_flutter_derivatives(v)[name]) for v in grid_v])
        use = np.abs(exact) > 0.1
        if name == "H4":
            assert abs(grid.values[0, j] / exact[0] - 1) > 0.15        # the known weak spot at V* = 3
            use &= grid_v >= 5
            tolerance = 0.01
        else:
            tolerance = 0.005
        assert np.max(np.abs(grid.values[use, j] / exact[use] - 1)) < tolerance, name


@pytest.mark.parametrize("method", ["linear", "pchip"])
def test_propagated_standard_errors_match_monte_carlo(method):
    rng = np.random.default_rng(3)
    vstar = np.array([2.0, 4.0, 6.0, 8.0, 12.0, 16.0])
    points = _theodorsen_points(vstar, relative_se=0.03)
    grid_v = np.array([3.0, 5.0, 7.0, 10.0, 14.0])
    predicted = resample_derivatives(points, grid_v, method=method).std_errors
    draws = []
    for _ in range(800):
        noisy = {n: (v, y + s * rng.standard_normal(y.size), s) for n, (v, y, s) in points.items()}
        draws.append(resample_derivatives(noisy, grid_v, method=method).values)
    observed = np.std(np.array(draws), axis=0, ddof=1)
    ratio = observed / predicted
    # 800 draws: the sample std has ~2.5 % relative scatter; the monotone cubic is only nearly linear.
    tolerance = 0.09 if method == "linear" else 0.2
    assert np.all(np.abs(ratio - 1) < tolerance), ratio


def test_outside_the_range_missing_or_held_and_flagged():
    points = _theodorsen_points(np.array([4.0, 6.0, 8.0]))
    grid = resample_derivatives(points, [2.0, 5.0, 10.0])
    assert np.all(np.isnan(grid.values[[0, 2]])) and np.all(np.isfinite(grid.values[1]))
    held = resample_derivatives(points, [2.0, 5.0, 10.0], extrapolate=True)
    assert held.extrapolated[[0, 2]].all() and not held.extrapolated[1].any()
    j = held.names.index("H1")                      # K H1 held: H1(10) = H1(8) * 10/8
    np.testing.assert_allclose(held.values[2, j], points["H1"][1][-1] * 10 / 8, rtol=1e-12)


def test_notations_scale_values_and_errors():
    points = _theodorsen_points(np.array([2.0, 4.0, 8.0, 16.0]))
    grid = resample_derivatives(points, [3.0, 6.0, 12.0])
    scanlan = grid.to_frame("scanlan")
    tomko = grid.to_frame("scanlan_tomko")
    np.testing.assert_allclose(tomko["value"], scanlan["value"] / 2)
    np.testing.assert_allclose(tomko["std_error"], scanlan["std_error"] / 2)
    polimi = grid.to_frame("polimi")
    expected = convert_table(scanlan.drop(columns=["notation", "symbol"]), to="polimi")
    np.testing.assert_allclose(polimi["value"], expected["value"], rtol=1e-13)
    np.testing.assert_allclose(polimi["std_error"], expected["std_error"], rtol=1e-13)
    assert set(polimi["symbol"]) == {f"{n[0].lower()}{n[1]}*" for n in LIFTING}
    wide = grid.to_wide("polimi")
    assert list(wide.columns[:4]) == ["reduced_velocity", "K", "h1*", "h1*_std_error"]


def test_bad_grid_is_an_option_error():
    points = _theodorsen_points(np.array([2.0, 4.0]))
    for bad in ([], [3.0, 2.0], [0.0, 1.0], [np.nan]):
        with pytest.raises(OptionError, match="--grid"):
            resample_derivatives(points, bad)


def test_cli_gives_a_gap_free_grid_from_a_campaign_table(tmp_path, small_forced_campaign):
    fitted = tmp_path / "fit"
    assert main(["fit", "flutter", str(small_forced_campaign), "-o", str(fitted), "-q", "--no-figure"]) == 0
    measured = pd.read_csv(fitted / "flutter_derivatives.csv")
    # Runs sit at slightly different V*: pivoting the measured table leaves gaps ...
    assert measured.pivot_table(index="reduced_velocity", columns="derivative", values="value").isna().any().any()
    out = tmp_path / "grid"
    assert main(["export", "derivatives", str(fitted / "flutter_derivatives.csv"), "-o", str(out), "-q",
                 "--grid", "4:10:1", "--notation", "scanlan,scanlan_tomko"]) == 0
    wide = pd.read_csv(out / "derivatives_grid_scanlan.csv")
    assert list(wide["reduced_velocity"]) == [4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0]
    # ... the grid has none inside the range every derivative was measured over.
    low = measured.groupby("derivative")["reduced_velocity"].min().max()
    high = measured.groupby("derivative")["reduced_velocity"].max().min()
    inside = wide[(wide["reduced_velocity"] >= low) & (wide["reduced_velocity"] <= high)]
    assert len(inside) >= 3 and inside.drop(columns=["reduced_velocity", "K"]).notna().all().all()
    tomko = pd.read_csv(out / "derivatives_grid_scanlan_tomko.csv")
    np.testing.assert_allclose(tomko["H1"], wide["H1"] / 2)
    names = {p.name for p in out.iterdir()} - {"quality.csv"}
    assert names == {"derivatives_grid.csv", "derivatives_grid_scanlan.csv",
                     "derivatives_grid_scanlan_tomko.csv", "metadata.json"}


@pytest.mark.parametrize("argv, culprit", [
    (["--grid", "4:2:1"], "--grid"), (["--grid", "a,b"], "--grid"), (["--notation", "cambridge"], "--notation"),
])
def test_cli_bad_options_one_line(tmp_path, capsys, argv, culprit):
    table = tmp_path / "t.csv"
    pd.DataFrame({"reduced_velocity": [2.0, 4.0], "derivative": ["H1", "H1"], "value": [-1.0, -2.0]}).to_csv(
        table, index=False)
    out = tmp_path / "o"
    assert main(["export", "derivatives", str(table), "-o", str(out), *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and culprit in err[0]
    assert not out.exists()
