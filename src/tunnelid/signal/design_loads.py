"""The statistics a designer reads from the seeds of one design case: moments, range, percentiles,
expected extremes (Gumbel across seeds, :mod:`tunnelid.signal.extremes`) and damage-equivalent loads
(rainflow, :mod:`tunnelid.signal.fatigue`).

The seeds of a case are realisations of the same stationary process: mean, standard deviation,
minimum, maximum and percentiles are of all samples pooled; the extremes are fitted to the seeds'
maxima (and minima, as maxima of -x); the damage of the seeds adds up (Palmgren-Miner) and the DEL
spreads it over N_eq = f_eq × (seeds × duration) cycles. Each seed is counted on its own (no cycle
spans two seeds).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tunnelid.signal.extremes import fit_gumbel
from tunnelid.signal.fatigue import damage_equivalent_load, miner_sum, rainflow_cycles

__all__ = ["DesignLoadStatistics", "design_load_statistics"]


@dataclass(frozen=True)
class DesignLoadStatistics:
    """Statistics of one channel over the seeds of one design case (the channel's unit throughout).

    Attributes
    ----------
    mean, std, minimum, maximum : float
        Of all samples pooled (``std`` with ddof 0).
    percentiles : dict
        Percentile (0-100) -> value, of all samples pooled (linear interpolation).
    expected_max, expected_min : float
        Means of the Gumbel fits of the seeds' maxima and minima; NaN with fewer than two seeds.
    gumbel_location_max, gumbel_scale_max : float
        The fit of the maxima (NaN with fewer than two seeds).
    dels : dict
        Wöhler exponent m -> DEL_m with N_eq = f_eq × seeds × duration.
    seeds : int
    equivalent_cycles : float
    """

    mean: float
    std: float
    minimum: float
    maximum: float
    percentiles: dict = field(default_factory=dict)
    expected_max: float = float("nan")
    expected_min: float = float("nan")
    gumbel_location_max: float = float("nan")
    gumbel_scale_max: float = float("nan")
    dels: dict = field(default_factory=dict)
    seeds: int = 0
    equivalent_cycles: float = float("nan")


def design_load_statistics(records, *, duration_s: float, percentiles=(5.0, 50.0, 95.0),
                           wohler_exponents=(3.0, 5.0, 10.0), equivalent_frequency_hz: float = 1.0
                           ) -> DesignLoadStatistics:
    """Statistics of one channel over the seeds of a design case.

    Parameters
    ----------
    records : sequence of array_like
        One 1-D history per seed (finite), equal sampling.
    duration_s : float
        Duration of each history (for N_eq). [s]
    percentiles : sequence of float
        Percentiles to report, in (0, 100).
    wohler_exponents : sequence of float
        Wöhler exponents m of the DELs (> 0).
    equivalent_frequency_hz : float
        f_eq of N_eq = f_eq × seeds × duration. [Hz]

    Returns
    -------
    DesignLoadStatistics

    Raises
    ------
    ValueError
        For no records, an empty or non-finite record, or a bad percentile, exponent or frequency.
    """
    arrays = [np.asarray(r, dtype=float).ravel() for r in records]
    if not arrays or any(a.size == 0 for a in arrays):
        raise ValueError("design-load statistics need at least one non-empty record")
    if not all(np.all(np.isfinite(a)) for a in arrays):
        raise ValueError("a record has non-finite values")
    if any(not 0.0 < p < 100.0 for p in percentiles):
        raise ValueError(f"percentiles must be in (0, 100), got {tuple(percentiles)}")
    if not (duration_s > 0 and equivalent_frequency_hz > 0):
        raise ValueError("duration and equivalent frequency must be positive")
    pooled = np.concatenate(arrays)
    values = np.percentile(pooled, list(percentiles)) if len(percentiles) else []
    n = len(arrays)
    maxima = np.array([a.max() for a in arrays])
    minima = np.array([a.min() for a in arrays])
    extremes = {}
    if n >= 2:
        high, low = fit_gumbel(maxima), fit_gumbel(-minima)
        extremes = dict(expected_max=high.expected, expected_min=-low.expected,
                        gumbel_location_max=high.location, gumbel_scale_max=high.scale)
    cycles = [rainflow_cycles(a) for a in arrays]
    n_eq = equivalent_frequency_hz * duration_s * n
    dels = {}
    for m in wohler_exponents:
        damage = sum(miner_sum(c, m) for c in cycles)
        dels[float(m)] = float((damage / n_eq) ** (1.0 / m))
    return DesignLoadStatistics(mean=float(pooled.mean()), std=float(pooled.std()), minimum=float(minima.min()),
                                maximum=float(maxima.max()),
                                percentiles={float(p): float(v) for p, v in zip(percentiles, values)},
                                dels=dels, seeds=n, equivalent_cycles=float(n_eq), **extremes)


# the single-history DEL stays available beside the pooled one (used in tests and notebooks)
_ = damage_equivalent_load
