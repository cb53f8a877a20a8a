"""The flutter speed's uncertainty from the standard errors of the flutter-derivative table.

Every tabulated point i (derivative d_i at reduced velocity V*_i) is a random variable with its
standard error sigma_i; points of two derivatives at the same V* (one forced run yields H1, H4,
A1, A4 together) may be correlated with a given coefficient rho(d_a, d_b); points at different
V* are independent. Two propagations to the flutter speed U_f:

- **Monte Carlo**: N tables drawn from the multivariate normal N(d, Σ) (Cholesky of Σ, seeded),
  each solved for U_f; reported: mean, standard deviation and the central interval of the
  samples (percentiles), and how many samples did not flutter in the search window.
- **Linearised** (first-order second-moment; e.g. JCGM 100:2008 §5.1): sigma²(U_f) = gᵀ Σ g
  with the gradient g_i = dU_f/dd_i by forward differences of sigma_i / 10. Only the points whose
  change can move the interpolated table at the flutter point are differenced (the monotone cubic
  interpolation is local: the two neighbours of V*_f on each side), the others have g_i = 0.
  The share of each derivative in the variance, Σ_{i in d} (g_i sigma_i)² / Σ_i (g_i sigma_i)²
  (without the cross terms), names the derivatives that dominate the uncertainty.

The solver is passed in (``flutter_speed(points) -> U_f or None``): the same code serves a
section and a bridge.

References
----------
.. [1] JCGM 100:2008 Evaluation of measurement data - Guide to the expression of uncertainty in
   measurement (GUM), §5.1 and Supplement 1 (JCGM 101:2008, Monte Carlo propagation).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tunnelid.aero.notation import DERIVATIVES
from tunnelid.errors import OptionError

__all__ = ["FlutterUncertainty", "point_covariance", "flutter_speed_uncertainty"]


@dataclass(frozen=True)
class FlutterUncertainty:
    """The flutter speed with its uncertainty.

    Attributes
    ----------
    nominal_m_s : float
        U_f of the table as given. [m/s]
    mc_mean_m_s, mc_std_m_s : float
        Mean and standard deviation of the Monte Carlo samples. [m/s]
    mc_interval_m_s : (float, float)
        Central interval of the samples at ``level``. [m/s]
    level : float
        Probability of the interval (e.g. 0.95).
    samples_m_s : ndarray (N,)
        U_f of every sample (NaN where a sample did not flutter in the window). [m/s]
    no_flutter : int
        Samples without flutter in the window.
    linear_std_m_s : float
        sqrt(gᵀ Σ g). [m/s]
    gradient : dict
        ``{derivative: ndarray of dU_f/dd at its table points}``. [m/s per unit]
    variance_share : dict
        ``{derivative: share of the linearised variance}`` (sums to 1 without cross terms). [-]
    """

    nominal_m_s: float
    mc_mean_m_s: float
    mc_std_m_s: float
    mc_interval_m_s: tuple
    level: float
    samples_m_s: np.ndarray
    no_flutter: int
    linear_std_m_s: float
    gradient: dict
    variance_share: dict


def point_covariance(points: dict, correlation: dict | None = None):
    """Σ of all table points (module docstring) and the flat index of each point.

    Parameters
    ----------
    points : dict
        ``{name: (reduced_velocity, value, std_error)}`` (a DerivativeTable's ``points``).
    correlation : dict, optional
        ``{(name_a, name_b): rho}`` between two derivatives at the same V*. [-], |rho| <= 1

    Returns
    -------
    (names, index, sigma, cov) : list, list, ndarray (p,), ndarray (p, p)
        For every point its derivative and position, its standard error, and Σ.
    """
    names, index, vstar, sigma = [], [], [], []
    for name in DERIVATIVES:
        if name not in points:
            continue
        v, _x, se = points[name]
        for i in range(len(v)):
            names.append(name)
            index.append(i)
            vstar.append(float(v[i]))
            sigma.append(float(se[i]) if np.isfinite(se[i]) else 0.0)
    sigma = np.array(sigma)
    cov = np.diag(sigma**2)
    for (a, b), rho in (correlation or {}).items():
        if not (-1.0 <= rho <= 1.0):
            raise OptionError(f"correlation of {a} and {b} must be in [-1, 1], got {rho}")
        for i, (na, va) in enumerate(zip(names, vstar)):
            if na != a:
                continue
            for j, (nb, vb) in enumerate(zip(names, vstar)):
                if nb == b and abs(va - vb) <= 1e-9 * max(1.0, va):
                    cov[i, j] = cov[j, i] = rho * sigma[i] * sigma[j]
    return names, index, sigma, cov


def _with(points, names, index, delta):
    """A copy of ``points`` with ``delta`` (p,) added to the values."""
    out = {n: (v, np.array(x, dtype=float), se) for n, (v, x, se) in points.items()}
    for k, (n, i) in enumerate(zip(names, index)):
        if delta[k] != 0.0:
            out[n][1][i] += delta[k]
    return out


def flutter_speed_uncertainty(points: dict, flutter_speed, *, samples: int = 200, seed: int = 0,
                              level: float = 0.95, correlation: dict | None = None,
                              nominal_frequency_hz: float | None = None,
                              chord_m: float | None = None) -> FlutterUncertainty:
    """Monte Carlo and linearised propagation of the table's standard errors to U_f.

    Parameters
    ----------
    points : dict
        ``{name: (reduced_velocity, value, std_error)}``.
    flutter_speed : callable
        ``flutter_speed(points) -> float or None``: U_f of a table. [m/s]
    samples : int
        Monte Carlo samples N (>= 10).
    seed : int
        Seed of the draws.
    level : float
        Probability of the reported interval.
    correlation : dict, optional
        ``{(name_a, name_b): rho}`` at equal V* (:func:`point_covariance`).
    nominal_frequency_hz, chord_m : float, optional
        Flutter frequency and B: with both, only the points near V*_f are differenced (else all).

    Returns
    -------
    FlutterUncertainty
        Value, intervals, gradient and variance shares.
    """
    if samples < 10:
        raise OptionError(f"the Monte Carlo needs at least 10 samples, got {samples}")
    if not 0 < level < 1:
        raise OptionError(f"the interval level must be in (0, 1), got {level}")
    names, index, sigma, cov = point_covariance(points, correlation)
    if not np.any(sigma > 0):
        raise OptionError("the derivative table has no standard errors (std_error): nothing to propagate")
    nominal = flutter_speed(points)
    if nominal is None:
        raise OptionError("the nominal table does not flutter in the search window: no uncertainty to give")
    # Monte Carlo (eigh: Σ may be singular where a correlation is +-1)
    values, vectors = np.linalg.eigh(cov)
    root = vectors * np.sqrt(np.clip(values, 0.0, None))
    rng = np.random.default_rng(seed)
    draws = rng.standard_normal((samples, sigma.size)) @ root.T
    speeds = np.full(samples, np.nan)
    for s in range(samples):
        u = flutter_speed(_with(points, names, index, draws[s]))
        if u is not None:
            speeds[s] = u
    good = speeds[np.isfinite(speeds)]
    tail = (1.0 - level) / 2.0
    interval = ((float(np.quantile(good, tail)), float(np.quantile(good, 1.0 - tail))) if good.size
                else (float("nan"), float("nan")))
    # linearised: forward differences at the points that can move the table at V*_f
    near = np.ones(sigma.size, dtype=bool)
    if nominal_frequency_hz is not None and chord_m is not None:
        vf = nominal / (nominal_frequency_hz * chord_m)
        near[:] = False
        for name in points:
            v = np.asarray(points[name][0])
            rank = np.searchsorted(v, vf)
            keep = set(range(max(rank - 2, 0), min(rank + 2, v.size)))
            for k, (n, i) in enumerate(zip(names, index)):
                if n == name and i in keep:
                    near[k] = True
    gradient = np.zeros(sigma.size)
    for k in np.flatnonzero(near & (sigma > 0)):
        step = np.zeros(sigma.size)
        step[k] = sigma[k] / 10.0
        u = flutter_speed(_with(points, names, index, step))
        if u is not None:
            gradient[k] = (u - nominal) / step[k]
    linear_std = float(np.sqrt(max(gradient @ cov @ gradient, 0.0)))
    contribution = (gradient * sigma) ** 2
    total = contribution.sum()
    grad_by_name, share = {}, {}
    for name in points:
        rows = [k for k, n in enumerate(names) if n == name]
        grad_by_name[name] = gradient[rows]
        share[name] = float(contribution[rows].sum() / total) if total > 0 else 0.0
    return FlutterUncertainty(
        nominal_m_s=float(nominal), mc_mean_m_s=float(np.mean(good)) if good.size else float("nan"),
        mc_std_m_s=float(np.std(good, ddof=1)) if good.size > 1 else float("nan"), mc_interval_m_s=interval,
        level=level, samples_m_s=speeds, no_flutter=int(np.sum(~np.isfinite(speeds))),
        linear_std_m_s=linear_std, gradient=grad_by_name, variance_share=share)
