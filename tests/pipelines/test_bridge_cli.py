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
