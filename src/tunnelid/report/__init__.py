"""Campaign reports: one self-contained HTML page per tunnelid output folder.

The report is a leaf of the stack (beside ``tables`` and ``plotting``): it reads what a command wrote
(``metadata.json``, the tables, ``quality.csv``, the figures) and renders it; it computes no
coefficient. :func:`collect_output_folder` reads a folder into a :class:`ReportContent`;
:func:`render_report` turns that into one HTML document with every figure embedded, so the page
opens offline in any browser and prints to PDF.
"""

from tunnelid.report.content import ReportContent, ReportFigure, ReportTable, collect_output_folder
from tunnelid.report.html import render_index, render_report

__all__ = ["ReportContent", "ReportFigure", "ReportTable", "collect_output_folder", "render_report",
           "render_index"]
