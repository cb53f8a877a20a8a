"""[scaling]: length scale, time scale and density ratio; Froude the default special case."""

import math

import pytest

from tunnelid.errors import CampaignError, OptionError
from tunnelid.hil.scaling import FROUDE_EXPONENTS, Scaling, froude_factor
from tunnelid.pipelines.hil import scaling_of
from types import SimpleNamespace


def test_froude_is_the_default_special_case():
    froude = Scaling(length_scale=50.0)
    assert froude.is_froude and froude.describe() == "Froude lambda = 50"
    for kind in FROUDE_EXPONENTS:
        assert froude.factor(kind) == pytest.approx(froude_factor(kind, length_scale=50.0), rel=1e-13)
    assert froude.factor("mass") == pytest.approx(50.0**3)


def test_relaxed_scaling_follows_from_length_time_and_density():
    lam, tau, rho = 40.0, 5.0, 1025.0 / 1000.0
    s = Scaling(length_scale=lam, time_scale=tau, density_ratio=rho)
    assert not s.is_froude
    assert s.factor("frequency") == pytest.approx(1 / tau)
    assert s.factor("velocity") == pytest.approx(lam / tau)
    assert s.factor("acceleration") == pytest.approx(lam / tau**2)
    assert s.factor("angular_acceleration") == pytest.approx(1 / tau**2)
    # force = mass x acceleration, moment = force x length
    assert s.factor("force") == pytest.approx(s.factor("mass") * s.factor("acceleration"))
    assert s.factor("moment") == pytest.approx(s.factor("force") * s.factor("length"))
    assert s.factor("force") == pytest.approx(rho * lam**4 / tau**2)
    with pytest.raises(OptionError):
        Scaling(length_scale=40.0, time_scale=-1.0)


def _campaign(tmp_path, table):
    # what io.read_campaign gives scaling_of: the settings, the typed [scaling] record, the file name
    from tunnelid.records.campaign import ScalingTable

    return SimpleNamespace(root=tmp_path, settings={"scaling": table}, toml_file=str(tmp_path / "campaign.toml"),
                           scaling=ScalingTable(length_scale=table.get("length_scale")))


def test_scaling_table_is_parsed_with_clear_errors(tmp_path):
    c = _campaign(tmp_path, {"length_scale": 50.0, "frequency_scale": 0.25, "density_ratio": 1.025})
    s = scaling_of(c)
    assert s.tau == pytest.approx(4.0) and s.density_ratio == 1.025
    assert math.isclose(scaling_of(_campaign(tmp_path, {"length_scale": 50.0})).tau, math.sqrt(50.0))
    for bad, message in (({"length_scale": 50.0, "time_scale": 5.0, "frequency_scale": 0.2}, "both"),
                         ({"length_scale": 50.0, "time_scale": 0}, "time_scale must be a positive"),
                         ({"length_scale": 50.0, "speed_scale": 2}, "unknown keys speed_scale")):
        with pytest.raises(CampaignError, match=message):
            scaling_of(_campaign(tmp_path, bad))
