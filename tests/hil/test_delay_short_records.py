"""Actuator delay on short, slow HIL records (7.5 s at model scale, motion at 2 Hz and slower).

Before: the biased cross-correlation was pulled towards zero lag by the record's ends, the
refinement was bounded to ±10 samples around it, and the delay came out on that bound (10.3 ms
for a true 11.3 ms) with a standard error of 0.01 ms.
"""

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import signal as sps

from tunnelid.errors import IdentificationError
from tunnelid.hil.metrics import estimate_delay, shift_signal
from tunnelid.io.openfast_out import write_out
from tunnelid.io.prediction import load_prediction
from tunnelid.pipelines import hil
from tunnelid.synth.hil import HilCampaignSpec, HilRunSpec, write_hil_campaign

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_hil_check import _irregular_prediction  # noqa: E402

DELAY = 0.0113


@pytest.mark.slow
def test_virtual_hil_short_slow_records_delay_and_honest_errors(tmp_path):
    z, errors = [], []
    for seed in (3,):
        folder = tmp_path / f"s{seed}"
        folder.mkdir()
        # 52.5 s at full scale = 7.5 s at model scale (1:49); wave band 0.4-1.4 Hz and drift at model scale
        path = write_out(folder / "prediction.out", _irregular_prediction(seed=seed, duration=52.5))
        spec = HilCampaignSpec(runs=(HilRunSpec("R1", load_prediction(path)),), length_scale=49.0, delay=DELAY,
                               sample_rate=1000.0, seed=seed)
        table = hil.run(write_hil_campaign(folder / "c", spec), path).to_frame()
        errors.extend(table["delay_model_s"] - DELAY)
        z.extend((table["delay_model_s"] - DELAY) / table["delay_se_model_s"])
    errors, z = np.asarray(errors), np.asarray(z)
    assert len(z) == 6 and np.all(np.isfinite(z))
    assert np.max(np.abs(errors)) < 1e-4  # within 0.1 ms
    assert np.all(np.abs(z) < 4)  # honest standard errors (the Monte Carlo is the test below)


def _slow_motion(seed, corner=0.5, n=1500, fs=200.0):
    rng = np.random.default_rng(seed)
    b, a = sps.butter(4, corner / (fs / 2))
    command = sps.lfilter(b, a, rng.standard_normal(n + 3000))[3000:]
    t = np.arange(n) / fs
    measured = 0.98 * shift_signal(t, command, DELAY) + 2e-3 * command.std() * rng.standard_normal(n)
    ok = np.isfinite(measured)
    return command[ok], measured[ok]


def test_slow_random_motion_monte_carlo_z_scores():
    estimates = [estimate_delay(*_slow_motion(seed), sample_rate=200.0) for seed in range(30)]
    z = np.array([(e.delay - DELAY) / e.standard_error for e in estimates])
    assert max(abs(e.delay - DELAY) for e in estimates) < 1e-4
    assert np.mean(np.abs(z) <= 3) >= 0.9
    assert 0.45 < np.median(np.abs(z)) < 0.95


def test_an_estimate_on_its_search_bound_is_refused():
    command, measured = _slow_motion(7)
    with pytest.raises(IdentificationError, match="search bound"):
        estimate_delay(command, measured, sample_rate=200.0, max_delay=0.010)
    inside = estimate_delay(command, measured, sample_rate=200.0, max_delay=0.03)
    assert inside.delay == pytest.approx(DELAY, abs=1e-4)
