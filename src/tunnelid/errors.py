"""The exception and warning hierarchy of tunnelid.

Hard errors derive from :class:`TunnelidError` (and a built-in such as ``ValueError`` so that
callers catching the built-in keep working). The command line turns any ``TunnelidError`` into a
one-line message and a non-zero exit status; anything else is a bug and keeps its traceback.

Plausibility warnings (:class:`PlausibilityWarning`) are kept apart from errors: they flag data
that is legal but suspicious. A wrong *option* is never a warning: it is an error.
"""

from __future__ import annotations

__all__ = [
    "TunnelidError",
    "InputError",
    "CampaignError",
    "ChannelError",
    "DataError",
    "OptionError",
    "IdentificationError",
    "OutputError",
    "PlausibilityWarning",
    "where",
]


def where(*, file=None, run=None, column=None, line=None, channel=None) -> str:
    """Format a location ``file 'x', run 'y', channel 'c', column 'z', line 3`` for an error message.

    Parameters
    ----------
    file : str or path, optional
        The file at fault.
    run : str, optional
        The run_id at fault.
    column : str, optional
        The column (of runs.csv or of a raw file).
    line : int, optional
        The line in the file (line 1 is a CSV file's header).
    channel : str, optional
        The canonical signal (entry of ``[channels]``).

    Returns
    -------
    str
        The parts that are given, in the order file, run, channel, column, line; empty if none.
    """
    parts = []
    if file is not None:
        parts.append(f"file '{file}'")
    if run is not None:
        parts.append(f"run '{run}'")
    if channel is not None:
        parts.append(f"channel '{channel}'")
    if column is not None:
        parts.append(f"column '{column}'")
    if line is not None:
        parts.append(f"line {line}")
    return ", ".join(parts)


class TunnelidError(Exception):
    """Base class of every error tunnelid raises on purpose."""


class InputError(TunnelidError, ValueError):
    """A bad input: the message names the file, run, column or line.

    Parameters
    ----------
    message : str
        What is wrong, in one sentence.
    file, run, column, line, channel : optional
        Where it is wrong; put in front of the message.
    """

    def __init__(self, message: str, *, file=None, run=None, column=None, line=None, channel=None):
        # one line whatever a library put in its message (pyarrow's span several lines)
        message = " ".join(part.strip() for part in str(message).splitlines() if part.strip())
        self.file, self.run, self.column, self.line, self.channel = file, run, column, line, channel
        self.message = message  # without the location, for a caller that re-raises with more of it
        loc = where(file=file, run=run, column=column, line=line, channel=channel)
        super().__init__(f"{loc}: {message}" if loc else message)


class CampaignError(InputError):
    """campaign.toml or runs.csv is malformed or inconsistent."""


class ChannelError(InputError):
    """A channel map entry, a unit or a raw-file column is wrong or missing."""


class DataError(InputError):
    """The recorded data cannot be reduced (NaN gaps, no motion, too short, unsettled...)."""


class OptionError(TunnelidError, ValueError):
    """An option given by the caller is invalid (never a warning)."""


class IdentificationError(TunnelidError, RuntimeError):
    """An identification step could not produce a trustworthy result."""


class PlausibilityWarning(UserWarning):
    """Legal but suspicious data (e.g. an angle that does not look like radians)."""


class OutputError(TunnelidError, ValueError):
    """The output folder cannot be used (a file, not writable, a foreign folder, exists without
    ``--overwrite``); the message names the path."""
