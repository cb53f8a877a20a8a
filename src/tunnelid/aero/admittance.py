"""Aerodynamic admittance of a section (seed Eq. 5): normalisation, quasi-steady limits, |chi/chi_qs|^2.

In tunnel axes (spec "Admittance"; u downwind, w up, lift up, moment nose up):

    D = q B (chi_Du u/U + chi_Dw w/U)
    L = q B (chi_Lu u/U + chi_Lw w/U)                                   # seed Eq. 5
    M = q B^2 (chi_Mu u/U + chi_Mw w/U)

q = rho U^2 / 2. A load-per-velocity transfer H_Fc [N/m per m/s] (or [N m/m per m/s]) therefore
gives chi_Fc = H_Fc U / (q B) (drag, lift) and H_Mc U / (q B^2) (moment). At large V* the
admittances tend to their quasi-steady values (Davenport 1962; Simiu & Scanlan 1996 §11.4):
chi_Du = 2 C_D, chi_Dw = C_D' - C_L, chi_Lu = 2 C_L, chi_Lw = C_L' + C_D, chi_Mu = 2 C_M,
chi_Mw = C_M' (' = d/d theta per rad). |chi / chi_qs|^2 is the Sears-like normalised admittance.

Arrays are ordered (load, component) with loads ``LOADS`` and components ``COMPONENTS``.

References
----------
.. [1] Davenport A.G. (1962) The response of slender, line-like structures to a gusty wind.
   Proc. ICE 23(3), 389-408, doi:10.1680/iicep.1962.10876.
.. [2] Simiu E., Scanlan R.H. (1996) Wind Effects on Structures, 3rd ed., Wiley.
.. [3] Fritsch F.N., Carlson R.E. (1980) Monotone piecewise cubic interpolation. SIAM J. Numer.
   Anal. 17(2), 238-246, doi:10.1137/0717021 (the cubic Hermite form used here, without the
   monotonicity limiter).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tunnelid.aero.gust_theory import half_chord_reduced_frequency, sears
from tunnelid.aero.static import (  # re-exported: the static coefficients at an angle live there
    ANGLE_RANGE_TOLERANCE,
    QuasiSteadyCoefficients,
    interpolate_quasi_steady,
)
from tunnelid.conventions import GUST_COMPONENTS, SPAN_LOADS
from tunnelid.signal.spectral import single_input_response, spectral_matrix_from_phasors

__all__ = ["LOADS", "COMPONENTS", "QuasiSteadyCoefficients", "ANGLE_RANGE_TOLERANCE", "AdmittanceEstimate",
           "fit_admittance_cross_spectral", "flat_plate_quasi_steady", "flat_plate_admittance",
           "normalized_admittance", "gust_scales", "admittance_estimate", "interpolate_quasi_steady",
           "scale_gust_signals", "frozen_turbulence_delay", "DeckAxisRecord", "align_to_deck_axis",
           "deck_axis_transfer", "deck_axis_inputs", "equal_normalized_admittance"]

#: The loads in the order of the admittance arrays and tables: alphabetical (drag, lift, moment).
LOADS = tuple(sorted(SPAN_LOADS))
COMPONENTS = GUST_COMPONENTS


def flat_plate_quasi_steady(*, mean_angle: float, drag: float = 0.02, drag_slope: float = 0.1) -> QuasiSteadyCoefficients:
    """Thin-aerofoil flat plate about mid-chord: C_L = 2 pi theta, C_M = (pi/2) theta.

    ``mean_angle`` [rad]; the plate's drag and its slope are not given by potential theory and
    are parameters (friction drag of a thin plate).

    Parameters
    ----------
    mean_angle : float
        Mean angle of attack theta of the plate. [rad]
    drag : float, optional
        Drag coefficient C_D of the plate (friction drag). [-]
    drag_slope : float, optional
        Slope dC_D/dtheta at the mean angle. [1/rad]

    Returns
    -------
    QuasiSteadyCoefficients
        C_D, C_L = 2 pi theta, C_M = (pi/2) theta and their slopes (2 pi and pi/2 per rad).
    """
    return QuasiSteadyCoefficients(drag=drag, lift=2 * math.pi * mean_angle, moment=0.5 * math.pi * mean_angle,
                                   drag_slope=drag_slope, lift_slope=2 * math.pi, moment_slope=0.5 * math.pi)


def flat_plate_admittance(*, frequency, wind_speed: float, chord: float,
                          quasi_steady: QuasiSteadyCoefficients) -> np.ndarray:
    """chi = chi_qs S(k) for all six admittances, S the Sears function at mid-chord [-].

    The Sears function is exact for chi_Lw and chi_Mw of a flat plate (the gust lift acts at the
    quarter chord); applying it to the u and drag terms is the usual strip assumption of one
    normalised admittance for every component. Returns shape (nf, 3, 2).

    Parameters
    ----------
    frequency : array_like, shape (nf,)
        Frequencies f. [Hz]
    wind_speed : float
        Mean wind speed U. [m/s]
    chord : float
        Deck width (chord) B. [m]
    quasi_steady : QuasiSteadyCoefficients
        Static coefficients and slopes that give chi_qs.

    Returns
    -------
    complex ndarray, shape (nf, 3, 2)
        chi(f), rows drag, lift, moment, columns u, w. [-]
    """
    k = half_chord_reduced_frequency(frequency=np.atleast_1d(frequency), wind_speed=wind_speed, chord=chord)
    return sears(k)[:, None, None] * quasi_steady.admittance()[None, :, :]


def normalized_admittance(chi: np.ndarray, chi_qs: np.ndarray) -> np.ndarray:
    """|chi / chi_qs|^2 (NaN where the quasi-steady value is zero).

    Parameters
    ----------
    chi : array_like of complex
        Admittances, e.g. shape (nf, 3, 2). [-]
    chi_qs : array_like
        Quasi-steady admittances, broadcastable to ``chi``. [-]

    Returns
    -------
    ndarray of float
        |chi / chi_qs|^2 of the shape of ``chi``; NaN where ``chi_qs`` is zero. [-]
    """
    chi_qs = np.broadcast_to(chi_qs, np.shape(chi))
    ratio = np.divide(chi, chi_qs, out=np.full(np.shape(chi), np.nan, complex), where=chi_qs != 0)
    return np.abs(ratio) ** 2


@dataclass(frozen=True)
class AdmittanceEstimate:
    """The six admittances of one run (or tone group) at one or more frequencies.

    Attributes
    ----------
    frequency : ndarray (nf,)
        [Hz]
    reduced_velocity : ndarray (nf,)
        V* = U / (f B). [-]
    chi : ndarray complex (nf, 3, 2)
        Admittances (load x component), phase referred to the deck axis.
    relative_error : ndarray (nf, 3, 2)
        Normalised random error of |chi| (= standard deviation of its phase [rad]).
    coherence : ndarray (nf, 3, 2)
        Partial coherence of each load with each component (the other removed).
    multiple_coherence : ndarray (nf, 3)
    quasi_steady : ndarray (3, 2)
        chi_qs.
    normalized : ndarray (nf, 3, 2)
        |chi / chi_qs|^2.
    """

    frequency: np.ndarray
    reduced_velocity: np.ndarray
    chi: np.ndarray
    relative_error: np.ndarray
    coherence: np.ndarray
    multiple_coherence: np.ndarray
    quasi_steady: np.ndarray
    normalized: np.ndarray


def fit_admittance_cross_spectral(*, frequency, transfer, relative_error, coherence, multiple_coherence,
                                  wind_speed: float, chord: float, air_density: float,
                                  quasi_steady: QuasiSteadyCoefficients) -> AdmittanceEstimate:
    """Admittances of seed Eq. 5 from load-per-velocity transfers at the deck axis.

    Parameters
    ----------
    frequency : array_like (nf,)
        [Hz], > 0
    transfer : array_like complex (nf, 3, 2)
        H of drag, lift [N/m per m/s] and moment [N m/m per m/s] to u and w.
    relative_error, coherence : array_like (nf, 3, 2)
    multiple_coherence : array_like (nf, 3)
    wind_speed : float
        Mean wind speed U. [m/s]
    chord : float
        B. [m]
    air_density : float
        [kg/m^3]
    quasi_steady : QuasiSteadyCoefficients

    Returns
    -------
    AdmittanceEstimate
    """
    velocity_scale, load_scale = gust_scales(wind_speed=wind_speed, chord=chord, air_density=air_density)
    chi = np.asarray(transfer, dtype=complex) * velocity_scale / load_scale[None, :, None]   # seed Eq. 5
    return admittance_estimate(frequency=frequency, chi=chi, relative_error=relative_error, coherence=coherence,
                               multiple_coherence=multiple_coherence, wind_speed=wind_speed, chord=chord,
                               quasi_steady=quasi_steady)


def gust_scales(*, wind_speed: float, chord: float, air_density: float) -> tuple[float, np.ndarray]:
    """The scales of seed Eq. 5: U for u and w, (q B, q B, q B^2) for drag, lift, moment.

    Dividing the velocities by the first and the loads by the second makes the transfer of a
    scaled load to a scaled velocity the admittance chi itself.

    Parameters
    ----------
    wind_speed : float
        Mean wind speed U. [m/s], > 0
    chord : float
        Deck width (chord) B. [m], > 0
    air_density : float
        Air density rho. [kg/m^3], > 0

    Returns
    -------
    velocity_scale : float
        U, the scale of u and w. [m/s]
    load_scales : ndarray, shape (3,)
        (q B, q B, q B^2) with q = rho U^2 / 2, the scales of drag, lift [N/m] and moment [N m/m].
    """
    if not (wind_speed > 0 and chord > 0 and air_density > 0):
        raise ValueError("wind speed, chord and air density must be positive")
    q = 0.5 * air_density * wind_speed**2
    return float(wind_speed), q * np.array([chord, chord, chord**2])


def admittance_estimate(*, frequency, chi, relative_error, coherence, multiple_coherence, wind_speed: float,
                        chord: float, quasi_steady: QuasiSteadyCoefficients) -> AdmittanceEstimate:
    """An :class:`AdmittanceEstimate` from admittances already scaled as in seed Eq. 5.

    Parameters
    ----------
    frequency : array_like, shape (nf,)
        Frequencies f. [Hz], > 0
    chi : array_like of complex, shape (nf, 3, 2)
        Admittances scaled as in seed Eq. 5 (load x component). [-]
    relative_error : array_like, shape (nf, 3, 2)
        Normalised random error of |chi|. [-]
    coherence : array_like, shape (nf, 3, 2)
        Partial coherence of each load with each gust component, the other component removed
        (the ordinary coherence with the quasi-steady load for one normalised admittance). [-]
    multiple_coherence : array_like, shape (nf, 3)
        Multiple coherence of each load with both gust components. [-]
    wind_speed : float
        Mean wind speed U. [m/s]
    chord : float
        Deck width (chord) B. [m]
    quasi_steady : QuasiSteadyCoefficients
        Static coefficients and slopes that give chi_qs.

    Returns
    -------
    AdmittanceEstimate
        The admittances with V* = U / (f B), chi_qs and |chi / chi_qs|^2.
    """
    frequency = np.asarray(frequency, dtype=float)
    if np.any(~(frequency > 0)):
        raise ValueError("admittance frequencies must be positive")
    chi = np.asarray(chi, dtype=complex)
    chi_qs = quasi_steady.admittance()
    return AdmittanceEstimate(frequency=frequency, reduced_velocity=wind_speed / (frequency * chord), chi=chi,
                              relative_error=np.asarray(relative_error, dtype=float),
                              coherence=np.asarray(coherence, dtype=float),
                              multiple_coherence=np.asarray(multiple_coherence, dtype=float),
                              quasi_steady=chi_qs, normalized=normalized_admittance(chi, chi_qs))


def scale_gust_signals(*, u, w, loads, wind_speed: float, chord: float, air_density: float):
    """The signals of a gust run scaled as in seed Eq. 5: u/U, w/U, D/(qB), L/(qB), M/(qB^2).

    The transfer of a scaled load to a scaled velocity is then the admittance chi itself.
    Noise levels (standard deviations in the signals' units) scale the same way.

    Parameters
    ----------
    u, w : array_like or float
        Along-wind and vertical turbulence at the probe. [m/s]
    loads : sequence of 3 array_like or float
        Drag, lift [N/m] and moment [N m/m] per unit span, in the order of :data:`LOADS`.
    wind_speed : float
        Mean wind speed U. [m/s], > 0
    chord : float
        Deck width (chord) B. [m], > 0
    air_density : float
        Air density rho. [kg/m^3], > 0

    Returns
    -------
    probes : list of 2
        u/U and w/U. [-]
    scaled_loads : list of 3
        D/(qB), L/(qB), M/(qB^2). [-]
    """
    velocity_scale, load_scale = gust_scales(wind_speed=wind_speed, chord=chord, air_density=air_density)
    return [u / velocity_scale, w / velocity_scale], [x / load_scale[i] for i, x in enumerate(loads)]


def frozen_turbulence_delay(*, probe_upstream: float, wind_speed: float) -> float:
    """Time the gust takes from the probe to the deck axis, x_p / U (Taylor's frozen turbulence).

    Taylor G.I. (1938) The spectrum of turbulence. Proc. R. Soc. Lond. A 164, 476-490,
    doi:10.1098/rspa.1938.0032: the eddies are carried at the mean speed without changing, so
    the deck axis sees at time t what the probe saw at t - x_p / U.

    Parameters
    ----------
    probe_upstream : float
        Distance x_p of the probe upstream of the deck axis (negative: downstream). [m]
    wind_speed : float
        Mean wind speed U. [m/s], > 0

    Returns
    -------
    float
        The delay x_p / U. [s]
    """
    return probe_upstream / wind_speed


@dataclass(frozen=True)
class DeckAxisRecord:
    """A gust record with its probe signals moved to the deck axis by whole samples.

    Attributes
    ----------
    time : ndarray
        Time of the aligned samples (the loads' time). [s]
    probes : list of ndarray
        The probe signals, delayed by ``shift`` samples.
    loads : list of ndarray
        The load signals, trimmed to the same length.
    shift : int
        Whole samples of the delay removed by shifting. [-]
    residual_delay : float
        The fraction of a sample still to remove as a phase (:func:`deck_axis_transfer`,
        :func:`deck_axis_inputs`): delay - shift / sample_rate. [s]
    """

    time: np.ndarray
    probes: list
    loads: list
    shift: int
    residual_delay: float


def align_to_deck_axis(*, time, probes, loads, delay: float, sample_rate: float) -> DeckAxisRecord:
    """Move the probe signals to the deck axis: u_deck(t) = u_probe(t - delay).

    Whole samples are removed by pairing load sample j with probe sample j - shift,
    shift = round(delay * sample_rate); the rest of the delay is returned as ``residual_delay``.

    Parameters
    ----------
    time : ndarray (n,)
        Sample times. [s]
    probes : sequence of ndarray (n,)
        Probe signals (u, w, scaled or not).
    loads : sequence of ndarray (n,)
        Load signals.
    delay : float
        Probe-to-deck delay, :func:`frozen_turbulence_delay`. [s]
    sample_rate : float
        Sampling rate. [Hz]

    Returns
    -------
    DeckAxisRecord

    Raises
    ------
    ValueError
        The delay is half the record or longer.
    """
    shift = int(round(delay * sample_rate))
    n = len(time)
    if abs(shift) >= n // 2:
        raise ValueError(f"the probe delay {delay:.3g} s is longer than half the record")
    if shift >= 0:
        probes = [p[:n - shift] for p in probes]
        loads = [x[shift:] for x in loads]
        time = time[shift:]
    else:
        probes = [p[-shift:] for p in probes]
        loads = [x[:n + shift] for x in loads]
        time = time[:n + shift]
    return DeckAxisRecord(time=time, probes=probes, loads=loads, shift=shift,
                          residual_delay=delay - shift / sample_rate)


def deck_axis_transfer(transfer, frequency, residual_delay: float):
    """Transfers from probe-referred inputs to the loads, referred to the deck axis.

    With the input at the deck axis lagging the probe by tau, X_deck = X_probe exp(-i omega tau),
    so a transfer to the probe input becomes H_deck = H_probe exp(i omega tau).

    Parameters
    ----------
    transfer : array_like of complex, shape (nf, 3, 2)
        Load-per-input transfers (e.g. the admittances) at the probe. [-]
    frequency : array_like, shape (nf,)
        Frequencies. [Hz]
    residual_delay : float
        Delay tau still to remove (:attr:`DeckAxisRecord.residual_delay`). [s]

    Returns
    -------
    complex ndarray, shape (nf, 3, 2)
        The transfers referred to the deck axis.
    """
    rotation = np.exp(2j * np.pi * np.asarray(frequency) * residual_delay)[:, None, None]
    return transfer * rotation


def deck_axis_inputs(phasors, frequency: float, residual_delay: float):
    """Probe phasors moved to the deck axis: X_deck = X_probe exp(-i omega tau).

    Parameters
    ----------
    phasors : array_like of complex
        Phasors of the probe signals at one frequency (e.g. blocks x (u, w)).
    frequency : float
        The tone frequency. [Hz]
    residual_delay : float
        Delay tau still to remove (:attr:`DeckAxisRecord.residual_delay`). [s]

    Returns
    -------
    complex ndarray
        The phasors at the deck axis, same shape.
    """
    return phasors * np.exp(-2j * np.pi * frequency * residual_delay)


def equal_normalized_admittance(*, phasors, frequency: float, wind_speed: float, chord: float,
                                quasi_steady: QuasiSteadyCoefficients):
    """Admittances of one tone run under Davenport's assumption of one normalised admittance per load.

    chi_Fu / chi_Fu,qs = chi_Fw / chi_Fw,qs = c_F (Davenport 1962, [1]): the load is
    y_F = c_F (chi_Fu,qs u + chi_Fw,qs w), a single-input transfer from the quasi-steady load z_F,
    estimated from the block phasors (:func:`tunnelid.signal.spectral.single_input_response`);
    then chi_Fc = c_F chi_Fc,qs. Used when u and w are collinear across the blocks and cannot be
    separated. A load whose chi_qs is zero for both components stays NaN.

    Parameters
    ----------
    phasors : array_like of complex, shape (blocks, 5)
        Block phasors of u/U, w/U (at the deck axis), D/(qB), L/(qB), M/(qB^2).
    frequency : float
        The tone frequency. [Hz]
    wind_speed : float
        Mean wind speed U. [m/s]
    chord : float
        Deck width B. [m]
    quasi_steady : QuasiSteadyCoefficients
        Static coefficients and slopes that give chi_qs.

    Returns
    -------
    estimate : AdmittanceEstimate
        The six admittances at ``frequency``; the coherence is the ordinary coherence of each load
        with its quasi-steady load.
    averages : float
        Number of averages (blocks) of the spectral estimate. [-]
    """
    phasors = np.asarray(phasors)
    chi_qs = quasi_steady.admittance()
    z = phasors[:, :2] @ chi_qs.T                            # (blocks, 3) quasi-steady load per block
    spectra = spectral_matrix_from_phasors(np.hstack([z, phasors[:, 2:]]), frequency=frequency)
    chi = np.full((1, 3, 2), np.nan, complex)
    error = np.full((1, 3, 2), np.nan)
    coherence = np.full((1, 3, 2), np.nan)
    multiple = np.full((1, 3), np.nan)
    for i in range(3):
        if not np.any(chi_qs[i] != 0):
            continue
        r = single_input_response(spectra, input=i, outputs=(3 + i,))
        chi[0, i] = r.transfer[0, 0] * chi_qs[i]
        error[0, i] = r.relative_error[0, 0]
        coherence[0, i] = r.coherence[0, 0]
        multiple[0, i] = r.coherence[0, 0]
    estimate = admittance_estimate(frequency=[frequency], chi=chi, relative_error=error, coherence=coherence,
                                   multiple_coherence=multiple, wind_speed=wind_speed, chord=chord,
                                   quasi_steady=quasi_steady)
    return estimate, float(spectra.averages)

