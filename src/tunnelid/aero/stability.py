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
from tunnelid.aero.notation import DERIVATIVES
from tunnelid.conventions import SECTION_DOFS
from tunnelid.errors import IdentificationError, OptionError
from tunnelid.records.structure import SectionalStructure, StructuralMode  # re-exported: the input of solve_pk

__all__ = [
    "DOFS",
    "StructuralMode",
    "SectionalStructure",
    "StabilityResult",
    "aerodynamic_matrices",
    "solve_pk",
    "classical_flutter",
]

#: The dofs of a sectional model, in the order of Scanlan's coordinates (h, alpha, p).
DOFS = SECTION_DOFS
_I = {name: i for i, name in enumerate(DERIVATIVES)}


# Derivative behind each entry of the dimensionless damping (C_f) and stiffness (K_f) blocks, and
# the power of B it carries (module docstring), rows/columns in Scanlan's order (h, alpha, p).
_CF_NAMES = (("H1", "H2", "H5"), ("A1", "A2", "A5"), ("P5", "P2", "P1"))
_KF_NAMES = (("H4", "H3", "H6"), ("A4", "A3", "A6"), ("P6", "P3", "P4"))
_B_POWER = np.array([[0, 1, 0], [1, 2, 1], [0, 1, 0]])
_CF_INDEX = np.array([[_I[n] for n in row] for row in _CF_NAMES])
_KF_INDEX = np.array([[_I[n] for n in row] for row in _KF_NAMES])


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


@dataclass(frozen=True)
class StabilityResult:
    """Damping and frequency of every branch against wind speed, and the flutter point.

    Attributes
    ----------
    wind_speed : ndarray (n,)
        U. [m/s]
    modes : tuple of str
        The branches, named after the still-air mode they start from.
    frequency_hz, damping_ratio, reduced_velocity : ndarray (n, m)
        Im(lambda)/(2 pi) [Hz], -Re(lambda)/|lambda| [-], V* = U/(f B) [-] per speed and branch.
    extrapolated : ndarray (n, m) of bool
        The derivatives at that point were held at a table end value.
    converged : ndarray (n, m) of bool
        The p-k iteration converged.
    flutter_speed_m_s, flutter_frequency_hz : float or None
        Lowest zero crossing of a branch's damping (None when stable over the sweep).
    critical_mode : str or None
        The branch that crosses.
    divergence_speed_m_s : float or None
        Lowest speed where a non-oscillating (real) root becomes positive: static divergence,
        interpolated linearly between sweep points; the damping ratio of such a root jumps from
        +1 to -1 there, which is not a flutter crossing.
    iterations : int
        Total p-k iterations (diagnostic).
    """

    wind_speed: np.ndarray
    modes: tuple
    frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    reduced_velocity: np.ndarray
    extrapolated: np.ndarray
    converged: np.ndarray
    flutter_speed_m_s: float | None
    flutter_frequency_hz: float | None
    critical_mode: str | None
    divergence_speed_m_s: float | None
    iterations: int
    options: dict = field(default_factory=dict)


