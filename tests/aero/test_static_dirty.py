"""Static coefficients from a dirty virtual tunnel (tunnelid.synth.imperfections).

Hum, quantisation, repeated samples, time-stamp jitter and a small encoder zero offset average out
of a mean load: the clean accuracy. A zero offset of the balance does not (it is a mean load): it
must be removed with a wind-off zero record before the reduction (docs/dirty_records.md).
"""

import math

import numpy as np
import pandas as pd

from tunnelid.pipelines import static
from tunnelid.synth.imperfections import Imperfections
from tunnelid.synth.static import StaticCampaignSpec, true_static_coefficients, write_static_campaign

DIRTY = Imperfections(mains_hum={"lift": 0.05, "drag": 0.05, "moment": 0.01},
                      quantisation={"lift": 2e-3, "drag": 2e-3, "moment": 2e-4, "pitch": 1e-5},
                      zero_offset={"pitch": math.radians(0.01)}, dropped_fraction=5e-4, dropped_mode="repeat",
                      timestamp_jitter=5e-5, seed=31)


def test_dirty_static_runs_in_body_axes_give_the_clean_accuracy(tmp_path):
    spec = StaticCampaignSpec(angles_deg=(-4.0, 0.0, 4.0), duration=10.0, sweep_range_deg=None, body_axes=True,
                              file_format="parquet", seed=8, imperfections=DIRTY)
    out = static.run(write_static_campaign(tmp_path / "c", spec))
    truth = pd.DataFrame(true_static_coefficients(spec))
    for key in ("CD", "CL", "CM"):
        z = (out.coefficients[key] - truth[key]) / out.coefficients[f"{key}_se"]
        assert (np.abs(z) < 4).all(), (key, z)


def test_a_balance_zero_offset_biases_the_mean_loads(tmp_path):
    # what the campaign format cannot see: documented, and shown here so that the claim stays true
    offset = Imperfections(zero_offset={"lift": 0.5})  # N/m: 2 % of q B at 10 m/s
    clean = StaticCampaignSpec(angles_deg=(0.0, 2.0), duration=10.0, sweep_range_deg=None, file_format="parquet", seed=8)
    dirty = StaticCampaignSpec(angles_deg=(0.0, 2.0), duration=10.0, sweep_range_deg=None, file_format="parquet", seed=8,
                               imperfections=offset)
    a = static.run(write_static_campaign(tmp_path / "a", clean)).coefficients
    b = static.run(write_static_campaign(tmp_path / "b", dirty)).coefficients
    q_b = 0.5 * clean.air_density * clean.wind_speed**2 * clean.chord
    np.testing.assert_allclose(b["CL"] - a["CL"], 0.5 / q_b, rtol=0.05)
