"""The uncertainty budget: exponents proven through the pipeline on raw data, coverage of U = 2 u_c."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pandas as pd
import pytest

from tunnelid.aero.uncertainty import (UncertaintyBudget, air_density_relative, combined_uncertainty,
                                       derivative_budget, derivative_exponents, static_budget, monte_carlo_interval, relative_systematic,
                                       static_exponents)
from tunnelid.errors import CampaignError
from tunnelid.io.uncertainty_budget import budget_from_settings, read_uncertainty_budget
from tunnelid.pipelines import flutter
from tunnelid.synth.forced import flat_plate_curves

R_AIR = 287.058  # J/(kg K), dry air


def test_exponents_follow_the_loads_definition():
    assert derivative_exponents("H4") == {"force": 1, "span": -1, "density": -1, "chord": -2, "heave_gain": -1}
    assert derivative_exponents("H3")["chord"] == -3 and derivative_exponents("H3")["pitch_gain"] == -1
    assert derivative_exponents("A1")["chord"] == -3 and "moment" in derivative_exponents("A1")
    assert derivative_exponents("A3")["chord"] == -4
    assert derivative_exponents("P1")["chord"] == -2 and derivative_exponents("P1")["sway_gain"] == -1
    assert derivative_exponents("P5")["heave_gain"] == -1
    assert "wind_speed" not in derivative_exponents("H1")          # U cancels (module doc)
    assert static_exponents("CM") == {"moment": 1, "span": -1, "chord": -2, "density": -1, "wind_speed": -2}
    assert static_exponents("CL", slope=True, pitot=True) == {"force": 1, "span": -1, "chord": -1,
                                                              "dynamic_pressure": -1, "pitch_gain": -1}


def _perturbed_copy(source, target, d):
    """The campaign as a rig with these systematic errors would have recorded and declared it."""
    shutil.copytree(source, target)
    scale = {"Fz_left": 1 + d["force"], "Fz_right": 1 + d["force"], "Fx_left": 1 + d["force"],
             "Fx_right": 1 + d["force"], "My_left": 1 + d["moment"], "My_right": 1 + d["moment"],
             "z_act": 1 + d["heave_gain"], "theta_act": 1 + d["pitch_gain"], "y_act": 1 + d["sway_gain"],
             "U_pitot": 1 + d["wind_speed"]}
    for path in (target / "data").glob("*.csv"):
        frame = pd.read_csv(path)
        for column, factor in scale.items():
            if column in frame:
                frame[column] = frame[column] * factor
        frame.to_csv(path, index=False, float_format="%.17g")
    toml = (target / "campaign.toml").read_text(encoding="utf-8")
    toml = toml.replace("chord_m = 0.45", f"chord_m = {0.45 + d['chord_m']!r}")
    toml = toml.replace("span_m = 1.2", f"span_m = {1.2 + d['span_m']!r}")
    toml = toml.replace("temperature_c = 20.0", f"temperature_c = {20.0 + d['temperature_k']!r}")
    toml = toml.replace("pressure_pa = 100978.449", f"pressure_pa = {100978.449 + d['pressure_pa']!r}")
    (target / "campaign.toml").write_text(toml, encoding="utf-8")
    return target


def _predicted_ratio(name, d):
    """c_estimate / c_clean = prod (1 + d_i)^n_i with the errors as the rig made them."""
    rho_ratio = ((100978.449 + d["pressure_pa"]) / (273.15 + 20.0 + d["temperature_k"])) / (100978.449 / 293.15)
    relative = {"force": d["force"], "moment": d["moment"], "span": d["span_m"] / 1.2,
                "chord": d["chord_m"] / 0.45, "density": rho_ratio - 1,
                "heave_gain": d["heave_gain"], "pitch_gain": d["pitch_gain"], "sway_gain": d["sway_gain"]}
    return math.prod((1 + relative[q]) ** n for q, n in derivative_exponents(name).items())


def test_exponents_hold_through_the_pipeline_on_raw_records(tmp_path, small_forced_campaign):
    """Raw loads, motions and wind speed scaled, geometry and air misdeclared: every derivative moves
    by exactly the budget's product of powers, and V* by (1 + d_U)/(1 + d_B)."""
    d = {"force": 0.013, "moment": -0.021, "heave_gain": 0.017, "pitch_gain": -0.011, "sway_gain": 0.0,
         "wind_speed": 0.031, "chord_m": 0.0042, "span_m": -0.006, "temperature_k": 2.5, "pressure_pa": -700.0}
    clean = flutter.run(small_forced_campaign).to_frame()
    dirty = flutter.run(_perturbed_copy(small_forced_campaign, tmp_path / "biased", d)).to_frame()
    assert list(clean["derivative"]) == list(dirty["derivative"])
    ratio = dirty["value"].to_numpy() / clean["value"].to_numpy()
    predicted = np.array([_predicted_ratio(n, d) for n in clean["derivative"]])
    np.testing.assert_allclose(ratio, predicted, rtol=2e-6)
    np.testing.assert_allclose(dirty["reduced_velocity"] / clean["reduced_velocity"],
                               (1 + d["wind_speed"]) / (1 + d["chord_m"] / 0.45), rtol=1e-9)


