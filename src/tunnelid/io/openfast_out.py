"""OpenFAST / FAST v8 time-series outputs: text ``.out`` and binary ``.outb``.

The binary layout (FAST v8 ``WrBinFAST``, OpenFAST ``WrBinFAST``; little-endian) is::

    int16    FileID                      1, 2, 3 or 4 (below)
    int16    ChanLen                     FileID 4 only: characters per name and unit
    int32    NumOutChans                 channels without the time channel
    int32    NT                          time steps
    float64  TimeScl, TimeOff            FileID 1 (time packed as int32)
    float64  TimeOut1, TimeIncr          FileID 2, 3, 4 (uniform time)
    float32  ColScl[NumOutChans], ColOff[NumOutChans]    compressed files (FileID 1, 2, 4)
    int32    LenDesc ; char DescStr[LenDesc]
    char     ChanName[NumOutChans + 1][ChanLen]          the first is the time channel
    char     ChanUnit[NumOutChans + 1][ChanLen]          "(m)", "(deg)", ...
    int32    PackedTime[NT]              FileID 1 only
    int16    PackedData[NT][NumOutChans] compressed; float64 for FileID 3

with ``value = (packed - ColOff) / ColScl`` and ``time = (packed_time - TimeOff) / TimeScl``.
FileID 1 = with time, 2 = without time, 3 = without time and not compressed, 4 = without time with
a variable channel-name length (OpenFAST ≥ 2.x); ChanLen is 10 for FileID 1-3.
Reference: the layout written by FAST v8's ``NWTC_IO.f90`` ``WrBinFAST`` (Jonkman & Jonkman,
FAST v8.16 User's Guide, NREL 2016); read here from the file format alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tunnelid.errors import DataError

__all__ = ["OpenFastOutput", "read_openfast_output", "read_outb", "read_out", "write_out", "FILE_IDS"]

#: The FileIDs understood and what they mean.
FILE_IDS = {
    1: "with time channel, int16 compressed",
    2: "without time channel (uniform steps), int16 compressed",
    3: "without time channel (uniform steps), float64 not compressed",
    4: "without time channel, variable name length, int16 compressed",
}


@dataclass(frozen=True)
class OpenFastOutput:
    """One OpenFAST time series as written (the file's own units, no conversion).

    Attributes
    ----------
    time : ndarray
        Time. [s]
    channels : dict of str to ndarray
        Every output channel by its name (e.g. ``PtfmPitch``), without the time channel.
    units : dict of str to str
        The unit of each channel without parentheses (``deg``, ``m``, ``kN-m``).
    description : str
        The file's description line.
    file_id : int or None
        The binary FileID (None for a text file).
    """

    time: np.ndarray
    channels: dict
    units: dict
    description: str = ""
    file_id: int | None = None


def _strip_unit(text: str) -> str:
    text = text.strip()
    if text.startswith("(") and text.endswith(")"):
        text = text[1:-1]
    return text.strip()


class _Reader:
    def __init__(self, data: bytes, path: Path):
        self.data, self.position, self.path = data, 0, path

    def take(self, dtype: str, count: int = 1) -> np.ndarray:
        size = np.dtype(dtype).itemsize * count
        if self.position + size > len(self.data):
            raise DataError(f"truncated .outb file: needs {size} bytes at offset {self.position}, "
                            f"the file has {len(self.data)}", file=str(self.path))
        values = np.frombuffer(self.data, dtype=dtype, count=count, offset=self.position)
        self.position += size
        return values


def read_outb(path) -> OpenFastOutput:
    """Read a FAST v8 / OpenFAST binary output file (``.outb``).

    Parameters
    ----------
    path : str or Path
        ``.outb`` file.

    Returns
    -------
    OpenFastOutput
        Time [s], channels and their units.

    Raises
    ------
    DataError
        An unknown FileID, a truncated file, or a header that cannot be right.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as error:
        raise DataError(f"cannot be read: {error.strerror}", file=str(path)) from None
    reader = _Reader(data, path)
    file_id = int(reader.take("<i2")[0])
    if file_id not in FILE_IDS:
        known = "; ".join(f"{k} = {v}" for k, v in FILE_IDS.items())
        raise DataError(f"unknown .outb FileID {file_id} (known: {known}); not a FAST v8/OpenFAST binary "
                        "output or a newer format", file=str(path))
    name_length = int(reader.take("<i2")[0]) if file_id == 4 else 10
    n_channels = int(reader.take("<i4")[0])
    n_steps = int(reader.take("<i4")[0])
    if not (0 < n_channels < 100_000 and 0 < n_steps < 10**9 and 0 < name_length < 1000):
        raise DataError(f"implausible header (FileID {file_id}, {n_channels} channels, {n_steps} steps)",
                        file=str(path))
    first, second = (float(v) for v in reader.take("<f8", 2))
    if not (math.isfinite(first) and math.isfinite(second)) or (file_id == 1 and first == 0):
        raise DataError(f"implausible time scale/offset ({first!r}, {second!r}): damaged header", file=str(path))
    compressed = file_id != 3
    if compressed:
        with np.errstate(invalid="ignore"):  # a damaged file may hold signalling NaNs; checked below
            scale = reader.take("<f4", n_channels).astype(float)
            offset = reader.take("<f4", n_channels).astype(float)
        if not (np.all(np.isfinite(scale)) and np.all(scale != 0) and np.all(np.isfinite(offset))):
            raise DataError("a channel scale is zero or not finite, or an offset not finite: damaged header",
                            file=str(path))
    description_length = int(reader.take("<i4")[0])
    if not 0 <= description_length < 100_000:
        raise DataError(f"implausible description length {description_length}", file=str(path))
    description = reader.take("S1", description_length).tobytes().decode("latin-1").strip()
    text = reader.take("S1", 2 * (n_channels + 1) * name_length).tobytes().decode("latin-1")
    fields = [text[i:i + name_length].strip() for i in range(0, len(text), name_length)]
    names, units = fields[: n_channels + 1], [_strip_unit(u) for u in fields[n_channels + 1:]]
    if file_id == 1:
        packed_time = reader.take("<i4", n_steps).astype(float)
        time = (packed_time - second) / first
    else:
        time = first + second * np.arange(n_steps)
    if compressed:
        packed = reader.take("<i2", n_steps * n_channels).reshape(n_steps, n_channels).astype(float)
        values = (packed - offset) / scale
    else:
        values = reader.take("<f8", n_steps * n_channels).reshape(n_steps, n_channels).copy()
    if reader.position != len(data):
        raise DataError(f"{len(data) - reader.position} bytes left after the data: not a FileID {file_id} file",
                        file=str(path))
    channels = {name: values[:, i].copy() for i, name in enumerate(names[1:])}
    return OpenFastOutput(time=time, channels=channels, units=dict(zip(names[1:], units[1:])),
                          description=description, file_id=file_id)


def read_out(path) -> OpenFastOutput:
    """Read an OpenFAST text output (``.out``): header lines, a name line starting with ``Time``,
    a unit line, then numbers (tab or space separated).

    Parameters
    ----------
    path : str or Path
        ``.out`` file.

    Returns
    -------
    OpenFastOutput
        Time [s], channels and their units.
    """
    path = Path(path)
    try:
        lines = path.read_text(encoding="latin-1").splitlines()
    except OSError as error:
        raise DataError(f"cannot be read: {error.strerror}", file=str(path)) from None
    start = next((i for i, line in enumerate(lines) if line.split() and line.split()[0] == "Time"), None)
    if start is None or start + 1 >= len(lines):
        raise DataError("no channel-name line starting with 'Time': not an OpenFAST .out file", file=str(path))
    names = lines[start].split()
    units = [_strip_unit(u) for u in lines[start + 1].split()]
    if len(units) != len(names):
        raise DataError(f"{len(names)} channel names but {len(units)} units", file=str(path), line=start + 2)
    rows = []
    for number, line in enumerate(lines[start + 2:], start=start + 3):
        if not line.strip():
            continue
        parts = line.split()
        if len(parts) != len(names):
            raise DataError(f"{len(parts)} values, expected {len(names)}", file=str(path), line=number)
        try:
            rows.append([float(p) for p in parts])
        except ValueError:
            raise DataError("a value is not a number", file=str(path), line=number) from None
    if not rows:
        raise DataError("no data rows", file=str(path))
    values = np.array(rows)
    description = "\n".join(line.strip() for line in lines[:start] if line.strip())
    return OpenFastOutput(time=values[:, 0], channels={n: values[:, i] for i, n in enumerate(names) if i},
                          units=dict(zip(names[1:], units[1:])), description=description)


def write_out(path, output: OpenFastOutput) -> Path:
    """Write an OpenFAST-style text ``.out`` (tab separated, units in parentheses).

    Parameters
    ----------
    path : str or Path
        File to write.
    output : OpenFastOutput
        Time [s], channels and their units.

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    names = list(output.channels)
    lines = [output.description or "Written by tunnelid", "", "", "",
             "\t".join(["Time", *names]), "\t".join(["(s)", *[f"({output.units[n]})" for n in names]])]
    table = np.column_stack([output.time, *[output.channels[n] for n in names]])
    lines.extend("\t".join(f"{v:.9E}" for v in row) for row in table)
    path.write_text("\n".join(lines) + "\n", encoding="latin-1")
    return path


def read_openfast_output(path) -> OpenFastOutput:
    """Read ``.outb`` (binary) or ``.out`` (text) by the file's suffix.

    Parameters
    ----------
    path : str or Path
        ``.outb`` or ``.out`` file.

    Returns
    -------
    OpenFastOutput
        Time [s], channels and their units.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".outb":
        return read_outb(path)
    if suffix == ".out":
        return read_out(path)
    raise DataError(f"not an OpenFAST output (expected .out or .outb, got '{suffix}')", file=str(path))

