"""Multimode flutter of a whole bridge: the p-k eigenproblem over its still-air modes.

The deck is described by n still-air modes (frequency f_j, damping ratio zeta_j, generalised mass
m_j) and their shapes phi_j(x) = (h, alpha, p)(x) at the deck nodes, in Scanlan's coordinates (h
down, alpha nose-up, p downwind; :mod:`tunnelid.pipelines.bridge_model` converts from the tunnel axes).
With the modal coordinates eta, x(x, t) = sum_j phi_j(x) eta_j(t), the equations of motion are
(seed Eq. 1-4; Jain, Jones & Scanlan 1996)::

    diag(m) eta'' + diag(2 zeta m omega) eta' + diag(m omega²) eta = C_ae eta' + K_ae eta

    C_ae = ½ rho B² omega  sum_ab C_f,ab(V*) G_ab,      K_ae = ½ rho B² omega² sum_ab K_f,ab(V*) G_ab
    G_ab,ij = ∫ phi_i,a(x) phi_j,b(x) dx   (the mode-shape products along the deck)

where C_f, K_f are the dimensionless 3 x 3 blocks of Scanlan's 18 derivatives of
:mod:`tunnelid.aero.stability` (rows and columns h, alpha, p, powers of B included). The deck
section is the same along the span, so the derivatives depend only on V* = 2 pi U/(B omega) and
the span integral reduces to the constant tensor G (trapezoid rule over the nodes, or any node
weights). A sectional model per unit length is the case of one node of weight 1 m whose modes are
the unit dofs (:meth:`ModalDeck.from_section`): :func:`tunnelid.aero.stability.solve_pk` is this
solver on that deck.

p-k (Hassig 1971): for every wind speed and every branch the state matrix is solved with the
derivatives at the branch's frequency omega (|lambda| by default) until omega agrees, with a secant
step. Branches are followed from speed to speed by choosing, among the 2n eigenvalues, the one
nearest the linear extrapolation in U of the branch's last two eigenvalues; when several
eigenvalues are about as near (mode veering of close modes), the one whose eigenvector is most like
the branch's previous one (modal assurance criterion) is kept. The flutter speed is the lowest
speed where an oscillating branch's damping ratio crosses zero, refined by Brent's method; static
divergence is the lowest speed where a real root enters the right half-plane.

References
----------
.. [1] Simiu E., Scanlan R.H. (1996) Wind Effects on Structures, 3rd ed., Wiley, §12.
.. [2] Hassig H.J. (1971) An approximate true damping solution of the flutter equation by
   determinant iteration. J. Aircraft 8(11), 885-889. doi:10.2514/3.44311
.. [3] Jain A., Jones N.P., Scanlan R.H. (1996) Coupled flutter and buffeting analysis of
   long-span bridges. J. Struct. Eng. 122(7), 716-725. doi:10.1061/(ASCE)0733-9445(1996)122:7(716)
.. [4] Allemang R.J. (2003) The modal assurance criterion - twenty years of use and abuse.
   Sound and Vibration 37(8), 14-23.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from tunnelid.aero.derivative_models import DerivativeSource
from tunnelid.aero.notation import DERIVATIVES
from tunnelid.conventions import SECTION_DOFS
from tunnelid.errors import IdentificationError, OptionError

__all__ = ["DOFS", "ModalDeck", "StabilityResult", "trapezoid_weights", "shape_products",
           "modal_aerodynamic_matrices", "solve_multimode", "static_divergence", "validate_speeds"]

#: The dofs of a deck point, in the order of Scanlan's coordinates (h, alpha, p).
DOFS = SECTION_DOFS
_I = {name: i for i, name in enumerate(DERIVATIVES)}

# Derivative behind each entry of the dimensionless damping (C_f) and stiffness (K_f) blocks, and
# the power of B it carries, rows/columns in Scanlan's order (h, alpha, p).
_CF_NAMES = (("H1", "H2", "H5"), ("A1", "A2", "A5"), ("P5", "P2", "P1"))
_KF_NAMES = (("H4", "H3", "H6"), ("A4", "A3", "A6"), ("P6", "P3", "P4"))
B_POWER = np.array([[0, 1, 0], [1, 2, 1], [0, 1, 0]])
CF_INDEX = np.array([[_I[n] for n in row] for row in _CF_NAMES])
KF_INDEX = np.array([[_I[n] for n in row] for row in _KF_NAMES])


def trapezoid_weights(x_m) -> np.ndarray:
    """The length each node carries in the trapezoid rule over the nodes ``x_m``.

    Parameters
    ----------
    x_m : array_like, shape (k,)
        Node positions along the span, strictly increasing. [m]

    Returns
    -------
    ndarray, shape (k,)
        w with ∫ f dx ≈ Σ w_k f(x_k). [m]
    """
    x = np.asarray(x_m, dtype=float)
    if x.ndim != 1 or x.size < 2 or np.any(np.diff(x) <= 0):
        raise OptionError("the deck nodes need at least two strictly increasing positions x_m")
    w = np.zeros_like(x)
    dx = np.diff(x)
    w[:-1] += dx / 2
    w[1:] += dx / 2
    return w


def shape_products(shapes, weights) -> np.ndarray:
    """G_ab,ij = Σ_k w_k phi_i,a(x_k) phi_j,b(x_k): the mode-shape products along the deck.

    Parameters
    ----------
    shapes : array_like, shape (n, k, 3)
        Mode shapes at the nodes, (h, alpha, p) per unit modal coordinate. [m, rad, m]
    weights : array_like, shape (k,)
        Integration weights of the nodes. [m]

    Returns
    -------
    ndarray, shape (3, 3, n, n)
        The span integrals. [m³, m² rad, ...]
    """
    phi = np.asarray(shapes, dtype=float)
    return np.einsum("k,ika,jkb->abij", np.asarray(weights, dtype=float), phi, phi)


@dataclass(frozen=True)
class ModalDeck:
    """Still-air modes of a bridge at its deck nodes, in Scanlan's coordinates.

    Parameters
    ----------
    names : tuple of str
        A label per mode (the branch names of the result).
    frequency_hz : array_like, shape (n,)
        Still-air natural frequencies. [Hz], > 0
    damping_ratio : array_like, shape (n,)
        Viscous structural damping ratios. [-], in [0, 1)
    generalized_mass : array_like, shape (n,)
        phi_jᵀ M phi_j of each shape. [kg or kg m²], > 0
    x_m : array_like, shape (k,)
        Node positions along the span. [m]
    shapes : array_like, shape (n, k, 3)
        (h down, alpha nose-up, p downwind) per unit modal coordinate. [m, rad, m]
    weights_m : array_like, shape (k,)
        Length of deck each node carries (the trapezoid rule of ``x_m`` for a bridge, 1 m for a
        section per unit length). [m], >= 0
    chord_m : float
        B. [m]
    air_density_kg_m3 : float
        rho. [kg/m³]
    """

    names: tuple
    frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    generalized_mass: np.ndarray
    x_m: np.ndarray
    shapes: np.ndarray
    weights_m: np.ndarray
    chord_m: float
    air_density_kg_m3: float

    def __post_init__(self):
        f = np.asarray(self.frequency_hz, dtype=float).ravel()
        n = f.size
        zeta = np.asarray(self.damping_ratio, dtype=float).ravel()
        mass = np.asarray(self.generalized_mass, dtype=float).ravel()
        shapes = np.asarray(self.shapes, dtype=float)
        x = np.asarray(self.x_m, dtype=float).ravel()
        w = np.asarray(self.weights_m, dtype=float).ravel()
        names = tuple(str(s) for s in self.names)
        if n == 0 or len(names) != n or zeta.size != n or mass.size != n:
            raise OptionError("names, frequencies, damping ratios and generalised masses need one "
                              "value per mode")
        if not np.all(np.isfinite(f) & (f > 0)):
            raise OptionError("mode frequencies must be positive and finite")
        if not np.all(np.isfinite(zeta) & (zeta >= 0) & (zeta < 1)):
            raise OptionError("mode damping ratios must be in [0, 1)")
        if not np.all(np.isfinite(mass) & (mass > 0)):
            raise OptionError("generalised masses must be positive and finite")
        if shapes.shape != (n, x.size, 3) or w.shape != x.shape:
            raise OptionError(f"shapes must be (modes, nodes, 3) = ({n}, {x.size}, 3) and one weight "
                              f"per node, got {shapes.shape} and {w.shape}")
        if not (np.all(np.isfinite(shapes)) and np.all(np.isfinite(w) & (w >= 0))):
            raise OptionError("mode shapes and node weights must be finite (weights >= 0)")
        for key in ("chord_m", "air_density_kg_m3"):
            value = getattr(self, key)
            if not (np.isfinite(value) and value > 0):
                raise OptionError(f"{key} must be a positive number, got {value!r}")
        for key, value in (("frequency_hz", f), ("damping_ratio", zeta), ("generalized_mass", mass),
                           ("x_m", x), ("shapes", shapes), ("weights_m", w)):
            value = value.copy()
            value.setflags(write=False)
            object.__setattr__(self, key, value)
        object.__setattr__(self, "names", names)

    @classmethod
    def from_section(cls, *, dofs, frequency_hz, damping_ratio, mass, chord_m, air_density_kg_m3):
        """A sectional model per unit length as a deck of one node (weight 1 m), one mode per dof.

        Parameters
        ----------
        dofs : sequence of str
            The dofs of the modes (``"heave"``, ``"pitch"``, ``"sway"``), one mode each.
        frequency_hz, damping_ratio, mass : sequence of float
            Per dof: frequency [Hz], damping ratio [-], mass or inertia per unit length [kg/m, kg m²/m].
        chord_m, air_density_kg_m3 : float
            B [m], rho [kg/m³].

        Returns
        -------
        ModalDeck
            Unit shapes, so that the modal matrices are the sectional matrices per unit length.
        """
        shapes = np.zeros((len(dofs), 1, 3))
        for j, dof in enumerate(dofs):
            shapes[j, 0, DOFS.index(dof)] = 1.0
        return cls(names=tuple(dofs), frequency_hz=frequency_hz, damping_ratio=damping_ratio,
                   generalized_mass=mass, x_m=np.zeros(1), shapes=shapes, weights_m=np.ones(1),
                   chord_m=chord_m, air_density_kg_m3=air_density_kg_m3)

    @property
    def n_modes(self) -> int:
        """Number of modes."""
        return self.frequency_hz.size

    @property
    def dofs(self) -> tuple:
        """The dofs the deck's shapes move (a dof whose shapes are all zero is left out)."""
        moving = np.any(self.shapes != 0.0, axis=(0, 1))
        return tuple(d for d, m in zip(DOFS, moving) if m)

    def products(self) -> np.ndarray:
        """The shape products of :func:`shape_products` with the deck's weights.

        Returns
        -------
        ndarray, shape (3, 3, n, n)
            G_ab,ij.
        """
        return shape_products(self.shapes, self.weights_m)

    def matrices(self):
        """Generalised mass, damping and stiffness matrices.

        Returns
        -------
        (M, C, K) : ndarrays (n, n)
            Diagonal: m_j, 2 zeta_j m_j omega_j, m_j omega_j².
        """
        m = self.generalized_mass
        omega = 2 * np.pi * self.frequency_hz
        return np.diag(m), np.diag(2.0 * self.damping_ratio * m * omega), np.diag(m * omega**2)


