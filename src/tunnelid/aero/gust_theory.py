"""Thin-aerofoil gust theory: the Sears function and the admittance approximations of Liepmann and Davenport.

Conventions (docs/admittance.md): phasors x(t) = Re(X e^{+i omega t}); reduced frequency on the half
chord k = omega b / U = pi f B / U = K / 2; the sinusoidal vertical gust is referred to the
**mid-chord** (the deck axis): w(x, t) = Re(W e^{i omega (t - x / U)}) with x measured downwind
from mid-chord. The gust lift of a flat plate is then

    L = pi rho U B W S(k) = q B (2 pi) S(k) w / U                       (Sears 1941)

and it acts at the quarter chord for every k, so the moment about mid-chord is L B / 4.
Referred to the leading edge instead (x = -b), the same function reads S(k) e^{-ik}, whose phase
tends to -pi/4 as k grows.

References
----------
.. [1] Sears W.R. (1941) Some aspects of non-stationary airfoil theory and its practical
   application. J. Aeronautical Sciences 8(3), 104-108, doi:10.2514/8.10655.
.. [2] Liepmann H.W. (1952) On the application of statistical concepts to the buffeting problem.
   J. Aeronautical Sciences 19(12), 793-800, doi:10.2514/8.2491.
.. [3] Davenport A.G. (1962) The response of slender, line-like structures to a gusty wind.
   Proc. Institution of Civil Engineers 23(3), 389-408, doi:10.1680/iicep.1962.10876.
.. [4] Bisplinghoff R.L., Ashley H., Halfman R.L. (1955) Aeroelasticity, Addison-Wesley, §5-7.
"""

from __future__ import annotations

import numpy as np
from scipy import special

from tunnelid.aero.theory import theodorsen

__all__ = ["sears", "sears_leading_edge", "liepmann_admittance", "davenport_admittance",
           "half_chord_reduced_frequency", "reference_admittances"]


def half_chord_reduced_frequency(*, frequency, wind_speed: float, chord: float):
    """k = omega b / U = pi f B / U [-] (``frequency`` in Hz, ``wind_speed`` in m/s, ``chord`` B in m).

    Parameters
    ----------
    frequency : array_like
        Frequency f. [Hz]
    wind_speed : float
        Mean wind speed U. [m/s]
    chord : float
        Chord B (twice the half chord b). [m]
    """
    return np.pi * np.asarray(frequency, dtype=float) * chord / wind_speed


def sears(k):
    """The Sears function S(k), gust referred to mid-chord, e^{+i omega t} convention.

    Parameters
    ----------
    k : array_like
        Reduced frequency on the half chord, k = omega b / U. [-], > 0

    Returns
    -------
    complex ndarray
        S(k) = [J0(k) - i J1(k)] C(k) + i J1(k) with Theodorsen's C(k) ([1], [4] eq. 5-329).
        S -> 1 as k -> 0; |S|^2 -> 1 / (2 pi k) as k -> infinity. It equals the closed form
        2 / (pi k [H0^(2)(k) - i H1^(2)(k)]) (checked in the tests).
    """
    k = np.asarray(k, dtype=float)
    if np.any(~(k > 0)):
        raise ValueError("the Sears function needs a positive reduced frequency k")
    j0, j1 = special.j0(k), special.j1(k)
    return (j0 - 1j * j1) * theodorsen(k) + 1j * j1


def sears_leading_edge(k):
    """S(k) e^{-ik}: the Sears function with the gust referred to the leading edge [-].

    Parameters
    ----------
    k : array_like
        Reduced frequency on the half chord, k = omega b / U. [-]
    """
    k = np.asarray(k, dtype=float)
    return sears(k) * np.exp(-1j * k)


def liepmann_admittance(k):
    """Liepmann's approximation |S(k)|^2 ~ 1 / (1 + 2 pi k) [2] (real, squared modulus) [-].

    Parameters
    ----------
    k : array_like
        Reduced frequency on the half chord, k = omega b / U. [-], >= 0
    """
    k = np.asarray(k, dtype=float)
    if np.any(k < 0):
        raise ValueError("reduced frequency must not be negative")
    return 1.0 / (1.0 + 2.0 * np.pi * k)


def davenport_admittance(*, frequency, wind_speed: float, chord: float, decay: float = 7.0):
    """Davenport's admittance |chi|^2 = 2 (lambda - 1 + e^{-lambda}) / lambda^2, lambda = c f B / U [3].

    Parameters
    ----------
    frequency : array_like
        [Hz]
    wind_speed : float
        [m/s]
    chord : float
        Reference length B (deck width). [m]
    decay : float
        Empirical decay constant c of the spanwise/chordwise coherence (7 to 8 is common for
        bridge decks; the default is 7). [-]

    Returns
    -------
    ndarray
        The squared modulus (1 at f -> 0, ~ 2 / lambda at large lambda). [-]
    """
    lam = decay * np.asarray(frequency, dtype=float) * chord / wind_speed
    out = np.ones_like(lam)
    big = lam > 1e-4
    lb = lam[big]
    out[big] = 2.0 * (lb - 1.0 + np.exp(-lb)) / lb**2
    small = ~big
    out[small] = 1.0 - lam[small] / 3.0  # series, avoids cancellation
    return out


def reference_admittances(reduced_velocity, *, davenport_decay: float = 7.0) -> dict:
    """The theoretical |chi|^2 an admittance figure is read against, as functions of V* = U/(fB).

    Sears |S(k)|^2 and Liepmann's 1/(1 + 2 pi k) with the half-chord reduced frequency
    k = omega b / U = pi / V* (b = B/2), and Davenport's admittance with lambda = c / V*.

    Parameters
    ----------
    reduced_velocity : array_like
        V* = U / (f B). [-], > 0
    davenport_decay : float, optional
        Decay constant c of Davenport's admittance. [-]

    Returns
    -------
    dict
        Curve label (``"Sears"``, ``"Liepmann"``, ``"Davenport (c = 7)"``) -> |chi|^2 at each V*. [-]
    """
    vstar = np.asarray(reduced_velocity, dtype=float)
    k = np.pi / vstar
    return {
        "Sears": np.abs(sears(k)) ** 2,
        "Liepmann": liepmann_admittance(k),
        f"Davenport (c = {davenport_decay:g})": davenport_admittance(frequency=1.0 / vstar, wind_speed=1.0,
                                                                      chord=1.0, decay=davenport_decay),
    }
