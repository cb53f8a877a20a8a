"""Reading a campaign folder (campaign.toml, runs.csv, raw CSV/Parquet files) into records.

The contract is ``spec/campaign-format.md``; extensions are documented in docs/campaign-format.md.
This is the only code that knows the lab's units and signs, summed balance columns, balance axes
and the raw-file formats: what leaves it is canonical (SI, tunnel axes, loads per unit span).
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import fields
from pathlib import Path

import numpy as np
import pandas as pd

from tunnelid.errors import CampaignError, ChannelError, DataError
from tunnelid.io.units import UNIT_FACTORS, to_si_factor
from tunnelid.io.validate import decode_error_message, number, read_text, read_toml
from tunnelid.records.campaign import (
    CANONICAL_SIGNALS,
    DOFS,
    RUN_KINDS,
    SPAN_LOADS,
    Campaign,
    ChannelSpec,
    ModelGeometry,
    QuasiSteadyTable,
    Run,
    RunInfo,
    ScalingTable,
    TurbulenceTable,
    VivTable,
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
def _parse_model(settings: dict, file: str) -> ModelGeometry | None:
    table = settings.get("model")
    if table is None:
        return None
    if not isinstance(table, dict):
        raise CampaignError("[model] must be a table", file=file)
    keys = ("chord_m", "span_m", "depth_m", "mass_kg_per_m", "inertia_kg_m2_per_m")
    unknown = sorted(set(table) - set(keys))
    if unknown:
        raise CampaignError(f"[model] has unknown key(s) {', '.join(unknown)}; expected {', '.join(keys)}",
                            file=file)
    return ModelGeometry(**{key: number(table, key, "[model]", file=file, required=False, positive=True,
                                        error_type=CampaignError) for key in keys})


#: Plausible air density of a wind tunnel [kg/m^3]: outside it the value is not air (water is
#: ~1000, i.e. off by ~1000; g/m^3 or g/cm^3 slips give 1200 or 0.0012).
AIR_DENSITY_RANGE_KG_M3 = (0.5, 2.0)


def _parse_density(settings: dict, file: str) -> float | None:
    table = settings.get("air")
    if table is None:
        return None
    if not isinstance(table, dict):
        raise CampaignError("[air] must be a table", file=file)
    low, high = AIR_DENSITY_RANGE_KG_M3
    if "density_kg_m3" in table:
        if "temperature_c" in table or "pressure_pa" in table:
            raise CampaignError("[air] gives density_kg_m3 and temperature/pressure: give one or the other",
                                file=file)
        density = number(table, "density_kg_m3", "[air]", file=file, positive=True, error_type=CampaignError)
    elif "temperature_c" in table or "pressure_pa" in table:
        pressure = number(table, "pressure_pa", "[air]", file=file, positive=True, error_type=CampaignError)
        temperature = number(table, "temperature_c", "[air]", file=file, minimum=-60.0, maximum=80.0,
                             error_type=CampaignError)
        density = air_density_dry(temperature_c=temperature, pressure_pa=pressure)
    else:
        return None
    if not low <= density <= high:
        raise CampaignError(f"[air] density {density:.4g} kg/m^3 is not air (expected {low:g}-{high:g} kg/m^3, "
                            "about 1.2; check the unit, or pressure_pa in Pa)", file=file)
    return density


def _parse_quasi_steady(settings: dict, file: str) -> QuasiSteadyTable | None:
    table = settings.get("quasi_steady")
    if table is None:
        return None
    if not isinstance(table, dict):
        raise CampaignError("[quasi_steady] must be a table", file=file)
    keys = [f.name for f in fields(QuasiSteadyTable)]
    unknown = sorted(set(table) - set(keys))
    if unknown:
        raise CampaignError(f"[quasi_steady] has unknown key(s) {', '.join(unknown)}; expected {', '.join(keys)}",
                            file=file)
    return QuasiSteadyTable(**{key: number(table, key, "[quasi_steady]", file=file, error_type=CampaignError)
                               for key in keys})


def _parse_turbulence(settings: dict, file: str) -> TurbulenceTable | None:
    table = settings.get("turbulence")
    if table is None:
        return None
    if not isinstance(table, dict):
        raise CampaignError("[turbulence] must be a table", file=file)
    return TurbulenceTable(probe_upstream_m=number(table, "probe_upstream_m", "[turbulence]", file=file,
                                                   required=False, error_type=CampaignError))


def _parse_viv(settings: dict, file: str) -> VivTable:
    table = settings.get("viv", {})
    if not isinstance(table, dict):
        raise CampaignError("[viv] must be a table", file=file)
    choice = table.get("scruton_reference", "depth")
    if choice not in ("depth", "chord"):
        raise CampaignError(f"[viv] scruton_reference must be 'depth' or 'chord', got {choice!r}", file=file)
    return VivTable(scruton_reference=choice)


def _parse_scaling(settings: dict, file: str) -> ScalingTable | None:
    table = settings.get("scaling")
    if table is None:
        return None
    if not isinstance(table, dict):
        raise CampaignError("[scaling] must be a table", file=file)
    return ScalingTable(length_scale=number(table, "length_scale", "[scaling]", file=file, required=False,
                                            positive=True, error_type=CampaignError))


def _parse_channels(settings: dict, file: str) -> dict[str, ChannelSpec]:
    table = settings.get("channels", {})
    if not isinstance(table, dict):
        raise CampaignError("[channels] must be a table", file=file)
    channels = {}
    for name, entry in table.items():
        if name not in CANONICAL_SIGNALS:
            raise ChannelError(f"unknown canonical signal; expected one of {', '.join(sorted(CANONICAL_SIGNALS))}",
                               file=file, channel=name)
        if not isinstance(entry, dict):
            raise ChannelError("must be a table like { column = \"t\", unit = \"s\" }", file=file, channel=name)
        if ("column" in entry) == ("columns" in entry):
            raise ChannelError("give exactly one of 'column' or 'columns'", file=file, channel=name)
        columns = entry.get("columns", [entry.get("column")])
        if isinstance(columns, str):
            columns = [columns]
        if not isinstance(columns, list) or not columns or not all(isinstance(c, str) and c.strip() for c in columns):
            raise ChannelError("column names must be non-empty strings", file=file, channel=name)
        columns = [c.strip() for c in columns]
        if len(set(columns)) != len(columns):
            raise ChannelError(f"a column is listed twice in {columns} (it would be summed twice)",
                               file=file, channel=name)
        if "unit" not in entry:
            raise ChannelError("has no 'unit'", file=file, channel=name)
        unit = entry["unit"]
        if not isinstance(unit, str):
            raise ChannelError(f"'unit' must be a text like \"mm\", got {unit!r}", file=file, channel=name)
        kind = CANONICAL_SIGNALS[name]
        try:
            scale = to_si_factor(unit, kind)
        except KeyError:
            raise ChannelError(f"unknown unit '{unit}'; known units: {', '.join(UNIT_FACTORS)}",
                               file=file, channel=name) from None
        except ValueError as error:
            raise ChannelError(str(error), file=file, channel=name) from None
        sign = entry.get("sign", 1)
        if isinstance(sign, bool) or sign not in (1, -1):
            raise ChannelError(f"'sign' must be 1 or -1, got {sign!r}", file=file, channel=name)
        unknown = sorted(set(entry) - {"column", "columns", "unit", "sign"})
        if unknown:
            raise ChannelError(f"unknown key(s) {', '.join(unknown)}", file=file, channel=name)
        channels[name] = ChannelSpec(name=name, columns=tuple(columns), unit=str(unit), sign=float(sign), scale=scale)
    return channels


# ----------------------------------------------------------------------------- runs.csv
def _optional_text(value: str) -> str | None:
    value = value.strip()
    return value or None


def _parse_number(value: str, column: str, line: int, file: str) -> float | None:
    value = value.strip()
    if not value:
        return None
    try:
        number = float(value)
    except ValueError:
        raise CampaignError(f"'{value}' is not a number", file=file, line=line, column=column) from None
    if not math.isfinite(number):
        raise CampaignError(f"'{value}' is not a finite number", file=file, line=line, column=column)
    return number


#: Characters a run_id may not hold: it names output files and figures on every system.
_BAD_RUN_ID_CHARACTERS = set('/\\:*?"<>|')


def _check_run_id(run_id: str, file: str, line: int) -> None:
    bad = sorted({c for c in run_id if c in _BAD_RUN_ID_CHARACTERS or ord(c) < 32})
    if bad or run_id in (".", ".."):
        shown = " ".join(repr(c) for c in bad) or repr(run_id)
        raise CampaignError(f"run_id '{run_id}' holds {shown}, which cannot be part of a file name",
                            file=file, line=line, column="run_id")


def _delimiter_hint(header_line: str) -> str:
    for delimiter, name in ((";", "semicolons"), ("\t", "tabs")):
        if delimiter in header_line and "," not in header_line:
            return f"; the header is separated by {name}: tunnelid reads comma-separated CSV"
    return ""


def _csv_rows(path: Path, error_type) -> tuple[list[str], list[tuple[int, list[str]]]]:
    """Header and (line, fields) of a small comma-separated text table, checked field by field."""
    text = read_text(path, error_type=error_type)
    rows = []
    try:
        reader = csv.reader(io.StringIO(text, newline=""))
        records = [(reader.line_num, row) for row in reader]
    except csv.Error as error:
        raise error_type(f"cannot be read as CSV: {error}", file=str(path)) from None
    records = [(line, row) for line, row in records if any(field.strip() for field in row)]
    if not records:
        raise error_type("is empty (no header line)", file=str(path))
    header_line, header = records[0][0], [field.strip() for field in records[0][1]]
    seen = {}
    for index, name in enumerate(header):
        if name in seen:
            raise error_type(f"column '{name}' appears twice in the header (columns {seen[name] + 1} and "
                             f"{index + 1})", file=str(path), line=header_line, column=name)
        seen[name] = index
    for line, row in records[1:]:
        if len(row) != len(header):
            what = "truncated or damaged line" if len(row) < len(header) else "a stray delimiter?"
            raise error_type(f"{len(row)} fields, the header has {len(header)} ({what})",
                             file=str(path), line=line)
        rows.append((line, row))
    return header, rows


def _parse_runs(root: Path) -> tuple[RunInfo, ...]:
    path = root / "runs.csv"
    file = str(path)
    if not path.is_file():
        raise CampaignError("the campaign folder has no runs.csv", file=file)
    header, records = _csv_rows(path, CampaignError)
    for column in ("run_id", "kind", "file"):
        if column not in header:
            hint = _delimiter_hint(",".join(header)) if len(header) == 1 else ""
            raise CampaignError(f"has no '{column}' column (columns: {', '.join(header)}){hint}",
                                file=file, column=column)
    runs = []
    for line, fields_ in records:
        row = dict(zip(header, fields_))
        run_id = row["run_id"].strip()
        if not run_id:
            raise CampaignError("empty run_id", file=file, line=line, column="run_id")
        _check_run_id(run_id, file, line)
        kind = row["kind"].strip()
        if kind not in RUN_KINDS:
            raise CampaignError(f"unknown kind '{kind}'; expected one of {', '.join(RUN_KINDS)}",
                                file=file, line=line, column="kind")
        raw_file = row["file"].strip()
        if not raw_file:
            raise CampaignError("empty file", file=file, line=line, column="file")
        raw = root / raw_file
        if raw.suffix.lower() not in _RAW_SUFFIXES:
            raise CampaignError(f"raw file '{raw_file}' is not CSV or Parquet", file=file, line=line, column="file")
        if not raw.is_file():
            raise CampaignError(f"raw file '{raw_file}' does not exist", file=file, line=line, column="file")
        numbers = {c: _parse_number(row.get(c, ""), c, line, file) for c in _NUMERIC_RUN_COLUMNS}
        dof = _optional_text(row.get("dof", ""))
        if kind in ("forced", "tare", "viv", "decay"):
            if dof not in DOFS:
                raise CampaignError(f"a {kind} run needs dof = heave, pitch or sway, got '{dof or ''}'",
                                    file=file, line=line, column="dof")
        sweep = _optional_text(row.get("sweep", ""))
        if sweep is not None and sweep not in ("up", "down"):
            raise CampaignError(f"sweep must be 'up' or 'down', got '{sweep}'", file=file, line=line, column="sweep")
        extra = {c: row[c] for c in header if c not in _RUN_COLUMNS}
        runs.append(RunInfo(
            run_id=run_id, kind=kind, file=raw_file, line=line, dof=dof,
            frequency_hz=numbers["frequency_hz"], amplitude=numbers["amplitude"],
            mean_angle_deg=numbers["mean_angle_deg"] or 0.0, wind_speed_m_s=numbers["wind_speed_m_s"],
            tare_run=_optional_text(row.get("tare_run", "")), decay_run=_optional_text(row.get("decay_run", "")),
            sweep=sweep, extra=extra, runs_file=file,
        ))
    if not runs:
        raise CampaignError("lists no runs", file=file)
    return tuple(runs)


def _campaign_root(path) -> Path:
    root = Path(path)
    if root.is_file():
        if root.name.lower() == "campaign.toml":
            return root.parent  # the campaign.toml of a folder: read the folder
        raise CampaignError("is a file: give the campaign folder (holding campaign.toml and runs.csv)",
                            file=str(root))
    if not root.is_dir():
        raise CampaignError("campaign folder does not exist", file=str(root))
    return root


def read_campaign(path) -> Campaign:
    """Read and validate a campaign folder (not the raw files: see :func:`load_run`).

    Parameters
    ----------
    path : str or Path
        The campaign folder holding campaign.toml and runs.csv (its campaign.toml is accepted
        too and stands for its folder).

    Returns
    -------
    Campaign
        The validated campaign (settings, typed tables, runs, channels), raw data not yet loaded.

    Raises
    ------
    CampaignError, ChannelError
        With the file, line, column or channel at fault.
    """
    root = _campaign_root(path)
    toml_path = root / "campaign.toml"
    file = str(toml_path)
    if not toml_path.is_file():
        raise CampaignError("the campaign folder has no campaign.toml", file=file)
    settings = read_toml(toml_path, error_type=CampaignError)
    balance = settings.get("balance", {})
    if not isinstance(balance, dict):
        raise CampaignError("[balance] must be a table", file=file)
    axes = balance.get("axes", "wind")
    if axes not in ("wind", "body"):
        raise CampaignError(f"[balance] axes must be 'wind' or 'body', got {axes!r}", file=file)
    total = balance.get("pitch_is_total_angle", False)
    if not isinstance(total, bool):
        raise CampaignError("[balance] pitch_is_total_angle must be true or false", file=file)
    title = settings.get("title", root.name)
    return Campaign(
        root=root, title=str(title), settings=settings, model=_parse_model(settings, file),
        air_density_kg_m3=_parse_density(settings, file), balance_axes=axes, pitch_is_total_angle=total,
        channels=_parse_channels(settings, file), runs=_parse_runs(root),
        quasi_steady=_parse_quasi_steady(settings, file), turbulence=_parse_turbulence(settings, file),
        viv=_parse_viv(settings, file), scaling=_parse_scaling(settings, file),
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
        header_line = _csv_header(path)
        try:
            names = [name.strip() for name in next(csv.reader([header_line]))] if header_line.strip() else []
        except csv.Error as error:  # e.g. a lone carriage return inside the header line
            raise DataError(f"malformed header line: {error}", file=str(path), line=1) from None
        _check_duplicates(path, names)
        present = {name: index for index, name in enumerate(names)}
        _check_columns(path, columns, present, hint=_delimiter_hint(header_line) if len(names) == 1 else "")
        usecols = [present[c] for c in columns]
        try:
            fast = pd.read_csv(path, usecols=usecols, engine="c", dtype=float, on_bad_lines="error",
                               encoding="utf-8-sig")
            fast.columns = _names_of(fast, names, usecols)
            result = {column: fast[column].to_numpy(dtype=float) for column in columns}
        except pd.errors.ParserError as error:
            raise DataError(f"malformed or truncated CSV: {error}", file=str(path)) from None
        except UnicodeDecodeError as error:
            data = path.read_bytes()
            message, line = decode_error_message(data, error)
            raise DataError(message, file=str(path), line=line) from None
        except ValueError:
            result = _read_text_columns(path, columns, names, usecols)  # a non-numeric cell: say where
        _check_field_counts(path, len(names))
        return result
    if suffix in (".parquet", ".pq"):
        import pyarrow.parquet as pq

        try:
            parquet = pq.ParquetFile(path)
            schema_names = parquet.schema_arrow.names
        except Exception as error:  # pyarrow raises several types for a corrupt footer
            raise DataError(f"cannot be read as Parquet (truncated or corrupt): {error}", file=str(path)) from None
        _check_duplicates(path, [str(name).strip() for name in schema_names])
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


def _csv_header(path: Path) -> str:
    """The first non-blank line of a raw CSV, decoded (a byte-order mark dropped)."""
    try:
        with open(path, "rb") as handle:
            for raw in handle:
                if raw.strip():
                    break
            else:
                raise DataError("cannot be read as CSV: the file is empty", file=str(path))
    except OSError as error:
        raise DataError(f"cannot be read: {error.strerror}", file=str(path)) from None
    try:
        return raw.decode("utf-8-sig").rstrip("\r\n")
    except UnicodeDecodeError as error:
        message, _ = decode_error_message(raw, error)
        raise DataError(message.replace(" at offset", " of the header at offset"), file=str(path), line=1) from None


def _names_of(frame: pd.DataFrame, names, usecols) -> list[str]:
    """The stripped header names of the columns pandas read (in the file's order)."""
    return [names[index] for index in sorted(usecols)] if len(frame.columns) == len(usecols) else \
        [str(c).strip() for c in frame.columns]


def _read_text_columns(path: Path, columns, names, usecols) -> dict[str, np.ndarray]:
    try:
        frame = pd.read_csv(path, usecols=usecols, engine="c", dtype=str, keep_default_na=False,
                            encoding="utf-8-sig")
    except (pd.errors.ParserError, UnicodeDecodeError, ValueError) as error:
        raise DataError(f"malformed CSV: {error}", file=str(path)) from None
    frame.columns = _names_of(frame, names, usecols)
    missing = [column for column in columns if column not in frame.columns]
    if missing:
        raise DataError(f"malformed CSV header (column '{missing[0]}' not found when read as text)", file=str(path))
    result = {}
    for column in columns:
        text = frame[column]
        values = pd.to_numeric(text, errors="coerce").to_numpy(dtype=float)
        stripped = text.str.strip()
        bad = np.isnan(values) & (stripped.to_numpy() != "") & ~stripped.str.lower().isin(("nan",)).to_numpy()
        if bad.any():
            first = int(np.argmax(bad))
            raise DataError(f"'{text.iloc[first]}' is not a number", file=str(path), column=column, line=first + 2)
        result[column] = values
    return result


def _check_field_counts(path: Path, n_fields: int) -> None:
    """Every line has the header's number of fields: a short line is truncated or damaged (pandas
    would read NaN, a "gap"), a long one has a stray delimiter (pandas would drop the extra fields)."""
    data = path.read_bytes()
    if data and b'"' not in data:  # vectorised: commas per line from the positions of the line ends
        array = np.frombuffer(data, dtype=np.uint8)
        ends = np.append(np.flatnonzero(array == 10), array.size)
        commas = np.concatenate(([0], np.cumsum(array == 44)))[ends]
        starts = np.concatenate(([0], ends[:-1] + 1))
        per_line = np.diff(np.concatenate(([0], commas)))
        length = ends - starts
        carriage = (length > 0) & (array[np.clip(ends - 1, 0, array.size - 1)] == 13)
        content = (length - carriage) > 0  # a blank line, possibly with its carriage return, has no fields
        if np.all(per_line[content] == n_fields - 1):
            return
    text = data.decode("utf-8-sig", errors="replace")
    records = [(number, row) for number, row in enumerate(csv.reader(io.StringIO(text, newline="")), start=1)
               if any(field.strip() for field in row)]
    last = records[-1][0] if records else 0
    for number, row in records[1:]:
        if len(row) < n_fields:
            what = "truncated file" if number == last else "truncated or damaged line"
            raise DataError(f"{len(row)} fields, the header has {n_fields} ({what})", file=str(path), line=number)
        if len(row) > n_fields:
            raise DataError(f"{len(row)} fields, the header has {n_fields} (a stray delimiter?)",
                            file=str(path), line=number)


def _check_duplicates(path: Path, names) -> None:
    seen = {}
    for index, name in enumerate(names):
        if name in seen:
            raise ChannelError(f"column '{name}' appears twice in the header (columns {seen[name] + 1} and "
                               f"{index + 1}): which one is meant?", file=str(path), column=name)
        seen[name] = index


def _check_columns(path: Path, columns, present: dict, hint: str = "") -> None:
    for column in columns:
        if column not in present:
            shown = ", ".join(map(str, present))
            if len(shown) > 200:
                shown = shown[:197] + "..."
            error = ChannelError(f"column '{column}' is not in the file (it has: {shown}){hint}",
                                 file=str(path), column=column)
            error.hint = hint
            raise error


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
                               file=campaign.toml_file, run=info.run_id, channel=name)
    columns = [column for name in wanted for column in campaign.channels[name].columns]
    try:
        raw = read_raw_columns(path, columns)
    except ChannelError as error:
        channel = next((n for n in wanted if error.column in campaign.channels[n].columns), None)
        if channel is None or not hasattr(error, "hint"):
            raise ChannelError(error.message, file=str(path), run=info.run_id, column=error.column) from None
        hint = error.hint
        raise ChannelError(f"column '{error.column}' of channel '{channel}' is not in the file{hint}",
                           file=str(path), run=info.run_id, channel=channel, column=error.column) from None
    except DataError as error:
        raise DataError(error.message, file=str(path), run=info.run_id,
                        column=error.column, line=error.line) from None
    if min(len(values) for values in raw.values()) < 2:
        raise DataError("the recording has fewer than two samples (a header without data?)", file=str(path),
                        run=info.run_id)
    for column, values in raw.items():
        if np.isfinite(np.add.reduce(values)):
            continue  # one pass, no temporary: a NaN or an infinity anywhere makes the sum non-finite
        missing = np.isnan(values)
        if missing.all():
            raise DataError("the column holds no numbers", file=str(path), run=info.run_id, column=column)
        infinite = np.isinf(values)
        if infinite.any():  # never a dropout: an overflow or a logger's error code
            raise DataError("infinite values", file=str(path), run=info.run_id, column=column,
                            line=_first_bad_line(infinite))
        if missing.any() and not allow_missing:
            raise DataError("empty or NaN cells (a gap in the recording)", file=str(path), run=info.run_id,
                            column=column, line=_first_bad_line(missing))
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
    wind_columns = campaign.channels["wind_speed"].columns if "wind_speed" in campaign.channels else ()
    return Run(info=info, data=frame, path=path, runs_file=campaign.runs_file, wind_speed_columns=wind_columns)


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