def modal_aerodynamic_matrices(values, *, products, chord_m: float, air_density_kg_m3: float, omega):
    """Modal aerodynamic damping and stiffness C_ae, K_ae (module docstring).

    Parameters
    ----------
    values : array_like, shape (..., 18)
        Scanlan's derivatives at K = B omega / U. [-]
    products : ndarray, shape (3, 3, n, n)
        Shape products G of :func:`shape_products`.
    chord_m : float
        B. [m]
    air_density_kg_m3 : float
        rho. [kg/m³]
    omega : array_like, shape (...)
        Circular frequency of the motion. [rad/s]

    Returns
    -------
    (C_ae, K_ae) : ndarrays of shape (..., n, n)
        Generalised self-excited load Q = C_ae eta' + K_ae eta. [SI]
    """
    values = np.asarray(values, dtype=float)
    omega = np.asarray(omega, dtype=float)[..., None, None]
    scale = float(chord_m) ** B_POWER
    cf = values[..., CF_INDEX] * scale
    kf = values[..., KF_INDEX] * scale
    w = 0.5 * air_density_kg_m3 * chord_m**2 * omega
    return (w * np.einsum("...ab,abij->...ij", cf, products),
            w * omega * np.einsum("...ab,abij->...ij", kf, products))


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
    static_divergence_speed_m_s : float or None
        The static divergence speed of :func:`static_divergence` when it lies at or below the
        sweep's highest speed (None otherwise, or when not computed).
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
    static_divergence_speed_m_s: float | None = None


