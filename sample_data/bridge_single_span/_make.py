"""Regenerate the sample bridge model folder (deterministic, no randomness).

    python sample_data/bridge_single_span/_make.py

A single-span deck of L = 1600 m, simply supported for every dof, with the IABSE TG3.1 Storebaelt
section per unit length (B = 31 m, m = 22740 kg/m, I = 2.47e6 kg m²/m; Diana et al. 2020, Part 1)
and sine shapes sin(j pi x / L) at 41 evenly spaced deck nodes (heave and sway in m, torsion in
rad per unit modal coordinate, max 1), so that each generalised mass is (m or I) L / 2. Five modes:
sway 1 (0.05 Hz), heave 1 (0.10 Hz), heave 2 (0.13 Hz), torsion 1 (0.278 Hz), torsion 2 (0.36 Hz),
damping ratio 0.003. The symmetric pair heave 1 / torsion 1 is the benchmark section on a sine:
its multimode flutter speed equals the sectional one (77.48 m/s, docs/bridge.md).

Derivatives (``ads.csv``): Theodorsen's flat plate (H1-H4, A1-A4) at V* = 1, 1.5, ..., 40 and the
quasi-steady drag terms of C_D = 0.05 (P1 = -2 C_D / K, the others zero), the 18 of Scanlan.
Static coefficients: the plate's (C_L' = 2 pi, C_M' = pi/2) with C_D = 0.05.
"""

from pathlib import Path

import numpy as np
import pandas as pd

from tunnelid.aero.derivative_models import QuasiSteadyDerivatives
from tunnelid.aero.notation import DERIVATIVES
from tunnelid.aero.theory import flat_plate_flutter_derivatives

HERE = Path(__file__).resolve().parent
SPAN_M = 1600.0
NODES = 41
MASS, INERTIA = 22740.0, 2.47e6
MODES = (  # mode, dof, half-waves, frequency
    (1, "sway", 1, 0.05), (2, "heave", 1, 0.100), (3, "heave", 2, 0.130),
    (4, "torsion", 1, 0.278), (5, "torsion", 2, 0.360))
DRAG = 0.05

BRIDGE_TOML = '''title = "Sample single-span bridge: IABSE Storebaelt section on sine modes (synthetic)"

[deck]
chord_m = 31.0
depth_m = 4.0
derivatives = "ads.csv"
CD = 0.05
CL = 0.0
CM = 0.0
dCD_dalpha = 0.0
dCL_dalpha = 6.283185307179586
dCM_dalpha = 1.5707963267948966

[air]
density_kg_m3 = 1.22

[wind]
turbulence_intensity_u = 0.10
turbulence_intensity_w = 0.05
length_scale_u_m = 200.0
length_scale_w_m = 20.0
spectrum = "von_karman"
coherence_decay_u = 10.0
coherence_decay_w = 6.5
admittance = "sears"
'''


def derivative_table() -> pd.DataFrame:
    vstar = np.arange(1.0, 40.01, 0.5)
    plate = flat_plate_flutter_derivatives(vstar)
    drag = QuasiSteadyDerivatives(lift_slope=0.0, moment_slope=0.0, drag=DRAG).values(vstar)
    rows = []
    for i, name in enumerate(DERIVATIVES):
        values = plate[name] if name in plate else (drag[:, i] if name[0] == "P" else np.zeros_like(vstar))
        rows += [(v, name, float(x)) for v, x in zip(vstar, values)]
    return pd.DataFrame(rows, columns=["reduced_velocity", "derivative", "value"])


def main() -> None:
    x = np.linspace(0.0, SPAN_M, NODES)
    modes, shapes = [], []
    for mode, dof, waves, frequency in MODES:
        phi = np.sin(waves * np.pi * x / SPAN_M)
        phi[[0, -1]] = 0.0
        mass = (INERTIA if dof == "torsion" else MASS) * SPAN_M / 2
        modes.append((mode, frequency, 0.003, mass))
        for node, (xi, p) in enumerate(zip(x, phi), start=1):
            shapes.append((mode, node, xi, p if dof == "heave" else 0.0, p if dof == "sway" else 0.0,
                           p if dof == "torsion" else 0.0))
    pd.DataFrame(modes, columns=["mode", "frequency_hz", "damping_ratio", "generalized_mass"]).to_csv(
        HERE / "modes.csv", index=False)
    pd.DataFrame(shapes, columns=["mode", "node", "x_m", "heave", "sway", "torsion"]).to_csv(
        HERE / "shapes.csv", index=False, float_format="%.10g")
    derivative_table().to_csv(HERE / "ads.csv", index=False, float_format="%.10g")
    (HERE / "bridge.toml").write_text(BRIDGE_TOML)


if __name__ == "__main__":
    main()
