"""Writing a campaign folder in the contract's format (used by the virtual tunnel).

The inverse of :mod:`tunnelid.io.campaign`: canonical signals (SI, tunnel axes, loads per unit
span) are turned into the lab's raw columns (units, signs, loads split over several balances,
body axes), and campaign.toml and runs.csv are written. Reading the folder back with
:func:`tunnelid.io.campaign.read_campaign` gives the canonical signals again.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from tunnelid.io.units import to_si_factor
from tunnelid.records.campaign import CANONICAL_SIGNALS, SPAN_LOADS

__all__ = ["SyntheticRun", "write_campaign", "dumps_toml"]


@dataclass(frozen=True)
class SyntheticRun:
    """One run to write: its runs.csv row and its canonical signals.

    Attributes
    ----------
    row : dict
        The runs.csv row (run_id, kind, file, dof, ...); ``file`` is relative to the campaign.
    signals : dict of str to ndarray
        Canonical signals including ``time`` (SI, tunnel axes, tunnel loads per unit span; u and w
        may include the mean).
    shares : dict of str to sequence of float
        For channels summed from several columns: each column's share of the total.
    body_angle : ndarray, optional
        The true angle of attack the body-axis balance turns with [rad]; by default the one the
        campaign's settings imply (mean angle + pitch, or pitch alone when it is the total angle).
    """

    row: dict
    signals: dict
    shares: dict = field(default_factory=dict)
    body_angle: np.ndarray | None = None


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(v)}" for k, v in value.items()) + " }"
    raise TypeError(f"cannot write {type(value).__name__} to TOML")


def dumps_toml(document: dict) -> str:
    """Serialise a two-level dict (scalars, then tables of scalars/inline tables) to TOML.

    Parameters
    ----------
    document : dict
        Scalars and tables (dicts) of scalars or inline tables.

    Returns
    -------
    str
        TOML text, ending with a newline.
    """
    lines = []
    for key, value in document.items():
        if not isinstance(value, dict):
            lines.append(f"{key} = {_toml_value(value)}")
    for key, value in document.items():
        if isinstance(value, dict):
            lines.append("")
            lines.append(f"[{key}]")
            for inner_key, inner in value.items():
                lines.append(f"{inner_key} = {_toml_value(inner)}")
    return "\n".join(lines) + "\n"


def _to_raw(name: str, canonical: np.ndarray, spec: dict, shares) -> dict[str, np.ndarray]:
    kind = CANONICAL_SIGNALS[name]
    factor = to_si_factor(spec["unit"], kind) * spec.get("sign", 1)
    total = canonical / factor
    columns = spec.get("columns", [spec.get("column")])
    if len(columns) == 1:
        return {columns[0]: total}
    shares = np.asarray(shares if shares is not None else np.full(len(columns), 1.0 / len(columns)), float)
    if len(shares) != len(columns) or not math.isclose(shares.sum(), 1.0, rel_tol=1e-12):
        raise ValueError(f"shares of channel '{name}' must be {len(columns)} numbers summing to 1")
    return {column: share * total for column, share in zip(columns, shares)}


def write_campaign(folder, *, settings: dict, channels: dict, runs, file_format: str = "csv",
                   single_precision: bool = False) -> Path:
    """Write a campaign folder.

    Parameters
    ----------
    folder : path
        Created if needed; campaign.toml, runs.csv and the raw files are (over)written.
    settings : dict
        campaign.toml content without [channels] (title, [model], [air], [balance], ...).
    channels : dict
        The lab channel map, as in campaign.toml [channels].
    runs : sequence of SyntheticRun
    file_format : {"csv", "parquet"}
        Raw file format (the ``file`` of each row gets the matching suffix).
    single_precision : bool
        Store raw columns as 32-bit floats (as many acquisition systems do; halves the size).

    Returns
    -------
    Path
        The campaign folder.
    """
    if file_format not in ("csv", "parquet"):
        raise ValueError(f"file_format must be 'csv' or 'parquet', got {file_format!r}")
    folder = Path(folder)
    (folder / "data").mkdir(parents=True, exist_ok=True)
    document = {**settings, "channels": channels}
    (folder / "campaign.toml").write_text(dumps_toml(document), encoding="utf-8")
    span = settings.get("model", {}).get("span_m")
    body_axes = settings.get("balance", {}).get("axes", "wind") == "body"
    total_angle = settings.get("balance", {}).get("pitch_is_total_angle", False)
    rows = []
    for run in runs:
        row = dict(run.row)
        stem = Path(row["file"]).with_suffix("")
        row["file"] = str(stem) + (".csv" if file_format == "csv" else ".parquet")
        signals = {k: np.asarray(v, dtype=float) for k, v in run.signals.items()}
        if span is not None:
            for name in SPAN_LOADS:
                if name in signals:
                    signals[name] = signals[name] * span
        if body_axes and "lift" in signals and "drag" in signals:
            mean = math.radians(float(row.get("mean_angle_deg") or 0.0))
            pitch = signals.get("pitch", 0.0)
            theta = pitch if total_angle else mean + pitch
            if run.body_angle is not None:
                theta = np.asarray(run.body_angle, dtype=float)
            drag, lift = signals["drag"], signals["lift"]
            # inverse of the reader's body-to-wind rotation
            signals["drag"] = drag * np.cos(theta) - lift * np.sin(theta)
            signals["lift"] = drag * np.sin(theta) + lift * np.cos(theta)
        columns = {}
        for name, values in signals.items():
            if name not in channels:
                continue
            columns.update(_to_raw(name, values, channels[name], run.shares.get(name)))
        frame = pd.DataFrame(columns)
        if single_precision:
            time_columns = channels["time"].get("columns", [channels["time"].get("column")])
            frame = frame.astype({c: "float32" for c in frame.columns if c not in time_columns})
        target = folder / row["file"]
        target.parent.mkdir(parents=True, exist_ok=True)
        if file_format == "csv":
            frame.to_csv(target, index=False, float_format="%.9g")
        else:
            frame.to_parquet(target, index=False)
        rows.append(row)
    pd.DataFrame(rows).to_csv(folder / "runs.csv", index=False)
    return folder
