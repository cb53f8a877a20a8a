"""Static coefficients and slopes: closed forms, then synthetic campaigns through files and CLI."""

import json
import math

import numpy as np
import pandas as pd
import pytest

from tunnelid.aero.static import bin_pitch_sweep, fit_static_coefficients, fit_static_slopes
from tunnelid.cli.main import main
from tunnelid.errors import CampaignError, DataError, OptionError
from tunnelid.pipelines import static
from tunnelid.synth.static import (
    PolynomialStaticCurves, StaticCampaignSpec, true_static_coefficients, write_static_campaign)

RHO, B, U = 1.2, 0.45, 10.0
SPEC = StaticCampaignSpec(duration=40.0, buffeting_coefficient_rms=0.02, file_format="parquet", seed=7)


def ar1(rng, n, phi, rms):
    e = rng.standard_normal(n)
    x = np.empty(n)
    x[0] = e[0] / math.sqrt(1 - phi**2)
    for i in range(1, n):
        x[i] = phi * x[i - 1] + e[i]
    return rms * x * math.sqrt(1 - phi**2)


def test_coefficients_of_a_steady_record_and_their_errors():
    """Known C with AR(1) buffeting: the estimate scatters as its SE says (24 records)."""
    rng = np.random.default_rng(0)
    q = 0.5 * RHO * U**2
    means, errors = [], []
    for _ in range(24):
        n = 6000
        noise = ar1(rng, n, 0.95, 0.02 * q * B)
        est = fit_static_coefficients(drag=q * B * 0.08 + noise / 2, lift=q * B * 0.3 + noise,
                                      moment=q * B**2 * 0.05 + noise * B / 4, wind_speed=U,
                                      air_density=RHO, chord=B, angle_rad=0.0)
        means.append(est.values["CL"])
        errors.append(est.std_errors["CL"])
        assert est.n_effective["CL"] < n / 20          # tau = 39 samples
    assert np.mean(means) == pytest.approx(0.3, abs=3 * np.mean(errors) / np.sqrt(24))
    assert np.sqrt(np.mean(np.square(errors))) == pytest.approx(np.std(means, ddof=1), rel=0.35)


def test_ratio_of_means_with_a_fluctuating_wind():
    """L = q(t) B C exactly: the estimate is exact and its error (no buffeting) tiny."""
    rng = np.random.default_rng(1)
    speed = U * (1 + 0.05 * rng.standard_normal(4000))
    q = 0.5 * RHO * speed**2
    est = fit_static_coefficients(drag=q * B * 0.1, lift=q * B * -0.2, moment=q * B**2 * 0.03,
                                  wind_speed=speed, air_density=RHO, chord=B, angle_rad=0.1)
    assert est.values == pytest.approx({"CD": 0.1, "CL": -0.2, "CM": 0.03}, rel=1e-12)
    assert max(est.std_errors.values()) < 1e-12
    assert est.wind_speed == pytest.approx(math.sqrt(np.mean(speed**2)))


def test_local_regression_slopes_are_exact_for_quadratics():
    theta = np.radians(np.arange(-6.0, 7.0))
    curve = {"CL": 0.1 + 4.4 * theta - 3.0 * theta**2}
    fit = fit_static_slopes(theta, curve)
    np.testing.assert_allclose(fit.slopes["CL"], 4.4 - 6.0 * theta, rtol=1e-9)
    # linear fits over three points: central differences inside
    lin = fit_static_slopes(theta, curve, points=3, degree=1)
    assert lin.slopes["CL"][6] == pytest.approx(4.4, rel=1e-9)
    with pytest.raises(OptionError, match="degree"):
        fit_static_slopes(theta, curve, degree=3)
    with pytest.raises(DataError, match="two angles"):
        fit_static_slopes(np.zeros(3), {"CL": np.ones(3)})


def test_sweep_bins_by_angle():
    theta = np.linspace(-0.1, 0.1, 20_000)
    q = 0.5 * RHO * U**2
    curves = PolynomialStaticCurves()
    c = curves.values(theta)
    bins = bin_pitch_sweep(angle_rad=theta, drag=q * B * c["CD"], lift=q * B * c["CL"],
                           moment=q * B**2 * c["CM"], wind_speed=U, air_density=RHO, chord=B,
                           bin_width_rad=math.radians(1.0))
    for b in bins:
        truth = curves.values(b.angle_rad)
        # the bin mean of a cubic differs from the value at the mean angle by c'' w²/24 at most
        assert b.values["CL"] == pytest.approx(float(truth["CL"]), abs=2e-4)
    with pytest.raises(DataError, match="no angle bin"):
        bin_pitch_sweep(angle_rad=theta[:100], drag=np.ones(100), lift=np.ones(100), moment=np.ones(100),
                        wind_speed=U, air_density=RHO, chord=B, min_samples=500)


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    return write_static_campaign(tmp_path_factory.mktemp("static") / "deck", SPEC)


@pytest.fixture(scope="module")
def result(campaign):
    return static.run(campaign)


