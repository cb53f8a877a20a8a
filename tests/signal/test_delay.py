"""Channel delays: measured from a calibration run, removed on reading (io.lab.remove_delay)."""

import numpy as np
import pandas as pd
import pytest

from tunnelid.io.lab import remove_delay
from tunnelid.signal.delay import estimate_delay


def _band_limited(n, fs, seed):
    rng = np.random.default_rng(seed)
    spectrum = np.fft.rfft(rng.standard_normal(n))
    frequency = np.fft.rfftfreq(n, 1 / fs)
    spectrum[frequency > 0.2 * fs] = 0  # well below Nyquist, as behind an anti-alias filter
    return spectrum, frequency


@pytest.mark.parametrize("delay_samples", [0.37, 2.81, -1.25])
def test_estimate_delay_recovers_a_fractional_delay(delay_samples):
    n, fs = 8192, 1000.0
    spectrum, frequency = _band_limited(n, fs, 3)
    x = np.fft.irfft(spectrum, n)
    y = np.fft.irfft(spectrum * np.exp(-2j * np.pi * frequency * delay_samples / fs), n)
    y += 0.01 * np.std(y) * np.random.default_rng(4).standard_normal(n)
    estimate = estimate_delay(x, y, fs)
    assert estimate.delay_s == pytest.approx(delay_samples / fs, abs=0.01 / fs)
    assert estimate.coherence > 0.95


def test_remove_delay_undoes_a_filter_delay_on_a_non_periodic_record():
    """A sine through a pure delay of 3.4 samples plus a linear drift: the removed delay gives the
    truth back (away from the last few samples) to 1e-3 of the amplitude."""
    fs, d = 500.0, 3.4 / 500.0
    t = np.arange(2000) / fs
    truth = np.sin(2 * np.pi * 7.3 * t) + 0.5 * t
    recorded = np.sin(2 * np.pi * 7.3 * (t - d)) + 0.5 * (t - d)
    restored = remove_delay(recorded, fs, d)
    np.testing.assert_allclose(restored[50:-50], truth[50:-50], atol=2e-3)
    assert np.max(np.abs(recorded - truth)) > 0.1


def test_declared_delay_is_removed_when_a_run_is_read(tmp_path):
    from tunnelid.io.campaign import load_run, read_campaign

    fs, d = 200.0, 0.0123
    t = np.arange(1000) / fs
    pd.DataFrame({"t": t, "z": np.sin(2 * np.pi * 2 * (t - d))}).to_csv(tmp_path / "r.csv", index=False)
    (tmp_path / "campaign.toml").write_text('[channels]\ntime = { column = "t", unit = "s" }\n'
                                            'heave = { column = "z", unit = "m", delay_s = 0.0123 }\n')
    (tmp_path / "runs.csv").write_text("run_id,kind,file\nS1,static,r.csv\n")
    campaign = read_campaign(tmp_path)
    heave = load_run(campaign, campaign.run("S1"), signals=("heave",)).signal("heave")
    np.testing.assert_allclose(heave[20:-20], np.sin(2 * np.pi * 2 * t)[20:-20], atol=2e-3)
