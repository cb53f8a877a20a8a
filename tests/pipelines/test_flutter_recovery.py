"""Recovery of known flutter derivatives from virtual-tunnel campaigns (issue: must show).

The campaigns here use seeds, curves and angles not used while developing the pipeline; the truth
is what the generator put in (tunnelid.synth.forced.true_derivatives).
"""

import numpy as np
import pandas as pd
import pytest

from tunnelid.aero.flutter_derivatives import DERIVATIVES_OF_DOF
from tunnelid.pipelines import flutter
from tunnelid.synth.forced import ForcedCampaignSpec, PolynomialCurves, true_derivatives, write_forced_campaign

#: A bluff deck with all 18 derivatives non-zero (c0 + c1 V* + c2 V*^2), magnitudes like a box girder's.
BLUFF_DECK = PolynomialCurves({
    "H1": (0.0, -0.6, 0.0), "H2": (0.0, -0.15, 0.0), "H3": (0.0, 0.0, -0.1), "H4": (1.2, -0.1, 0.0),
    "H5": (0.0, 0.1, 0.0), "H6": (0.5, 0.0, 0.0),
    "A1": (0.0, 0.15, 0.0), "A2": (0.0, -0.02, -0.001), "A3": (0.0, 0.0, 0.025), "A4": (0.3, -0.01, 0.0),
    "A5": (0.0, -0.03, 0.0), "A6": (0.1, 0.0, 0.0),
    "P1": (0.0, -0.2, 0.0), "P2": (0.0, 0.05, 0.0), "P3": (0.0, 0.0, 0.01), "P4": (0.4, 0.0, 0.0),
    "P5": (0.0, 0.15, 0.0), "P6": (0.4, 0.0, 0.0),
})


def _merged(folder, spec, options=flutter.FlutterOptions()):
    table = flutter.run(folder, options).to_frame()
    truth = pd.DataFrame(true_derivatives(spec))
    merged = table.merge(truth, on=["run_id", "derivative"], suffixes=("", "_true"), validate="one_to_one")
    assert len(merged) == len(truth) == len(table)
    return merged


def _pair_errors(merged):
    """|estimate - truth| / |truth| of each complex pair (displacement + i velocity) per run and load."""
    errors = []
    values = merged.set_index(["run_id", "derivative"])
    for run_id, dof in merged[["run_id", "dof"]].drop_duplicates().itertuples(index=False):
        for load, (disp, vel) in DERIVATIVES_OF_DOF[dof].items():
            est = values.loc[(run_id, disp), "value"] + 1j * values.loc[(run_id, vel), "value"]
            true = values.loc[(run_id, disp), "value_true"] + 1j * values.loc[(run_id, vel), "value_true"]
            errors.append((run_id, load, abs(est - true) / abs(true) if true != 0 else np.inf))
    return pd.DataFrame(errors, columns=["run_id", "load", "relative_error"])


@pytest.mark.slow
def test_bluff_deck_all_pairs_within_two_percent_body_axes_mean_angle(tmp_path):
    """Smooth flow (sigma_CL = 0.002), 60 s runs: every pair of all 18 derivatives within 2 %.

    The accuracy is limited by the buffeting near the forcing frequency alone (no bias: see the
    coverage test); with more buffeting the reported standard errors grow and say so.
    """
    spec = ForcedCampaignSpec(derivatives=BLUFF_DECK, reduced_velocities=(3.5, 7.0, 13.0), dofs=("heave", "pitch", "sway"),
                              mean_angle_deg=3.0, static_coefficients=(0.11, 0.25, 0.03), body_axes=True,
                              buffeting_coefficient_rms=0.002, file_format="parquet", seed=424242)
    merged = _merged(write_forced_campaign(tmp_path / "c", spec), spec)
    np.testing.assert_allclose(merged["reduced_velocity"], merged["reduced_velocity_true"], rtol=2e-3)
    errors = _pair_errors(merged)
    assert errors["relative_error"].max() < 0.02, errors.sort_values("relative_error").tail()


def test_flat_plate_lift_and_moment_pairs_within_two_percent(tmp_path):
    spec = ForcedCampaignSpec(reduced_velocities=(2.5, 6.0, 11.0, 18.0), dofs=("heave", "pitch"),
                              mean_angle_deg=-2.0, file_format="parquet", seed=97531)
    merged = _merged(write_forced_campaign(tmp_path / "c", spec), spec)
    errors = _pair_errors(merged)
    # a flat plate has no drag derivatives: relative errors of zero pairs are meaningless
    lifting = errors[errors["load"] != "drag"]
    assert lifting["relative_error"].max() < 0.02, lifting.sort_values("relative_error").tail()
    drag = merged[merged["derivative"].str.startswith("P")]
    assert (np.abs(drag["value"]) < 4 * drag["std_error"]).all()


@pytest.mark.slow
def test_standard_errors_cover_the_truth_and_are_not_inflated(tmp_path):
    z = []
    for seed in (8101, 8102, 8103, 8104, 8105, 8106):
        spec = ForcedCampaignSpec(derivatives=BLUFF_DECK, reduced_velocities=(4.5, 9.0), dofs=("heave", "pitch", "sway"),
                                  mean_angle_deg=1.5, duration=30.0, sample_rate=300.0, ramp=3.0,
                                  buffeting_coefficient_rms=0.03, file_format="parquet", seed=seed)
        merged = _merged(write_forced_campaign(tmp_path / f"c{seed}", spec), spec)
        z.extend((merged["value"] - merged["value_true"]) / merged["std_error"])
    z = np.asarray(z)
    assert len(z) == 6 * 2 * 3 * 6
    assert np.mean(np.abs(z) <= 3) >= 0.9
    # honest, not inflated: the z-scores spread like a unit normal
    assert 0.75 < np.sqrt(np.mean(z**2)) < 1.3


def test_csv_and_parquet_give_the_same_table(tmp_path, small_forced_spec, small_forced_campaign):
    from dataclasses import replace

    parquet = write_forced_campaign(tmp_path / "p", replace(small_forced_spec, file_format="parquet"))
    a = flutter.run(small_forced_campaign).to_frame()
    b = flutter.run(parquet).to_frame()
    np.testing.assert_allclose(a["value"], b["value"], rtol=1e-6, atol=1e-6)


def test_result_carries_provenance_and_quality(small_forced_campaign):
    result = flutter.run(small_forced_campaign)
    meta = result.provenance.to_dict()
    assert meta["options"]["harmonics"] == 3
    paths = {entry["path"] for entry in meta["inputs"]}
    assert {"campaign.toml", "runs.csv", "data/F_heave_01.csv", "data/T_heave_01.csv"} <= paths
    assert meta["digest"] == "blake3"
    assert all(entry["digest"].startswith("blake3:") and len(entry["digest"]) == 7 + 64
               for entry in meta["inputs"])
    quality = result.quality_frame()
    assert {"settled_fraction", "motion_harmonic_2", "snr_lift", "harmonic_3_moment"} <= set(quality["check"])
    assert list(result.to_frame().columns[:11]) == list(flutter.TABLE_COLUMNS)
    assert (result.to_frame()["model_config"] == "A").all()  # extra runs.csv columns carried over