#: Two candidate eigenvalues within this relative distance of each other (to the target) are
#: told apart by their eigenvectors (mode veering).
_AMBIGUOUS = 0.01


class _PK:
    """The p-k eigen-solver for one modal deck and one derivative source."""

    def __init__(self, deck: ModalDeck, source: DerivativeSource, tol, max_iter, frequency="modulus"):
        if frequency not in ("modulus", "imaginary"):
            raise OptionError(f"unknown p-k frequency '{frequency}' (expected modulus or imaginary)")
        self.use_modulus = frequency == "modulus"
        self.deck = deck
        self.source = source
        self.tol = tol
        self.max_iter = max_iter
        self.n = deck.n_modes
        M, Cs, Ks = deck.matrices()
        self.Minv = np.linalg.inv(M)
        self.omega_n = 2 * np.pi * deck.frequency_hz
        self.minv_ks = self.Minv @ Ks
        self.minv_cs = self.Minv @ Cs
        # The derivative blocks enter only through the dofs the shapes move.
        self.keep = [DOFS.index(d) for d in deck.dofs]
        grid = np.ix_(self.keep, self.keep)
        self.cf_index, self.kf_index = CF_INDEX[grid], KF_INDEX[grid]
        self.b_scale = float(deck.chord_m) ** B_POWER[grid]
        self.products = deck.products()[grid]
        self.B = deck.chord_m
        self.half_rho_b2 = 0.5 * deck.air_density_kg_m3 * deck.chord_m**2
        self.iterations = 0
        self.vectors = None          # the branches' last eigenvectors (displacement part)

    def state_matrices(self, wind_speed, omega):
        """State matrices (m, 2n, 2n) with the aerodynamics at frequencies ``omega`` (m,)."""
        vstar = 2.0 * np.pi * wind_speed / (self.B * omega)
        values = self.source.values(vstar)
        w = self.half_rho_b2 * omega[:, None, None]
        cf = values[:, self.cf_index] * self.b_scale
        kf = values[:, self.kf_index] * self.b_scale
        Ca = w * np.einsum("mab,abij->mij", cf, self.products)
        Ka = w * omega[:, None, None] * np.einsum("mab,abij->mij", kf, self.products)
        n = self.n
        A = np.zeros((omega.size, 2 * n, 2 * n))
        A[:, :n, n:] = np.eye(n)
        A[:, n:, :n] = self.Minv @ Ka - self.minv_ks
        A[:, n:, n:] = self.Minv @ Ca - self.minv_cs
        return A, vstar

    def _pick(self, eig, A, target, rows):
        """Index, per row, of the eigenvalue that continues each branch (module docstring)."""
        upper = np.where(eig.imag >= 0, eig, np.conj(eig))     # one of each conjugate pair
        distance = np.abs(upper - target[:, None])
        pick = np.argmin(distance, axis=1)
        if self.vectors is None or self.n <= 1:
            return upper, pick
        scale = np.maximum(np.abs(target), 1e-12)
        distinct = np.where(eig.imag >= 0, distance, np.inf)     # each root once
        order = np.sort(distinct, axis=1)
        # only oscillating branches veer; an overdamped (real) root keeps the nearest candidate
        oscillating = target.imag > _AMBIGUOUS * scale
        ambiguous = np.flatnonzero(((order[:, 1] - order[:, 0]) < _AMBIGUOUS * scale) & oscillating)
        for r in ambiguous:
            values, vec = np.linalg.eig(A[r])
            d = np.where(values.imag >= 0, np.abs(values - target[r]), np.inf)
            near = np.flatnonzero(d <= d.min() + _AMBIGUOUS * scale[r])
            v = vec[: self.n, near]
            ref = self.vectors[rows[r]]
            mac = np.abs(ref.conj() @ v) ** 2 / (np.sum(np.abs(v) ** 2, axis=0) * np.vdot(ref, ref).real)
            best = values[near[np.argmax(mac)]]
            pick[r] = np.argmin(np.abs(upper[r] - best))       # the same root in eigvals' order
        return upper, pick

    def solve(self, wind_speed, target, rows=None):
        """p-k at one speed for the branches ``rows``; ``target`` complex: the expected eigenvalues.

        Returns (eigenvalues, reduced velocity, converged), one per branch of ``rows``.
        """
        rows = np.arange(target.size) if rows is None else np.asarray(rows)
        start = np.abs(target) if self.use_modulus else np.abs(target.imag)
        omega = np.maximum(start, 1e-3 * self.omega_n.min())
        converged = np.zeros(omega.size, dtype=bool)
        lam = target.copy()
        vstar = np.zeros(omega.size)
        last = np.zeros((omega.size, 2 * self.n, 2 * self.n))
        floor = 1e-4 * self.omega_n.min()
        previous = None
        active = np.arange(omega.size)
        for _ in range(self.max_iter):
            self.iterations += 1
            A, vs = self.state_matrices(wind_speed, omega[active])
            eig = np.linalg.eigvals(A)
            upper, pick = self._pick(eig, A, target[active], rows[active])
            idx = np.arange(active.size)
            lam[active] = upper[idx, pick]
            vstar[active] = vs
            last[active] = A
            mapped = np.maximum(np.abs(lam[active]) if self.use_modulus else lam[active].imag, floor)
            done = np.abs(mapped - omega[active]) <= self.tol * omega[active]
            converged[active] = done
            # Secant step on g(omega) = mapped(omega) - omega (fixed-point step as a fallback).
            new_omega = mapped
            if previous is not None:
                p_omega, p_mapped = previous[0][active], previous[1][active]
                g, g_prev = mapped - omega[active], p_mapped - p_omega
                with np.errstate(divide="ignore", invalid="ignore"):
                    secant = omega[active] - g * (omega[active] - p_omega) / (g - g_prev)
                usable = np.isfinite(secant) & (secant > 0.5 * omega[active]) & (secant < 2.0 * omega[active])
                new_omega = np.where(usable, secant, mapped)
            full_mapped = omega.copy()
            full_mapped[active] = mapped
            previous = (omega.copy(), full_mapped)
            omega[active] = np.where(done, omega[active], np.maximum(new_omega, floor))
            active = active[~done]
            if active.size == 0:
                break
        return lam, vstar, converged, last

    def eigenvectors(self, A, lam):
        """Displacement part (m, n) of the eigenvector of each A[r] (m, 2n, 2n) for lam[r].

        One step of inverse iteration with a shift a hair off the converged eigenvalue: the
        solution is the eigenvector to within (shift offset / eigenvalue gap).
        """
        m, size = lam.size, 2 * self.n
        shift = lam * (1.0 + 1e-9) + 1e-12 * np.abs(lam).max()
        system = A.astype(complex) - shift[:, None, None] * np.eye(size)
        start = np.ones((m, size, 1), dtype=complex)
        v = np.linalg.solve(system, start)[:, : self.n, 0]
        return v / np.linalg.norm(v, axis=1, keepdims=True)

    def remember(self, lam, matrices):
        """Keep the branches' eigenvectors (of their last state matrices) for the next speed."""
        if self.n <= 1:
            return
        self.vectors = self.eigenvectors(matrices, lam)


