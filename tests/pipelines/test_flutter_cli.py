"""``tunnelid fit flutter`` end to end, and every bad input as a one-line error with nothing written."""

import json
import shutil
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from tunnelid.cli.main import main
from tunnelid.pipelines.flutter import TABLE_COLUMNS


def test_cli_writes_the_four_outputs(small_forced_campaign, tmp_path, capsys):
    out = tmp_path / "results"
    assert main(["fit", "flutter", str(small_forced_campaign), "-o", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["flutter_derivatives.csv", "flutter_derivatives.png",
                                                    "metadata.json", "quality.csv"]
    table = pd.read_csv(out / "flutter_derivatives.csv")
    assert list(table.columns[: len(TABLE_COLUMNS)]) == list(TABLE_COLUMNS)
    assert len(table) == 4 * 6
    assert set(table["derivative"]) == {"H1", "H4", "A1", "A4", "P5", "P6", "H2", "H3", "A2", "A3", "P2", "P3"}
    meta = json.loads((out / "metadata.json").read_text())
    assert meta["conventions"]["flutter_derivatives"].startswith("Scanlan")
    assert "forced runs" in capsys.readouterr().out


def test_console_script_runs(small_forced_campaign, tmp_path):
    exe = shutil.which("tunnelid")
    command = [exe] if exe else [sys.executable, "-m", "tunnelid"]
    done = subprocess.run(command + ["fit", "flutter", str(small_forced_campaign), "-o", str(tmp_path / "o"), "-q",
                                     "--no-figure", "--format", "parquet"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "o" / "flutter_derivatives.parquet").is_file()


@pytest.fixture
def campaign_copy(small_forced_campaign, tmp_path):
    target = tmp_path / "campaign"
    shutil.copytree(small_forced_campaign, target)
    return target


def _fails(campaign, tmp_path, capsys, *patterns, extra=()):
    out = tmp_path / "out"
    status = main(["fit", "flutter", str(campaign), "-o", str(out), "-q", *extra])
    err = capsys.readouterr().err.strip()
    assert status == 2
    assert len(err.splitlines()) == 1, err
    assert err.startswith("tunnelid: error: ")
    for pattern in patterns:
        assert pattern in err, (pattern, err)
    assert not out.exists() or not any(out.iterdir())
    assert not any(p.name.startswith(".out.tunnelid-staging") for p in tmp_path.iterdir())
    return err


def _edit_raw(campaign, run_id, edit):
    path = campaign / "data" / f"{run_id}.csv"
    frame = pd.read_csv(path)
    frame = edit(frame)
    frame.to_csv(path, index=False)


def test_missing_column(campaign_copy, tmp_path, capsys):
    _edit_raw(campaign_copy, "F_pitch_02", lambda f: f.drop(columns=["My_right"]))
    _fails(campaign_copy, tmp_path, capsys, "F_pitch_02.csv", "run 'F_pitch_02'", "moment", "My_right")


def test_misspelt_column_in_channel_map(campaign_copy, tmp_path, capsys):
    toml = campaign_copy / "campaign.toml"
    toml.write_text(toml.read_text().replace('"Fx_left"', '"Fx_lfet"'))
    _fails(campaign_copy, tmp_path, capsys, "Fx_lfet", "drag", "F_heave_01.csv")


def test_unknown_unit(campaign_copy, tmp_path, capsys):
    toml = campaign_copy / "campaign.toml"
    toml.write_text(toml.read_text().replace('unit = "N mm"', 'unit = "Nmmm"'))
    _fails(campaign_copy, tmp_path, capsys, "campaign.toml", "channel 'moment'", "unknown unit 'Nmmm'")


def test_non_monotonic_time(campaign_copy, tmp_path, capsys):
    def edit(frame):
        frame.loc[1000, "time_ms"] = frame.loc[998, "time_ms"]
        return frame

    _edit_raw(campaign_copy, "T_heave_02", edit)
    _fails(campaign_copy, tmp_path, capsys, "T_heave_02.csv", "time_ms", "line 1002", "decreasing")


def test_duplicated_time(campaign_copy, tmp_path, capsys):
    def edit(frame):
        frame.loc[300, "time_ms"] = frame.loc[299, "time_ms"]
        return frame

    _edit_raw(campaign_copy, "F_heave_01", edit)
    _fails(campaign_copy, tmp_path, capsys, "F_heave_01.csv", "line 302", "duplicated")


def test_nan_gap(campaign_copy, tmp_path, capsys):
    def edit(frame):
        frame.loc[4000:4010, "Fz_left"] = np.nan
        return frame

    _edit_raw(campaign_copy, "F_pitch_01", edit)
    _fails(campaign_copy, tmp_path, capsys, "F_pitch_01.csv", "Fz_left", "line 4002", "gap")


def test_forced_run_without_tare(campaign_copy, tmp_path, capsys):
    runs = campaign_copy / "runs.csv"
    frame = pd.read_csv(runs, dtype=str, keep_default_na=False)
    frame.loc[frame["run_id"] == "F_pitch_01", "tare_run"] = ""
    frame.to_csv(runs, index=False)
    _fails(campaign_copy, tmp_path, capsys, "runs.csv", "F_pitch_01", "tare_run", "line 6")


def test_forced_run_with_unknown_tare(campaign_copy, tmp_path, capsys):
    runs = campaign_copy / "runs.csv"
    runs.write_text(runs.read_text().replace(",T_heave_02,", ",T_heave_99,"))
    _fails(campaign_copy, tmp_path, capsys, "T_heave_99", "not in the run log", "tare_run")


def test_forced_run_with_zero_wind(campaign_copy, tmp_path, capsys):
    def edit(frame):
        frame["U_pitot"] = 0.01 * np.abs(np.sin(frame["time_ms"]))
        return frame

    _edit_raw(campaign_copy, "F_heave_02", edit)
    _fails(campaign_copy, tmp_path, capsys, "F_heave_02", "needs wind")


def test_motion_that_does_not_move(campaign_copy, tmp_path, capsys):
    def edit(frame):
        frame["theta_act"] = 1e-4 * np.random.default_rng(0).standard_normal(len(frame))
        return frame

    _edit_raw(campaign_copy, "F_pitch_02", edit)
    _fails(campaign_copy, tmp_path, capsys, "F_pitch_02", "theta_act")


def test_frequency_far_from_measured(campaign_copy, tmp_path, capsys):
    runs = campaign_copy / "runs.csv"
    frame = pd.read_csv(runs, dtype=str, keep_default_na=False)
    frame.loc[frame["run_id"] == "F_heave_01", "frequency_hz"] = "6.2"
    frame.to_csv(runs, index=False)
    _fails(campaign_copy, tmp_path, capsys, "runs.csv", "F_heave_01", "frequency_hz", "far from the measured")


def test_truncated_file(campaign_copy, tmp_path, capsys):
    path = campaign_copy / "data" / "T_pitch_01.csv"
    text = path.read_text()
    path.write_text(text[: int(len(text) * 0.6) + 3])
    _fails(campaign_copy, tmp_path, capsys, "T_pitch_01.csv")


def test_failed_run_leaves_existing_output_untouched(campaign_copy, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["fit", "flutter", str(campaign_copy), "-o", str(out), "-q", "--no-figure"]) == 0
    before = (out / "flutter_derivatives.csv").read_bytes()
    _edit_raw(campaign_copy, "F_pitch_02", lambda f: f.drop(columns=["Fz_left"]))
    status = main(["fit", "flutter", str(campaign_copy), "-o", str(out), "-q"])
    assert status == 2
    assert (out / "flutter_derivatives.csv").read_bytes() == before
    assert not (out / "flutter_derivatives.png").exists()


def test_bad_options_are_errors(small_forced_campaign, tmp_path, capsys):
    status = main(["fit", "flutter", str(small_forced_campaign), "-o", str(tmp_path / "o"), "--notation", "cambridge"])
    assert status == 2
    assert "unknown notation" in capsys.readouterr().err
    status = main(["fit", "flutter", str(small_forced_campaign), "-o", str(tmp_path / "o"), "--settle-tolerance", "3"])
    assert status == 2
    assert "--settle-tolerance must" in capsys.readouterr().err   # the flag, not the field name
    assert not (tmp_path / "o").exists()


def test_notation_tables(small_forced_campaign, tmp_path):
    out = tmp_path / "o"
    assert main(["fit", "flutter", str(small_forced_campaign), "-o", str(out), "-q", "--no-figure",
                 "--notation", "polimi,ntnu"]) == 0
    scanlan = pd.read_csv(out / "flutter_derivatives.csv")
    for name in ("polimi", "ntnu"):
        other = pd.read_csv(out / f"flutter_derivatives_{name}.csv")
        assert len(other) == len(scanlan)
        assert (other["notation"] == name).all()


def test_tare_with_wind(campaign_copy, tmp_path, capsys):
    def edit(frame):
        frame["U_pitot"] = 8.0
        return frame

    _edit_raw(campaign_copy, "T_pitch_02", edit)
    _fails(campaign_copy, tmp_path, capsys, "T_pitch_02", "has wind", "wind-off")


def test_rig_without_drag_balance_gives_lift_and_moment_derivatives(campaign_copy, tmp_path):
    toml = campaign_copy / "campaign.toml"
    toml.write_text("\n".join(line for line in toml.read_text().splitlines() if not line.startswith("drag ")) + "\n")
    out = tmp_path / "o"
    assert main(["fit", "flutter", str(campaign_copy), "-o", str(out), "-q", "--no-figure"]) == 0
    table = pd.read_csv(out / "flutter_derivatives.csv")
    assert not table["derivative"].str.startswith("P").any()
    assert set(table["derivative"]) == {"H1", "H4", "A1", "A4", "H2", "H3", "A2", "A3"}


def test_asking_for_a_load_the_map_lacks_is_an_error(campaign_copy, tmp_path, capsys):
    toml = campaign_copy / "campaign.toml"
    toml.write_text("\n".join(line for line in toml.read_text().splitlines() if not line.startswith("drag ")) + "\n")
    _fails(campaign_copy, tmp_path, capsys, "drag", extra=("--loads", "lift,drag"))