class _PK:
    """The p-k eigen-solver for one structure and one derivative source."""

    def __init__(self, structure: SectionalStructure, source: DerivativeSource, tol, max_iter,
                 frequency="modulus"):
        if frequency not in ("modulus", "imaginary"):
            raise OptionError(f"unknown p-k frequency '{frequency}' (expected modulus or imaginary)")
        self.use_modulus = frequency == "modulus"
        self.structure = structure
        self.source = source
        self.tol = tol
        self.max_iter = max_iter
        self.dofs = structure.dofs
        self.n = len(self.dofs)
        M, Cs, Ks = structure.matrices()
        self.Minv = np.linalg.inv(M)
        self.Cs, self.Ks = Cs, Ks
        self.omega_n = np.sqrt(np.diag(Ks) / np.diag(M))
        self.keep = [DOFS.index(d) for d in self.dofs]
        grid = np.ix_(self.keep, self.keep)
        self.cf_index, self.kf_index = _CF_INDEX[grid], _KF_INDEX[grid]
        self.b_scale = float(structure.chord_m) ** _B_POWER[grid]
        self.minv_ks = self.Minv @ self.Ks
        self.minv_cs = self.Minv @ self.Cs
        self.B = structure.chord_m
        self.half_rho_b2 = 0.5 * structure.air_density_kg_m3 * structure.chord_m**2
        self.iterations = 0

    def state_eigenvalues(self, wind_speed, omega):
        """Eigenvalues (m, 2n) of the state matrices with the aerodynamics at frequencies ``omega``."""
        vstar = 2.0 * np.pi * wind_speed / (self.B * omega)
        values = self.source.values(vstar)
        w = self.half_rho_b2 * omega[:, None, None]
        Ca = w * values[:, self.cf_index] * self.b_scale                 # C_a, module docstring
        Ka = w * omega[:, None, None] * values[:, self.kf_index] * self.b_scale
        n = self.n
        A = np.zeros((omega.size, 2 * n, 2 * n))
        A[:, :n, n:] = np.eye(n)
        A[:, n:, :n] = self.Minv @ Ka - self.minv_ks
        A[:, n:, n:] = self.Minv @ Ca - self.minv_cs
        return np.linalg.eigvals(A), vstar

    def solve(self, wind_speed, target):
        """p-k at one speed for all branches; ``target`` (m,) complex: the expected eigenvalues.

        Returns (eigenvalues (m,), reduced velocity (m,), converged (m,)).
        """
        start = np.abs(target) if self.use_modulus else np.abs(target.imag)
        omega = np.maximum(start, 1e-3 * self.omega_n.min())
        converged = np.zeros(omega.size, dtype=bool)
        lam = target.copy()
        vstar = None
        floor = 1e-4 * self.omega_n.min()
        previous = None
        for _ in range(self.max_iter):
            self.iterations += 1
            eig, vstar = self.state_eigenvalues(wind_speed, omega)
            upper = np.where(eig.imag >= 0, eig, np.conj(eig))     # one of each conjugate pair
            pick = np.argmin(np.abs(upper - target[:, None]), axis=1)
            lam = upper[np.arange(omega.size), pick]
            mapped = np.maximum(np.abs(lam) if self.use_modulus else lam.imag, floor)
            converged = np.abs(mapped - omega) <= self.tol * omega
            if converged.all():
                break
            # Secant step on g(omega) = mapped(omega) - omega (fixed-point step as a fallback).
            new_omega = mapped
            if previous is not None:
                g, g_prev = mapped - omega, previous[1] - previous[0]
                with np.errstate(divide="ignore", invalid="ignore"):
                    secant = omega - g * (omega - previous[0]) / (g - g_prev)
                usable = np.isfinite(secant) & (secant > 0.5 * omega) & (secant < 2.0 * omega)
                new_omega = np.where(usable, secant, mapped)
            previous = (omega, mapped)
            omega = np.maximum(new_omega, floor)
        return lam, vstar, converged


def _validate_speeds(wind_speeds):
    speeds = np.asarray(wind_speeds, dtype=float)
    if speeds.ndim != 1 or speeds.size < 2:
        raise OptionError("the wind speed sweep needs at least two speeds")
    if np.any(~np.isfinite(speeds)) or np.any(speeds <= 0):
        raise OptionError("wind speeds must be positive and finite")
    if np.any(np.diff(speeds) <= 0):
        raise OptionError("wind speeds must be strictly increasing")
    return speeds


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
    speeds = _validate_speeds(wind_speeds)
    source.check_covers(structure.dofs)
    solver = _PK(structure, source, tol, max_iter, frequency)
    m = solver.n
    lam = np.zeros((speeds.size, m), dtype=complex)
    vstar = np.zeros((speeds.size, m))
    ok = np.zeros((speeds.size, m), dtype=bool)
    # Start each branch from its still-air eigenvalue.
    zeta0 = np.array([structure.mode(d).damping_ratio for d in structure.dofs])
    still = solver.omega_n * (-zeta0 + 1j * np.sqrt(1.0 - zeta0**2))
    start = _lead_in(solver, structure, speeds[0], still)
    for i, U in enumerate(speeds):
        if i == 0:
            target = start
        elif i == 1:
            target = lam[0]
        else:   # linear extrapolation in U of the branch's eigenvalue
            slope = (lam[i - 1] - lam[i - 2]) / (speeds[i - 1] - speeds[i - 2])
            target = lam[i - 1] + slope * (U - speeds[i - 1])
        lam[i], vstar[i], ok[i] = solver.solve(U, target)
    frequency = lam.imag / (2 * np.pi)
    damping = -lam.real / np.abs(lam)
    flags = source.extrapolated(vstar)
    speed, freq, mode = _first_crossing(solver, speeds, lam, damping, refine)
    return StabilityResult(
        wind_speed=speeds, modes=structure.dofs, frequency_hz=frequency, damping_ratio=damping,
        reduced_velocity=vstar, extrapolated=flags, converged=ok, flutter_speed_m_s=speed,
        flutter_frequency_hz=freq, critical_mode=mode,
        divergence_speed_m_s=_divergence(speeds, lam, solver.omega_n.min()),
        iterations=solver.iterations,
        options={"method": "p-k", "pk_frequency": frequency, "tol": tol, "max_iter": max_iter, "refine": refine,
                 "branch_tracking": "nearest to the linear extrapolation in U",
                 "structural_damping": "viscous, c_j = 2 zeta_j m_j omega_j (still-air modes)"})