def test_recovery_on_a_synthetic_campaign(result):
    truth = pd.DataFrame(true_static_coefficients(SPEC))
    fixed = result.coefficients[result.coefficients["kind"] == "fixed"].reset_index(drop=True)
    assert list(fixed.columns[:9]) == list(static.COEFFICIENT_COLUMNS)
    np.testing.assert_allclose(fixed["mean_angle_deg"], truth["mean_angle_deg"], atol=1e-3)
    np.testing.assert_allclose(fixed["wind_speed_m_s"], U, rtol=0.002)
    for key in ("CD", "CL", "CM"):
        error = (fixed[key] - truth[key]).abs()
        # within 1 % of the truth (of the curve's largest magnitude where it crosses zero)
        scale = np.maximum(truth[key].abs(), 0.5 * truth[key].abs().max())
        assert (error <= 0.01 * scale).all(), (key, (error / scale).max())
        assert (error <= 4 * fixed[f"{key}_se"]).all()
    slopes = result.slopes[result.slopes["source"] == "fixed"].reset_index(drop=True)
    assert list(slopes.columns[:4]) == list(static.SLOPE_COLUMNS)
    inner = truth["mean_angle_deg"].abs() < 5.5
    for key in ("CL", "CM"):
        truth_slope = truth[f"d{key}_dalpha"]
        relative = (slopes[f"d{key}_dalpha"] - truth_slope).abs() / truth_slope.abs()
        # within 3 % inside; the two end angles have one-sided windows, whose quadratic fit of
        # the cubic truth is biased by ~2 % before noise (docs/static.md): 5 % there
        assert (relative[inner] <= 0.03).all(), (key, relative[inner].max())
        assert (relative[~inner] <= 0.05).all(), (key, relative[~inner].max())
        error = (slopes[f"d{key}_dalpha"] - truth_slope).abs()
        assert (error[inner] <= 5 * slopes[f"d{key}_dalpha_se"][inner]).all()
    # Table 1 of the seed: the Storebaelt-like deck has K_L = 4.4, K_M = 1.2 at 0 deg
    zero = slopes.iloc[(slopes["mean_angle_deg"]).abs().argmin()]
    assert zero["dCL_dalpha"] == pytest.approx(4.4, rel=0.03)
    assert zero["dCM_dalpha"] == pytest.approx(1.2, rel=0.03)


def test_sweep_recovery(result):
    bins = result.coefficients[result.coefficients["kind"] == "sweep"]
    assert len(bins) >= 30 and (bins["run_id"] == "SW_01").all()
    curves = SPEC.curves
    theta = np.radians(bins["mean_angle_deg"].to_numpy())
    truth = curves.values(theta)
    for key in ("CL", "CM"):
        scale = np.maximum(np.abs(truth[key]), 0.5 * np.abs(truth[key]).max())
        assert (np.abs(bins[key] - truth[key]) <= 0.01 * scale + 4 * bins[f"{key}_se"]).all()
    sweep_slopes = result.slopes[result.slopes["source"] == "SW_01"]
    inside = sweep_slopes["mean_angle_deg"].abs() < 6.5
    s_truth = curves.slopes(np.radians(sweep_slopes["mean_angle_deg"][inside].to_numpy()))
    error = np.abs(sweep_slopes["dCL_dalpha"][inside] - s_truth["CL"])
    # bins of 0.5 deg hold ~1500 correlated samples: the slopes are noisier than the fixed runs'
    assert (error <= np.maximum(0.03 * np.abs(s_truth["CL"]), 4 * sweep_slopes["dCL_dalpha_se"][inside])).all()
    assert np.median(error / np.abs(s_truth["CL"])) < 0.02
    assert result.sweeps["SW_01"] < 1e-3


def test_body_axes_campaign_gives_the_same_coefficients(tmp_path):
    spec = StaticCampaignSpec(angles_deg=(-4.0, 0.0, 4.0), duration=10.0, sweep_range_deg=None,
                              body_axes=True, file_format="parquet", seed=3)
    out = static.run(write_static_campaign(tmp_path / "body", spec))
    truth = pd.DataFrame(true_static_coefficients(spec))
    for key in ("CD", "CL", "CM"):
        assert (np.abs(out.coefficients[key] - truth[key]) <= 4 * out.coefficients[f"{key}_se"] + 1e-4).all()


def test_cli_fit_static(campaign, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["fit", "static", str(campaign), "-o", str(out), "-q"]) == 0
    table = pd.read_csv(out / "static_coefficients.csv")
    slopes = pd.read_csv(out / "static_slopes.csv")
    assert list(table.columns[:9]) == list(static.COEFFICIENT_COLUMNS)
    assert list(slopes.columns[:4]) == list(static.SLOPE_COLUMNS)
    assert (out / "static_coefficients.png").exists()
    meta = json.loads((out / "metadata.json").read_text())
    assert any(i["path"] == "runs.csv" for i in meta["inputs"])
    assert main(["fit", "static", str(campaign), "-o", str(tmp_path / "bad"), "--bin-width", "-1"]) == 2
    assert "--bin-width must be positive" in capsys.readouterr().err      # the flag, not the field
    assert not (tmp_path / "bad").exists()


