"""Time-domain buffeting with the rational self-excited loads against the frequency-domain solution."""

import numpy as np
import pytest

from tunnelid.aero.buffeting import AdmittanceModel, buffeting_response
from tunnelid.aero.derivative_models import TheodorsenDerivatives
from tunnelid.aero.multimode import ModalDeck, trapezoid_weights
from tunnelid.aero.static import QuasiSteadyCoefficients
from tunnelid.aero.time_domain import fit_self_excited, time_domain_buffeting
from tunnelid.aero.turbulence import Turbulence
from tunnelid.aero.wind_field import simulate_wind_field

PLATE = QuasiSteadyCoefficients(drag=0.0, lift=0.0, moment=0.0, drag_slope=0.0, lift_slope=2 * np.pi,
                                moment_slope=np.pi / 2)


def span_deck():
    """Heave and torsion on sin(pi x/L) over 600 m, 13 nodes: the IABSE section on a sine."""
    x = np.linspace(0.0, 600.0, 13)
    shapes = np.zeros((2, x.size, 3))
    shapes[0, :, 0] = np.sin(np.pi * x / 600.0)
    shapes[1, :, 1] = np.sin(np.pi * x / 600.0)
    return ModalDeck(names=("h1", "t1"), frequency_hz=[0.1, 0.278], damping_ratio=[0.003, 0.003],
                     generalized_mass=[22740.0 * 300.0, 2.47e6 * 300.0], x_m=x, shapes=shapes,
                     weights_m=trapezoid_weights(x), chord_m=31.0, air_density_kg_m3=1.22)


def test_rational_fit_reproduces_the_self_excited_loads():
    deck = span_deck()
    omega = 2 * np.pi * np.geomspace(1e-3, 2.0, 200)
    fit = fit_self_excited(deck, TheodorsenDerivatives(), wind_speed=45.0, omega=omega)
    assert fit.relative_error < 0.01                 # measured 7e-4 on the section
    assert fit.mass_inf[0, 0] == pytest.approx(-1.22 * np.pi * 31.0**2 / 4 * 300.0, rel=0.02)   # apparent mass


def test_time_domain_rms_and_spectra_match_the_frequency_domain():
    """Spanwise coherence (Davenport), u and w, Sears admittance, 45 m/s, 1 h at 4 Hz: the RMS of
    heave and torsion at mid-span within 5 %, the RMS in two bands (off and at the torsional
resonance) within 10 % (one realisation: the spanwise mixture makes each line's amplitude random)."""
    deck = span_deck()
    turbulence = Turbulence(intensity_u=0.1, intensity_w=0.05, length_scale_u_m=200.0, length_scale_w_m=20.0)
    admittance = AdmittanceModel("sears", QuasiSteadyCoefficients(drag=0.05, lift=0.0, moment=0.0, drag_slope=0.0,
                                                                  lift_slope=2 * np.pi, moment_slope=np.pi / 2))
    U = 45.0
    field = simulate_wind_field(deck.x_m, turbulence, wind_speed=U, duration_s=3600.0, sample_rate_hz=4.0, seed=5)
    r = time_domain_buffeting(deck, TheodorsenDerivatives(), admittance, field)
    keep = r.time_s > 300.0
    mid = 6
    fd = buffeting_response(deck, TheodorsenDerivatives(), admittance, turbulence, wind_speeds=[U],
                            frequency=field.frequency_hz)
    df = field.frequency_hz[1] - field.frequency_hz[0]
    for dof in (0, 1):
        td = r.nodes[mid, dof, keep].std()
        expected = np.sqrt(fd.psd[0, mid, dof].sum() * df)
        assert td == pytest.approx(expected, rel=0.05)
    # band energies from the periodogram of the steady part against the frequency-domain PSD
    series = r.nodes[mid, 1, keep]
    spectrum = np.abs(np.fft.rfft(series - series.mean())) ** 2 * 2 / (series.size * 4.0)
    f = np.fft.rfftfreq(series.size, 0.25)
    for lo, hi in ((0.05, 0.2), (0.2, 0.35)):
        band = (f >= lo) & (f < hi)
        band_fd = (field.frequency_hz >= lo) & (field.frequency_hz < hi)
        band_rms = np.sqrt(spectrum[band].sum() * (f[1] - f[0]))
        assert band_rms == pytest.approx(np.sqrt(fd.psd[0, mid, 1, band_fd].sum() * df), rel=0.10)