def _lead_in(solver, structure, first_speed, still):
    """The branches' eigenvalues near ``first_speed``, followed up from a low speed.

    A sweep that starts at a high speed would otherwise attach the branches to the still-air
    eigenvalues directly; from V* = 0.5 of the lowest mode a hidden geometric ramp of 20 speeds
    keeps each branch's identity up to the first speed of the sweep.
    """
    low = 0.5 * structure.chord_m * min(m.frequency_hz for m in structure.modes)
    if first_speed <= 4.0 * low:
        return still
    ramp = np.geomspace(low, first_speed, 21)[:-1]
    previous = [still, still]
    for k, U in enumerate(ramp):
        if k < 2:
            target = previous[-1]
        else:
            slope = (previous[-1] - previous[-2]) / (ramp[k - 1] - ramp[k - 2])
            target = previous[-1] + slope * (U - ramp[k - 1])
        lam, _, _ = solver.solve(U, target)
        previous = [previous[-1], lam]
    slope = (previous[-1] - previous[-2]) / (ramp[-1] - ramp[-2])
    return previous[-1] + slope * (first_speed - ramp[-1])


def _first_crossing(solver, speeds, lam, damping, refine):
    """Lowest speed where an oscillating branch's damping goes from positive to non-positive."""
    oscillating = lam.imag > 1e-6 * solver.omega_n.min()
    best = None
    for j in range(damping.shape[1]):
        down = np.flatnonzero((damping[:-1, j] > 0) & (damping[1:, j] <= 0)
                              & oscillating[:-1, j] & oscillating[1:, j])
        if down.size == 0:
            continue
        i = int(down[0])
        if best is None or speeds[i] < speeds[best[1]]:
            best = (j, i)
    if best is None:
        return None, None, None
    j, i = best
    u0, u1, z0, z1 = speeds[i], speeds[i + 1], damping[i, j], damping[i + 1, j]

    def branch(U):
        s = (U - u0) / (u1 - u0)
        target = lam[i] + s * (lam[i + 1] - lam[i])
        eig, _, converged = solver.solve(U, target)
        if not converged[j]:
            raise IdentificationError(f"p-k did not converge at U = {U:.4g} m/s near flutter")
        return eig[j]

    if refine:
        speed = brentq(lambda U: -branch(U).real, u0, u1, xtol=1e-9 * u1, rtol=1e-12)
        frequency = branch(speed).imag / (2 * np.pi)
    else:
        speed = u0 + z0 * (u1 - u0) / (z0 - z1)
        s = (speed - u0) / (u1 - u0)
        frequency = ((1 - s) * lam[i, j].imag + s * lam[i + 1, j].imag) / (2 * np.pi)
    return float(speed), float(frequency), solver.dofs[j]


def _divergence(speeds, lam, omega_ref):
    """Lowest speed where a non-oscillating root crosses into the right half-plane (or None)."""
    real_root = np.abs(lam.imag) <= 1e-6 * omega_ref
    found = []
    for j in range(lam.shape[1]):
        up = np.flatnonzero(real_root[:-1, j] & real_root[1:, j]
                            & (lam[:-1, j].real <= 0) & (lam[1:, j].real > 0))
        if up.size:
            i = int(up[0])
            r0, r1 = lam[i, j].real, lam[i + 1, j].real
            found.append(speeds[i] + (speeds[i + 1] - speeds[i]) * (-r0) / (r1 - r0))
    return float(min(found)) if found else None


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
