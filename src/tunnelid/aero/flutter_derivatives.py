"""Scanlan's 18 flutter derivatives from load-per-motion transfer values (seed Eq. 4).

The one place where tunnel axes (z, lift up) meet Scanlan's axes (h, L_S down): the spec's
definition (Simiu & Scanlan 1996, §12.2, with sway and drag terms as in Jain, Jones & Scanlan 1996)

    L_S = qB  [ K H1 h'/U + K H2 B a'/U + K² H3 a + K² H4 h/B + K H5 p'/U + K² H6 p/B ]
    D   = qB  [ K P1 p'/U + K P2 B a'/U + K² P3 a + K² P4 p/B + K P5 h'/U + K² P6 h/B ]
    M   = qB² [ K A1 h'/U + K A2 B a'/U + K² A3 a + K² A4 h/B + K A5 p'/U + K² A6 p/B ]

with h = -heave, L_S = -lift, p = sway, a = pitch, K = B omega / U. For harmonic motion
x = Re(X e^{i omega t}) each load-per-motion transfer value T = F / X gives a displacement
derivative (real part) and a velocity derivative (imaginary part):

    (displacement + i velocity) = sign * T / (q K² B^n)

with ``sign`` and ``n`` from :data:`TRANSFER_FACTORS`.

References
----------
.. [1] Simiu E., Scanlan R.H. (1996) Wind Effects on Structures, 3rd ed., Wiley.
.. [2] Jain A., Jones N.P., Scanlan R.H. (1996) Coupled flutter and buffeting analysis of
   long-span bridges. J. Struct. Eng. 122(7), 716-725. doi:10.1061/(ASCE)0733-9445(1996)122:7(716)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tunnelid.conventions import FLUTTER_DERIVATIVES

__all__ = [
    "DERIVATIVE_NAMES",
    "DERIVATIVES_OF_DOF",
    "TRANSFER_FACTORS",
    "FlutterDerivativeEstimate",
    "fit_flutter_derivatives_harmonic",
    "self_excited_transfer",
    "reduced_velocity",
]

DERIVATIVE_NAMES = FLUTTER_DERIVATIVES

#: dof -> load -> (displacement derivative, velocity derivative)
DERIVATIVES_OF_DOF = {
    "heave": {"lift": ("H4", "H1"), "drag": ("P6", "P5"), "moment": ("A4", "A1")},
    "pitch": {"lift": ("H3", "H2"), "drag": ("P3", "P2"), "moment": ("A3", "A2")},
    "sway": {"lift": ("H6", "H5"), "drag": ("P4", "P1"), "moment": ("A6", "A5")},
}

#: (dof, load) -> (sign, power of B): (disp + i vel) = sign * (F/X) / (q K² B^power), tunnel axes
#: F, X. Signs: h = -heave and L_S = -lift (Scanlan's downward axes); power: pitch is an angle
#: (one B fewer in the load) and the moment carries one more B.
TRANSFER_FACTORS = {
    ("heave", "lift"): (+1.0, 0), ("heave", "drag"): (-1.0, 0), ("heave", "moment"): (-1.0, 1),
    ("pitch", "lift"): (-1.0, 1), ("pitch", "drag"): (+1.0, 1), ("pitch", "moment"): (+1.0, 2),
    ("sway", "lift"): (-1.0, 0), ("sway", "drag"): (+1.0, 0), ("sway", "moment"): (+1.0, 1),
}


def reduced_velocity(*, wind_speed: float, frequency: float, chord: float) -> float:
    """V* = U / (f B). [-]

    Parameters
    ----------
    wind_speed : float
        Mean wind speed U. [m/s]
    frequency : float
        Frequency f. [Hz]
    chord : float
        Deck width (chord) B. [m]

    Returns
    -------
    float
        V* = U / (f B). [-]
    """
    return wind_speed / (frequency * chord)


@dataclass(frozen=True)
class FlutterDerivativeEstimate:
    """The six derivatives of one forced-motion run.

    Attributes
    ----------
    dof : str
        The moved dof.
    reduced_velocity : float
        V* = U / (f B). [-]
    K : float
        Reduced frequency B omega / U. [-]
    values, std_errors : dict of str to float
        Derivative name -> value and standard error (Scanlan's definition).
    """

    dof: str
    reduced_velocity: float
    K: float
    values: dict
    std_errors: dict


def _normaliser(dof: str, load: str, *, dynamic_pressure: float, K: float, chord: float) -> float:
    sign, power = TRANSFER_FACTORS[(dof, load)]
    return sign / (dynamic_pressure * K**2 * chord**power)


def fit_flutter_derivatives_harmonic(*, dof: str, transfers: dict, wind_speed: float, frequency: float,
                                     chord: float, air_density: float) -> FlutterDerivativeEstimate:
    """Flutter derivatives of one forced run from its aerodynamic transfer values.

    Parameters
    ----------
    dof : {"heave", "pitch", "sway"}
        The moved dof.
    transfers : dict
        load ("lift", "drag", "moment") -> (value, se_real, se_imag): the aerodynamic part (tare
        removed) of load per unit span per unit motion, tunnel axes, phasor sense e^{+i omega t}.
        [N/m per m, N/m per rad, N per m, N per rad]
    wind_speed : float
        Mean wind speed U. [m/s]
    frequency : float
        Forcing frequency f. [Hz]
    chord : float
        Deck width B. [m]
    air_density : float
        rho. [kg/m^3]

    Returns
    -------
    FlutterDerivativeEstimate
        Loads missing from ``transfers`` give no derivatives.
    """
    if dof not in DERIVATIVES_OF_DOF:
        raise ValueError(f"dof must be heave, pitch or sway, got {dof!r}")
    if not (wind_speed > 0 and frequency > 0 and chord > 0 and air_density > 0):
        raise ValueError("wind speed, frequency, chord and density must be positive")
    q = 0.5 * air_density * wind_speed**2
    K = 2.0 * np.pi * frequency * chord / wind_speed
    values, errors = {}, {}
    for load, (value, se_real, se_imag) in transfers.items():
        factor = _normaliser(dof, load, dynamic_pressure=q, K=K, chord=chord)
        displacement, velocity = DERIVATIVES_OF_DOF[dof][load]
        values[displacement] = float((factor * value).real)
        values[velocity] = float((factor * value).imag)
        errors[displacement] = float(abs(factor) * se_real)
        errors[velocity] = float(abs(factor) * se_imag)
    return FlutterDerivativeEstimate(dof=dof, reduced_velocity=wind_speed / (frequency * chord), K=float(K),
                                     values=values, std_errors=errors)


def self_excited_transfer(*, dof: str, derivatives: dict, wind_speed: float, frequency: float,
                          chord: float, air_density: float) -> dict:
    """Load per unit motion (tunnel axes) that the derivatives imply: the inverse of the fit.

    Parameters
    ----------
    dof : str
        Moving degree of freedom (``"heave"``, ``"pitch"`` or ``"sway"``).
    derivatives : dict
        Scanlan's derivatives by name (``"H1"`` ...) at this reduced velocity. [-]
    wind_speed : float
        Mean wind speed U. [m/s]
    frequency : float
        Motion frequency f. [Hz]
    chord : float
        Deck width (chord) B. [m]
    air_density : float
        Air density rho. [kg/m^3]

    Returns
    -------
    dict
        load -> complex transfer value (per unit span, per m or per rad); derivatives missing from
        ``derivatives`` count as zero.
    """
    q = 0.5 * air_density * wind_speed**2
    K = 2.0 * np.pi * frequency * chord / wind_speed
    result = {}
    for load, (displacement, velocity) in DERIVATIVES_OF_DOF[dof].items():
        pair = derivatives.get(displacement, 0.0) + 1j * derivatives.get(velocity, 0.0)
        result[load] = complex(pair / _normaliser(dof, load, dynamic_pressure=q, K=K, chord=chord))
    return result
