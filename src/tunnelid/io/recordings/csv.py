"""CSV raw files: comma-separated, one header line, channels by column name."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from tunnelid.errors import DataError
from tunnelid.io.recordings._common import missing

__all__ = ["FORMAT", "SUFFIXES", "read", "list_channels"]

FORMAT = "csv"
SUFFIXES = (".csv",)


def _header(path: Path):
    try:
        return pd.read_csv(path, nrows=0).columns
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as error:
        raise DataError(f"cannot be read as CSV: {error}", file=str(path)) from None


def list_channels(path: Path) -> list[str]:
    """The column names of a CSV file (stripped).

    Parameters
    ----------
    path : Path
        The CSV file.

    Returns
    -------
    list of str
        Its header's column names.
    """
    return [str(c).strip() for c in _header(path)]


def read(path: Path, columns) -> dict[str, np.ndarray]:
    """Read the named columns of a CSV file as float arrays (only those columns are parsed).

    Parameters
    ----------
    path : Path
        The CSV file.
    columns : list of str
        Column names (stripped of surrounding blanks in the header).

    Returns
    -------
    dict of str to ndarray
        Column -> float array; empty cells are NaN.

    Raises
    ------
    ChannelError
        A column that is not in the header.
    DataError
        A malformed or truncated file, a non-numeric cell (with its line).
    """
    present = {str(c).strip(): c for c in _header(path)}
    for column in columns:
        if column not in present:
            raise missing(path, column, present)
    usecols = [present[c] for c in columns]
    try:
        fast = pd.read_csv(path, usecols=usecols, engine="c", dtype=float, on_bad_lines="error")
        fast.columns = [str(c).strip() for c in fast.columns]
        return {column: fast[column].to_numpy(dtype=float) for column in columns}
    except pd.errors.ParserError as error:
        raise DataError(f"malformed or truncated CSV: {error}", file=str(path)) from None
    except ValueError:
        pass  # a non-numeric cell: read again as text to say where
    frame = pd.read_csv(path, usecols=usecols, engine="c", dtype=str, keep_default_na=False)
    frame.columns = [str(c).strip() for c in frame.columns]
    result = {}
    for column in columns:
        text = frame[column]
        values = pd.to_numeric(text, errors="coerce").to_numpy(dtype=float)
        stripped = text.str.strip()
        bad = np.isnan(values) & (stripped.to_numpy() != "") & ~stripped.str.lower().isin(("nan",)).to_numpy()
        if bad.any():
            first = int(np.argmax(bad))
            raise DataError(f"'{text.iloc[first]}' is not a number", file=str(path), column=column, line=first + 2)
        result[column] = values
    return result
