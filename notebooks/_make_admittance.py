"""Generate notebooks/admittance.ipynb (run: python notebooks/_make_admittance.py)."""

from pathlib import Path

import nbformat as nbf

cells = [
    nbf.v4.new_markdown_cell(
        "# Aerodynamic admittance from active-turbulence tests\n\n"
        "The six admittances of seed Eq. 5 (chi_Du ... chi_Mw) of the sample campaign "
        "`sample_data/gust_flat_plate` — a flat plate in tunnelid's virtual tunnel, tone runs at three "
        "vane frequencies (two vane modes each) and one broadband run — compared with the Sears function. "
        "The same table comes from the command line:\n\n"
        "    tunnelid fit admittance sample_data/gust_flat_plate -o results/ --resolution 0.5"),
    nbf.v4.new_code_cell(
        "from pathlib import Path\n"
        "import numpy as np\n"
        "import pandas as pd\n"
        "from tunnelid.io.campaign import read_campaign\n"
        "from tunnelid.pipelines import admittance\n"
        "from tunnelid.aero.gust_theory import sears, half_chord_reduced_frequency, reference_admittances\n"
        "from tunnelid.plotting.admittance import plot_admittance\n\n"
        "campaign = read_campaign(Path('..') / 'sample_data' / 'gust_flat_plate')\n"
        "print(campaign.title, '-', len(campaign.runs), 'runs; B =', campaign.model.chord_m, 'm')\n"
        "pd.DataFrame([{'run_id': r.run_id, 'frequency_hz': r.frequency_hz, **r.extra} for r in campaign.runs])"),
    nbf.v4.new_markdown_cell(
        "## Identification\n\nBroadband: Welch spectra and the two-input (u, w) solve per frequency. Tones: "
        "block phasors of the runs at one frequency solved together (the two vane modes make u and w "
        "separable). Probes are moved to the deck axis with the frozen-turbulence delay."),
    nbf.v4.new_code_cell(
        "result = admittance.run(campaign, admittance.AdmittanceOptions(resolution_hz=0.5))\n"
        "table = result.to_frame()\n"
        "table[table['method'] == 'tone_regression'].iloc[:, :9].round(4)"),
    nbf.v4.new_code_cell("fig = plot_admittance(table, theory=reference_admittances, title='Sample flat plate: |chi/chi_qs|^2 against V*')"),
    nbf.v4.new_markdown_cell("## Against the Sears function\n\nRatio of |chi/chi_qs|^2 to |S(k)|^2 and the "
                             "phase difference, where the (partial) coherence exceeds 0.8:"),
    nbf.v4.new_code_cell(
        "good = table[table['coherence'] > 0.8].copy()\n"
        "k = half_chord_reduced_frequency(frequency=good['frequency_hz'].to_numpy(), wind_speed=10.0, chord=0.45)\n"
        "qs = result.quasi_steady.admittance()\n"
        "loads, comps = ['drag', 'lift', 'moment'], ['u', 'w']\n"
        "chi_qs = np.array([qs[loads.index(l), comps.index(c)] for l, c in zip(good['load'], good['component'])])\n"
        "chi = good['chi_real'].to_numpy() + 1j * good['chi_imag'].to_numpy()\n"
        "good['ratio_to_sears'] = good['normalized_magnitude_squared'] / np.abs(sears(k)) ** 2\n"
        "good['phase_error_deg'] = np.degrees(np.angle(chi / chi_qs / sears(k)))\n"
        "good.groupby(['method', 'load', 'component'])[['ratio_to_sears', 'phase_error_deg']].agg(['min', 'max']).round(3)"),
    nbf.v4.new_markdown_cell("## Data quality"),
    nbf.v4.new_code_cell("result.quality_frame()"),
]
notebook = nbf.v4.new_notebook(cells=cells, metadata={"kernelspec": {"name": "python3", "display_name": "Python 3",
                                                                     "language": "python"}})
nbf.write(notebook, Path(__file__).resolve().parent / "admittance.ipynb")
