"""Rainflow counting and damage-equivalent loads (DEL) of a load history.

Rainflow counting (ASTM E1049-85 (2017), "Standard practices for cycle counting in fatigue
analysis", §5.4.4) splits a history into cycles of range S_i, each a full (count 1) or half
(count 0.5) cycle; the counting itself is the maintained ``rainflow`` package. With a Wöhler (S-N)
curve N(S) = K S^-m and Palmgren-Miner summation, the damage-equivalent load is the constant
range that does the same damage in N_eq cycles:

    DEL_m = ( Σ_i n_i S_i^m / N_eq )^(1/m)

with N_eq = f_eq T, a reference frequency f_eq (often 1 Hz) times the duration T (the definition
of IEC 61400-13:2015, "Measurement of mechanical loads", and of NREL's MLife: Hayman G.J. (2012)
MLife theory manual for version 1.00, NREL, "short-term damage-equivalent loads").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["RainflowCycles", "rainflow_cycles", "damage_equivalent_load", "miner_sum"]


@dataclass(frozen=True)
class RainflowCycles:
    """Cycles of a history.

    Attributes
    ----------
    ranges : ndarray
        Range of each cycle (peak to valley), in the history's unit.
    means : ndarray
        Mean of each cycle.
    counts : ndarray
        1.0 for a full cycle, 0.5 for a half cycle (the residue).
    """

    ranges: np.ndarray
    means: np.ndarray
    counts: np.ndarray


def rainflow_cycles(history) -> RainflowCycles:
    """Rainflow-count a load history (ASTM E1049-85 §5.4.4, by the ``rainflow`` package).

    Parameters
    ----------
    history : array_like
        The history (1-D, finite), any unit.

    Returns
    -------
    RainflowCycles
        In the order the package extracts them.

    Raises
    ------
    ValueError
        For a history that is not 1-D or not finite.
    """
    import rainflow

    x = np.asarray(history, dtype=float)
    if x.ndim != 1 or not np.all(np.isfinite(x)):
        raise ValueError("a rainflow history must be a 1-D array of finite numbers")
    if x.size < 2:
        empty = np.zeros(0)
        return RainflowCycles(empty, empty, empty)
    # reversals first (numpy): the package's counting loop then sees only turning points
    turning = _reversals(x)
    cycles = np.array([(r, m, c) for r, m, c, _, _ in rainflow.extract_cycles(turning)], dtype=float).reshape(-1, 3)
    return RainflowCycles(ranges=cycles[:, 0], means=cycles[:, 1], counts=cycles[:, 2])


def _reversals(x: np.ndarray) -> np.ndarray:
    """The first and last points and every local extremum (plateaus collapsed)."""
    keep = np.concatenate(([True], np.diff(x) != 0.0))
    y = x[keep]
    if y.size < 3:
        return y
    d = np.diff(y)
    turn = np.sign(d[1:]) != np.sign(d[:-1])
    return np.concatenate((y[:1], y[1:-1][turn], y[-1:]))


def miner_sum(cycles: RainflowCycles, wohler_exponent: float) -> float:
    """Σ n_i S_i^m: the damage of the cycles up to the Wöhler constant K.

    Parameters
    ----------
    cycles : RainflowCycles
    wohler_exponent : float
        m of N(S) = K S^-m (e.g. 3 for welded steel, 10 for glass fibre). [-]

    Returns
    -------
    float
        In the history's unit to the power m.
    """
    if not wohler_exponent > 0:
        raise ValueError(f"the Wöhler exponent must be positive, got {wohler_exponent}")
    return float(np.sum(cycles.counts * cycles.ranges ** wohler_exponent))


def damage_equivalent_load(cycles: RainflowCycles, wohler_exponent: float, equivalent_cycles: float) -> float:
    """DEL_m = (Σ n_i S_i^m / N_eq)^(1/m) (IEC 61400-13:2015 §9.3).

    Parameters
    ----------
    cycles : RainflowCycles
        Cycles of one history (or several, concatenated, for the damage of all of them).
    wohler_exponent : float
        m of the S-N curve. [-]
    equivalent_cycles : float
        N_eq, e.g. f_eq × duration with f_eq = 1 Hz. [-]

    Returns
    -------
    float
        The constant range with the same damage in N_eq cycles, in the history's unit.
    """
    if not equivalent_cycles > 0:
        raise ValueError(f"the number of equivalent cycles must be positive, got {equivalent_cycles}")
    return float((miner_sum(cycles, wohler_exponent) / equivalent_cycles) ** (1.0 / wohler_exponent))
