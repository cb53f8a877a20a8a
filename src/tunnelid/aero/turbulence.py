"""Atmospheric turbulence along a bridge deck: point spectra and spanwise coherence.

One-sided spectra per Hz of the along-wind u and vertical w components at mean speed U, each
integrating to sigma² = (I U)², with the integral length scale L (n = f L / U):

- von Kármán (von Kármán 1948; ESDU 85020; EN 1991-1-4 Annex B form for u)::

      f S_u / sigma_u² = 4 n / (1 + 70.8 n²)^(5/6)
      f S_w / sigma_w² = 4 n (1 + 755.2 n²) / (1 + 283.2 n²)^(11/6)

- Kaimal in the integral-scale form of IEC 61400-1 (2005), Annex B, the same for u and w::

      f S / sigma² = 4 n / (1 + 6 n)^(5/3)

Spanwise coherence (Davenport 1962): the root-coherence of one component between two deck points
Δx apart is exp(-C f Δx / U) (real, no phase: the co-spectrum S(f) exp(-C f Δx/U)); u and w are
taken uncorrelated.

References
----------
.. [1] von Kármán T. (1948) Progress in the statistical theory of turbulence. PNAS 34, 530-539.
.. [2] Kaimal J.C., Wyngaard J.C., Izumi Y., Coté O.R. (1972) Spectral characteristics of
   surface-layer turbulence. Q. J. R. Meteorol. Soc. 98, 563-589. doi:10.1002/qj.49709841707
.. [3] IEC 61400-1 (2005) Wind turbines - Part 1: Design requirements, Annex B.
.. [4] Davenport A.G. (1962) The response of slender, line-like structures to a gusty wind.
   Proc. ICE 23(3), 389-408. doi:10.1680/iicep.1962.10876
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tunnelid.errors import OptionError

__all__ = ["SPECTRA", "Turbulence", "turbulence_spectrum", "davenport_coherence"]

SPECTRA = ("von_karman", "kaimal")


@dataclass(frozen=True)
class Turbulence:
    """The wind along the deck (bridge model ``[wind]``).

    Parameters
    ----------
    intensity_u, intensity_w : float
        I_u = sigma_u/U, I_w = sigma_w/U. [-], >= 0
    length_scale_u_m, length_scale_w_m : float
        Integral length scales of u and w along the wind. [m], > 0
    spectrum : {"von_karman", "kaimal"}
        Point spectrum.
    coherence_decay_u, coherence_decay_w : float
        Davenport's decay constants C_u, C_w. [-], >= 0
    """

    intensity_u: float
    intensity_w: float
    length_scale_u_m: float
    length_scale_w_m: float
    spectrum: str = "von_karman"
    coherence_decay_u: float = 10.0
    coherence_decay_w: float = 6.5

    def __post_init__(self):
        if self.spectrum not in SPECTRA:
            raise OptionError(f"unknown turbulence spectrum '{self.spectrum}' (expected {', '.join(SPECTRA)})")
        for key in ("intensity_u", "intensity_w", "coherence_decay_u", "coherence_decay_w"):
            value = getattr(self, key)
            if not (np.isfinite(value) and value >= 0):
                raise OptionError(f"{key} must be a non-negative number, got {value!r}")
        for key in ("length_scale_u_m", "length_scale_w_m"):
            value = getattr(self, key)
            if not (np.isfinite(value) and value > 0):
                raise OptionError(f"{key} must be positive, got {value!r}")

    def spectra(self, frequency, wind_speed: float):
        """S_u, S_w at ``frequency`` for mean speed ``wind_speed`` (module docstring).

        Parameters
        ----------
        frequency : array_like
            f. [Hz], >= 0
        wind_speed : float
            U. [m/s], > 0

        Returns
        -------
        (S_u, S_w) : ndarrays like ``frequency``
            One-sided spectra. [(m/s)²/Hz]
        """
        su = turbulence_spectrum(frequency, sigma=self.intensity_u * wind_speed, wind_speed=wind_speed,
                                 length_scale=self.length_scale_u_m, kind=self.spectrum, component="u")
        sw = turbulence_spectrum(frequency, sigma=self.intensity_w * wind_speed, wind_speed=wind_speed,
                                 length_scale=self.length_scale_w_m, kind=self.spectrum, component="w")
        return su, sw


def turbulence_spectrum(frequency, *, sigma: float, wind_speed: float, length_scale: float,
                        kind: str = "von_karman", component: str = "u"):
    """One-sided point spectrum of one turbulence component (module docstring).

    Parameters
    ----------
    frequency : array_like
        f. [Hz], >= 0
    sigma : float
        Standard deviation of the component. [m/s]
    wind_speed : float
        U. [m/s], > 0
    length_scale : float
        Integral length scale L. [m]
    kind : {"von_karman", "kaimal"}
        Spectrum.
    component : {"u", "w"}
        Along-wind or vertical (von Kármán only distinguishes them).

    Returns
    -------
    ndarray like ``frequency``
        S(f), integrating to sigma² over 0 < f < inf. [(m/s)²/Hz]
    """
    if kind not in SPECTRA:
        raise OptionError(f"unknown turbulence spectrum '{kind}' (expected {', '.join(SPECTRA)})")
    if component not in ("u", "w"):
        raise OptionError(f"unknown turbulence component '{component}' (expected u or w)")
    if not (wind_speed > 0):
        raise OptionError(f"the mean wind speed must be positive, got {wind_speed!r}")
    f = np.asarray(frequency, dtype=float)
    n = f * length_scale / wind_speed
    scale = sigma**2 * 4.0 * length_scale / wind_speed        # S = sigma² 4 L/U g(n)
    if kind == "kaimal":
        return scale / (1.0 + 6.0 * n) ** (5.0 / 3.0)
    if component == "u":
        return scale / (1.0 + 70.8 * n**2) ** (5.0 / 6.0)
    return scale * (1.0 + 755.2 * n**2) / (1.0 + 283.2 * n**2) ** (11.0 / 6.0)


def davenport_coherence(frequency, separation, *, decay: float, wind_speed: float):
    """Davenport's root-coherence exp(-C f Δx / U).

    Parameters
    ----------
    frequency : array_like, shape (...)
        f. [Hz]
    separation : array_like
        Δx between the two points (broadcast against ``frequency[..., None, None]`` if 2-D). [m]
    decay : float
        C. [-]
    wind_speed : float
        U. [m/s]

    Returns
    -------
    ndarray
        Coherence of shape ``frequency.shape + separation.shape``. [-], in (0, 1]
    """
    f = np.asarray(frequency, dtype=float)
    dx = np.abs(np.asarray(separation, dtype=float))
    return np.exp(-decay * f.reshape(f.shape + (1,) * dx.ndim) * dx / wind_speed)
