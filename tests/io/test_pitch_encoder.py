"""A pitch encoder reading the total angle or the motion about the mean: the record says which.

Before this check, a body-axis campaign whose encoder read the total angle was rotated by twice the
angle and gave the drag derivatives 50-75 % wrong at 4° with standard errors of 1 %.
"""

import math

import numpy as np
import pandas as pd
import pytest

from tunnelid.errors import DataError
from tunnelid.io.pitch_angle import resolve_pitch_angle
from tunnelid.pipelines import flutter
from tunnelid.synth.forced import ForcedCampaignSpec, PolynomialCurves, true_derivatives, write_forced_campaign

#: A bluff deck whose drag derivatives are large (the ones a wrong rotation spoils).
DECK = PolynomialCurves({
    "H1": (0.0, -0.5, 0.0), "H2": (0.0, -0.12, 0.0), "H3": (0.0, 0.0, -0.08), "H4": (1.0, -0.1, 0.0),
    "H5": (0.0, 0.12, 0.0), "H6": (0.4, 0.0, 0.0),
    "A1": (0.0, 0.12, 0.0), "A2": (0.0, -0.02, 0.0), "A3": (0.0, 0.0, 0.02), "A4": (0.2, 0.0, 0.0),
    "A5": (0.0, -0.02, 0.0), "A6": (0.1, 0.0, 0.0),
    "P1": (0.0, -0.25, 0.0), "P2": (0.0, 0.06, 0.0), "P3": (0.0, 0.0, 0.012), "P4": (0.3, 0.0, 0.0),
    "P5": (0.0, 0.14, 0.0), "P6": (0.3, 0.0, 0.0),
})


def _spec(encoder, declare=False, seed=2718):
    return ForcedCampaignSpec(derivatives=DECK, reduced_velocities=(4.0, 11.0), dofs=("heave", "pitch", "sway"),
                              mean_angle_deg=4.0, static_coefficients=(0.12, 0.3, 0.04), body_axes=True,
                              pitch_encoder=encoder, declare_pitch_encoder=declare, buffeting_coefficient_rms=0.003,
                              duration=30.0, sample_rate=400.0, ramp=3.0, file_format="parquet", seed=seed)


@pytest.mark.parametrize("encoder", ["total", "relative"])
def test_drag_derivatives_at_four_degrees_with_either_encoder(tmp_path, encoder):
    spec = _spec(encoder)
    result = flutter.run(write_forced_campaign(tmp_path / "c", spec))
    truth = pd.DataFrame(true_derivatives(spec))
    merged = result.to_frame().merge(truth, on=["run_id", "derivative"], suffixes=("", "_true"))
    drag = merged[merged["derivative"].isin(["P2", "P3", "P5", "H5"])]
    assert len(drag) == 8
    relative = np.abs(drag["value"] - drag["value_true"]) / np.abs(drag["value_true"])
    assert relative.max() < 0.03, drag
    z = (drag["value"] - drag["value_true"]) / drag["std_error"]
    assert np.all(np.abs(z) < 4), z  # the standard errors are honest, not 1 % of a 60 % error
    quality = result.quality_frame()
    found = quality[quality["check"].str.startswith("pitch_angle_")]
    assert set(found["check"]) == {f"pitch_angle_{encoder}"}
    assert len(found) == 2 * len(result.runs)  # every forced and tare run says how it was read


def test_a_declaration_the_record_contradicts_is_an_error(tmp_path):
    folder = write_forced_campaign(tmp_path / "c", _spec("total", declare=True))
    toml = (folder / "campaign.toml").read_text().replace("pitch_is_total_angle = true", "pitch_is_total_angle = false")
    (folder / "campaign.toml").write_text(toml)
    with pytest.raises(DataError, match=r"run 'F_heave_01'.*pitch_is_total_angle = false.*mean is 4 deg.*"
                                        r"mean_angle_deg = 4.*total angle"):
        flutter.run(folder)


def _channel(mean_deg, amplitude_deg=2.0, noise_deg=0.01, n=4000, seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(n) / 400.0
    return np.radians(mean_deg + amplitude_deg * np.sin(2 * np.pi * 1.7 * t) + noise_deg * rng.standard_normal(n))


def test_resolution_rules():
    assert resolve_pitch_angle(_channel(4.0), mean_angle_deg=4.0, declared_total=None).convention == "total"
    assert resolve_pitch_angle(_channel(0.02), mean_angle_deg=4.0, declared_total=None).convention == "relative"
    # mean angle zero: the two readings coincide, even with a zero offset of the encoder
    coincide = resolve_pitch_angle(_channel(0.3), mean_angle_deg=0.0, declared_total=None)
    assert (coincide.convention, coincide.source) == ("relative", "coincide")
    # a channel mean that is neither: no guess
    with pytest.raises(DataError, match=r"run 'R7'.*mean is 2.* mean_angle_deg = 4"):
        resolve_pitch_angle(_channel(2.0), mean_angle_deg=4.0, declared_total=None, run="R7")
    # a declaration decides what the record cannot (a tiny mean angle under a large, drifting motion)
    drifting = _channel(0.0, amplitude_deg=3.0) + np.radians(np.linspace(-0.4, 0.4, 4000))
    with pytest.raises(DataError, match="cannot tell"):
        resolve_pitch_angle(drifting, mean_angle_deg=0.2, declared_total=None)
    declared = resolve_pitch_angle(drifting, mean_angle_deg=0.2, declared_total=True)
    assert (declared.convention, declared.source) == ("total", "declared")
    assert math.isclose(declared.declared_mean_deg, 0.2)
