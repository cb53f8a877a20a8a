"""The floater pipeline and `tunnelid simulate floater` on the IEA-15 sample platform."""

import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from tunnelid.cli.main import main
from tunnelid.io.platform import SeaSpec, read_platform
from tunnelid.pipelines import floater as pf

SAMPLE = Path(__file__).parent.parent.parent / "sample_data" / "platforms"


@pytest.fixture(scope="module")
def linear_iea():
    spec = read_platform(SAMPLE / "iea15_semi.toml")
    # OpenFAST's state space (no fit: fast), linear model
    spec = dataclasses.replace(spec, quadratic_damping=np.zeros(6), radiation_ss=spec.wamit_file(".ss"))
    return pf.load_platform_model(spec)


def test_regular_wave_motions_follow_the_rao_table(linear_iea):
    period, height = 12.0, 4.0
    sea = SeaSpec(kind="regular", duration_s=10 * period, dt_s=0.05, height_m=height, period_s=period,
                  start="steady")
    res = pf.run(linear_iea, sea=sea)
    assert list(res.motions.columns) == list(pf.MOTION_COLUMNS)
    m = res.motions
    w = 2 * np.pi / period
    t = m["time_s"].to_numpy()[:-1]
    c = np.exp(-1j * w * t)
    eta = 2 * (m["wave_elevation"].to_numpy()[:-1] * c).mean()
    assert abs(eta) == pytest.approx(height / 2, rel=1e-9)
    # the RAO table's frequency grid is WAMIT's: compare at 12 s through the state-space RAO itself
    from tunnelid.hydro import floater as fl
    from tunnelid.hydro import second_order as so
    exc = linear_iea.excitation
    x = so.interpolate_excitation(omega_data=exc.omega, heading_data=exc.headings, excitation=exc.force,
                                  omega=[w], heading=0.0)
    rao = fl.rao_state_space(linear_iea.model, omega=[w], excitation=x)[0]
    for i, dof in enumerate(("surge", "heave", "pitch")):
        k = (0, 2, 4)[i]
        motion = 2 * (m[dof].to_numpy()[:-1] * c).mean()
        assert motion / eta == pytest.approx(rao[k], rel=2e-3)
    table = res.rao
    assert list(table.columns) == list(pf.RAO_COLUMNS) + ["amplitude_unit", "amplitude_panel_unit"]
    heave = table[table["dof"] == "heave"]
    low = heave.iloc[0]
    assert low["amplitude"] == pytest.approx(1.0, abs=0.03)        # long waves: the body follows the surface
    assert set(res.modes["dof"]) == {"surge", "sway", "heave", "roll", "pitch", "yaw"}


def test_decay_and_second_order_runs(linear_iea):
    decay = SeaSpec(kind="decay", duration_s=120.0, dt_s=0.1, decay_dof=2, decay_offset=1.0)
    res = pf.run(linear_iea, sea=decay)
    assert res.motions["heave"].iloc[0] == 1.0
    assert np.all(res.motions["wave_elevation"] == 0.0)
    period = res.modes.set_index("dof").loc["heave", "period_s"]
    from tunnelid.hydro.floater import zero_crossing_period
    assert zero_crossing_period(res.motions["time_s"], res.motions["heave"]) == pytest.approx(period, rel=0.01)
    sea = SeaSpec(kind="jonswap", duration_s=600.0, dt_s=0.1, hs_m=4.0, tp_s=9.0, seed=5, second_order="newman")
    newman = pf.run(linear_iea, sea=sea)
    full = pf.run(linear_iea, sea=dataclasses.replace(sea, second_order="full"))
    first = pf.run(linear_iea, sea=dataclasses.replace(sea, second_order="none"))
    # the mean drift pushes the platform downwave; Newman and the full QTF agree on the mean
    drift_n = newman.motions["surge"].mean() - first.motions["surge"].mean()
    drift_f = full.motions["surge"].mean() - first.motions["surge"].mean()
    assert drift_n > 0.05 and drift_f == pytest.approx(drift_n, rel=0.15)
    hs = 4 * newman.motions["wave_elevation"].std()
    assert hs == pytest.approx(4.0, rel=0.05)


def test_cli_writes_hil_prediction_tables(tmp_path):
    platform = tmp_path / "p.toml"
    text = (SAMPLE / "iea15_semi.toml").read_text()
    text = text.replace('wamit = "IEA-15-240-RWT-UMaineSemi"', f'wamit = "{(SAMPLE / "IEA-15-240-RWT-UMaineSemi").as_posix()}"')
    text = text.replace('# radiation_ss = "IEA-15-240-RWT-UMaineSemi.ss"',
                        f'radiation_ss = "{(SAMPLE / "IEA-15-240-RWT-UMaineSemi.ss").as_posix()}"')
    assert "\nradiation_ss" in text
    text = text.replace("duration_s = 3600.0", "duration_s = 300.0").replace("dt_s = 0.05", "dt_s = 0.1")
    platform.write_text(text)
    out = tmp_path / "out"
    assert main(["simulate", "floater", str(platform), "-o", str(out), "-q"]) == 0
    motions = pd.read_csv(out / "motions.csv")
    assert list(motions.columns) == list(pf.MOTION_COLUMNS) and len(motions) == 3001
    rao = pd.read_csv(out / "rao.csv")
    assert {"frequency_hz", "dof", "amplitude", "phase_deg"} <= set(rao.columns)
    assert (out / "metadata.json").is_file()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("mass_kg = 2.01e7", "mass_kg = -1"))
    assert main(["simulate", "floater", str(bad), "-o", str(tmp_path / "o2"), "-q"]) == 2
    assert not (tmp_path / "o2").exists()
