"""Aeroelastic stability of a bridge-deck section: the p-k eigenproblem and the flutter speed.

A sectional model with two or three dofs (heave, pitch and optionally sway), per unit length, in
Scanlan's coordinates x = (h, alpha, p) (h downward, alpha nose-up, p downwind)::

    M x'' + C_s x' + K_s x = F_se,    F_se = (L_S, M, D) of the spec's Scanlan loads (seed Eq. 4)

with M = diag(m, I, m) [kg/m, kg m²/m, kg/m] per unit length, C_s = diag(2 zeta_j M_jj omega_j)
(viscous structural damping, zeta_j the damping ratio of mode j measured in still air, i.e.
without the aerodynamic terms) and K_s = diag(M_jj omega_j²). At the oscillation frequency omega
the self-excited loads are F_se = C_a(omega) x' + K_a(omega) x with, K = B omega / U,

    C_a = ½ rho B² omega [[H1, B H2, H5], [B A1, B² A2, B A5], [P5, B P2, P1]]
    K_a = ½ rho B² omega² [[H4, B H3, H6], [B A4, B² A3, B A6], [P6, B P3, P4]]

(Simiu & Scanlan 1996 §12.3). For every wind speed U and every branch the p-k iteration (Hassig
1971) solves the eigenproblem of the state matrix with the derivatives at V* = 2 pi U/(B omega),
updates omega = |lambda| (or Im(lambda), option) and repeats until omega agrees; damping ratio zeta = -Re(lambda)/|lambda|,
frequency Im(lambda)/(2 pi). Branches are followed from speed to speed by choosing, among the
eigenvalues, the one nearest the linear extrapolation of the branch's last two eigenvalues: a
branch keeps its identity (no swapping) through coalescence. The flutter speed is the lowest
speed where a branch's damping ratio crosses zero, refined by Brent's method on the p-k solution.

References
----------
.. [1] Simiu E., Scanlan R.H. (1996) Wind Effects on Structures, 3rd ed., Wiley, §12.
.. [2] Hassig H.J. (1971) An approximate true damping solution of the flutter equation by
   determinant iteration. J. Aircraft 8(11), 885-889. doi:10.2514/3.44311
.. [3] Theodorsen T. (1935) General theory of aerodynamic instability and the mechanism of
   flutter. NACA Report 496.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from tunnelid.aero.derivative_models import DerivativeSource
from tunnelid.aero.multimode import (
    B_POWER, CF_INDEX, DOFS, KF_INDEX, ModalDeck, StabilityResult, solve_multimode)
from tunnelid.errors import OptionError
from tunnelid.records.structure import SectionalStructure, StructuralMode  # re-exported: the input of solve_pk

__all__ = [
    "DOFS",
    "StructuralMode",
    "SectionalStructure",
    "StabilityResult",
    "aerodynamic_matrices",
    "solve_pk",
    "modal_deck",
    "classical_flutter",
]



_CF_INDEX, _KF_INDEX, _B_POWER = CF_INDEX, KF_INDEX, B_POWER


def _derivative_blocks(values, chord, keep=(0, 1, 2)):
    """The blocks C_f, K_f (..., n, n) from Scanlan's 18 derivatives (..., 18), dofs ``keep``."""
    keep = np.asarray(keep)
    scale = float(chord) ** _B_POWER[np.ix_(keep, keep)]
    cf = values[..., _CF_INDEX[np.ix_(keep, keep)]] * scale
    kf = values[..., _KF_INDEX[np.ix_(keep, keep)]] * scale
    return cf, kf


def aerodynamic_matrices(values, *, chord_m: float, air_density_kg_m3: float, omega, dofs=DOFS):
    """Aerodynamic damping and stiffness per unit length, C_a and K_a (module docstring).

    Parameters
    ----------
    values : array_like, shape (..., 18)
        Scanlan's derivatives at K = B omega / U. [-]
    chord_m : float
        B. [m]
    air_density_kg_m3 : float
        rho. [kg/m³]
    omega : array_like, shape (...)
        Circular frequency of the motion. [rad/s]
    dofs : sequence of str
        Rows and columns to keep, in Scanlan's order.

    Returns
    -------
    (C_a, K_a) : ndarrays of shape (..., n, n)
        F_se = C_a x' + K_a x for x = (h, alpha, p) restricted to ``dofs``. [SI per unit length]
    """
    keep = [DOFS.index(d) for d in dofs]
    cf, kf = _derivative_blocks(np.asarray(values, dtype=float), chord_m, keep)
    scale = 0.5 * air_density_kg_m3 * chord_m**2 * np.asarray(omega, dtype=float)[..., None, None]
    return scale * cf, scale * np.asarray(omega, dtype=float)[..., None, None] * kf


