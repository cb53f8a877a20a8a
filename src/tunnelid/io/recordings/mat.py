"""MATLAB raw files: v5 (and v4/v6) through scipy.io, v7.3 (HDF5 inside) through h5py.

A channel is a variable (``"Fz_left"``) or a struct field path (``"data.Fz_left"``,
``"run.bal.L1"``). Only the variables a run needs are loaded (``loadmat(variable_names=...)``;
for v7.3 the datasets are read lazily). A row or column vector is one signal; a matrix is an error.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tunnelid.errors import DataError
from tunnelid.io.recordings._common import as_vector, missing

__all__ = ["FORMAT", "SUFFIXES", "read", "list_channels", "is_v73"]

FORMAT = "mat"
SUFFIXES = (".mat",)


def is_v73(path: Path) -> bool:
    """Whether a .mat file is MATLAB v7.3 (an HDF5 file with a MATLAB header).

    Parameters
    ----------
    path : Path
        The .mat file.

    Returns
    -------
    bool
        True for v7.3 (read with h5py), False for v4/v5/v6 (read with scipy.io).
    """
    import h5py

    try:
        return bool(h5py.is_hdf5(path))
    except OSError as error:
        raise DataError(f"cannot be read: {error}", file=str(path)) from None


def _fields(value, prefix: str) -> list[str]:
    names = getattr(value, "_fieldnames", None)
    if names is None:
        return [prefix]
    out = []
    for name in names:
        out.extend(_fields(getattr(value, name), f"{prefix}.{name}"))
    return out


def _loadmat(path: Path, names=None) -> dict:
    from scipy.io import loadmat

    try:
        return loadmat(path, variable_names=names, squeeze_me=True, struct_as_record=False)
    except Exception as error:  # scipy raises ValueError, TypeError, MatReadError for a bad file
        raise DataError(f"cannot be read as a MATLAB file: {error}", file=str(path)) from None


def list_channels(path: Path) -> list[str]:
    """The variables and struct field paths of a .mat file.

    Parameters
    ----------
    path : Path
        The .mat file.

    Returns
    -------
    list of str
        ``"name"`` or ``"struct.field"`` for each numeric leaf.
    """
    if is_v73(path):
        from tunnelid.io.recordings.hdf5 import dataset_paths, open_hdf5

        with open_hdf5(path) as handle:
            return [name.lstrip("/").replace("/", ".") for name in dataset_paths(handle)
                    if not name.startswith("/#")]
    content = _loadmat(path)
    out = []
    for name, value in content.items():
        if not name.startswith("__"):
            out.extend(_fields(value, name))
    return out


def read(path: Path, columns) -> dict[str, np.ndarray]:
    """Read the named variables or struct fields of a .mat file as float arrays.

    Parameters
    ----------
    path : Path
        The .mat file (v5 or v7.3).
    columns : list of str
        Variable names or dotted struct field paths.

    Returns
    -------
    dict of str to ndarray
        Channel -> float array.

    Raises
    ------
    ChannelError
        A variable or field that is not in the file.
    DataError
        An unreadable file, a non-numeric variable, a matrix where a signal is expected.
    """
    if is_v73(path):
        return _read_v73(path, columns)
    content = _loadmat(path, sorted({column.split(".", 1)[0] for column in columns}))
    result = {}
    for column in columns:
        value = content
        for depth, part in enumerate(column.split(".")):
            if depth == 0:
                value = value.get(part) if isinstance(value, dict) else None
            else:
                value = getattr(value, part, None) if hasattr(value, "_fieldnames") else None
            if value is None:
                raise missing(path, column, list_channels(path))
        if hasattr(value, "_fieldnames"):
            raise DataError(f"'{column}' is a struct, not a signal", file=str(path), column=column)
        result[column] = as_vector(value, path, column)
    return result


def _read_v73(path: Path, columns) -> dict[str, np.ndarray]:
    import h5py

    from tunnelid.io.recordings.hdf5 import open_hdf5

    result = {}
    with open_hdf5(path) as handle:
        for column in columns:
            item = handle.get("/" + column.replace(".", "/"))
            if item is None:
                raise missing(path, column, list_channels(path))
            if not isinstance(item, h5py.Dataset):
                raise DataError(f"'{column}' is a struct, not a signal", file=str(path), column=column)
            result[column] = as_vector(item[()], path, column)
    return result
