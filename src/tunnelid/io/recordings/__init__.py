"""The raw-reader registry: which module reads a recording, by its suffix or a declared format.

A reader is a module with ``SUFFIXES`` (lower-case file suffixes), ``FORMAT`` (its name) and
``read(path, columns) -> dict[str, ndarray]`` (the named channels as 1-D float arrays, in the
file's units, only those channels read); optionally ``list_channels(path) -> list[str]`` (for
``tunnelid inspect``) and ``waveform_time(path, channel) -> ndarray`` (a time base from the file's
own properties, TDMS). A new recording format is one module listed in ``_READER_MODULES``.

Channel names are what the campaign's channel map writes in ``column``/``columns``: a CSV or
Parquet column, a TDMS ``"Group/Channel"``, a MATLAB variable or struct field path
(``"data.Fz_left"``), an HDF5 dataset path (``"/balance/Fz_left"``).
"""

from __future__ import annotations

import importlib
from pathlib import Path

import numpy as np

from tunnelid.errors import ChannelError, DataError
from tunnelid.io.recordings._common import as_vector, missing  # noqa: F401  (re-exported for reader modules)

__all__ = ["RAW_SUFFIXES", "FORMATS", "reader_for", "read_columns", "list_channels", "waveform_time"]

#: Reader modules of this package, one per format.
_READER_MODULES = ("csv", "parquet", "tdms", "mat", "hdf5")


def _load_readers():
    readers = {}
    for name in _READER_MODULES:
        readers[name] = importlib.import_module(f"{__name__}.{name}")
    return readers


_READERS = _load_readers()
#: Format name -> reader module.
FORMATS = {module.FORMAT: module for module in _READERS.values()}
_BY_SUFFIX = {suffix: module for module in _READERS.values() for suffix in module.SUFFIXES}
#: Every suffix a raw file may have (lower case, with the dot).
RAW_SUFFIXES = tuple(_BY_SUFFIX)


def reader_for(path, file_format: str | None = None):
    """The reader module of a raw file.

    Parameters
    ----------
    path : str or Path
        The raw file.
    file_format : str, optional
        A declared format name (``"csv"``, ``"parquet"``, ``"tdms"``, ``"mat"``, ``"hdf5"``) that wins
        over the suffix.

    Returns
    -------
    module
        The reader (``read``, ``SUFFIXES``, ``FORMAT``).

    Raises
    ------
    DataError
        Unknown format or suffix, naming the file.
    """
    path = Path(path)
    if file_format is not None:
        if file_format not in FORMATS:
            raise DataError(f"unknown recording format '{file_format}'; known: {', '.join(FORMATS)}", file=str(path))
        return FORMATS[file_format]
    suffix = path.suffix.lower()
    if suffix not in _BY_SUFFIX:
        raise DataError(f"unknown recording format '{suffix or '(no suffix)'}'; raw files may be "
                        f"{', '.join(RAW_SUFFIXES)}", file=str(path))
    return _BY_SUFFIX[suffix]


def read_columns(path, columns, file_format: str | None = None) -> dict[str, np.ndarray]:
    """Read the named channels of a raw file as 1-D float arrays of one common length.

    Parameters
    ----------
    path : str or Path
        The raw file.
    columns : iterable of str
        Channel names (duplicates read once).
    file_format : str, optional
        Declared format (see :func:`reader_for`).

    Returns
    -------
    dict of str to ndarray
        Channel name -> float array, in the file's units.

    Raises
    ------
    ChannelError
        A channel that is not in the file (its ``column`` names it).
    DataError
        Unreadable file, non-numeric or multi-dimensional data, channels of different lengths.
    """
    path = Path(path)
    columns = list(dict.fromkeys(columns))
    data = reader_for(path, file_format).read(path, columns)
    lengths = {column: len(values) for column, values in data.items()}
    if len(set(lengths.values())) > 1:
        common = max(set(lengths.values()), key=list(lengths.values()).count)
        odd = next(column for column, n in lengths.items() if n != common)
        raise DataError(f"channel '{odd}' has {lengths[odd]} samples, the others {common}", file=str(path),
                        column=odd)
    return data


def list_channels(path, file_format: str | None = None) -> list[str]:
    """The channel names a raw file holds, as a channel map would write them.

    Parameters
    ----------
    path : str or Path
        The raw file.
    file_format : str, optional
        Declared format (see :func:`reader_for`).

    Returns
    -------
    list of str
        Channel names (CSV/Parquet columns, TDMS ``Group/Channel``, MAT variables and struct fields,
        HDF5 dataset paths).
    """
    return list(reader_for(path, file_format).list_channels(Path(path)))


def waveform_time(path, channel: str, file_format: str | None = None) -> np.ndarray:
    """A time base [s] from a channel's waveform properties (TDMS ``wf_start_offset``, ``wf_increment``).

    Parameters
    ----------
    path : str or Path
        The raw file.
    channel : str
        The channel whose properties give the time base (``"Group/Channel"``).
    file_format : str, optional
        Declared format (see :func:`reader_for`).

    Returns
    -------
    ndarray
        t_k = wf_start_offset + k * wf_increment, one per sample of the channel. [s]
    """
    path = Path(path)
    reader = reader_for(path, file_format)
    if not hasattr(reader, "waveform_time"):
        raise ChannelError(f"a {reader.FORMAT} file has no waveform properties: give time a column",
                           file=str(path), channel="time")
    return reader.waveform_time(path, channel)
