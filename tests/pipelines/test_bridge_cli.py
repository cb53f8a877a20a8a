"""`tunnelid flutter --bridge` and `tunnelid buffeting` on the sample bridge."""

import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.integrate import trapezoid

from tunnelid.cli.main import main

SAMPLE = Path(__file__).resolve().parents[2] / "sample_data" / "bridge_single_span"


def test_flutter_bridge_finds_the_sectional_flutter_speed(tmp_path):
    """The sample's symmetric heave/torsion pair on sin(pi x/L) is the IABSE section (77.48 m/s);
    the other modes are orthogonal to it or (sway) uncoupled by the derivatives."""
    out = tmp_path / "flutter"
    assert main(["flutter", "--bridge", str(SAMPLE), "-o", str(out), "--speeds", "40:100:61", "-q"]) == 0
    document = json.loads((out / "flutter.json").read_text())
    assert document["flutter_speed_m_s"] == pytest.approx(77.48, abs=0.01)
    assert document["critical_mode"] == 4
    assert document["modes_used"] == [1, 2, 3, 4, 5]
    table = pd.read_csv(out / "modes_in_wind.csv")
    assert list(table.columns[:4]) == ["wind_speed_m_s", "mode", "frequency_hz", "damping_ratio"]
    assert len(table) == 61 * 5


def test_flutter_bridge_rejects_sectional_options_and_leaves_no_output(tmp_path):
    out = tmp_path / "flutter"
    status = main(["flutter", "--bridge", str(SAMPLE), "--structure", "x.toml", "-o", str(out)])
    assert status != 0 and not out.exists()


def test_buffeting_writes_rms_and_psd(tmp_path):
    out = tmp_path / "buffeting"
    assert main(["buffeting", str(SAMPLE), "-o", str(out), "--speeds", "20:40:2", "--frequencies",
                 "0.002:0.8:300", "-q"]) == 0
    rms = pd.read_csv(out / "buffeting_rms.csv")
    psd = pd.read_csv(out / "buffeting_psd.csv")
    assert list(rms.columns) == ["wind_speed_m_s", "node", "x_m", "dof", "rms"]
    assert set(rms["dof"]) == {"heave", "sway", "torsion"}
    mid = rms[(rms["node"] == 21) & (rms["dof"] == "heave")]["rms"].to_numpy()
    assert mid[1] > mid[0] > 0                                  # grows with the wind speed
    ends = rms[rms["node"].isin([1, 41])]["rms"].to_numpy()
    np.testing.assert_allclose(ends, 0.0, atol=1e-12)           # simply supported
    one = psd[(psd["node"] == 21) & (psd["dof"] == "heave") & (psd["wind_speed_m_s"] == 40)]
    assert np.sqrt(trapezoid(one["psd"], one["frequency_hz"])) == pytest.approx(mid[1], rel=1e-9)


def test_buffeting_without_wind_is_an_error(tmp_path):
    folder = tmp_path / "bridge"
    shutil.copytree(SAMPLE, folder)
    text = (folder / "bridge.toml").read_text()
    (folder / "bridge.toml").write_text(text[: text.index("[wind]")])
    out = tmp_path / "out"
    assert main(["buffeting", str(folder), "-o", str(out)]) != 0
    assert not out.exists()


@pytest.mark.slow
def test_flutter_uncertainty_option_writes_the_table(tmp_path):
    """Two modes of the sample (the symmetric pair) and 3 % standard errors on A2 and A3 only."""
    folder = tmp_path / "bridge"
    shutil.copytree(SAMPLE, folder)
    modes = pd.read_csv(folder / "modes.csv")
    modes[modes["mode"].isin([2, 4])].to_csv(folder / "modes.csv", index=False)
    shapes = pd.read_csv(folder / "shapes.csv")
    shapes[shapes["mode"].isin([2, 4])].to_csv(folder / "shapes.csv", index=False)
    ads = pd.read_csv(folder / "ads.csv")
    ads["std_error"] = np.where(ads["derivative"].isin(["A2", "A3"]), 0.03 * ads["value"].abs(), 0.0)
    ads.to_csv(folder / "ads.csv", index=False)
    out = tmp_path / "flutter"
    assert main(["flutter", "--bridge", str(folder), "-o", str(out), "--speeds", "60:95:8", "--uncertainty", "12",
                 "-q"]) == 0
    document = json.loads((out / "flutter.json").read_text())["uncertainty"]
    assert document["nominal_m_s"] == pytest.approx(77.48, abs=0.01)
    assert 0.1 < document["linearised_std_m_s"] < 2.0
    assert document["interval_m_s"][0] < document["nominal_m_s"] < document["interval_m_s"][1]
    table = pd.read_csv(out / "flutter_uncertainty.csv")
    assert set(table["derivative"][:2]) == {"A2", "A3"}
    assert table["variance_share"].sum() == pytest.approx(1.0)
    assert main(["flutter", "--bridge", str(folder), "-o", str(tmp_path / "x"), "--uncertainty", "3"]) != 0


def test_simulate_wind_writes_a_reproducible_field(tmp_path):
    args = ["simulate", "wind", str(SAMPLE), "--speed", "30", "--duration", "120", "--rate", "5", "--seed", "11",
            "--format", "csv", "-q"]
    assert main(args + ["-o", str(tmp_path / "a")]) == 0
    assert main(args + ["-o", str(tmp_path / "b")]) == 0
    a = pd.read_csv(tmp_path / "a" / "wind_field.csv")
    b = pd.read_csv(tmp_path / "b" / "wind_field.csv")
    pd.testing.assert_frame_equal(a, b)
    assert a.shape == (600, 1 + 2 * 41) and list(a.columns[:2]) == ["time_s", "u_1"]
    assert main(["simulate", "wind", str(SAMPLE), "--speed", "-3", "-o", str(tmp_path / "c")]) != 0
    assert not (tmp_path / "c").exists()
