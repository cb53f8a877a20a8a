"""Small pristine inputs for the bad-input corpus, made once per session from sample_data/.

Each base is a folder (copied before every mutation): a few runs of a sample campaign with the
raw files as CSV (mutations are text edits), or the sample platform/WAMIT/derivative files.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[2]
SAMPLES = ROOT / "sample_data"

#: (case count, must-work count) filled by the corpus tests, printed in the terminal summary.
COUNTS = {"bad": set(), "work": set(), "fuzz": 0}


def _campaign_subset(target: Path, sample: str, runs: list[str], *, rows: int | None = None,
                     keep_parquet: tuple = ()) -> Path:
    source = SAMPLES / sample
    target.mkdir(parents=True)
    (target / "data").mkdir()
    shutil.copy(source / "campaign.toml", target / "campaign.toml")
    log = pd.read_csv(source / "runs.csv", dtype=str, keep_default_na=False)
    log = log[log["run_id"].isin(runs)].copy()
    files = []
    for _, row in log.iterrows():
        raw = source / row["file"]
        if row["run_id"] in keep_parquet or raw.suffix == ".csv":
            shutil.copy(raw, target / row["file"])
            files.append(row["file"])
            continue
        frame = pd.read_parquet(raw)
        if rows is not None:
            frame = frame.iloc[:rows]
        name = str(Path(row["file"]).with_suffix(".csv"))
        frame.to_csv(target / name, index=False, float_format="%.9g")
        files.append(name)
    log["file"] = files
    log.to_csv(target / "runs.csv", index=False)
    return target


def _build_bases(root: Path) -> dict[str, Path]:
    bases = {}
    bases["static"] = _campaign_subset(root / "static", "static_deck", ["S_06", "S_07", "S_08", "S_09"],
                                       keep_parquet=("S_09",))
    bases["forced"] = _campaign_subset(root / "forced", "flat_plate_forced", ["F_heave_01", "T_heave_01"])
    bases["viv"] = _campaign_subset(root / "viv", "viv_twin_box", ["D1", "V1_up_07", "V1_up_08", "V1_up_09"])
    bases["gust"] = _campaign_subset(root / "gust", "gust_flat_plate", ["G_T03_A", "G_T03_B"], rows=12000)
    hil = root / "hil"
    hil.mkdir()
    for name in ("campaign.toml", "prediction.outb"):
        shutil.copy(SAMPLES / "hil_semi" / name, hil / name)
    (hil / "data").mkdir()
    shutil.copy(SAMPLES / "hil_semi" / "data" / "HIL01.csv", hil / "data" / "HIL01.csv")
    (hil / "runs.csv").write_text("run_id,kind,file,dof,sea_state\nHIL01,hil,data/HIL01.csv,,irregular\n")
    bases["hil"] = hil
    platform = root / "platform"
    platform.mkdir()
    for name in ("oc3_spar.toml", "spar.1", "spar.3", "spar.hst"):
        shutil.copy(SAMPLES / "platforms" / name, platform / name)
    bases["platform"] = platform
    flutter = root / "flutter"
    flutter.mkdir()
    shutil.copy(SAMPLES / "derivatives" / "flat_plate_coarse.csv", flutter / "derivatives.csv")
    shutil.copy(SAMPLES / "structures" / "iabse_storebaelt.toml", flutter / "structure.toml")
    bases["flutter"] = flutter
    files = root / "files"
    files.mkdir()
    for name in ("IEA-15-240-RWT-UMaineSemi.12d", "IEA-15-240-RWT-UMaineSemi.ss"):
        shutil.copy(SAMPLES / "platforms" / name, files / name)
    shutil.copy(ROOT / "tests" / "data" / "openfast" / "Test25.outb", files / "Test25.outb")
    bases["files"] = files
    return bases


@pytest.fixture(scope="session")
def bases(tmp_path_factory) -> dict[str, Path]:
    """Pristine small inputs (never mutate them: copy first)."""
    return _build_bases(tmp_path_factory.mktemp("bad-input-bases"))


def pytest_terminal_summary(terminalreporter):
    if COUNTS["bad"] or COUNTS["work"] or COUNTS["fuzz"]:
        terminalreporter.write_line(f"bad-input corpus: {len(COUNTS['bad'])} cases, {len(COUNTS['work'])} must-work"
                                    + (f", {COUNTS['fuzz']} fuzz examples" if COUNTS["fuzz"] else ""))


@pytest.fixture(scope="session")
def corpus_counts() -> dict:
    """The counters that the terminal summary prints."""
    return COUNTS