def test_campaign_errors(tmp_path):
    spec = StaticCampaignSpec(angles_deg=(0.0,), duration=5.0, sweep_range_deg=None, file_format="parquet")
    folder = write_static_campaign(tmp_path / "one", spec)
    with pytest.raises(DataError, match="two angles"):
        static.run(folder)
    runs = pd.read_csv(folder / "runs.csv")
    runs.assign(kind="gust").to_csv(folder / "runs.csv", index=False)
    with pytest.raises(CampaignError, match="no static runs"):
        static.run(folder)
    with pytest.raises(OptionError, match="slope_points"):
        static.StaticOptions(slope_points=1)
    still = write_static_campaign(tmp_path / "still", StaticCampaignSpec(
        angles_deg=(0.0, 2.0), duration=5.0, wind_speed=0.1, sweep_range_deg=None, file_format="parquet"))
    with pytest.raises(DataError, match="S_01.*needs wind"):
        static.run(still)


def _pooled_by_angle(rows, key):
    """Inverse-variance mean and its SE of the rows at each distinct angle (written out here)."""
    out = {}
    for angle, part in rows.groupby(rows["mean_angle_deg"].round(9)):
        w = 1 / part[f"{key}_se"].to_numpy() ** 2
        out[angle] = (float(np.sum(w * part[key].to_numpy()) / w.sum()), float(1 / np.sqrt(w.sum())))
    return out


def test_slopes_table_carries_the_pooled_coefficients(tmp_path):
    """static_slopes.csv's CD, CL, CM and their _se are the inverse-variance means of the runs at each angle."""
    spec = StaticCampaignSpec(angles_deg=(0.0, 0.0, 2.0, 2.0, 2.0, 4.0, 6.0), duration=8.0, sweep_range_deg=None,
                              file_format="csv", seed=21)
    folder = write_static_campaign(tmp_path / "repeats", spec)
    toml = folder / "campaign.toml"
    # no pitch channel: the angle is the runs.csv mean_angle_deg, so repeated angles are pooled
    toml.write_text("\n".join(l for l in toml.read_text().splitlines() if not l.startswith("pitch =")) + "\n")
    fitted = static.run(folder)
    table, slopes = fitted.coefficients, fitted.slopes
    out = tmp_path / "out"
    assert main(["fit", "static", str(folder), "-o", str(out), "-q", "--no-figure"]) == 0
    written = pd.read_csv(out / "static_slopes.csv")
    assert list(written.columns[:4]) == list(static.SLOPE_COLUMNS)
    assert list(written.columns[-6:]) == ["CD", "CL", "CM", "CD_se", "CL_se", "CM_se"]
    np.testing.assert_allclose(written[list(written.columns[-6:])], slopes[list(written.columns[-6:])], rtol=1e-9)
    np.testing.assert_allclose(slopes["mean_angle_deg"], [0.0, 2.0, 4.0, 6.0], atol=1e-9)
    truth = spec.curves.values(np.radians(slopes["mean_angle_deg"].to_numpy()))
    for key in ("CD", "CL", "CM"):
        pooled = _pooled_by_angle(table, key)
        expected = np.array([pooled[a] for a in (0.0, 2.0, 4.0, 6.0)])
        np.testing.assert_allclose(slopes[key], expected[:, 0], rtol=1e-12)
        np.testing.assert_allclose(slopes[f"{key}_se"], expected[:, 1], rtol=1e-12)
        # the pooled value is the better estimate: within 4 of its (smaller) SEs of the truth
        assert (np.abs(slopes[key] - truth[key]) <= 4 * slopes[f"{key}_se"]).all(), key
        three = table[table["mean_angle_deg"].round(9) == 2.0][f"{key}_se"]
        assert slopes[f"{key}_se"][1] < three.min()


def test_slopes_of_a_sweep_carry_its_bins(result):
    """One bin per angle: the slopes table repeats that bin's coefficients and SEs (to rounding)."""
    bins = result.coefficients[result.coefficients["kind"] == "sweep"].sort_values("mean_angle_deg")
    sweep = result.slopes[result.slopes["source"] == "SW_01"]
    assert len(sweep) == len(bins)
    for key in ("CD", "CL", "CM", "CD_se", "CL_se", "CM_se"):
        np.testing.assert_allclose(sweep[key].to_numpy(), bins[key].to_numpy(), rtol=1e-14)


def test_pooling_without_standard_errors_is_the_plain_mean():
    fit = fit_static_slopes(np.radians([0.0, 0.0, 1.0, 2.0]), {"CL": np.array([0.1, 0.3, 0.2, 0.4])},
                            {"CL": np.array([0.0, 0.01, 0.02, 0.02])}, points=3, degree=1)
    np.testing.assert_allclose(fit.values["CL"], [0.2, 0.2, 0.4], rtol=1e-15)
    np.testing.assert_array_equal(fit.std_errors["CL"], [0.0, 0.02, 0.02])
