"""One rule for the numbers and texts of the input files (campaign.toml, platform and structure TOML).

Every TOML reader takes its numbers through :func:`number` so that a string where a number belongs,
a boolean, an integer too large for a float, NaN or an infinity give the same one-line
:class:`~tunnelid.errors.InputError` (naming the file and the key) everywhere. :func:`read_toml`
and :func:`read_text` decode files one way for every reader: UTF-8 with an optional byte-order
mark; an undecodable byte is an error naming the file, the line and the byte offset.

Path form of every error: the path as the user gave it (relative stays relative), joined with the
file's name inside a folder the user gave (``my_campaign/runs.csv``).
"""

from __future__ import annotations

import math
from pathlib import Path

try:  # Python 3.11+
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

from tunnelid.errors import InputError

__all__ = ["number", "integer", "read_toml", "read_text", "decode_error_message", "check_csv_header"]

_MISSING = object()


def decode_error_message(data: bytes, error: UnicodeDecodeError, encoding: str = "UTF-8") -> tuple[str, int]:
    """The message and line of an undecodable byte.

    Parameters
    ----------
    data : bytes
        The file's content.
    error : UnicodeDecodeError
        The decode failure (its ``start`` is the byte offset).
    encoding : str
        Name of the expected encoding, for the message.

    Returns
    -------
    (str, int)
        ``"byte 0xff at offset 12 is not UTF-8 text ..."`` and the 1-based line holding it.
    """
    offset = int(error.start)
    line = data.count(b"\n", 0, offset) + 1
    byte = data[offset:offset + 1].hex() or "??"
    return (f"byte 0x{byte} at offset {offset} is not {encoding} text (save the file as {encoding})", line)


def read_text(path, *, error_type=InputError, encoding: str = "utf-8") -> str:
    """A text file decoded as UTF-8 (an optional byte-order mark is dropped).

    Parameters
    ----------
    path : path-like
        The file.
    error_type : type
        The InputError subclass to raise.
    encoding : str
        ``"utf-8"`` (default) or ``"latin-1"`` for the formats that allow it.

    Returns
    -------
    str
        The decoded text.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as error:
        raise error_type(f"cannot be read: {error.strerror}", file=str(path)) from None
    if encoding.lower().replace("_", "-") in ("utf-8", "utf8"):
        try:
            return data.decode("utf-8-sig")
        except UnicodeDecodeError as error:
            message, line = decode_error_message(data, error)
            raise error_type(message, file=str(path), line=line) from None
    return data.decode(encoding)


def read_toml(path, *, error_type=InputError) -> dict:
    """Parse a TOML file; UTF-8 with or without a byte-order mark (Excel and Windows editors write one).

    Parameters
    ----------
    path : path-like
        The TOML file.
    error_type : type
        The InputError subclass to raise.

    Returns
    -------
    dict
        The document.
    """
    text = read_text(path, error_type=error_type)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise error_type(f"not valid TOML: {error}", file=str(path)) from None


def _describe(value) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def number(table, key: str, where: str = "", *, file, required: bool = True, default=None,
           positive: bool = False, non_negative: bool = False, finite: bool = True,
           minimum: float | None = None, maximum: float | None = None, error_type=InputError):
    """A validated number ``table[key]`` of a parsed TOML table, as float.

    Parameters
    ----------
    table : dict
        The TOML table.
    key : str
        The key.
    where : str
        The table's name for the message (``"[model]"``); empty at the top level.
    file : str
        The file, as the user named it.
    required : bool
        A missing key is an error (else ``default`` is returned).
    default : float or None
        Returned when the key is missing and not required.
    positive, non_negative : bool
        Require > 0 or >= 0.
    finite : bool
        Reject NaN and infinities (default).
    minimum, maximum : float, optional
        Closed range the value must lie in.
    error_type : type
        The InputError subclass to raise.

    Returns
    -------
    float or None
        The number (``default`` when the key is missing and not required).
    """
    label = f"{where} '{key}'" if where else f"'{key}'"
    if not isinstance(table, dict):
        raise error_type(f"{where or 'the document'} must be a table", file=file)
    value = table.get(key, _MISSING)
    if value is _MISSING:
        if required:
            raise error_type(f"{where + ' ' if where else ''}missing '{key}'", file=file)
        return default
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise error_type(f"{label} must be a number, got {_describe(value)}", file=file)
    try:
        result = float(value)
    except OverflowError:
        raise error_type(f"{label} is too large for a number: {str(value)[:20]}...", file=file) from None
    if finite and not math.isfinite(result):
        raise error_type(f"{label} must be a finite number, got {value}", file=file)
    if positive and not result > 0:
        raise error_type(f"{label} must be positive, got {value:g}", file=file)
    if non_negative and not result >= 0:
        raise error_type(f"{label} must not be negative, got {value:g}", file=file)
    if minimum is not None and not result >= minimum:
        raise error_type(f"{label} must be at least {minimum:g}, got {value:g}", file=file)
    if maximum is not None and not result <= maximum:
        raise error_type(f"{label} must be at most {maximum:g}, got {value:g}", file=file)
    return result


def integer(table, key: str, where: str = "", *, file, required: bool = True, default=None,
            minimum: int | None = None, error_type=InputError):
    """A validated integer ``table[key]`` (no bool, no float).

    Parameters
    ----------
    table : dict
        The TOML table.
    key : str
        The key.
    where : str
        The table's name for the message.
    file : str
        The file, as the user named it.
    required : bool
        A missing key is an error (else ``default`` is returned).
    default : int or None
        Returned when the key is missing and not required.
    minimum : int, optional
        Smallest allowed value.
    error_type : type
        The InputError subclass to raise.

    Returns
    -------
    int or None
        The integer.
    """
    label = f"{where} '{key}'" if where else f"'{key}'"
    value = table.get(key, _MISSING) if isinstance(table, dict) else _MISSING
    if value is _MISSING:
        if required:
            raise error_type(f"{where + ' ' if where else ''}missing '{key}'", file=file)
        return default
    if isinstance(value, bool) or not isinstance(value, int):
        raise error_type(f"{label} must be an integer, got {_describe(value)}", file=file)
    if minimum is not None and value < minimum:
        raise error_type(f"{label} must be an integer >= {minimum}, got {value}", file=file)
    return value


def check_csv_header(path, *, error_type=InputError, comment: str | None = None) -> list[str]:
    """The header names of a comma-separated file, checked: decodable, no name twice.

    pandas renames a repeated name (``value``, ``value.1``) and the first one would silently win;
    here a repeat is an error naming the column.

    Parameters
    ----------
    path : path-like
        The CSV file.
    error_type : type
        The InputError subclass to raise.
    comment : str, optional
        Lines starting with it (after blanks) are skipped before the header.

    Returns
    -------
    list of str
        The stripped header names.
    """
    import csv

    path = Path(path)
    text = read_text(path, error_type=error_type)
    for number_, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped or (comment and stripped.startswith(comment)):
            continue
        try:
            names = [name.strip() for name in next(csv.reader([line]))]
        except csv.Error as error:
            raise error_type(f"malformed header line: {error}", file=str(path), line=number_) from None
        seen = {}
        for index, name in enumerate(names):
            if name in seen:
                raise error_type(f"column '{name}' appears twice in the header (columns {seen[name] + 1} and "
                                 f"{index + 1})", file=str(path), line=number_, column=name)
            seen[name] = index
        return names
    raise error_type("is empty (no header line)", file=str(path))