BUDGET = UncertaintyBudget(balance_force_rel=0.008, balance_moment_rel=0.010, wind_speed_rel=0.006,
                           temperature_k=0.5, pressure_pa=120.0, chord_m=0.0008, span_m=0.002,
                           heave_gain_rel=0.006, pitch_gain_rel=0.007)


def test_expanded_intervals_cover_95_percent(small_forced_campaign):
    """Systematic errors drawn from the declared budget, applied as the rig records them (exact, by the
    test above): |estimate - truth at the reported V*| <= 2 u_c for about 95 % of the derivatives."""
    table = flutter.run(small_forced_campaign).to_frame()
    names = table["derivative"].to_numpy()
    vstar = table["reduced_velocity"].to_numpy()
    value = table["value"].to_numpy()
    se = table["std_error"].to_numpy()
    density_rel = air_density_relative(BUDGET, temperature_c=20.0, pressure_pa=100978.449)
    relative_sys = np.array([relative_systematic(derivative_exponents(n), BUDGET, density_rel=density_rel,
                                                 chord_m=0.45, span_m=1.2) for n in names])
    vstar_rel = math.hypot(BUDGET.wind_speed_rel, BUDGET.chord_m / 0.45)
    slope = np.zeros_like(value)
    for name in np.unique(names):                 # the slope along V* from the table itself
        rows = np.flatnonzero(names == name)
        if rows.size > 1:
            slope[rows] = np.gradient(value[rows], vstar[rows])
    _, u_c = combined_uncertainty(value, se, relative_sys, slope=slope, coordinate_u=vstar * vstar_rel)
    # The table-level function the pipelines use gives the same intervals.
    columns = derivative_budget(names, vstar, value, se, BUDGET, temperature_c=20.0, pressure_pa=100978.449,
                                chord_m=0.45, span_m=1.2)
    np.testing.assert_allclose(columns.combined, u_c, rtol=1e-12)
    np.testing.assert_allclose(columns.expanded, 2 * u_c, rtol=1e-12)
    rng = np.random.default_rng(20261216)
    covered, random_only, total = 0, 0, 0
    for _ in range(400):
        d = {"force": rng.normal(0, BUDGET.balance_force_rel), "moment": rng.normal(0, BUDGET.balance_moment_rel),
             "heave_gain": rng.normal(0, BUDGET.heave_gain_rel), "pitch_gain": rng.normal(0, BUDGET.pitch_gain_rel),
             "sway_gain": 0.0, "wind_speed": rng.normal(0, BUDGET.wind_speed_rel),
             "chord_m": rng.normal(0, BUDGET.chord_m), "span_m": rng.normal(0, BUDGET.span_m),
             "temperature_k": rng.normal(0, BUDGET.temperature_k), "pressure_pa": rng.normal(0, BUDGET.pressure_pa)}
        estimate = value * np.array([_predicted_ratio(n, d) for n in names])
        reported_vstar = vstar * (1 + d["wind_speed"]) / (1 + d["chord_m"] / 0.45)
        truth = np.array([flat_plate_curves(v)[n] for v, n in zip(reported_vstar, names)])
        covered += int(np.sum(np.abs(estimate - truth) <= BUDGET.coverage_factor * u_c))
        random_only += int(np.sum(np.abs(estimate - truth) <= 2 * se))
        total += names.size
    coverage = covered / total
    print(f"expanded-interval coverage {coverage:.3f}; random part alone {random_only / total:.3f}")
    assert 0.92 <= coverage <= 0.985, coverage
    # The budget matters here: the random standard errors alone would cover far less.
    assert random_only / total < 0.85