def solve_pk(structure: SectionalStructure, source: DerivativeSource, *, wind_speeds,
             tol: float = 1e-9, max_iter: int = 60, refine: bool = True,
             frequency: str = "modulus") -> StabilityResult:
    """Damping and frequency of each branch over a wind-speed sweep by the p-k method.

    Parameters
    ----------
    structure : SectionalStructure
        Section per unit length and its still-air modes.
    source : DerivativeSource
        Flutter derivatives (table or model), Scanlan's definition.
    wind_speeds : array_like
        Strictly increasing mean wind speeds U. [m/s]
    tol : float
        Relative tolerance on the branch frequency of the p-k iteration. [-]
    max_iter : int
        Iteration limit per speed.
    refine : bool
        Refine the flutter speed between the two sweep points around the zero crossing by
        Brent's method on the p-k damping (else linear interpolation).
    frequency : {"modulus", "imaginary"}
        The frequency at which the derivatives are evaluated: |lambda| (default) or Im(lambda).
        Both agree at zero damping, hence give the same flutter point; with Im(lambda) a heavily
        damped branch can lose its p-k fixed point (the heave branch of the IABSE flat plate does
        at about 75 m/s, with a damping ratio near 0.5), with |lambda| it stays continuous.

    Returns
    -------
    StabilityResult

    Raises
    ------
    InputError
        When the source lacks a derivative the structure's dofs need.
    """
    deck = modal_deck(structure)
    return solve_multimode(deck, source, wind_speeds=wind_speeds, tol=tol, max_iter=max_iter,
                           refine=refine, frequency=frequency)


def modal_deck(structure: SectionalStructure) -> ModalDeck:
    """The section as the one-node deck of the multimode solver (unit shapes, weight 1 m).

    Parameters
    ----------
    structure : SectionalStructure
        Section per unit length and its still-air modes.

    Returns
    -------
    ModalDeck
        One mode per dof, generalised masses m, I, m per unit length.
    """
    mass = {"heave": structure.mass_kg_per_m, "pitch": structure.inertia_kg_m2_per_m,
            "sway": structure.mass_kg_per_m}
    dofs = structure.dofs
    return ModalDeck.from_section(
        dofs=dofs, frequency_hz=[structure.mode(d).frequency_hz for d in dofs],
        damping_ratio=[structure.mode(d).damping_ratio for d in dofs],
        mass=[mass[d] for d in dofs], chord_m=structure.chord_m,
        air_density_kg_m3=structure.air_density_kg_m3)


def classical_flutter(structure: SectionalStructure, source: DerivativeSource, *,
                      reduced_velocity_range=(1.0, 40.0), samples: int = 400):
    """Flutter at zero total damping by the classical determinant (Theodorsen 1935; Bleich).

    An independent check of :func:`solve_pk` for undamped structures: at fixed K the aerodynamic
    terms scale with omega², so det(K_s - omega² [M + ½ rho B² (K_f + i C_f)]) = 0 is a
    generalised eigenproblem in omega²; flutter is the K at which one eigenvalue omega² is real.
    The structural damping is ignored (set it to zero in ``structure`` for a like-for-like check).

    Parameters
    ----------
    structure : SectionalStructure
    source : DerivativeSource
    reduced_velocity_range : (float, float)
        V* = 2 pi / K bracket searched. [-]
    samples : int
        Points of the scan before root refinement.

    Returns
    -------
    (speed, frequency_hz) : float, float
        Lowest flutter speed [m/s] and its frequency [Hz] (``(None, None)`` if none found).
    """
    dofs = structure.dofs
    M, _Cs, Ks = structure.matrices()
    keep = [DOFS.index(d) for d in dofs]
    B = structure.chord_m
    half = 0.5 * structure.air_density_kg_m3 * B**2

    def eigen(vstar):
        cf, kf = _derivative_blocks(source.values(np.asarray(vstar)), B, keep)
        # (Ks - w² (M + half (kf + i cf))) X = 0 -> eigenvalues w² of inv(Mtot) Ks
        Mtot = M + half * (kf + 1j * cf)
        return np.linalg.eigvals(np.linalg.solve(Mtot, Ks))

    def imag_part(vstar, j):
        w2 = np.sort_complex(eigen(vstar))
        return w2[j].imag / abs(w2[j])

    grid = np.linspace(*reduced_velocity_range, samples)
    found = []
    for j in range(len(dofs)):
        g = np.array([imag_part(v, j) for v in grid])
        for a in np.flatnonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0):
            vstar = brentq(imag_part, grid[a], grid[a + 1], args=(j,), xtol=1e-12)
            if abs(imag_part(vstar, j)) > 1e-8:      # a jump of the sorted order, not a root
                continue
            w2 = np.sort_complex(eigen(vstar))[j].real
            if w2 > 0:
                omega = np.sqrt(w2)
                found.append((vstar * B * omega / (2 * np.pi), omega / (2 * np.pi)))
    if not found:
        return None, None
    return min(found)
