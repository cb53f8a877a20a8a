"""Expected extremes from the maxima of several realisations: a Gumbel (type I) fit across seeds.

The largest value of a long record of a process with exponential-type tails (Gaussian, Rayleigh
peaks) tends to the Gumbel distribution F(x) = exp(-exp(-(x - μ)/β)) (Gumbel E.J. (1958)
Statistics of extremes, Columbia University Press, ch. 5). Fitted by maximum likelihood to the
maxima of n seeds, its mean μ + γβ (γ = 0.5772..., Euler's constant) is the expected extreme and
its quantiles give a most probable or a p-fractile extreme (DNV-RP-C205 (2021) §3.5.11 uses the
same fit of seed maxima for a design extreme).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["GumbelFit", "fit_gumbel", "EULER_GAMMA"]

#: Euler-Mascheroni constant: the mean of the standard Gumbel distribution.
EULER_GAMMA = 0.5772156649015329


@dataclass(frozen=True)
class GumbelFit:
    """A Gumbel distribution of maxima.

    Attributes
    ----------
    location : float
        μ, the mode (most probable maximum), in the data's unit.
    scale : float
        β > 0, in the data's unit.
    samples : int
        The number of maxima fitted.
    """

    location: float
    scale: float
    samples: int

    @property
    def expected(self) -> float:
        """The expected maximum μ + γβ."""
        return self.location + EULER_GAMMA * self.scale

    def quantile(self, probability: float) -> float:
        """The maximum not exceeded with ``probability``: μ - β ln(-ln p).

        Parameters
        ----------
        probability : float
            Non-exceedance probability in (0, 1).

        Returns
        -------
        float
        """
        if not 0.0 < probability < 1.0:
            raise ValueError(f"a probability must be in (0, 1), got {probability}")
        return self.location - self.scale * np.log(-np.log(probability))


def fit_gumbel(maxima) -> GumbelFit:
    """Maximum-likelihood Gumbel fit of block maxima (one per seed).

    Parameters
    ----------
    maxima : array_like
        At least two finite maxima, any unit.

    Returns
    -------
    GumbelFit

    Raises
    ------
    ValueError
        For fewer than two maxima or non-finite values. Equal maxima give ``scale`` 0 (a
        deterministic extreme), not an error.
    """
    from scipy.stats import gumbel_r

    x = np.asarray(maxima, dtype=float).ravel()
    if x.size < 2 or not np.all(np.isfinite(x)):
        raise ValueError(f"a Gumbel fit needs at least two finite maxima, got {x.size}")
    spread = float(np.std(x))
    if spread == 0.0 or spread <= 1e-12 * max(1.0, float(np.max(np.abs(x)))):
        return GumbelFit(location=float(x[0]), scale=0.0, samples=int(x.size))
    location, scale = gumbel_r.fit(x)
    return GumbelFit(location=float(location), scale=float(scale), samples=int(x.size))