def test_linear_propagation_agrees_with_monte_carlo():
    """GUM S1 against the linear law where the exponents are largest (A3: chord^-4)."""
    exponents = derivative_exponents("A3")
    relative_u = {"moment": 0.01, "span": 0.002, "density": 0.002, "chord": 0.004, "pitch_gain": 0.007}
    value, se = 0.61, 0.004
    linear = math.sqrt(se**2 + (value * math.sqrt(sum((n * relative_u[q]) ** 2 for q, n in exponents.items()))) ** 2)
    low, high, std = monte_carlo_interval(value, se, exponents, relative_u, draws=400_000, seed=1)
    assert abs(std / linear - 1) < 0.01
    assert abs((high - low) / (2 * 1.95996 * linear) - 1) < 0.01


def test_budget_reader(tmp_path):
    budget = budget_from_settings({"uncertainty": {"balance_force_rel": 0.005, "chord_m": 1e-4}})
    assert budget.balance_force_rel == 0.005 and budget.chord_m == 1e-4 and budget.coverage_factor == 2.0
    assert budget_from_settings({}) is None
    for table, culprit in [({"balance_force": 0.005}, "unknown entry"), ({"chord_m": -1.0}, ">= 0"),
                           ({"chord_m": "1 mm"}, "must be a number"), ({"chord_m": 10**400}, "too large"),
                           ({"chord_m": True}, "must be a number"),
                           ({"wind_speed_rel": 0.01, "dynamic_pressure_rel": 0.01}, "not both")]:
        with pytest.raises(CampaignError, match=culprit) as error:
            budget_from_settings({"uncertainty": table}, file="lab/campaign.toml")
        assert "lab/campaign.toml" in str(error.value) and "\n" not in str(error.value)
    (tmp_path / "campaign.toml").write_text("[uncertainty]\npitch_offset_deg = 0.05\n", encoding="utf-8")
    assert read_uncertainty_budget(tmp_path).pitch_offset_deg == 0.05


def test_static_budget_columns():
    """C_L = 2 pi alpha-like curve: the encoder offset enters through the slope, the gain only the slope."""
    budget = UncertaintyBudget(balance_force_rel=0.01, wind_speed_rel=0.005, pitch_offset_deg=0.1,
                               pitch_gain_rel=0.01)
    angle = np.array([-4.0, -2.0, 0.0, 2.0, 4.0])
    cl = 2 * np.pi * np.radians(angle)
    coefficient = static_budget("CL", angle, cl, np.zeros(5), budget, temperature_c=20.0, pressure_pa=101325.0,
                                chord_m=0.45, span_m=1.2)
    relative = math.hypot(0.01, 2 * 0.005)                    # force^1, U^-2 (density not declared)
    expected = np.hypot(np.abs(cl) * relative, 2 * np.pi * math.radians(0.1))
    np.testing.assert_allclose(coefficient.systematic, expected, rtol=1e-9)
    slope = static_budget("CL", angle, np.full(5, 2 * np.pi), np.zeros(5), budget, temperature_c=20.0,
                          pressure_pa=101325.0, chord_m=0.45, span_m=1.2, slope=True)
    np.testing.assert_allclose(slope.systematic, 2 * np.pi * math.sqrt(relative**2 + 0.01**2), rtol=1e-12)
    np.testing.assert_allclose(slope.expanded, 2 * slope.combined)
