"""Flutter derivatives from a dirty virtual tunnel (tunnelid.synth.imperfections).

Offsets, drift, mains hum, quantisation, repeated samples and time-stamp jitter are harmless to
phasors on whole settled cycles: the same accuracy as clean. A lag between the load and motion
channels is not: it is detected from the tare (whose inertial load has no phase) and flagged.
"""

import math

import numpy as np
import pandas as pd
import pytest

from tunnelid.aero.flutter_derivatives import DERIVATIVES_OF_DOF
from tunnelid.errors import DataError
from tunnelid.pipelines import flutter
from tunnelid.synth.forced import ForcedCampaignSpec, PolynomialCurves, true_derivatives, write_forced_campaign
from tunnelid.synth.imperfections import Imperfections

DECK = PolynomialCurves({
    "H1": (0.0, -0.5, 0.0), "H2": (0.0, -0.12, 0.0), "H3": (0.0, 0.0, -0.08), "H4": (1.0, -0.1, 0.0),
    "H5": (0.0, 0.12, 0.0), "H6": (0.4, 0.0, 0.0),
    "A1": (0.0, 0.12, 0.0), "A2": (0.0, -0.02, 0.0), "A3": (0.0, 0.0, 0.02), "A4": (0.2, 0.0, 0.0),
    "A5": (0.0, -0.02, 0.0), "A6": (0.1, 0.0, 0.0),
    "P1": (0.0, -0.25, 0.0), "P2": (0.0, 0.06, 0.0), "P3": (0.0, 0.0, 0.012), "P4": (0.3, 0.0, 0.0),
    "P5": (0.0, 0.14, 0.0), "P6": (0.3, 0.0, 0.0),
})

#: A lab's acquisition: loads per unit span [N/m, N m/m], motions [m, rad].
DIRTY = Imperfections(
    zero_offset={"lift": 0.5, "drag": -0.3, "moment": 0.05, "pitch": math.radians(0.03), "heave": 2e-4},
    drift={"lift": 0.2, "drag": 0.1, "moment": 0.02},
    mains_hum={"lift": 0.05, "drag": 0.05, "moment": 0.01},
    quantisation={"lift": 2e-3, "drag": 2e-3, "moment": 2e-4, "pitch": 1e-5, "heave": 1e-6, "sway": 1e-6},
    dropped_fraction=5e-4, dropped_mode="repeat", timestamp_jitter=2e-5, seed=9)


def _spec(imperfections, seed=555):
    return ForcedCampaignSpec(derivatives=DECK, reduced_velocities=(4.0, 11.0), dofs=("heave", "pitch", "sway"),
                              mean_angle_deg=2.0, static_coefficients=(0.12, 0.3, 0.04), buffeting_coefficient_rms=0.003,
                              duration=30.0, sample_rate=400.0, ramp=3.0, file_format="parquet", seed=seed,
                              imperfections=imperfections)


def _run(tmp_path, spec):
    result = flutter.run(write_forced_campaign(tmp_path / "c", spec))
    merged = result.to_frame().merge(pd.DataFrame(true_derivatives(spec)), on=["run_id", "derivative"],
                                     suffixes=("", "_true"))
    return result, merged


def _pair_errors(merged):
    values = merged.set_index(["run_id", "derivative"])
    errors = []
    for run_id, dof in merged[["run_id", "dof"]].drop_duplicates().itertuples(index=False):
        for disp, vel in DERIVATIVES_OF_DOF[dof].values():
            est = values.loc[(run_id, disp), "value"] + 1j * values.loc[(run_id, vel), "value"]
            true = values.loc[(run_id, disp), "value_true"] + 1j * values.loc[(run_id, vel), "value_true"]
            errors.append(abs(est - true) / abs(true))
    return np.asarray(errors)


def test_dirty_acquisition_gives_the_clean_accuracy_and_honest_errors(tmp_path):
    result, merged = _run(tmp_path, _spec(DIRTY))
    assert _pair_errors(merged).max() < 0.04  # the clean campaign of this spec: 3.4 %
    z = (merged["value"] - merged["value_true"]) / merged["std_error"]
    assert np.mean(np.abs(z) <= 3) >= 0.9
    assert 0.4 < np.median(np.abs(z)) < 1.0
    quality = result.quality_frame()
    lags = quality[quality["check"].str.startswith("channel_lag_")]
    assert len(lags) and (lags["severity"] == "info").all()


def test_a_load_channel_lag_is_detected_from_the_tare(tmp_path):
    # second-order 100 Hz anti-alias filters on the balance only: ~1.8 ms behind the encoders
    lagged = Imperfections(sensor_lag={"lift": (2, 100.0), "drag": (2, 100.0), "moment": (2, 100.0)})
    result, _ = _run(tmp_path, _spec(lagged, seed=556))
    quality = result.quality_frame()
    lags = quality[quality["check"].str.startswith("channel_lag_")]
    assert len(lags) >= len(result.runs) and (lags["severity"] == "warning").all()
    assert lags["message"].str.contains("ms").all()


def test_dropped_samples_as_empty_cells_are_an_error_naming_the_run(tmp_path):
    gaps = Imperfections(dropped_fraction=1e-3, dropped_mode="nan", seed=2)
    folder = write_forced_campaign(tmp_path / "c", _spec(gaps))
    with pytest.raises(DataError, match=r"run 'F_heave_01'.*line \d+: empty or NaN cells"):
        flutter.run(folder)


def test_a_logged_wind_speed_the_record_contradicts_is_flagged(tmp_path):
    folder = write_forced_campaign(tmp_path / "c", _spec(DIRTY))
    log = pd.read_csv(folder / "runs.csv")
    log.loc[log["run_id"] == "F_pitch_02", "wind_speed_m_s"] = 12.0  # the record says 9 m/s
    log.to_csv(folder / "runs.csv", index=False)
    quality = flutter.run(folder).quality_frame().set_index(["run_id", "check"])
    assert quality.loc[("F_pitch_02", "wind_speed_mismatch"), "severity"] == "warning"
    assert "12" in quality.loc[("F_pitch_02", "wind_speed_mismatch"), "message"]
    assert quality.loc[("F_pitch_01", "wind_speed_mismatch"), "severity"] == "info"
