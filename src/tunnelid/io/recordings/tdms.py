"""NI TDMS raw files (LabVIEW) through npTDMS: channels named ``"Group/Channel"``.

The file is opened in streaming mode (``TdmsFile.open``): only the metadata is read up front and
each named channel is read on its own, so memory is bounded by the channels a run needs, not by
the file. ``channel[:]`` returns *scaled* data: npTDMS applies the channel's NI scaling properties
(``NI_Scale[n]_...``, e.g. a linear slope and intercept from raw counts to volts), so the values
are in the unit the channel map (or a balance's ``input_unit``) declares.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tunnelid.errors import ChannelError, DataError
from tunnelid.io.recordings._common import as_vector, missing

__all__ = ["FORMAT", "SUFFIXES", "read", "list_channels", "waveform_time"]

FORMAT = "tdms"
SUFFIXES = (".tdms",)


def _open(path: Path):
    from nptdms import TdmsFile

    try:
        return TdmsFile.open(path)
    except Exception as error:  # npTDMS raises ValueError, KeyError, struct.error ... for a bad file
        raise DataError(f"cannot be read as TDMS: {error}", file=str(path)) from None


def _names(tdms) -> list[str]:
    return [f"{group.name}/{channel.name}" for group in tdms.groups() for channel in group.channels()]


def _channel(tdms, path: Path, column: str):
    group_name, sep, channel_name = column.partition("/")
    if not sep:
        raise ChannelError(f"a TDMS channel is named 'Group/Channel', got '{column}'", file=str(path), column=column)
    groups = {group.name: group for group in tdms.groups()}
    if group_name not in groups:
        raise ChannelError(f"group '{group_name}' of channel '{column}' is not in the file "
                           f"(groups: {', '.join(groups) or 'none'})", file=str(path), column=column)
    channels = {channel.name: channel for channel in groups[group_name].channels()}
    if channel_name not in channels:
        raise missing(path, column, _names(tdms))
    return channels[channel_name]


def list_channels(path: Path) -> list[str]:
    """The channels of a TDMS file as ``"Group/Channel"``.

    Parameters
    ----------
    path : Path
        The TDMS file.

    Returns
    -------
    list of str
        Every channel of every group.
    """
    with _open(path) as tdms:
        return _names(tdms)


def read(path: Path, columns) -> dict[str, np.ndarray]:
    """Read the named channels (scaled) of a TDMS file, one channel at a time.

    Parameters
    ----------
    path : Path
        The TDMS file.
    columns : list of str
        ``"Group/Channel"`` names.

    Returns
    -------
    dict of str to ndarray
        Channel -> float array, scaled by the channel's NI scaling properties.

    Raises
    ------
    ChannelError
        A group or channel that is not in the file (naming the file and the channel).
    DataError
        An unreadable file or a non-numeric channel.
    """
    result = {}
    with _open(path) as tdms:
        for column in columns:
            channel = _channel(tdms, path, column)
            try:
                values = channel[:]
            except Exception as error:
                raise DataError(f"channel '{column}' cannot be read: {error}", file=str(path), column=column) from None
            result[column] = as_vector(values, path, column)
    return result


def waveform_time(path: Path, channel: str) -> np.ndarray:
    """Time base of a waveform channel: t_k = wf_start_offset + k · wf_increment. [s]

    Parameters
    ----------
    path : Path
        The TDMS file.
    channel : str
        ``"Group/Channel"`` carrying the waveform properties.

    Returns
    -------
    ndarray
        One time per sample of the channel, relative to the waveform's start. [s]

    Raises
    ------
    ChannelError
        The channel is missing or has no ``wf_increment``.
    """
    with _open(path) as tdms:
        found = _channel(tdms, path, channel)
        properties = found.properties
        if "wf_increment" not in properties:
            raise ChannelError(f"channel '{channel}' has no wf_increment property: no waveform time base",
                               file=str(path), channel="time", column=channel)
        increment = float(properties["wf_increment"])
        if not increment > 0:
            raise ChannelError(f"channel '{channel}' has wf_increment {increment!r}, not a positive time step",
                               file=str(path), channel="time", column=channel)
        offset = float(properties.get("wf_start_offset", 0.0))
        return offset + increment * np.arange(len(found))