def validate_speeds(wind_speeds) -> np.ndarray:
    """The wind-speed sweep as an array, checked (at least two, positive, increasing).

    Parameters
    ----------
    wind_speeds : array_like
        Mean wind speeds. [m/s]

    Returns
    -------
    ndarray
        The speeds. [m/s]
    """
    speeds = np.asarray(wind_speeds, dtype=float)
    if speeds.ndim != 1 or speeds.size < 2:
        raise OptionError("the wind speed sweep needs at least two speeds")
    if np.any(~np.isfinite(speeds)) or np.any(speeds <= 0):
        raise OptionError("wind speeds must be positive and finite")
    if np.any(np.diff(speeds) <= 0):
        raise OptionError("wind speeds must be strictly increasing")
    return speeds


def solve_multimode(deck: ModalDeck, source: DerivativeSource, *, wind_speeds, tol: float = 1e-9,
                    max_iter: int = 60, refine: bool = True, frequency: str = "modulus",
                    method: str = "p-k") -> StabilityResult:
    """Damping and frequency of every branch of a modal deck over a wind-speed sweep by p-k.

    Parameters
    ----------
    deck : ModalDeck
        Still-air modes at the deck nodes (Scanlan's coordinates).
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
    method : str
        Label written into the result's options.

    Returns
    -------
    StabilityResult
        One branch per mode, named after the mode.

    Raises
    ------
    InputError
        When the source lacks a derivative the deck's dofs need.
    """
    speeds = validate_speeds(wind_speeds)
    source.check_covers(deck.dofs)
    solver = _PK(deck, source, tol, max_iter, frequency)
    m = solver.n
    lam = np.zeros((speeds.size, m), dtype=complex)
    vstar = np.zeros((speeds.size, m))
    ok = np.zeros((speeds.size, m), dtype=bool)
    zeta0 = deck.damping_ratio
    still = solver.omega_n * (-zeta0 + 1j * np.sqrt(1.0 - zeta0**2))
    start = _lead_in(solver, deck, speeds[0], still)
    for i, U in enumerate(speeds):
        if i == 0:
            target = start
        elif i == 1:
            target = lam[0]
        else:   # linear extrapolation in U of the branch's eigenvalue
            slope = (lam[i - 1] - lam[i - 2]) / (speeds[i - 1] - speeds[i - 2])
            target = lam[i - 1] + slope * (U - speeds[i - 1])
        lam[i], vstar[i], ok[i], matrices = solver.solve(U, target)
        solver.remember(lam[i], matrices)
    frequency_hz = lam.imag / (2 * np.pi)
    damping = -lam.real / np.abs(lam)
    flags = source.extrapolated(vstar)
    speed, freq, mode = _first_crossing(solver, speeds, lam, damping, refine)
    return StabilityResult(
        wind_speed=speeds, modes=deck.names, frequency_hz=frequency_hz, damping_ratio=damping,
        reduced_velocity=vstar, extrapolated=flags, converged=ok, flutter_speed_m_s=speed,
        flutter_frequency_hz=freq, critical_mode=mode,
        divergence_speed_m_s=_divergence(speeds, lam, solver.omega_n.min()),
        iterations=solver.iterations,
        static_divergence_speed_m_s=_within(static_divergence(deck, source), speeds[-1]),
        options={"method": method, "pk_frequency": frequency, "tol": tol, "max_iter": max_iter,
                 "refine": refine,
                 "branch_tracking": "nearest to the linear extrapolation in U; eigenvector MAC "
                                    "between near candidates",
                 "structural_damping": "viscous, c_j = 2 zeta_j m_j omega_j (still-air modes)"})


