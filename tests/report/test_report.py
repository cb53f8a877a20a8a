"""The campaign report: content read as written, one self-contained page, checked in a real browser."""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import struct
import subprocess
from pathlib import Path

import pandas as pd
import pytest

from tunnelid.cli.main import main
from tunnelid.report import collect_output_folder, render_report
from tunnelid.report.html import explain_check


@pytest.fixture(scope="module")
def flutter_output(tmp_path_factory, small_forced_campaign) -> Path:
    out = tmp_path_factory.mktemp("report") / "flutter out"
    assert main(["fit", "flutter", str(small_forced_campaign), "-o", str(out), "-q"]) == 0
    return out


@pytest.fixture(scope="module")
def report_page(tmp_path_factory, flutter_output) -> Path:
    out = tmp_path_factory.mktemp("page") / "report"
    assert main(["report", str(flutter_output), "-o", str(out), "-q"]) == 0
    pages = sorted(out.glob("*.html"))
    assert [p.name for p in pages] == ["flutter out.html"]
    return pages[0]


def test_content_is_what_the_command_wrote(flutter_output):
    content = collect_output_folder(flutter_output)
    table = pd.read_csv(flutter_output / "flutter_derivatives.csv")
    [written] = [t for t in content.tables if t.name == "flutter_derivatives.csv"]
    pd.testing.assert_frame_equal(written.frame, table)
    assert content.quality is not None and len(content.quality) == len(pd.read_csv(flutter_output / "quality.csv"))
    assert [f.name for f in content.figures] == ["flutter_derivatives.png"]
    assert content.title == content.metadata["campaign"]["title"]


def test_page_is_self_contained_and_complete(report_page, flutter_output):
    page = report_page.read_text(encoding="utf-8")
    # No file or network reference: every src is an embedded data URI, no stylesheet or script links.
    sources = re.findall(r'(?:src|href)="([^"]*)"', page)
    assert sources and all(s.startswith("data:") for s in sources)
    assert "<link" not in page and "http://" not in page and "https://" not in page
    # Every row of the derivative table and every quality finding is on the page.
    table = pd.read_csv(flutter_output / "flutter_derivatives.csv")
    body = page.split('<h3>flutter_derivatives.csv', 1)[1].split("</table>", 1)[0]
    assert body.count("<tr") == len(table) + 1
    quality = pd.read_csv(flutter_output / "quality.csv")
    for check in quality["check"].unique():
        assert explain_check(check), f"no explanation for quality check {check!r}"
    assert "What the checks mean" in page
    # The provenance: every input's digest.
    for digest in (i.get("sha256") or i.get("digest") for i in
                   __import__("json").loads((flutter_output / "metadata.json").read_text())["inputs"]):
        assert digest in page


def test_explanations_by_prefix():
    assert explain_check("snr_lift") == explain_check("snr")
    assert explain_check("motion_harmonic_3").startswith("Higher harmonic of the imposed motion")
    assert explain_check("nis_surge").startswith("Mean normalised innovation")
    assert explain_check("no_such_check") == ""


def test_several_folders_get_an_index(tmp_path, flutter_output):
    second = tmp_path / "second" / flutter_output.name
    shutil.copytree(flutter_output, second)
    out = tmp_path / "reports"
    assert main(["report", str(flutter_output), str(second), "-o", str(out), "-q"]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == ["flutter out-2.html", "flutter out.html", "index.html", "metadata.json"]
    index = (out / "index.html").read_text(encoding="utf-8")
    assert 'href="flutter out.html"' in index and 'href="flutter out-2.html"' in index


@pytest.mark.parametrize("make, culprit", [
    (lambda d: None, "holds no metadata.json"),
    (lambda d: (d / "metadata.json").write_text("{not json", encoding="utf-8"), "is not valid JSON"),
    (lambda d: (d / "metadata.json").write_text("[1, 2]", encoding="utf-8"), "must hold a JSON object"),
])
def test_bad_folder_is_one_line_and_writes_nothing(tmp_path, capsys, make, culprit):
    folder = tmp_path / "not an output"
    folder.mkdir()
    make(folder)
    out = tmp_path / "report"
    assert main(["report", str(folder), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and culprit in err[0] and "not an output" in err[0]
    assert not out.exists()


def test_bad_table_names_the_file(tmp_path, capsys, flutter_output):
    folder = tmp_path / "broken"
    shutil.copytree(flutter_output, folder)
    (folder / "flutter_derivatives.parquet").write_bytes(b"PAR1 not really")
    assert main(["report", str(folder), "-o", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "flutter_derivatives.parquet" in err[0]


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    if os.environ.get("CI"):
        pytest.fail("CI must have Chromium for the report's browser test (.ci/run installs it)")
    pytest.skip("no Chromium on this machine (apt-get install chromium)")


def _browser(tmp_path, *arguments) -> subprocess.CompletedProcess:
    # The flags keep a headless Chromium off the network (this machine has none) and out of the
    # user's profile; --no-sandbox because tests may run as root.
    command = [_chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
               "--disable-background-networking", "--disable-component-update", "--disable-sync",
               "--disable-extensions", f"--user-data-dir={tmp_path / 'profile'}", *arguments]
    return subprocess.run(command, capture_output=True, text=True, timeout=120)


def test_page_renders_in_a_real_browser(tmp_path, report_page):
    """Opened in headless Chromium: every figure decodes, every table renders, no script error."""
    before = hashlib.sha256(report_page.read_bytes()).hexdigest()
    done = _browser(tmp_path, "--virtual-time-budget=10000", "--dump-dom", report_page.as_uri())
    assert done.returncode == 0, done.stderr[-2000:]
    match = re.search(r'<div id="tunnelid-selfcheck"[^>]*>', done.stdout)
    assert match, "the page's self-check did not run"
    attributes = dict(re.findall(r'data-([a-z-]+)="([^"]*)"', match.group(0)))
    assert attributes["done"] == "yes"
    assert int(attributes["images"]) == 1 and attributes["images-decoded"] == attributes["images"]
    assert int(attributes["tables"]) >= 2                   # derivatives + quality findings
    assert attributes["errors"] == "[]"
    assert "Uncaught" not in done.stderr
    # A screenshot of a known size.
    shot = tmp_path / "page.png"
    done = _browser(tmp_path, "--window-size=1280,900", f"--screenshot={shot}", report_page.as_uri())
    assert done.returncode == 0 and shot.is_file()
    header = shot.read_bytes()[:24]
    assert header[:8] == b"\x89PNG\r\n\x1a\n" and struct.unpack(">II", header[16:24]) == (1280, 900)
    # Printing to PDF gives the whole report over several pages.
    pdf = tmp_path / "page.pdf"
    done = _browser(tmp_path, "--no-pdf-header-footer", f"--print-to-pdf={pdf}", report_page.as_uri())
    assert done.returncode == 0 and pdf.read_bytes()[:5] == b"%PDF-"
    assert len(re.findall(rb"/Type\s*/Page[^s]", pdf.read_bytes())) >= 3
    assert hashlib.sha256(report_page.read_bytes()).hexdigest() == before
