"""Measuring the delay between two channels that recorded the same signal (a calibration run).

The delay d of ``delayed`` behind ``reference`` (delayed(t) = reference(t - d)) is found in two
steps: the whole-sample lag that maximises the cross-correlation, then the fraction from the slope
of the cross-spectrum's phase, phi(f) = -2 pi f d_frac, fitted by weighted least squares over the
frequencies that carry the signal (weights |G_xy|; Bendat & Piersol, Random Data, 4th ed. 2010,
§9.2.4 on time-delay estimation from the phase of the cross-spectrum).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal as sps

__all__ = ["DelayEstimate", "estimate_delay"]


@dataclass(frozen=True)
class DelayEstimate:
    """The measured delay of one channel behind another.

    Attributes
    ----------
    delay_s : float
        d: the second channel lags the first by d (positive) seconds. [s]
    coherence : float
        Mean magnitude-squared coherence over the frequencies used. [-]
    """

    delay_s: float
    coherence: float


def estimate_delay(reference, delayed, sample_rate: float, *, power_fraction: float = 0.99) -> DelayEstimate:
    """The delay of ``delayed`` behind ``reference``, to a small fraction of a sample.

    Parameters
    ----------
    reference, delayed : array_like
        The same signal recorded on two channels, uniformly sampled, same length.
    sample_rate : float
        Sampling rate. [Hz]
    power_fraction : float
        The frequencies holding this fraction of the reference's power are used for the phase fit.

    Returns
    -------
    DelayEstimate
        The delay d (delayed(t) = reference(t - d)) [s] and the mean coherence [-].
    """
    x = np.asarray(reference, dtype=float) - np.mean(reference)
    y = np.asarray(delayed, dtype=float) - np.mean(delayed)
    if x.shape != y.shape or x.ndim != 1 or len(x) < 16:
        raise ValueError("reference and delayed must be 1-D records of the same length (>= 16 samples)")
    correlation = sps.correlate(y, x, mode="full", method="fft")
    lag = int(np.argmax(correlation)) - (len(x) - 1)
    shifted = np.roll(y, -lag)
    keep = slice(max(0, -lag), len(x) - max(0, lag))
    segment = min(len(x[keep]), 1024)
    frequency, cross = sps.csd(x[keep], shifted[keep], fs=sample_rate, nperseg=segment)
    _, coherence = sps.coherence(x[keep], shifted[keep], fs=sample_rate, nperseg=segment)
    _, power = sps.welch(x[keep], fs=sample_rate, nperseg=segment)
    order = np.argsort(power)[::-1]
    cumulative = np.cumsum(power[order]) / np.sum(power)
    used = np.sort(order[: int(np.searchsorted(cumulative, power_fraction)) + 1])
    used = used[frequency[used] > 0]
    weights = np.abs(cross[used])
    phase = np.angle(cross[used])
    # phase of conj(X) Y is -2 pi f d: weighted least squares through the origin
    slope = np.sum(weights * frequency[used] * phase) / np.sum(weights * frequency[used] ** 2)
    fraction = -slope / (2 * np.pi)
    return DelayEstimate(delay_s=lag / sample_rate + fraction, coherence=float(np.mean(coherence[used])))
