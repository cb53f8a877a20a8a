"""The layers of docs/architecture.md hold: no module imports a layer its row does not allow.

The allowed table is the "may import" column of docs/architecture.md, parsed here (written once,
in the document a maintainer reads). Every module under src/tunnelid is parsed with ``ast``, so
imports inside functions (the lazy ones of the command line) count as much as top-level ones.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SOURCE = ROOT / "src" / "tunnelid"
ARCHITECTURE = ROOT / "docs" / "architecture.md"
PACKAGE = "tunnelid"          # the layer key of the package root (__init__.py, __main__.py)


def allowed_imports(markdown: str) -> dict[str, frozenset]:
    """Layer -> the layers it may import, from the architecture table (rows in order).

    The first cell names the layer(s) as `tunnelid.X` (``tunnelid`` alone: the package root);
    the "may import" cell lists layers separated by commas, "—" for none, "all above" for every
    layer of the rows above; a parenthesis (``(and numpy/scipy)``) is a comment.
    """
    table: dict[str, frozenset] = {}
    for line in markdown.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 3 or not cells[0].startswith("`tunnelid"):
            continue
        layers = [PACKAGE if name == PACKAGE else name[len(PACKAGE) + 1:]
                  for name in re.findall(r"`(tunnelid[\w.]*)`", cells[0])]
        allowed: set[str] = set()
        for token in re.sub(r"\(.*?\)", "", cells[2]).replace("`", "").split(","):
            token = token.strip()
            if token.startswith(PACKAGE + "."):
                token = token[len(PACKAGE) + 1:]
            if token in ("", "—", "-"):
                continue
            if token == "all above":
                allowed |= set(table)
            else:
                allowed.add(token)
        for layer in layers:
            table[layer] = frozenset(allowed)
    return table


def layer_of(module: str, layers) -> str | None:
    """The layer of a dotted module name (``tunnelid.aero.stability`` -> ``aero``)."""
    parts = module.split(".")
    if parts[0] != PACKAGE:
        return None
    if len(parts) == 1 or parts[1] == "__main__":
        return PACKAGE
    return parts[1] if parts[1] in layers else f"<unknown: {parts[1]}>"


def imported_modules(source: str, module: str, *, is_package: bool = False):
    """Every tunnelid module ``source`` imports, as (dotted name, line), function bodies included."""
    package = module if is_package else module.rpartition(".")[0]
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target == PACKAGE:           # from tunnelid import errors -> tunnelid.errors
                for alias in node.names:
                    yield f"{PACKAGE}.{alias.name}", node.lineno
            else:
                yield target, node.lineno


def violations(source: str, module: str, table, *, is_package: bool = False) -> list[str]:
    """The imports of ``module`` (its source text) that go against ``table``."""
    own = layer_of(module, table)
    found = []
    for target, line in imported_modules(source, module, is_package=is_package):
        other = layer_of(target, table)
        if other is None or other == own:
            continue
        if own not in table:
            found.append(f"{module}: layer '{own}' has no row in docs/architecture.md")
        elif other not in table or other not in table[own]:
            found.append(f"{module}:{line} imports {target} ({other}), not allowed for {own} "
                         f"(may import: {', '.join(sorted(table[own])) or 'nothing'})")
    return found


def _modules():
    for path in sorted(SOURCE.rglob("*.py")):
        parts = path.relative_to(SOURCE.parent).with_suffix("").parts
        is_package = parts[-1] == "__init__"
        yield ".".join(parts[:-1] if is_package else parts), path, is_package


TABLE = allowed_imports(ARCHITECTURE.read_text(encoding="utf-8"))


def test_the_table_names_every_layer():
    layers = {"errors", "conventions", "_version", "records", "io", "signal", "ident", "aero", "hydro",
              "hil", "pipelines", "tables", "plotting", "cli", "synth", PACKAGE}
    assert layers <= set(TABLE), sorted(layers - set(TABLE))
    assert TABLE["errors"] == frozenset()
    assert {"records", "io", "aero", "hil"} <= TABLE["pipelines"]
    assert "aero" not in TABLE["io"] and "aero" not in TABLE["plotting"]


def test_every_subpackage_has_a_row():
    present = {p.name for p in SOURCE.iterdir() if (p / "__init__.py").exists()}
    present |= {p.stem for p in SOURCE.glob("*.py") if p.stem not in ("__init__", "__main__")}
    assert present <= set(TABLE), f"no row in docs/architecture.md for {sorted(present - set(TABLE))}"


def test_no_import_goes_against_the_layers():
    found = []
    for module, path, is_package in _modules():
        found += violations(path.read_text(encoding="utf-8"), module, TABLE, is_package=is_package)
    assert not found, "\n".join(found)


# ------------------------------------------------------------------ the test of the test
@pytest.mark.parametrize("module, source", [
    ("tunnelid.io.fake", "from tunnelid.aero.stability import DOFS\n"),
    ("tunnelid.io.fake", "def read():\n    from tunnelid.aero import notation\n    return notation\n"),
    ("tunnelid.plotting.fake", "import tunnelid.aero.theory\n"),
    ("tunnelid.records.fake", "import tunnelid\n"),
    ("tunnelid.records.fake", "from tunnelid import pipelines\n"),
    ("tunnelid.signal.fake", "from ..hydro import waves\n"),
    ("tunnelid.cli.cmd_fake", "def handle(args):\n    from tunnelid.hil.metrics import HilTolerances\n"),
    ("tunnelid.newlayer.fake", "from tunnelid.errors import DataError\n"),
])
def test_an_upward_import_is_caught(module, source):
    assert violations(source, module, TABLE)


@pytest.mark.parametrize("module, source", [
    ("tunnelid.io.fake", "from tunnelid.records.campaign import Campaign\nfrom tunnelid.errors import DataError\n"),
    ("tunnelid.aero.fake", "from .theory import theodorsen\nfrom tunnelid.signal import spectral\n"),
    ("tunnelid.pipelines.fake", "def run():\n    from tunnelid.hydro.radiation import fit_radiation_frequency_domain\n"),
    ("tunnelid.cli.cmd_fake", "import numpy as np\nfrom tunnelid.pipelines import flutter\n"),
])
def test_an_allowed_import_passes(module, source):
    assert violations(source, module, TABLE) == []


def test_the_table_parser():
    markdown = ("| subpackage | what | may import |\n|---|---|---|\n"
                "| `tunnelid.errors` | e | — |\n"
                "| `tunnelid.signal`, `tunnelid.ident` | s | errors (and numpy/scipy) |\n"
                "| `tunnelid.pipelines` | p | all above |\n")
    table = allowed_imports(markdown)
    assert table == {"errors": frozenset(), "signal": frozenset({"errors"}), "ident": frozenset({"errors"}),
                     "pipelines": frozenset({"errors", "signal", "ident"})}
