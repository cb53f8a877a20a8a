"""The project's documentation stands on its own.

- every ``module.function`` that docs/equations.md names exists in tunnelid;
- no doc links to a file that is not in the repository;
- no doc points to what a user does not have: the steering folder outside the repository, the issue
  tracker (``issue 3``), the design notes (``DESIGN.md``).

"Docs" are docs/*.md, README.md, every README.md / SOURCES.md under sample_data, tests/data and
benchmarks, and the markdown cells of the notebooks.
"""

from __future__ import annotations

import importlib
import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LAYERS = ("errors", "conventions", "records", "io", "signal", "ident", "aero", "hydro", "hil", "pipelines",
          "tables", "plotting", "synth")
FORBIDDEN = [
    (re.compile(r"\.\./shared|/work/shared|/work/"), "a path outside the repository"),
    (re.compile(r"\bissues?\s*#?\d+", re.IGNORECASE), "an issue number"),
    (re.compile(r"\bissues show\b|\bthe issue(?:'s)?\b", re.IGNORECASE), "the issue tracker"),
    (re.compile(r"\b(?:DESIGN|STYLE)\.md\b"), "the design notes"),
    (re.compile(r"\bspec/(?:campaign-format|bridge-model)\.md\b|\bsteering repositor", re.IGNORECASE),
     "the steering repository"),
]


def _documents():
    """(name, markdown text, folder links are relative to) of every doc."""
    paths = sorted(ROOT.glob("docs/*.md")) + [ROOT / "README.md"]
    for folder in ("sample_data", "tests/data", "benchmarks"):
        paths += sorted(p for p in (ROOT / folder).rglob("*.md"))
    for path in paths:
        yield str(path.relative_to(ROOT)), path.read_text(encoding="utf-8"), path.parent
    for path in sorted(ROOT.glob("notebooks/*.ipynb")):
        cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
        text = "\n\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "markdown")
        yield str(path.relative_to(ROOT)), text, path.parent


DOCUMENTS = list(_documents())
IDS = [name for name, _, _ in DOCUMENTS]


def named_functions(markdown: str) -> list[str]:
    """Every `layer.module.name` in backticks (``aero.stability.solve_pk``)."""
    pattern = r"`((?:%s)\.[A-Za-z_][\w.]*)`" % "|".join(LAYERS)
    return sorted(set(re.findall(pattern, markdown)))


def resolve(dotted: str):
    """The object ``tunnelid.<dotted>`` names: the longest importable module, then attributes."""
    parts = dotted.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module("tunnelid." + ".".join(parts[:cut]))
        except ModuleNotFoundError:
            continue
        for name in parts[cut:]:
            obj = getattr(obj, name)
        return obj
    raise ModuleNotFoundError(dotted)


def test_equations_table_names_functions_that_exist():
    text = (ROOT / "docs" / "equations.md").read_text(encoding="utf-8")
    rows = [line for line in text.splitlines() if re.match(r"\|\s*\d+\s*\|", line)]
    assert [int(line.split("|")[1]) for line in rows] == list(range(1, 15)), "one row per Eq. 1-14"
    missing = []
    for row in rows:
        names = named_functions(row)
        if not names:
            assert "not implemented" in row, f"Eq. row without a function or 'not implemented': {row[:60]}"
        for dotted in names:
            try:
                resolve(dotted)
            except (ModuleNotFoundError, AttributeError):
                missing.append(dotted)
    assert not missing, f"docs/equations.md names what does not exist: {missing}"


@pytest.mark.parametrize("name, text, folder", DOCUMENTS, ids=IDS)
def test_links_point_to_files_in_the_repository(name, text, folder):
    broken = []
    for target in re.findall(r"\]\(([^)\s]+)\)", text):
        if re.match(r"[a-z]+:", target) or target.startswith("#"):
            continue                                   # a web address or an anchor on the page
        path = (folder / target.split("#")[0]).resolve()
        if not path.exists():
            broken.append(target)
    assert not broken, f"{name} links to missing files: {broken}"


@pytest.mark.parametrize("name, text, folder", DOCUMENTS, ids=IDS)
def test_no_reference_a_user_cannot_follow(name, text, folder):
    found = [f"{what}: {m.group(0)!r}" for pattern, what in FORBIDDEN for m in pattern.finditer(text)]
    assert not found, f"{name} refers to {found}"


@pytest.mark.parametrize("text", ["see " + "../" + "shared/spec/campaign-format.md", "as agreed in issue 3",
                                  "Issue #11 says", "DESIGN.md puts", "the steering repository's spec"])
def test_the_reference_check_catches(text):
    assert any(pattern.search(text) for pattern, _ in FORBIDDEN)


def test_named_functions_and_resolve():
    assert named_functions("`aero.stability.solve_pk` and `hydro.radiation_kernel.radiation_kernel`") == [
        "aero.stability.solve_pk", "hydro.radiation_kernel.radiation_kernel"]
    assert callable(resolve("aero.stability.solve_pk"))
    with pytest.raises(AttributeError):
        resolve("aero.stability.no_such_function")
