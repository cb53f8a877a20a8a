"""Helpers shared by the raw readers: one signal per channel, the missing-channel error."""

from __future__ import annotations

import numpy as np

from tunnelid.errors import ChannelError, DataError

__all__ = ["as_vector", "missing"]


def as_vector(values, path, column) -> np.ndarray:
    """A recorded channel as a 1-D float array (a row or column vector is flattened).

    Parameters
    ----------
    values : array_like
        The channel's data as stored.
    path : Path
        The raw file (for the error message).
    column : str
        The channel name (for the error message).

    Returns
    -------
    ndarray
        1-D float64 array.
    """
    array = np.asarray(values)
    if array.ndim > 1:
        if sum(n > 1 for n in array.shape) > 1:
            raise DataError(f"channel '{column}' is a {'x'.join(map(str, array.shape))} array, not one signal",
                            file=str(path), column=column)
        array = array.reshape(-1)
    if array.ndim == 0:
        array = array.reshape(1)
    if array.dtype.kind not in "fiub":
        raise DataError(f"channel '{column}' is not numeric ({array.dtype})", file=str(path), column=column)
    return array.astype(float, copy=False)


def missing(path, column, present) -> ChannelError:
    """The one-line error for a channel that is not in a raw file.

    Parameters
    ----------
    path : Path
        The raw file.
    column : str
        The channel asked for.
    present : iterable of str
        The channels the file has (the first 20 are listed).

    Returns
    -------
    ChannelError
        ``file '...', column '...': column 'x' is not in the file (it has: ...)``.
    """
    names = list(map(str, present))
    listed = ", ".join(names[:20]) + (f", ... ({len(names)} in all)" if len(names) > 20 else "")
    return ChannelError(f"column '{column}' is not in the file (it has: {listed})", file=str(path), column=column)
