"""``[tunnel]`` and the air's viscosity in campaign.toml: what the flow-condition columns need.

```toml
[tunnel]
width_m = 2.4          # test-section width and height (or area_m2 = ...), closed test section
height_m = 1.8
maskell_theta = 2.5    # optional: apply Maskell's bluff-body blockage correction with this theta

[air]
temperature_c = 20.0   # gives the viscosity by Sutherland's law; or viscosity_pa_s = 1.81e-5
```
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from tunnelid.errors import CampaignError
from tunnelid.records.campaign import Campaign

__all__ = ["FlowSetup", "read_flow_setup"]


@dataclass(frozen=True)
class FlowSetup:
    """What a campaign says about its flow (None where it says nothing).

    Attributes
    ----------
    temperature_c : float or None
        Air temperature ([air] temperature_c). [°C]
    viscosity_pa_s : float or None
        Declared dynamic viscosity ([air] viscosity_pa_s), wins over the temperature. [Pa s]
    tunnel_area_m2 : float or None
        Test-section cross-section C. [m^2]
    maskell_theta : float or None
        Maskell's theta; None: no blockage correction is applied.
    """

    temperature_c: float | None
    viscosity_pa_s: float | None
    tunnel_area_m2: float | None
    maskell_theta: float | None


def _number(table: dict, key: str, where: str, *, positive: bool = True):
    value = table.get(key)
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or (
            positive and value <= 0):
        raise CampaignError(f"{where} '{key}' must be a {'positive ' if positive else ''}number, got {value!r}",
                            file="campaign.toml")
    return float(value)


def read_flow_setup(campaign: Campaign) -> FlowSetup:
    """Read ``[tunnel]`` and the viscosity keys of ``[air]``.

    Parameters
    ----------
    campaign : Campaign
        The campaign (its raw settings).

    Returns
    -------
    FlowSetup
        The declared flow setup.

    Raises
    ------
    CampaignError
        An unknown ``[tunnel]`` key, a non-positive size, both area and width/height, or a
        Maskell theta without a cross-section.
    """
    tunnel = campaign.settings.get("tunnel", {})
    air = campaign.settings.get("air", {})
    if not isinstance(tunnel, dict):
        raise CampaignError("[tunnel] must be a table", file="campaign.toml")
    keys = ("width_m", "height_m", "area_m2", "maskell_theta")
    unknown = sorted(set(tunnel) - set(keys))
    if unknown:
        raise CampaignError(f"[tunnel] has unknown key(s) {', '.join(unknown)}; expected {', '.join(keys)}",
                            file="campaign.toml")
    width, height = _number(tunnel, "width_m", "[tunnel]"), _number(tunnel, "height_m", "[tunnel]")
    area = _number(tunnel, "area_m2", "[tunnel]")
    if area is not None and (width is not None or height is not None):
        raise CampaignError("[tunnel] gives area_m2 and width_m/height_m: give one or the other", file="campaign.toml")
    if area is None and (width is None) != (height is None):
        raise CampaignError("[tunnel] needs both width_m and height_m (or area_m2)", file="campaign.toml")
    if area is None and width is not None:
        area = width * height
    theta = _number(tunnel, "maskell_theta", "[tunnel]")
    if theta is not None and area is None:
        raise CampaignError("[tunnel] maskell_theta needs the test section's width_m and height_m (or area_m2)",
                            file="campaign.toml")
    temperature = air.get("temperature_c") if isinstance(air, dict) else None
    return FlowSetup(temperature_c=float(temperature) if isinstance(temperature, (int, float)) else None,
                     viscosity_pa_s=_number(air, "viscosity_pa_s", "[air]") if isinstance(air, dict) else None,
                     tunnel_area_m2=area, maskell_theta=theta)
