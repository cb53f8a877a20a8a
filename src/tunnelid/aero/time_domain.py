"""Time-domain buffeting of a modal deck: self-excited loads from a rational approximation.

The modal self-excited load of the derivatives, Q_se(iω) = iω C_ae(ω) + K_ae(ω) (n x n, at one
wind speed; :mod:`tunnelid.aero.multimode`), tends at high frequency to K_∞ + iω C_∞ (the
derivatives' values at the table's lowest V* (held there), less ω² M_∞ where the source has an
apparent mass (Theodorsen's K² H4 grows like K²); the asymptote is fitted by least squares over
the top quarter of the band. The rest, R(iω) = Q_se(iω) - K_∞ - iω C_∞ + ω² M_∞, is strictly proper and is fitted column by
column by vector fitting (:func:`tunnelid.ident.rational.fit_rational_vector`; the column j shares
its poles over the n loads it drives) and realised as ż_j = A_j z_j + b_j η_j,
Q_se = K_∞ η + C_∞ η' + Σ_j C_jᵀ z_j. The modal equations

    (M - M_∞) η'' + (C_s - C_∞) η' + (K_s - K_∞) η - Σ_j C_jᵀ z_j = Q_b(t)

are integrated exactly for piecewise-linear input (scipy.signal.lsim, first-order hold). The
buffeting load Q_b(t) is built from a simulated wind field's Fourier coefficients with the same
admittance and load factors as the frequency-domain solution (:mod:`tunnelid.aero.buffeting`), so
the two solutions differ only by the rational fit and the integration.

References
----------
.. [1] Chen X., Matsumoto M., Kareem A. (2000) Time domain flutter and buffeting response
   analysis of bridges. J. Eng. Mech. 126(1), 7-16. doi:10.1061/(ASCE)0733-9399(2000)126:1(7)
.. [2] Gustavsen B., Semlyen A. (1999) Rational approximation of frequency domain responses by
   vector fitting. IEEE Trans. Power Delivery 14(3), 1052-1061. doi:10.1109/61.772353
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal

from tunnelid.aero.buffeting import AdmittanceModel, scanlan_load_factors
from tunnelid.aero.derivative_models import DerivativeSource
from tunnelid.aero.multimode import ModalDeck, modal_aerodynamic_matrices
from tunnelid.aero.wind_field import WindField
from tunnelid.errors import OptionError
from tunnelid.ident.rational import fit_rational_vector, rational_response, real_realization

__all__ = ["SelfExcitedStateSpace", "fit_self_excited", "TimeDomainResult", "time_domain_buffeting"]


@dataclass(frozen=True)
class SelfExcitedStateSpace:
    """Q_se = K_inf η + C_inf η' + M_inf η'' + Σ_j C_jᵀ z_j, ż_j = A_j z_j + b_j η_j, at one U.

    Attributes
    ----------
    stiffness_inf, damping_inf, mass_inf : ndarray (n, n)
        K_∞, C_∞, M_∞ of the asymptote K_∞ + iω C_∞ - ω² M_∞. [SI]
    blocks : tuple of (A, b, C)
        Per modal column j: A (o, o), b (o,), C (o, n).
    relative_error : float
        max over the entries of max |Q̂_se - Q_se| / max |Q_se| of that entry over the band. [-]
    """

    stiffness_inf: np.ndarray
    damping_inf: np.ndarray
    mass_inf: np.ndarray
    blocks: tuple
    relative_error: float


def _self_excited(deck, source, wind_speed, omega):
    vstar = 2 * np.pi * wind_speed / (omega * deck.chord_m)
    Ca, Ka = modal_aerodynamic_matrices(source.values(vstar), products=deck.products(), chord_m=deck.chord_m,
                                        air_density_kg_m3=deck.air_density_kg_m3, omega=omega)
    return Ca, Ka


def fit_self_excited(deck: ModalDeck, source: DerivativeSource, *, wind_speed: float, omega,
                     order: int = 6) -> SelfExcitedStateSpace:
    """The rational approximation of the modal self-excited loads (module docstring).

    Parameters
    ----------
    deck : ModalDeck
        Still-air modes.
    source : DerivativeSource
        Flutter derivatives.
    wind_speed : float
        U. [m/s]
    omega : array_like
        Angular frequencies of the fit, increasing, > 0; the highest stands for infinity. [rad/s]
    order : int
        States per modal column.

    Returns
    -------
    SelfExcitedStateSpace
        The realisation and its fit error.
    """
    w = np.asarray(omega, dtype=float)
    if w.ndim != 1 or w.size < 2 * order or np.any(np.diff(w) <= 0) or w[0] <= 0:
        raise OptionError("the self-excited fit needs increasing positive frequencies, at least 2 x order")
    Ca, Ka = _self_excited(deck, source, wind_speed, w)
    Q = 1j * w[:, None, None] * Ca + Ka
    # the high-frequency asymptote K_inf + i w C_inf - w² M_inf (an apparent mass, e.g. the flat
    # plate's K² H4 -> pi K² / 2) by least squares over the highest quarter of the band
    top = w >= w[int(0.75 * w.size)]
    design = np.column_stack([np.ones(top.sum()), -w[top] ** 2])
    coef = np.linalg.lstsq(design, Q[top].real.reshape(top.sum(), -1), rcond=None)[0]
    K_inf, M_inf = coef[0].reshape(Q.shape[1:]), coef[1].reshape(Q.shape[1:])
    C_inf = np.mean(Q[top].imag / w[top, None, None], axis=0)
    R = Q - K_inf - 1j * w[:, None, None] * C_inf + w[:, None, None] ** 2 * M_inf
    blocks = []
    fitted = np.zeros_like(R)
    error = 0.0
    for j in range(deck.n_modes):
        # each load of the column scaled to unit size, so that a small entry is fitted as well as a
        # large one (the residues are linear in the data: the scale comes back out exactly)
        size = np.maximum(np.abs(Q[:, :, j]).max(axis=0), 1e-300)
        fit = fit_rational_vector(w, R[:, :, j] / size, order, zero_at_origin=False)
        A, b, c = real_realization(fit)
        blocks.append((A, b, np.asarray(c).reshape(A.shape[0], -1) * size))
        fitted[:, :, j] = np.asarray(rational_response(fit, w)).reshape(w.size, -1) * size
        error = max(error, float((np.abs(fitted[:, :, j] - R[:, :, j]).max(axis=0) / size).max()))
    return SelfExcitedStateSpace(stiffness_inf=K_inf, damping_inf=C_inf, mass_inf=M_inf, blocks=tuple(blocks),
                                 relative_error=error)


@dataclass(frozen=True)
class TimeDomainResult:
    """Modal and nodal response time series.

    Attributes
    ----------
    time_s : ndarray (M,)
        t. [s]
    modal : ndarray (n, M)
        η(t).
    nodes : ndarray (k, 3, M)
        (h, alpha, p) at the nodes (Scanlan's coordinates). [m, rad, m]
    self_excited : SelfExcitedStateSpace
        The rational approximation used.
    """

    time_s: np.ndarray
    modal: np.ndarray
    nodes: np.ndarray
    self_excited: SelfExcitedStateSpace


def time_domain_buffeting(deck: ModalDeck, source: DerivativeSource, admittance: AdmittanceModel,
                          field: WindField, *, order: int = 6) -> TimeDomainResult:
    """Integrate the modal equations under the buffeting of ``field`` (module docstring).

    Parameters
    ----------
    deck : ModalDeck
        Still-air modes; ``field`` must be simulated at ``deck.x_m``.
    source : DerivativeSource
        Flutter derivatives.
    admittance : AdmittanceModel
        The six chi.
    field : WindField
        Simulated u, w at the deck nodes (its mean speed is U).
    order : int
        States per modal column of the self-excited fit.

    Returns
    -------
    TimeDomainResult
        η(t) and the nodal response.
    """
    if field.x_m.shape != deck.x_m.shape or not np.allclose(field.x_m, deck.x_m):
        raise OptionError("the wind field must be simulated at the deck's nodes")
    U = field.wind_speed
    f = field.frequency_hz
    chi = admittance.values(f, wind_speed=U, chord_m=deck.chord_m)
    a = scanlan_load_factors(chi, wind_speed=U, chord_m=deck.chord_m, air_density_kg_m3=deck.air_density_kg_m3)
    wphi = deck.shapes * deck.weights_m[None, :, None]                     # (n, k, 3)
    Qhat = np.zeros((deck.n_modes, f.size), dtype=complex)
    for c, X in enumerate((field.u_coefficients, field.w_coefficients)):
        P = np.einsum("fd,jkd->jkf", a[:, :, c], wphi)                     # (n, k, nf)
        Qhat += np.sum(P * X[None] / U, axis=1)
    samples = field.time_s.size
    spectrum = np.zeros((deck.n_modes, samples), dtype=complex)
    spectrum[:, 1:f.size + 1] = Qhat
    load = np.real(np.fft.ifft(spectrum, axis=1)) * samples                 # Q_b(t), (n, M)
    # the fit covers the structure's band (to 4 x the highest mode); above it the asymptote holds
    top = min(f[-1], 4.0 * float(deck.frequency_hz.max()))
    omega = 2 * np.pi * np.geomspace(f[0], top, 200)
    se = fit_self_excited(deck, source, wind_speed=U, omega=omega, order=order)
    M, Cs, Ks = deck.matrices()
    n = deck.n_modes
    Minv = np.linalg.inv(M - se.mass_inf)
    o = sum(A.shape[0] for A, _b, _c in se.blocks)
    size = 2 * n + o
    A = np.zeros((size, size))
    B = np.zeros((size, n))
    A[:n, n:2 * n] = np.eye(n)
    A[n:2 * n, :n] = -Minv @ (Ks - se.stiffness_inf)
    A[n:2 * n, n:2 * n] = -Minv @ (Cs - se.damping_inf)
    B[n:2 * n] = Minv
    row = 2 * n
    for j, (Aj, bj, Cj) in enumerate(se.blocks):
        m = Aj.shape[0]
        A[row:row + m, row:row + m] = Aj
        A[row:row + m, j] = bj
        A[n:2 * n, row:row + m] = Minv @ Cj.T
        row += m
    Cout = np.zeros((n, size))
    Cout[:, :n] = np.eye(n)
    system = signal.StateSpace(A, B, Cout, np.zeros((n, n)))
    _t, eta, _x = signal.lsim(system, load.T, field.time_s, interp=True)
    eta = np.asarray(eta).reshape(samples, n).T
    nodes = np.einsum("jkd,jt->kdt", deck.shapes, eta)
    return TimeDomainResult(time_s=field.time_s, modal=eta, nodes=nodes, self_excited=se)
