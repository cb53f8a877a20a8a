"""CSV raw files: comma-separated, one header line, channels by column name."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
import pandas as pd

from tunnelid.errors import ChannelError, DataError
from tunnelid.io.validate import decode_error_message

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
        A column that is not in the header (with a hint when the file uses another delimiter), or a
        column name that appears twice.
    DataError
        A malformed or truncated file or line, undecodable bytes, a non-numeric cell (with its line).
    """
    columns = list(dict.fromkeys(columns))
    header_line = _csv_header(path)
    try:
        names = [name.strip() for name in next(csv.reader([header_line]))] if header_line.strip() else []
    except csv.Error as error:  # e.g. a lone carriage return inside the header line
        raise DataError(f"malformed header line: {error}", file=str(path), line=1) from None
    _check_duplicates(path, names)
    present = {name: index for index, name in enumerate(names)}
    _check_columns(path, columns, present, hint=_delimiter_hint(header_line) if len(names) == 1 else "")
    usecols = [present[c] for c in columns]
    try:
        fast = pd.read_csv(path, usecols=usecols, engine="c", dtype=float, on_bad_lines="error",
                           encoding="utf-8-sig")
        fast.columns = _names_of(fast, names, usecols)
        result = {column: fast[column].to_numpy(dtype=float) for column in columns}
    except pd.errors.ParserError as error:
        raise DataError(f"malformed or truncated CSV: {error}", file=str(path)) from None
    except UnicodeDecodeError as error:
        data = path.read_bytes()
        message, line = decode_error_message(data, error)
        raise DataError(message, file=str(path), line=line) from None
    except ValueError:
        result = _read_text_columns(path, columns, names, usecols)  # a non-numeric cell: say where
    _check_field_counts(path, len(names))
    return result


def _csv_header(path: Path) -> str:
    """The first non-blank line of a raw CSV, decoded (a byte-order mark dropped)."""
    try:
        with open(path, "rb") as handle:
            for raw in handle:
                if raw.strip():
                    break
            else:
                raise DataError("cannot be read as CSV: the file is empty", file=str(path))
    except OSError as error:
        raise DataError(f"cannot be read: {error.strerror}", file=str(path)) from None
    try:
        return raw.decode("utf-8-sig").rstrip("\r\n")
    except UnicodeDecodeError as error:
        message, _ = decode_error_message(raw, error)
        raise DataError(message.replace(" at offset", " of the header at offset"), file=str(path), line=1) from None


def _names_of(frame: pd.DataFrame, names, usecols) -> list[str]:
    """The stripped header names of the columns pandas read (in the file's order)."""
    return [names[index] for index in sorted(usecols)] if len(frame.columns) == len(usecols) else \
        [str(c).strip() for c in frame.columns]


def _read_text_columns(path: Path, columns, names, usecols) -> dict[str, np.ndarray]:
    try:
        frame = pd.read_csv(path, usecols=usecols, engine="c", dtype=str, keep_default_na=False,
                            encoding="utf-8-sig")
    except (pd.errors.ParserError, UnicodeDecodeError, ValueError) as error:
        raise DataError(f"malformed CSV: {error}", file=str(path)) from None
    frame.columns = _names_of(frame, names, usecols)
    missing = [column for column in columns if column not in frame.columns]
    if missing:
        raise DataError(f"malformed CSV header (column '{missing[0]}' not found when read as text)", file=str(path))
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


def _check_field_counts(path: Path, n_fields: int) -> None:
    """Every line has the header's number of fields: a short line is truncated or damaged (pandas
    would read NaN, a "gap"), a long one has a stray delimiter (pandas would drop the extra fields)."""
    data = path.read_bytes()
    if data and b'"' not in data:  # vectorised: commas per line from the positions of the line ends
        array = np.frombuffer(data, dtype=np.uint8)
        ends = np.append(np.flatnonzero(array == 10), array.size)
        commas = np.concatenate(([0], np.cumsum(array == 44)))[ends]
        starts = np.concatenate(([0], ends[:-1] + 1))
        per_line = np.diff(np.concatenate(([0], commas)))
        length = ends - starts
        carriage = (length > 0) & (array[np.clip(ends - 1, 0, array.size - 1)] == 13)
        content = (length - carriage) > 0  # a blank line, possibly with its carriage return, has no fields
        if np.all(per_line[content] == n_fields - 1):
            return
    text = data.decode("utf-8-sig", errors="replace")
    records = [(number, row) for number, row in enumerate(csv.reader(io.StringIO(text, newline="")), start=1)
               if any(field.strip() for field in row)]
    last = records[-1][0] if records else 0
    for number, row in records[1:]:
        if len(row) < n_fields:
            what = "truncated file" if number == last else "truncated or damaged line"
            raise DataError(f"{len(row)} fields, the header has {n_fields} ({what})", file=str(path), line=number)
        if len(row) > n_fields:
            raise DataError(f"{len(row)} fields, the header has {n_fields} (a stray delimiter?)",
                            file=str(path), line=number)


def _check_duplicates(path: Path, names) -> None:
    seen = {}
    for index, name in enumerate(names):
        if name in seen:
            raise ChannelError(f"column '{name}' appears twice in the header (columns {seen[name] + 1} and "
                               f"{index + 1}): which one is meant?", file=str(path), column=name)
        seen[name] = index


def _check_columns(path: Path, columns, present: dict, hint: str = "") -> None:
    for column in columns:
        if column not in present:
            shown = ", ".join(map(str, present))
            if len(shown) > 200:
                shown = shown[:197] + "..."
            error = ChannelError(f"column '{column}' is not in the file (it has: {shown}){hint}",
                                 file=str(path), column=column)
            error.hint = hint
            raise error


def _delimiter_hint(header_line: str) -> str:
    for delimiter, name in ((";", "semicolons"), ("\t", "tabs")):
        if delimiter in header_line and "," not in header_line:
            return f"; the header is separated by {name}: tunnelid reads comma-separated CSV"
    return ""
