"""Flow conditions of a run: viscosity of air, Reynolds number, blockage ratio, Maskell's correction.

- Dynamic viscosity of air by Sutherland's law, mu = mu_ref (T/T_ref)^{3/2} (T_ref + S)/(T + S)
  (White, *Viscous Fluid Flow*, 3rd ed., 2006, Eq. 1-36), mu_ref = 1.716e-5 Pa s at
  T_ref = 273.15 K (White's Table 1-2) and S = 110.4 K (the U.S. Standard Atmosphere 1976 value;
  White's table rounds it to 111 K).
- Reynolds number on the deck width, Re = rho U B / mu.
- Blockage ratio: the model's frontal area over the tunnel's cross-section, h L / C, with the
  frontal height of a section of width B and depth D at an angle alpha, h = D |cos alpha| + B |sin alpha|.
- Maskell's bluff-body blockage correction for a closed test section (Maskell, "A theory of the
  blockage effects on bluff bodies and stalled wings in a closed wind tunnel", ARC R&M 3400, 1963;
  also ESDU 80024): the effective dynamic pressure is q_c = q (1 + epsilon), epsilon =
  theta C_D S / C, where C_D S is the uncorrected drag area. With the drag coefficient on B
  (C_D = D/(q B) per unit span), C_D S = C_D B L, so epsilon = theta C_D B L / C. Maskell's
  empirical theta is 5/2 for bluff bodies of moderate aspect ratio; a section spanning the tunnel
  needs the value the lab trusts, so theta is always declared, never assumed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["SUTHERLAND_MU_REF", "SUTHERLAND_T_REF", "SUTHERLAND_S", "air_viscosity", "reynolds_number",
           "frontal_height", "blockage_ratio", "maskell_factor", "FlowConditions", "flow_conditions"]

SUTHERLAND_MU_REF = 1.716e-5   # Pa s (White 2006, Table 1-2, air)
SUTHERLAND_T_REF = 273.15      # K
SUTHERLAND_S = 110.4           # K (U.S. Standard Atmosphere 1976)


def air_viscosity(temperature_c: float) -> float:
    """Dynamic viscosity of air by Sutherland's law (White 2006, Eq. 1-36). [Pa s]

    Parameters
    ----------
    temperature_c : float
        Air temperature. [°C]

    Returns
    -------
    float
        mu = mu_ref (T/T_ref)^{3/2} (T_ref + S)/(T + S). [Pa s]
    """
    t = temperature_c + 273.15
    return SUTHERLAND_MU_REF * (t / SUTHERLAND_T_REF) ** 1.5 * (SUTHERLAND_T_REF + SUTHERLAND_S) / (t + SUTHERLAND_S)


def reynolds_number(wind_speed, length: float, density: float, viscosity: float):
    """Reynolds number Re = rho U l / mu. [-]

    Parameters
    ----------
    wind_speed : float or ndarray
        Mean wind speed U. [m/s]
    length : float
        Reference length l (the deck width B). [m]
    density : float
        Air density rho. [kg/m^3]
    viscosity : float
        Dynamic viscosity mu. [Pa s]

    Returns
    -------
    float or ndarray
        Re. [-]
    """
    return density * np.asarray(wind_speed, dtype=float) * length / viscosity


def frontal_height(chord: float, depth: float, angle_rad):
    """Height of a section's projection on the plane normal to the wind, h = D|cos a| + B|sin a|. [m]

    Parameters
    ----------
    chord : float
        Section width B. [m]
    depth : float
        Section depth D. [m]
    angle_rad : float or ndarray
        Angle of attack. [rad]

    Returns
    -------
    float or ndarray
        Frontal height h. [m]
    """
    a = np.asarray(angle_rad, dtype=float)
    return depth * np.abs(np.cos(a)) + chord * np.abs(np.sin(a))


def blockage_ratio(frontal_height_m, span: float, tunnel_area: float):
    """Solid blockage ratio S / C = h L / C. [-]

    Parameters
    ----------
    frontal_height_m : float or ndarray
        Frontal height h of the section. [m]
    span : float
        Model length L in the tunnel. [m]
    tunnel_area : float
        Test-section cross-section C. [m^2]

    Returns
    -------
    float or ndarray
        S / C. [-]
    """
    return np.asarray(frontal_height_m, dtype=float) * span / tunnel_area


def maskell_factor(drag_coefficient, chord: float, span: float, tunnel_area: float, theta: float):
    """Maskell's (1963) dynamic-pressure factor q_c / q = 1 + theta C_D B L / C. [-]

    Divide coefficients measured with the uncorrected q by this factor.

    Parameters
    ----------
    drag_coefficient : float or ndarray
        Uncorrected drag coefficient on B, C_D = D / (q B). [-]
    chord : float
        B. [m]
    span : float
        L. [m]
    tunnel_area : float
        C. [m^2]
    theta : float
        Maskell's blockage factor (5/2 in Maskell 1963 for bluff bodies). [-]

    Returns
    -------
    float or ndarray
        1 + epsilon. [-]
    """
    return 1.0 + theta * np.asarray(drag_coefficient, dtype=float) * chord * span / tunnel_area


@dataclass(frozen=True)
class FlowConditions:
    """Flow conditions of one run (NaN where the campaign does not give what they need).

    Attributes
    ----------
    reynolds_number : float
        rho U B / mu. [-]
    blockage_ratio : float
        h L / C. [-]
    maskell_q_factor : float
        q_c/q applied to the run's coefficients (1.0: no correction applied). [-]
    """

    reynolds_number: float
    blockage_ratio: float
    maskell_q_factor: float

    def as_dict(self) -> dict:
        """The table columns ``reynolds_number, blockage_ratio, maskell_q_factor``.

        Returns
        -------
        dict
            Column name -> value.
        """
        return {"reynolds_number": self.reynolds_number, "blockage_ratio": self.blockage_ratio,
                "maskell_q_factor": self.maskell_q_factor}


def flow_conditions(*, wind_speed: float, angle_rad: float, chord: float, span: float | None,
                    depth: float | None, density: float, viscosity: float | None,
                    tunnel_area: float | None, maskell_theta: float | None = None,
                    drag_coefficient: float | None = None) -> FlowConditions:
    """Reynolds number, blockage ratio and (when theta and C_D are given) Maskell's factor.

    Parameters
    ----------
    wind_speed : float
        Mean wind speed U. [m/s]
    angle_rad : float
        Mean angle of attack. [rad]
    chord : float
        B. [m]
    span : float or None
        L. [m]
    depth : float or None
        D (for the frontal height). [m]
    density : float
        rho. [kg/m^3]
    viscosity : float or None
        mu (None: no Reynolds number). [Pa s]
    tunnel_area : float or None
        C (None: no blockage). [m^2]
    maskell_theta : float or None
        Maskell's theta; None: no correction.
    drag_coefficient : float or None
        Uncorrected C_D on B (needed for the correction). [-]

    Returns
    -------
    FlowConditions
        NaN for what cannot be computed; maskell_q_factor 1.0 when no correction is applied.
    """
    re = float(reynolds_number(wind_speed, chord, density, viscosity)) if viscosity else math.nan
    ratio = math.nan
    if tunnel_area and span and depth:
        ratio = float(blockage_ratio(frontal_height(chord, depth, angle_rad), span, tunnel_area))
    factor = 1.0
    if maskell_theta is not None and drag_coefficient is not None and tunnel_area and span:
        factor = float(maskell_factor(drag_coefficient, chord, span, tunnel_area, maskell_theta))
    return FlowConditions(reynolds_number=re, blockage_ratio=ratio, maskell_q_factor=factor)
