"""The flow-condition columns of the tunnel tables (Reynolds number, blockage, Maskell factor).

Chains :func:`tunnelid.io.flow.read_flow_setup` (what campaign.toml declares) and
:mod:`tunnelid.aero.flow` (the formulas); the columns come after each table's spec columns.
"""

from __future__ import annotations

from tunnelid.aero.flow import FlowConditions, air_viscosity, flow_conditions
from tunnelid.io.flow import read_flow_setup
from tunnelid.records.campaign import Campaign

__all__ = ["FLOW_COLUMNS", "run_flow_conditions"]

FLOW_COLUMNS = ("reynolds_number", "blockage_ratio", "maskell_q_factor")


def run_flow_conditions(campaign: Campaign, *, wind_speed: float, angle_rad: float,
                        drag_coefficient: float | None = None) -> FlowConditions:
    """The flow conditions of one run (Maskell's factor only where ``drag_coefficient`` is given).

    Parameters
    ----------
    campaign : Campaign
        The campaign ([model], [air], [tunnel]).
    wind_speed : float
        The run's mean wind speed. [m/s]
    angle_rad : float
        The run's mean angle of attack. [rad]
    drag_coefficient : float, optional
        The uncorrected C_D on B: with ``[tunnel] maskell_theta``, the correction factor. [-]

    Returns
    -------
    FlowConditions
        Reynolds number on B, blockage ratio, Maskell factor (1.0 when not applied).
    """
    setup = read_flow_setup(campaign)
    model = campaign.model
    viscosity = setup.viscosity_pa_s
    if viscosity is None and setup.temperature_c is not None:
        viscosity = air_viscosity(setup.temperature_c)
    return flow_conditions(wind_speed=wind_speed, angle_rad=angle_rad, chord=model.chord_m, span=model.span_m,
                           depth=model.depth_m, density=campaign.require_density(), viscosity=viscosity,
                           tunnel_area=setup.tunnel_area_m2, maskell_theta=setup.maskell_theta,
                           drag_coefficient=drag_coefficient)
