"""Execute every report notebook in place, so that the repository shows their outputs.

Run from the repository root after changing a notebook or a number it shows:
``python notebooks/_execute.py`` (the test suite executes them again from a clean kernel).
"""

from pathlib import Path

import nbclient
import nbformat

for path in sorted(Path(__file__).resolve().parent.glob("*.ipynb")):
    notebook = nbformat.read(path, as_version=4)
    nbclient.NotebookClient(notebook, timeout=900, kernel_name="python3",
                            resources={"metadata": {"path": str(path.parent)}}).execute()
    for cell in notebook.cells:
        cell.get("metadata", {}).pop("execution", None)
    nbformat.write(notebook, path)
    print(f"executed {path.name}")
