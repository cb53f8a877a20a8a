"""simulate floater --sea-states: one tidy statistics table, seeds reproducible, numbers equal to
the statistics of the single simulations."""

import numpy as np
import pandas as pd
import pytest

from tunnelid.cli.main import main
from tunnelid.errors import InputError
from tunnelid.io.platform import read_platform
from tunnelid.io.sea_states import read_sea_state_table
from tunnelid.pipelines import floater
from tunnelid.signal.design_loads import design_load_statistics


def test_sea_state_table_gives_the_pooled_statistics_of_its_seeds(tmp_path, fast_semi_platform, sea_state_table):
    platform, table = fast_semi_platform, sea_state_table
    argv = ["simulate", "floater", str(platform), "--sea-states", str(table), "--wohler", "3,10", "-q",
            "--workers", "0"]
    assert main([*argv, "-o", str(tmp_path / "a")]) == 0
    assert main([*argv, "-o", str(tmp_path / "b")]) == 0
    a = (tmp_path / "a" / "statistics.csv").read_bytes()
    assert a == (tmp_path / "b" / "statistics.csv").read_bytes()            # seeds reproducible
    frame = pd.read_csv(tmp_path / "a" / "statistics.csv")
    assert list(frame.columns[:6]) == ["sea_state", "dof", "mean", "std", "min", "max"]
    assert {"p05", "p50", "p95", "expected_max", "del_m03", "del_m10", "seeds"} <= set(frame.columns)
    assert list(frame["sea_state"].unique()) == ["calm", "rough"] and len(frame) == 2 * 7
    # the 'rough' rows are the statistics of seeds 5, 6, 7 of that sea, simulated one by one
    cases = read_sea_state_table(table, read_platform(platform).sea)
    rough = cases[1]
    assert rough.seeds == (5, 6, 7) and rough.sea.heading_rad == pytest.approx(np.radians(30))
    model = floater.load_platform_model(platform)
    heave = [floater.run(model, sea=rough.sea_for(s)).motions["heave"].to_numpy() for s in rough.seeds]
    truth = design_load_statistics(heave, duration_s=200.0, wohler_exponents=(3.0, 10.0))
    row = frame[(frame["sea_state"] == "rough") & (frame["dof"] == "heave")].iloc[0]
    for column, value in [("mean", truth.mean), ("std", truth.std), ("max", truth.maximum),
                          ("p95", truth.percentiles[95.0]), ("expected_max", truth.expected_max),
                          ("del_m03", truth.dels[3.0]), ("del_m10", truth.dels[10.0])]:
        assert row[column] == pytest.approx(value, rel=1e-9, abs=1e-12), column
    assert row["seeds"] == 3
    # a rougher sea moves the platform more: a physical sanity check of the table
    std = frame[frame["dof"] == "heave"].set_index("sea_state")["std"]
    assert std["rough"] > 2 * std["calm"]


@pytest.mark.parametrize("text, message", [
    ("sea_state,hs_m\nx,2\n", "missing column 'tp_s'"),
    ("sea_state,hs_m,tp_s,seeds\nx,2,8,0\n", "column 'seeds', line 2"),
    ("sea_state,hs_m,tp_s\nx,2,8\nx,3,9\n", "repeats line 2"),
    ("sea_state,hs_m,tp_s,dt_s,duration_s\nx,2,8,10,5\n", "dt_s"),
    ("sea_state,hs_m,tp_s,wind\nx,2,8,3\n", "unknown column"),
])
def test_a_bad_sea_state_table_is_one_line_naming_line_and_column(tmp_path, fast_semi_platform, text, message,
                                                                 capsys):
    platform = fast_semi_platform
    table = tmp_path / "seas.csv"
    table.write_text(text)
    with pytest.raises(InputError, match=message):
        read_sea_state_table(table, read_platform(platform).sea)
    assert main(["simulate", "floater", str(platform), "--sea-states", str(table), "-o", str(tmp_path / "o")]) == 2
    assert "seas.csv" in capsys.readouterr().err and not (tmp_path / "o").exists()
