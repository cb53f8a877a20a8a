"""Reading a campaign folder (campaign.toml, runs.csv, raw CSV/Parquet files) into records.

The contract is ``spec/campaign-format.md``; extensions are documented in docs/campaign-format.md.
This is the only code that knows the lab's units and signs, summed balance columns, balance axes
and the raw-file formats: what leaves it is canonical (SI, tunnel axes, loads per unit span).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

try:  # Python 3.11+
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

from tunnelid.errors import CampaignError, ChannelError, DataError
from tunnelid.io.units import UNIT_FACTORS, to_si_factor
from tunnelid.records.campaign import (
    CANONICAL_SIGNALS,
    DOFS,
    RUN_KINDS,
    SPAN_LOADS,
    Campaign,
    ChannelSpec,
    ModelGeometry,
    Run,
    RunInfo,
)

__all__ = ["read_campaign", "load_run", "read_raw_columns", "air_density_dry"]

#: Specific gas constant of dry air [J/(kg K)] (ISO 2533).
GAS_CONSTANT_DRY_AIR = 287.05
_RUN_COLUMNS = ("run_id", "kind", "file", "dof", "frequency_hz", "amplitude", "mean_angle_deg",
                "wind_speed_m_s", "tare_run", "decay_run", "sweep")
_NUMERIC_RUN_COLUMNS = ("frequency_hz", "amplitude", "mean_angle_deg", "wind_speed_m_s")
_RAW_SUFFIXES = (".csv", ".parquet", ".pq")


def air_density_dry(*, temperature_c: float, pressure_pa: float) -> float:
    """Density of dry air from the ideal gas law, rho = p / (R_d T). [kg/m^3]

    Parameters
    ----------
    temperature_c : float
        Air temperature. [°C]
    pressure_pa : float
        Static pressure. [Pa]

    Returns
    -------
    float
        Dry-air density rho. [kg/m^3]
    """
    return pressure_pa / (GAS_CONSTANT_DRY_AIR * (temperature_c + 273.15))


# ----------------------------------------------------------------------------- campaign.toml
def _positive(table: dict, key: str, where: str, *, required: bool = False):
    value = table.get(key)
    if value is None:
        if required:
            raise CampaignError(f"{where} has no '{key}'", file="campaign.toml")
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise CampaignError(f"{where} '{key}' must be a positive number, got {value!r}", file="campaign.toml")
    return float(value)


def _parse_model(settings: dict) -> ModelGeometry | None:
    table = settings.get("model")
    if table is None:
        return None
    if not isinstance(table, dict):
        raise CampaignError("[model] must be a table", file="campaign.toml")
    keys = ("chord_m", "span_m", "depth_m", "mass_kg_per_m", "inertia_kg_m2_per_m")
    unknown = sorted(set(table) - set(keys))
    if unknown:
        raise CampaignError(f"[model] has unknown key(s) {', '.join(unknown)}; expected {', '.join(keys)}",
                            file="campaign.toml")
    return ModelGeometry(**{key: _positive(table, key, "[model]") for key in keys})


def _parse_density(settings: dict) -> float | None:
    table = settings.get("air")
    if table is None:
        return None
    if "density_kg_m3" in table:
        if "temperature_c" in table or "pressure_pa" in table:
            raise CampaignError("[air] gives density_kg_m3 and temperature/pressure: give one or the other",
                                file="campaign.toml")
        return _positive(table, "density_kg_m3", "[air]")
    if "temperature_c" in table or "pressure_pa" in table:
        pressure = _positive(table, "pressure_pa", "[air]", required=True)
        temperature = table.get("temperature_c")
        if isinstance(temperature, bool) or not isinstance(temperature, (int, float)) or not -60 < temperature < 80:
            raise CampaignError(f"[air] 'temperature_c' must be a temperature in °C, got {temperature!r}",
                                file="campaign.toml")
        return air_density_dry(temperature_c=float(temperature), pressure_pa=pressure)
    return None


def _parse_channels(settings: dict) -> dict[str, ChannelSpec]:
    table = settings.get("channels", {})
    if not isinstance(table, dict):
        raise CampaignError("[channels] must be a table", file="campaign.toml")
    channels = {}
    for name, entry in table.items():
        if name not in CANONICAL_SIGNALS:
            raise ChannelError(f"unknown canonical signal; expected one of {', '.join(sorted(CANONICAL_SIGNALS))}",
                               file="campaign.toml", channel=name)
        if not isinstance(entry, dict):
            raise ChannelError("must be a table like { column = \"t\", unit = \"s\" }", file="campaign.toml", channel=name)
        if ("column" in entry) == ("columns" in entry):
            raise ChannelError("give exactly one of 'column' or 'columns'", file="campaign.toml", channel=name)
        columns = entry.get("columns", [entry.get("column")])
        if isinstance(columns, str):
            columns = [columns]
        if not columns or not all(isinstance(c, str) and c for c in columns):
            raise ChannelError("column names must be non-empty strings", file="campaign.toml", channel=name)
        if "unit" not in entry:
            raise ChannelError("has no 'unit'", file="campaign.toml", channel=name)
        unit = entry["unit"]
        kind = CANONICAL_SIGNALS[name]
        try:
            scale = to_si_factor(unit, kind)
        except KeyError:
            raise ChannelError(f"unknown unit '{unit}'; known units: {', '.join(UNIT_FACTORS)}",
                               file="campaign.toml", channel=name) from None
        except ValueError as error:
            raise ChannelError(str(error), file="campaign.toml", channel=name) from None
        sign = entry.get("sign", 1)
        if sign not in (1, -1) or isinstance(sign, bool):
            raise ChannelError(f"'sign' must be 1 or -1, got {sign!r}", file="campaign.toml", channel=name)
        unknown = sorted(set(entry) - {"column", "columns", "unit", "sign"})
        if unknown:
            raise ChannelError(f"unknown key(s) {', '.join(unknown)}", file="campaign.toml", channel=name)
        channels[name] = ChannelSpec(name=name, columns=tuple(columns), unit=str(unit), sign=float(sign), scale=scale)
    return channels


def _read_toml(path: Path) -> dict:
    if not path.is_file():
        raise CampaignError("the campaign folder has no campaign.toml", file=str(path))
    try:
        with open(path, "rb") as handle:
            return tomllib.load(handle)
    except tomllib.TOMLDecodeError as error:
        raise CampaignError(f"not valid TOML: {error}", file=str(path)) from None


# ----------------------------------------------------------------------------- runs.csv
def _optional_text(value: str) -> str | None:
    value = value.strip()
    return value or None


def _parse_number(value: str, column: str, line: int) -> float | None:
    value = value.strip()
    if not value:
        return None
    try:
        number = float(value)
    except ValueError:
        raise CampaignError(f"'{value}' is not a number", file="runs.csv", line=line, column=column) from None
    if not math.isfinite(number):
        raise CampaignError(f"'{value}' is not a finite number", file="runs.csv", line=line, column=column)
    return number


def _parse_runs(root: Path) -> tuple[RunInfo, ...]:
    path = root / "runs.csv"
    if not path.is_file():
        raise CampaignError("the campaign folder has no runs.csv", file=str(path))
    try:
        table = pd.read_csv(path, dtype=str, keep_default_na=False, skipinitialspace=True)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as error:
        raise CampaignError(f"cannot be read as CSV: {error}", file=str(path)) from None
    table.columns = [str(c).strip() for c in table.columns]
    for column in ("run_id", "kind", "file"):
        if column not in table.columns:
            raise CampaignError(f"has no '{column}' column (columns: {', '.join(table.columns)})",
                                file=str(path), column=column)
    runs = []
    for index, row in enumerate(table.to_dict("records")):
        line = index + 2
        run_id = row["run_id"].strip()
        if not run_id:
            raise CampaignError("empty run_id", file=str(path), line=line, column="run_id")
        kind = row["kind"].strip()
        if kind not in RUN_KINDS:
            raise CampaignError(f"unknown kind '{kind}'; expected one of {', '.join(RUN_KINDS)}",
                                file=str(path), line=line, column="kind")
        file = row["file"].strip()
        if not file:
            raise CampaignError("empty file", file=str(path), line=line, column="file")
        raw = root / file
        if raw.suffix.lower() not in _RAW_SUFFIXES:
            raise CampaignError(f"raw file '{file}' is not CSV or Parquet", file=str(path), line=line, column="file")
        if not raw.is_file():
            raise CampaignError(f"raw file '{file}' does not exist", file=str(path), line=line, column="file")
        numbers = {c: _parse_number(row.get(c, ""), c, line) for c in _NUMERIC_RUN_COLUMNS}
        dof = _optional_text(row.get("dof", ""))
        if kind in ("forced", "tare", "viv", "decay"):
            if dof not in DOFS:
                raise CampaignError(f"a {kind} run needs dof = heave, pitch or sway, got '{dof or ''}'",
                                    file=str(path), line=line, column="dof")
        sweep = _optional_text(row.get("sweep", ""))
        if sweep is not None and sweep not in ("up", "down"):
            raise CampaignError(f"sweep must be 'up' or 'down', got '{sweep}'", file=str(path), line=line, column="sweep")
        extra = {c: row[c] for c in table.columns if c not in _RUN_COLUMNS}
        runs.append(RunInfo(
            run_id=run_id, kind=kind, file=file, line=line, dof=dof,
            frequency_hz=numbers["frequency_hz"], amplitude=numbers["amplitude"],
            mean_angle_deg=numbers["mean_angle_deg"] or 0.0, wind_speed_m_s=numbers["wind_speed_m_s"],
            tare_run=_optional_text(row.get("tare_run", "")), decay_run=_optional_text(row.get("decay_run", "")),
            sweep=sweep, extra=extra,
        ))
    if not runs:
        raise CampaignError("lists no runs", file=str(path))
    return tuple(runs)


def read_campaign(path) -> Campaign:
    """Read and validate a campaign folder (not the raw files: see :func:`load_run`).

    Parameters
    ----------
    path : str or Path
        The campaign folder holding campaign.toml and runs.csv.

    Returns
    -------
    Campaign
        The validated campaign (settings, runs, channels), raw data not yet loaded.

    Raises
    ------
    CampaignError, ChannelError
        With the file, line, column or channel at fault.
    """
    root = Path(path)
    if not root.is_dir():
        raise CampaignError("campaign folder does not exist", file=str(root))
    settings = _read_toml(root / "campaign.toml")
    balance = settings.get("balance", {})
    axes = balance.get("axes", "wind")
    if axes not in ("wind", "body"):
        raise CampaignError(f"[balance] axes must be 'wind' or 'body', got {axes!r}", file="campaign.toml")
    total = balance.get("pitch_is_total_angle", False)
    if not isinstance(total, bool):
        raise CampaignError("[balance] pitch_is_total_angle must be true or false", file="campaign.toml")
    title = settings.get("title", root.name)
    return Campaign(
        root=root, title=str(title), settings=settings, model=_parse_model(settings),
        air_density_kg_m3=_parse_density(settings), balance_axes=axes, pitch_is_total_angle=total,
        channels=_parse_channels(settings), runs=_parse_runs(root),
    )


# ----------------------------------------------------------------------------- raw files
def read_raw_columns(path: Path, columns) -> dict[str, np.ndarray]:
    """Read the named columns of a CSV or Parquet raw file as float arrays.

    Raises DataError for unreadable/truncated files or non-numeric cells (with the line), and
    ChannelError-compatible KeyError-free messages are produced by the caller for missing columns.

    Parameters
    ----------
    path : Path
        CSV or Parquet raw file.
    columns : iterable of str
        Column names to read (duplicates are read once).

    Returns
    -------
    dict of str to ndarray
        Column name -> float array, in the file's units.
    """
    columns = list(dict.fromkeys(columns))
    suffix = path.suffix.lower()
    if suffix == ".csv":
        try:
            header = pd.read_csv(path, nrows=0).columns
        except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as error:
            raise DataError(f"cannot be read as CSV: {error}", file=str(path)) from None
        present = {str(c).strip(): c for c in header}
        _check_columns(path, columns, present)
        usecols = [present[c] for c in columns]
        try:
            fast = pd.read_csv(path, usecols=usecols, engine="c", dtype=float, on_bad_lines="error")
            fast.columns = [str(c).strip() for c in fast.columns]
            return {column: fast[column].to_numpy(dtype=float) for column in columns}
        except pd.errors.ParserError as error:
            raise DataError(f"malformed or truncated CSV: {error}", file=str(path)) from None
        except ValueError:
            pass  # a non-numeric cell: read again as text to say where
        frame = pd.read_csv(path, usecols=usecols, engine="c", dtype=str, keep_default_na=False)
        frame.columns = [str(c).strip() for c in frame.columns]
        result = {}
        for column in columns:
            text = frame[column]
            values = pd.to_numeric(text, errors="coerce").to_numpy(dtype=float)
            bad = np.isnan(values) & (text.str.strip().to_numpy() != "") & ~text.str.strip().str.lower().isin(("nan",)).to_numpy()
            if bad.any():
                first = int(np.argmax(bad))
                raise DataError(f"'{text.iloc[first]}' is not a number", file=str(path), column=column, line=first + 2)
            result[column] = values
        return result
    if suffix in (".parquet", ".pq"):
        import pyarrow.parquet as pq

        import pyarrow as pa

        from tunnelid.io.provenance import read_bytes_with_digest

        try:
            # one read of the bytes for both the reduction and the provenance digest
            data = read_bytes_with_digest(path)
            parquet = pq.ParquetFile(path if data is None else pa.BufferReader(data))
            schema_names = parquet.schema_arrow.names
        except Exception as error:  # pyarrow raises several types for a corrupt footer
            raise DataError(f"cannot be read as Parquet (truncated or corrupt): {error}", file=str(path)) from None
        _check_columns(path, columns, {name: name for name in schema_names})
        try:
            table = parquet.read(columns=columns)
        except Exception as error:
            raise DataError(f"cannot be read as Parquet (truncated or corrupt): {error}", file=str(path)) from None
        result = {}
        for column in columns:
            try:
                result[column] = table.column(column).to_numpy().astype(float, copy=False)
            except (TypeError, ValueError) as error:
                raise DataError(f"not numeric: {error}", file=str(path), column=column) from None
        return result
    raise DataError("raw files must be CSV or Parquet", file=str(path))


def _check_columns(path: Path, columns, present: dict) -> None:
    for column in columns:
        if column not in present:
            raise ChannelError(f"column '{column}' is not in the file (it has: {', '.join(map(str, present))})",
                               file=str(path), column=column)


def _first_bad_line(values: np.ndarray) -> int:
    return int(np.argmax(values)) + 2  # header is line 1 (Parquet: row number + 2 as well)


def load_run(campaign: Campaign, info: RunInfo, *, signals, optional=(), allow_missing: bool = False) -> Run:
    """Load one run's raw file into canonical signals.

    Parameters
    ----------
    campaign : Campaign
    info : RunInfo
        The run (e.g. ``campaign.run("H01")``).
    signals : sequence of str
        Canonical signals the caller needs (``time`` is always loaded); a signal missing from the
        channel map or its column missing from the file is a ChannelError.
    optional : sequence of str
        Signals loaded when the channel map has them.
    allow_missing : bool
        Keep empty cells as NaN (HIL dropouts) instead of raising DataError.

    Returns
    -------
    Run
        Canonical signals: SI, tunnel axes (balance rotated from body to wind axes when
        ``[balance] axes = "body"``), tunnel loads per unit span, u and w as fluctuations.
    """
    wanted = list(dict.fromkeys(["time", *signals]))
    for name in optional:
        if name in campaign.channels and name not in wanted:
            wanted.append(name)
    rotate = campaign.balance_axes == "body" and any(name in ("lift", "drag") for name in wanted)
    if rotate:
        for name in ("lift", "drag"):
            if name not in wanted:
                wanted.append(name)
        if "pitch" in campaign.channels and "pitch" not in wanted:
            wanted.append("pitch")
    path = campaign.root / info.file
    for name in wanted:
        if name not in campaign.channels:
            raise ChannelError(f"the run needs channel '{name}' but [channels] has no such entry",
                               file="campaign.toml", run=info.run_id, channel=name)
    columns = [column for name in wanted for column in campaign.channels[name].columns]
    try:
        raw = read_raw_columns(path, columns)
    except ChannelError as error:
        channel = next(n for n in wanted if error.column in campaign.channels[n].columns)
        raise ChannelError(f"column '{error.column}' of channel '{channel}' is not in the file",
                           file=str(path), run=info.run_id, channel=channel, column=error.column) from None
    except DataError as error:
        raise DataError(str(error).split(": ", 1)[-1], file=str(path), run=info.run_id,
                        column=error.column, line=error.line) from None
    for column, values in raw.items():
        if np.isfinite(np.add.reduce(values)):
            continue  # one pass, no temporary: a NaN or an infinity anywhere makes the sum non-finite
        missing = np.isnan(values)
        if missing.all():
            raise DataError("the column holds no numbers", file=str(path), run=info.run_id, column=column)
        if missing.any() and not allow_missing:
            raise DataError("empty or NaN cells (a gap in the recording)", file=str(path), run=info.run_id,
                            column=column, line=_first_bad_line(missing))
        if not missing.any():
            bad = ~np.isfinite(values)
            raise DataError("infinite values", file=str(path), run=info.run_id, column=column,
                            line=_first_bad_line(bad))
    signals_si = {}
    for name in wanted:
        spec = campaign.channels[name]
        factor = spec.sign * spec.scale
        if len(spec.columns) == 1:
            total = raw[spec.columns[0]] * factor if factor != 1 else raw[spec.columns[0]].copy()
        else:
            total = raw[spec.columns[0]] + raw[spec.columns[1]]
            for column in spec.columns[2:]:
                total += raw[column]
            if factor != 1:
                total *= factor
        signals_si[name] = total
    time = signals_si["time"]
    if np.isnan(time).any():
        raise DataError("the time column has empty cells", file=str(path), run=info.run_id,
                        column=campaign.channels["time"].columns[0], line=_first_bad_line(np.isnan(time)))
    steps = np.diff(time)
    if (steps <= 0).any():
        first = int(np.argmax(steps <= 0))
        what = "duplicated" if steps[first] == 0 else "decreasing"
        raise DataError(f"time is {what} (not strictly increasing)", file=str(path), run=info.run_id,
                        column=campaign.channels["time"].columns[0], line=first + 3)
    span_loads = [name for name in SPAN_LOADS if name in signals_si]
    if span_loads:
        span = campaign.require_model("span_m").span_m
        for name in span_loads:
            signals_si[name] /= span
    if rotate:
        _body_to_wind(campaign, info, signals_si)
    for name in ("u", "w"):
        if name in signals_si:
            signals_si[name] = signals_si[name] - np.nanmean(signals_si[name])
    frame = pd.DataFrame({name: signals_si[name] for name in wanted}, copy=False)
    return Run(info=info, data=frame, path=path)


def _body_to_wind(campaign: Campaign, info: RunInfo, signals_si: dict) -> None:
    """Rotate the balance's drag/lift from body to wind axes by the instantaneous angle.

    Body axes turn with the model: with the angle of attack theta (nose up), the chordwise force
    F_x and the normal force F_z give D = F_x cos(theta) + F_z sin(theta) and
    L = -F_x sin(theta) + F_z cos(theta). theta = mean angle + pitch motion, or the pitch signal
    alone when ``[balance] pitch_is_total_angle = true``.
    """
    mean = math.radians(info.mean_angle_deg)
    if "pitch" in signals_si:
        theta = signals_si["pitch"] if campaign.pitch_is_total_angle else mean + signals_si["pitch"]
    else:
        theta = np.full_like(signals_si["drag"], mean)
    cos, sin = np.cos(theta), np.sin(theta)
    chordwise, normal = signals_si["drag"], signals_si["lift"]
    signals_si["drag"] = chordwise * cos + normal * sin
    signals_si["lift"] = -chordwise * sin + normal * cos
