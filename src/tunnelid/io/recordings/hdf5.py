"""HDF5 raw files through h5py: channels named by dataset path (``"/balance/Fz_left"``).

Datasets are read lazily, one at a time, so memory is bounded by the channels a run needs.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tunnelid.errors import DataError
from tunnelid.io.recordings._common import as_vector, missing

__all__ = ["FORMAT", "SUFFIXES", "read", "list_channels", "open_hdf5", "dataset_paths"]

FORMAT = "hdf5"
SUFFIXES = (".h5", ".hdf5")


def open_hdf5(path: Path):
    """Open an HDF5 file read-only (DataError when it is not one).

    Parameters
    ----------
    path : Path
        The file.

    Returns
    -------
    h5py.File
        The open file (use as a context manager).
    """
    import h5py

    try:
        return h5py.File(path, "r")
    except OSError as error:
        raise DataError(f"cannot be read as HDF5: {error}", file=str(path)) from None


def dataset_paths(handle) -> list[str]:
    """Every dataset of an open HDF5 file, as absolute paths.

    Parameters
    ----------
    handle : h5py.File or h5py.Group
        The open file.

    Returns
    -------
    list of str
        ``"/group/dataset"`` paths, in the file's order.
    """
    import h5py

    found = []
    handle.visititems(lambda name, item: found.append("/" + name) if isinstance(item, h5py.Dataset) else None)
    return found


def list_channels(path: Path) -> list[str]:
    """The dataset paths of an HDF5 file.

    Parameters
    ----------
    path : Path
        The HDF5 file.

    Returns
    -------
    list of str
        ``"/group/dataset"`` paths.
    """
    with open_hdf5(path) as handle:
        return dataset_paths(handle)


def read(path: Path, columns) -> dict[str, np.ndarray]:
    """Read the named datasets of an HDF5 file as float arrays.

    Parameters
    ----------
    path : Path
        The HDF5 file.
    columns : list of str
        Dataset paths (a leading ``/`` is optional).

    Returns
    -------
    dict of str to ndarray
        Dataset path (as asked) -> float array.

    Raises
    ------
    ChannelError
        A dataset that is not in the file.
    DataError
        An unreadable file, a group where a dataset is expected, a non-numeric or 2-D dataset.
    """
    import h5py

    result = {}
    with open_hdf5(path) as handle:
        for column in columns:
            item = handle.get("/" + column.lstrip("/"))
            if item is None:
                raise missing(path, column, dataset_paths(handle))
            if not isinstance(item, h5py.Dataset):
                raise DataError(f"'{column}' is a group, not a dataset", file=str(path), column=column)
            result[column] = as_vector(item[()], path, column)
    return result
