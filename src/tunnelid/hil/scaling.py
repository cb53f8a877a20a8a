"""Froude scaling between a HIL model and the full-scale floater it stands for.

With the same fluid density and gravity, Froude similitude at length scale lambda (full-scale
length / model length) gives (Chakrabarti 1994, Offshore Structure Modeling, Ch. 3):

    length lambda, time and period sqrt(lambda), frequency 1/sqrt(lambda), angle 1,
    velocity sqrt(lambda), acceleration 1, angular velocity 1/sqrt(lambda),
    angular acceleration 1/lambda, force lambda^3, moment lambda^4.

Spec: campaign-format.md, "HIL runs", ``[scaling] length_scale``.
"""

from __future__ import annotations

import math

from tunnelid.conventions import dof_kind  # re-exported: the kind of a dof's position, velocity, acceleration
from tunnelid.errors import OptionError

__all__ = ["FROUDE_EXPONENTS", "froude_factor", "to_full_scale", "to_model_scale", "dof_kind"]

#: Exponent of lambda of each kind of quantity (full = model * lambda**exponent).
FROUDE_EXPONENTS = {
    "length": 1.0,
    "time": 0.5,
    "frequency": -0.5,
    "angle": 0.0,
    "velocity": 0.5,
    "acceleration": 0.0,
    "angular_velocity": -0.5,
    "angular_acceleration": -1.0,
    "force": 3.0,
    "moment": 4.0,
}


def froude_factor(kind: str, *, length_scale: float) -> float:
    """Factor from model to full scale of a quantity of ``kind`` (:data:`FROUDE_EXPONENTS`).

    Parameters
    ----------
    kind : str
        Quantity kind, a key of FROUDE_EXPONENTS (``"length"``, ``"force"`` ...).
    length_scale : float
        Full-scale length over model-scale length lambda. [-], > 0

    Returns
    -------
    float
        lambda ** exponent of ``kind``. [-]
    """
    if kind not in FROUDE_EXPONENTS:
        raise OptionError(f"unknown quantity kind '{kind}'; expected one of {', '.join(FROUDE_EXPONENTS)}")
    if isinstance(length_scale, bool) or not (isinstance(length_scale, (int, float)) and math.isfinite(length_scale)
                                              and length_scale > 0):
        raise OptionError(f"length_scale must be a positive number, got {length_scale!r}")
    return float(length_scale) ** FROUDE_EXPONENTS[kind]


def to_full_scale(value, kind: str, *, length_scale: float):
    """Model-scale ``value`` of ``kind`` at full scale.

    Parameters
    ----------
    value : float or array_like
        Model-scale value (SI unit of ``kind``).
    kind : str
        Quantity kind, a key of FROUDE_EXPONENTS.
    length_scale : float
        Full-scale length over model-scale length lambda. [-], > 0
    """
    return value * froude_factor(kind, length_scale=length_scale)


def to_model_scale(value, kind: str, *, length_scale: float):
    """Full-scale ``value`` of ``kind`` at model scale.

    Parameters
    ----------
    value : float or array_like
        Full-scale value (SI unit of ``kind``).
    kind : str
        Quantity kind, a key of FROUDE_EXPONENTS.
    length_scale : float
        Full-scale length over model-scale length lambda. [-], > 0
    """
    return value / froude_factor(kind, length_scale=length_scale)