def static_divergence(deck: ModalDeck, source: DerivativeSource, *, reduced_velocity: float = 1e6):
    """The lowest static divergence speed: det(K_s - ½ rho U² S) = 0 (Simiu & Scanlan 1996 §12.2).

    At omega -> 0 the self-excited stiffness is K_ae = ½ rho U² S with S = Σ_ab (K² K_f,ab) G_ab,
    the steady limit (K² H3, K² A3, ... at V* -> inf; a table holds its highest-V* value); U² is
    the smallest positive real eigenvalue of K_s v = ½ rho U² S v.

    Parameters
    ----------
    deck : ModalDeck
        Still-air modes.
    source : DerivativeSource
        Flutter derivatives.
    reduced_velocity : float
        The V* that stands for the steady limit. [-]

    Returns
    -------
    float or None
        U_div [m/s], or None when no real positive root exists.
    """
    K = 2 * np.pi / reduced_velocity
    values = source.values(np.array([reduced_velocity]))[0] * K**2
    kf = values[KF_INDEX] * float(deck.chord_m) ** B_POWER
    S = np.einsum("ab,abij->ij", kf, deck.products())
    _M, _C, Ks = deck.matrices()
    q = np.linalg.eigvals(np.linalg.solve(Ks, S))          # 1/q eigenvalues of Ks^-1 S
    with np.errstate(divide="ignore"):
        dynamic_pressure = 1.0 / q[(np.abs(q.imag) <= 1e-9 * np.abs(q).max()) & (q.real > 0)].real
    if dynamic_pressure.size == 0:
        return None
    return float(np.sqrt(2.0 * dynamic_pressure.min() / deck.air_density_kg_m3))


