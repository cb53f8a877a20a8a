"""Generate notebooks/flutter_derivatives.ipynb (run: python notebooks/_make_flutter_derivatives.py)."""

from pathlib import Path

import nbformat as nbf

cells = [
    nbf.v4.new_markdown_cell(
        "# Flutter derivatives from forced-motion tests\n\n"
        "This report identifies Scanlan's flutter derivatives (seed paper Eq. 4) of the bundled sample "
        "campaign `sample_data/flat_plate_forced` — a flat plate in tunnelid's virtual tunnel, heave and "
        "pitch forced-motion runs with their wind-off tare runs, recorded in a lab's units and signs — "
        "and compares them with Theodorsen's theory. The same table comes from the command line:\n\n"
        "    tunnelid fit flutter sample_data/flat_plate_forced -o results/"),
    nbf.v4.new_code_cell(
        "from pathlib import Path\n"
        "import numpy as np\n"
        "import pandas as pd\n"
        "from tunnelid.io.campaign import read_campaign\n"
        "from tunnelid.pipelines import flutter\n"
        "from tunnelid.aero.theory import flat_plate_flutter_derivatives\n"
        "from tunnelid.plotting.flutter_derivatives import plot_flutter_derivatives\n\n"
        "campaign = read_campaign(Path('..') / 'sample_data' / 'flat_plate_forced')\n"
        "print(campaign.title, '-', len(campaign.runs), 'runs; B =', campaign.model.chord_m, 'm; rho =',\n"
        "      round(campaign.air_density_kg_m3, 4), 'kg/m3')\n"
        "pd.DataFrame([r.__dict__ for r in campaign.runs]).drop(columns=['extra', 'line']).head()"),
    nbf.v4.new_markdown_cell(
        "## Identification\n\nEach forced run and its tare run are reduced to phasors on their settled "
        "windows; the tare's load-per-motion transfer is subtracted and the six derivatives of the moved "
        "dof follow (docs/flutter_derivatives.md)."),
    nbf.v4.new_code_cell(
        "result = flutter.run(campaign)\n"
        "table = result.to_frame()\n"
        "table.head(12)"),
    nbf.v4.new_code_cell("fig = plot_flutter_derivatives(table, theory=flat_plate_flutter_derivatives, title='Sample flat plate: identified vs Theodorsen')"),
    nbf.v4.new_markdown_cell("## Against Theodorsen's exact flat plate\n\nThe deviation in units of the "
                             "reported standard error: for honest errors about 95 % lie within ±2."),
    nbf.v4.new_code_cell(
        "lifting = table[table['derivative'].str[0].isin(['H', 'A'])].copy()\n"
        "theory = [float(flat_plate_flutter_derivatives(v)[d]) for v, d in zip(lifting['reduced_velocity'], lifting['derivative'])]\n"
        "lifting['theodorsen'] = theory\n"
        "lifting['z'] = (lifting['value'] - lifting['theodorsen']) / lifting['std_error']\n"
        "print('share within 2 standard errors:', np.mean(np.abs(lifting['z']) < 2).round(3))\n"
        "lifting[['run_id', 'reduced_velocity', 'derivative', 'value', 'theodorsen', 'std_error', 'z']].round(4)"),
    nbf.v4.new_markdown_cell("## Data quality\n\nWhat the reduction noticed (settled share, harmonic content, "
                             "signal-to-noise of each aerodynamic load); warnings only:"),
    nbf.v4.new_code_cell("q = result.quality_frame()\nq[q['severity'] == 'warning']"),
]
notebook = nbf.v4.new_notebook(cells=cells, metadata={"kernelspec": {"name": "python3", "display_name": "Python 3",
                                                                     "language": "python"}})
nbf.write(notebook, Path(__file__).with_name("flutter_derivatives.ipynb"))
