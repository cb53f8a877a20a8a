"""What a report shows, read from one tunnelid output folder.

An output folder is what a command wrote: ``metadata.json`` (provenance), tables (CSV or Parquet),
``quality.csv`` (data-quality findings, when the reduction has any) and figures (PNG, SVG). Every
file is read as written; nothing is recomputed. A folder without ``metadata.json`` is not a tunnelid
output and is refused.
"""

from __future__ import annotations

import base64
import json
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from tunnelid.errors import InputError

__all__ = ["ReportContent", "ReportTable", "ReportFigure", "collect_output_folder"]

_TABLE_SUFFIXES = (".csv", ".parquet")
_FIGURE_TYPES = {".png": "image/png", ".svg": "image/svg+xml"}
# Figures larger than this are linked, not embedded: a report must stay small enough to mail.
_MAX_EMBEDDED_BYTES = 8 * 1024 * 1024


@dataclass(frozen=True)
class ReportTable:
    """One table of the output folder.

    Parameters
    ----------
    name : str
        File name (``flutter_derivatives.csv``).
    frame : pandas.DataFrame
        Its content as written.
    """

    name: str
    frame: pd.DataFrame


@dataclass(frozen=True)
class ReportFigure:
    """One figure of the output folder, ready to embed.

    Parameters
    ----------
    name : str
        File name (``flutter_derivatives.png``).
    media_type : str
        ``image/png`` or ``image/svg+xml``.
    data : bytes
        The file's bytes.
    """

    name: str
    media_type: str
    data: bytes

    def data_uri(self) -> str:
        """The figure as a ``data:`` URI (base64), for an ``<img>`` that needs no other file.

        Returns
        -------
        str
            ``data:<media type>;base64,<bytes>``.
        """
        return f"data:{self.media_type};base64,{base64.b64encode(self.data).decode('ascii')}"


@dataclass(frozen=True)
class ReportContent:
    """Everything one report page shows.

    Parameters
    ----------
    folder : Path
        The output folder it was read from.
    metadata : dict
        ``metadata.json`` as written (provenance: method, options, inputs and their digests).
    tables : tuple of ReportTable
        Result tables, in file-name order (quality.csv excluded).
    quality : pandas.DataFrame or None
        ``quality.csv`` (columns run_id, check, severity, value, threshold, message), if written.
    figures : tuple of ReportFigure
        Embeddable figures, in file-name order.
    other_files : tuple of str
        Files listed but not embedded (e.g. an OpenFAST ``.ss`` model, a PDF figure).
    """

    folder: Path
    metadata: dict
    tables: tuple
    quality: pd.DataFrame | None
    figures: tuple
    other_files: tuple

    @property
    def title(self) -> str:
        """The campaign's title from the metadata, else the folder's name.

        Returns
        -------
        str
            A title for the page.
        """
        campaign = self.metadata.get("campaign") or {}
        if isinstance(campaign, dict) and campaign.get("title"):
            return str(campaign["title"])
        return self.folder.name


def _read_table(path: Path) -> pd.DataFrame:
    try:
        if path.suffix == ".csv":
            return pd.read_csv(path, encoding="utf-8-sig")
        return pd.read_parquet(path)
    except (OSError, ValueError, UnicodeDecodeError) as error:
        raise InputError(f"cannot read the table: {str(error).splitlines()[0]}", file=path) from error


def collect_output_folder(folder) -> ReportContent:
    """Read a tunnelid output folder for its report.

    Parameters
    ----------
    folder : str or Path
        A folder written by a tunnelid command (it holds ``metadata.json``).

    Returns
    -------
    ReportContent
        Metadata, tables, quality findings and figures as written.

    Raises
    ------
    InputError
        If the folder does not exist, holds no ``metadata.json``, or a file in it cannot be read.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError("is not a folder (give the output folder of a tunnelid command)", file=folder)
    metadata_path = folder / "metadata.json"
    if not metadata_path.is_file():
        raise InputError("holds no metadata.json: not a tunnelid output folder", file=folder)
    try:
        metadata = json.loads(metadata_path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as error:
        raise InputError(f"is not valid JSON ({error})", file=metadata_path) from error
    if not isinstance(metadata, dict):
        raise InputError("must hold a JSON object", file=metadata_path)

    tables, figures, others, quality = [], [], [], None
    for path in sorted(p for p in folder.iterdir() if p.is_file() and not p.name.startswith(".")):
        if path.name == "metadata.json":
            continue
        if path.suffix in _TABLE_SUFFIXES:
            frame = _read_table(path)
            if path.stem == "quality":
                quality = frame
            else:
                tables.append(ReportTable(path.name, frame))
        elif path.suffix in _FIGURE_TYPES and path.stat().st_size <= _MAX_EMBEDDED_BYTES:
            figures.append(ReportFigure(path.name, _FIGURE_TYPES[path.suffix], path.read_bytes()))
        else:
            others.append(path.name)
    return ReportContent(folder=folder, metadata=metadata, tables=tuple(tables), quality=quality,
                         figures=tuple(figures), other_files=tuple(others))