def _lead_in(solver, deck, first_speed, still):
    """The branches' eigenvalues near ``first_speed``, followed up from a low speed.

    A sweep that starts at a high speed would otherwise attach the branches to the still-air
    eigenvalues directly; from V* = 0.5 of the lowest mode a hidden geometric ramp of 20 speeds
    keeps each branch's identity up to the first speed of the sweep.
    """
    low = 0.5 * deck.chord_m * float(np.min(deck.frequency_hz))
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
        lam, _, _, matrices = solver.solve(U, target)
        solver.remember(lam, matrices)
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
    solver.vectors = None      # the refinement follows one branch by its eigenvalue alone

    def branch(U):
        s = (U - u0) / (u1 - u0)
        target = lam[i, j] + s * (lam[i + 1, j] - lam[i, j])
        eig, _, converged, _ = solver.solve(U, np.array([target]), rows=np.array([j]))
        if not converged[0]:
            raise IdentificationError(f"p-k did not converge at U = {U:.4g} m/s near flutter")
        return eig[0]

    if refine:
        speed = brentq(lambda U: -branch(U).real, u0, u1, xtol=1e-9 * u1, rtol=1e-12)
        frequency = branch(speed).imag / (2 * np.pi)
    else:
        speed = u0 + z0 * (u1 - u0) / (z0 - z1)
        s = (speed - u0) / (u1 - u0)
        frequency = ((1 - s) * lam[i, j].imag + s * lam[i + 1, j].imag) / (2 * np.pi)
    return float(speed), float(frequency), solver.deck.names[j]


def _within(speed, top):
    return speed if speed is not None and speed <= top else None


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
