"""Shared fixtures: small synthetic campaigns made by the virtual tunnel in temporary folders."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).resolve().parent / "data"


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def test_data() -> Path:
    return DATA


@pytest.fixture(scope="session")
def small_forced_spec():
    from tunnelid.synth.forced import ForcedCampaignSpec

    return ForcedCampaignSpec(reduced_velocities=(4.0, 10.0), dofs=("heave", "pitch"), duration=24.0,
                              sample_rate=400.0, ramp=3.0, file_format="csv", seed=11)


@pytest.fixture(scope="session")
def small_forced_campaign(tmp_path_factory, small_forced_spec) -> Path:
    """A read-only small forced campaign (copy it before corrupting it)."""
    from tunnelid.synth.forced import write_forced_campaign

    return write_forced_campaign(tmp_path_factory.mktemp("forced") / "campaign", small_forced_spec)


# --- design tables (tests/batch, tests/pipelines/test_floater_sea_states.py) ---

@pytest.fixture()
def fast_semi_platform(tmp_path, repo_root):
    """The IEA-15 semi with OpenFAST's radiation state space (no fit) and first-order waves only."""
    source = repo_root / "sample_data" / "platforms"
    text = (source / "iea15_semi.toml").read_text()
    text = text.replace('wamit = "IEA-15-240-RWT-UMaineSemi"', f'wamit = "{source / "IEA-15-240-RWT-UMaineSemi"}"')
    text = text.replace('# radiation_ss = "IEA-15-240-RWT-UMaineSemi.ss"',
                        f'radiation_ss = "{source / "IEA-15-240-RWT-UMaineSemi.ss"}"')
    text = text.replace('second_order = "full"', 'second_order = "none"')
    path = tmp_path / "semi.toml"
    path.write_text(text)
    return path


@pytest.fixture()
def sea_state_table(tmp_path):
    """Two sea states of 200 s, 2 and 3 seeds."""
    path = tmp_path / "seas.csv"
    path.write_text("sea_state,hs_m,tp_s,heading_deg,duration_s,dt_s,seed,seeds\n"
                    "calm,2.0,8.0,0,200,0.2,1,2\n"
                    "rough,5.0,11.0,30,200,0.2,5,3\n")
    return path
