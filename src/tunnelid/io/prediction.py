"""Numerical predictions of platform motion for ``tunnelid check hil`` (full scale, SI).

Sources (spec: campaign-format.md, "HIL runs"):

- OpenFAST ``.out`` / ``.outb``: PtfmSurge, PtfmSway, PtfmHeave [m], PtfmRoll, PtfmPitch,
  PtfmYaw [deg], Wave1Elev [m] (other names through a prediction map);
- the floater simulation's ``motions.csv`` (``time_s, surge, sway, heave, roll, pitch, yaw,
  wave_elevation``; m, rad), recognised by its columns;
- any CSV with a prediction map ``signal=column:unit,...`` (e.g.
  ``time=t:s,surge=x:m,pitch=theta:deg``).

Every unit is checked against the kind of the signal (a length in deg is an error); degrees
become radians here.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from tunnelid.conventions import RIGID_BODY_DOFS, ROTATIONS
from tunnelid.errors import ChannelError, DataError, OptionError
from tunnelid.io.validate import check_csv_header
from tunnelid.io.openfast_out import read_openfast_output
from tunnelid.io.units import UNIT_FACTORS, normalise_unit, to_si_factor

__all__ = ["Prediction", "load_prediction", "parse_prediction_map", "OPENFAST_CHANNELS", "PREDICTION_SIGNALS"]

DOFS = RIGID_BODY_DOFS
#: Canonical prediction signals and their kind of quantity.
PREDICTION_SIGNALS = {"time": "time", **{d: ("angle" if d in ROTATIONS else "length") for d in DOFS},
                      "wave_elevation": "length"}
#: Default OpenFAST channel of each signal.
OPENFAST_CHANNELS = {"surge": "PtfmSurge", "sway": "PtfmSway", "heave": "PtfmHeave", "roll": "PtfmRoll",
                     "pitch": "PtfmPitch", "yaw": "PtfmYaw", "wave_elevation": "Wave1Elev"}
_MOTIONS_COLUMNS = ("time_s", *DOFS)


@dataclass(frozen=True)
class Prediction:
    """A full-scale prediction: time [s] and signals [m, rad] by canonical name."""

    time: np.ndarray
    signals: dict
    source: str
    channels: dict

    def require(self, names) -> None:
        """Raise :class:`~tunnelid.errors.ChannelError` unless every signal of ``names`` is present.

        Parameters
        ----------
        names : iterable of str
            Signal names the caller needs.
        """
        missing = [n for n in names if n not in self.signals]
        if missing:
            raise ChannelError(f"the prediction has no {', '.join(missing)} (it has: "
                               f"{', '.join(self.signals) or 'nothing'})", file=self.source)


def parse_prediction_map(text: str | None) -> dict:
    """``"time=t:s,surge=x:m,pitch=th:deg"`` -> {signal: (column, unit or None)}.

    Parameters
    ----------
    text : str or None
        Comma-separated ``signal=column[:unit]`` entries (the ``--prediction-map`` option).

    Returns
    -------
    dict
        signal -> (column, unit or None); empty for None or blank text.
    """
    if text is None or not str(text).strip():
        return {}
    mapping = {}
    for item in str(text).split(","):
        if "=" not in item:
            raise OptionError(f"--prediction-map entry '{item.strip()}' is not signal=column[:unit]")
        signal, target = (part.strip() for part in item.split("=", 1))
        if signal not in PREDICTION_SIGNALS:
            raise OptionError(f"--prediction-map: unknown signal '{signal}'; expected one of "
                              f"{', '.join(PREDICTION_SIGNALS)}")
        column, _, unit = target.partition(":")
        if not column.strip():
            raise OptionError(f"--prediction-map: signal '{signal}' has no column")
        mapping[signal] = (column.strip(), unit.strip() or None)
    return mapping


def _factor(signal: str, unit: str, source: str, column: str) -> float:
    kind = PREDICTION_SIGNALS[signal]
    try:
        return to_si_factor(unit, kind)
    except KeyError:
        raise ChannelError(f"unknown unit '{unit}' (known: {', '.join(UNIT_FACTORS)})", file=source,
                           channel=signal, column=column) from None
    except ValueError:
        raise ChannelError(f"unit '{unit}' is not a unit of {kind.replace('_', ' ')}: different units than "
                           f"the prediction needs for {signal}", file=source, channel=signal, column=column) from None


def _check_time(time: np.ndarray, source: str, column: str) -> None:
    if time.size < 4 or not np.isfinite(time).all():
        raise DataError("the time column must hold at least 4 finite values", file=source, column=column)
    steps = np.diff(time)
    if (steps <= 0).any():
        raise DataError(f"time is not strictly increasing (row {int(np.argmax(steps <= 0)) + 2})",
                        file=source, column=column)


def _from_openfast(path: Path, mapping: dict, signals, optional) -> Prediction:
    output = read_openfast_output(path)
    source = str(path)
    channels = {name: (OPENFAST_CHANNELS[name], None) for name in OPENFAST_CHANNELS}
    channels.update({k: v for k, v in mapping.items() if k != "time"})
    result, used = {}, {}
    present_optional = [n for n in optional if n not in signals and channels[n][0] in output.channels]
    for name in [*signals, *present_optional]:
        column, expected_unit = channels[name]
        if column not in output.channels:
            raise ChannelError(f"the prediction has no channel '{column}' for {name} (it has "
                               f"{len(output.channels)} channels, e.g. {', '.join(list(output.channels)[:8])})",
                               file=source, channel=name, column=column)
        unit = output.units.get(column, "")
        if expected_unit is not None and normalise_unit(expected_unit) != normalise_unit(unit):
            raise ChannelError(f"the map says '{expected_unit}' but the file says '{unit}'", file=source,
                               channel=name, column=column)
        result[name] = output.channels[column] * _factor(name, unit, source, column)
        used[name] = f"{column} [{unit}]"
    _check_time(output.time, source, "Time")
    return Prediction(time=np.asarray(output.time, dtype=float), signals=result, source=source, channels=used)


def _from_csv(path: Path, mapping: dict, signals, optional) -> Prediction:
    source = str(path)
    try:
        check_csv_header(path, error_type=DataError)
        frame = pd.read_csv(path, encoding="utf-8-sig")
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as error:
        raise DataError(f"cannot be read as CSV: {error}", file=source) from None
    frame.columns = [str(c).strip() for c in frame.columns]
    if not mapping:
        if not set(_MOTIONS_COLUMNS) <= set(frame.columns):
            raise ChannelError("a CSV prediction needs --prediction-map (signal=column:unit,...) unless it is a "
                               f"floater motions.csv with columns {', '.join(_MOTIONS_COLUMNS)}; it has "
                               f"{', '.join(frame.columns)}", file=source)
        mapping = {"time": ("time_s", "s"), **{d: (d, "rad" if PREDICTION_SIGNALS[d] == "angle" else "m") for d in DOFS}}
        if "wave_elevation" in frame.columns:
            mapping["wave_elevation"] = ("wave_elevation", "m")
    if "time" not in mapping:
        raise OptionError("--prediction-map must name the time column (time=column:s)")
    result, used = {}, {}
    wanted = list(signals) + [s for s in optional if s in mapping and s not in signals]
    for name in ["time", *wanted]:
        if name not in mapping:
            raise ChannelError(f"the prediction map has no entry for {name}", file=source, channel=name)
        column, unit = mapping[name]
        if unit is None:
            raise OptionError(f"--prediction-map: give the unit of {name} (e.g. {name}={column}:"
                              f"{'deg' if PREDICTION_SIGNALS[name] == 'angle' else 'm'})")
        if column not in frame.columns:
            raise ChannelError(f"column '{column}' is not in the file (it has: {', '.join(frame.columns)})",
                               file=source, channel=name, column=column)
        values = pd.to_numeric(frame[column], errors="coerce").to_numpy(dtype=float)
        if np.isnan(values).any():
            raise DataError("empty or non-numeric cells", file=source, column=column,
                            line=int(np.argmax(np.isnan(values))) + 2)
        result[name] = values * _factor(name, unit, source, column)
        used[name] = f"{column} [{unit}]"
    time = result.pop("time")
    _check_time(time, source, mapping["time"][0])
    used.pop("time")
    return Prediction(time=time, signals=result, source=source, channels=used)


def load_prediction(path, *, signals=DOFS, optional=("wave_elevation",), prediction_map: str | dict | None = None
                    ) -> Prediction:
    """Load a full-scale prediction.

    Parameters
    ----------
    path : path
        ``.out``, ``.outb`` or ``.csv``.
    signals : sequence of str
        Required signals (a missing one is a ChannelError naming it).
    optional : sequence of str
        Loaded when present (OpenFAST: when the channel exists; CSV: when mapped).
    prediction_map : str or dict, optional
        ``signal=column:unit`` pairs (:func:`parse_prediction_map`).

    Returns
    -------
    Prediction
        SI (m, rad, s).
    """
    path = Path(path)
    if not path.is_file():
        raise DataError("prediction file does not exist", file=str(path))
    mapping = parse_prediction_map(prediction_map) if not isinstance(prediction_map, dict) else dict(prediction_map)
    bad = [s for s in signals if s not in PREDICTION_SIGNALS]
    if bad:
        raise OptionError(f"unknown prediction signal(s) {', '.join(bad)}")
    suffix = path.suffix.lower()
    if suffix in (".out", ".outb"):
        return _from_openfast(path, mapping, signals, optional)
    if suffix == ".csv":
        return _from_csv(path, mapping, signals, optional)
    raise DataError(f"unknown prediction format '{suffix}' (expected .out, .outb or .csv)", file=str(path))
