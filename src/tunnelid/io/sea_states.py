"""The sea-state table of a design-load run (``--sea-states TABLE.csv``).

Columns as the platform file's ``[sea]`` keys: ``sea_state`` (a unique name), ``hs_m``, ``tp_s``,
optionally ``gamma``, ``heading_deg``, ``duration_s``, ``dt_s``, ``seed`` (the first seed) and
``seeds`` (how many seeds, default 1: seeds ``seed, seed+1, ...``). Keys not in the table come from
the platform file's ``[sea]``; every row is a JONSWAP sea.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from tunnelid.errors import InputError
from tunnelid.io.platform import SeaSpec

__all__ = ["SeaStateCase", "read_sea_state_table", "SEA_STATE_COLUMNS"]

SEA_STATE_COLUMNS = ("sea_state", "hs_m", "tp_s", "gamma", "heading_deg", "duration_s", "dt_s", "seed", "seeds")
_REQUIRED = ("sea_state", "hs_m", "tp_s")


@dataclass(frozen=True)
class SeaStateCase:
    """One design case: a sea state and its seeds.

    Attributes
    ----------
    name : str
        The ``sea_state`` column.
    sea : SeaSpec
        The sea (its ``seed`` is the first seed).
    seeds : tuple of int
        The seeds simulated, in order.
    """

    name: str
    sea: SeaSpec
    seeds: tuple

    def sea_for(self, seed: int) -> SeaSpec:
        """The sea of one seed.

        Parameters
        ----------
        seed : int

        Returns
        -------
        SeaSpec
        """
        return dataclasses.replace(self.sea, seed=int(seed))


def _number(row, column, file, line, *, positive=True):
    text = str(row[column]).strip()
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"'{text}' is not a number", file=file, line=line, column=column) from None
    if not math.isfinite(value) or (positive and value <= 0):
        raise InputError(f"must be a positive number, got {text}", file=file, line=line, column=column)
    return value


def _integer(row, column, file, line, *, minimum):
    text = str(row[column]).strip()
    try:
        value = int(text)
    except ValueError:
        raise InputError(f"'{text}' is not a whole number", file=file, line=line, column=column) from None
    if value < minimum:
        raise InputError(f"must be at least {minimum}, got {value}", file=file, line=line, column=column)
    return value


def read_sea_state_table(path, base: SeaSpec) -> tuple[SeaStateCase, ...]:
    """Read and check a sea-state table.

    Parameters
    ----------
    path : str or Path
        The CSV table.
    base : SeaSpec
        The platform file's ``[sea]``: the values of the columns the table leaves out.

    Returns
    -------
    tuple of SeaStateCase
        In the order of the table.

    Raises
    ------
    InputError
        Naming the file, line and column of a missing or unknown column, a repeated name or a bad
        value (``dt_s`` not below ``duration_s``, ``gamma`` outside [1, 7], negative seeds).
    """
    path = Path(path)
    if not path.is_file():
        raise InputError("sea-state table not found", file=path)
    try:
        frame = pd.read_csv(path, dtype=str, keep_default_na=False, skipinitialspace=True)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as error:
        raise InputError(f"not a readable CSV file ({str(error).splitlines()[0]})", file=path) from None
    frame.columns = [str(c).strip() for c in frame.columns]
    for column in _REQUIRED:
        if column not in frame.columns:
            raise InputError(f"missing column '{column}'", file=path, line=1)
    unknown = [c for c in frame.columns if c not in SEA_STATE_COLUMNS]
    if unknown:
        raise InputError(f"unknown column(s) {', '.join(unknown)} (expected {', '.join(SEA_STATE_COLUMNS)})",
                         file=path, line=1)
    if frame.empty:
        raise InputError("the table has no sea states", file=path)
    cases, seen = [], {}
    for index, row in frame.iterrows():
        line = int(index) + 2
        name = row["sea_state"].strip()
        if not name:
            raise InputError("empty sea_state name", file=path, line=line, column="sea_state")
        if name in seen:
            raise InputError(f"sea_state '{name}' repeats line {seen[name]}", file=path, line=line, column="sea_state")
        seen[name] = line
        given = lambda c: c in frame.columns and str(row[c]).strip() != ""  # noqa: E731
        values = dict(kind="jonswap", hs_m=_number(row, "hs_m", path, line), tp_s=_number(row, "tp_s", path, line),
                      gamma=_number(row, "gamma", path, line) if given("gamma") else
                      (base.gamma if base.kind == "jonswap" else None))
        if values["gamma"] is not None and not 1.0 <= values["gamma"] <= 7.0:
            raise InputError(f"must be in [1, 7], got {values['gamma']}", file=path, line=line, column="gamma")
        if given("heading_deg"):
            values["heading_rad"] = math.radians(_number(row, "heading_deg", path, line, positive=False))
        for column in ("duration_s", "dt_s"):
            if given(column):
                values[column] = _number(row, column, path, line)
        values["seed"] = _integer(row, "seed", path, line, minimum=0) if given("seed") else base.seed
        seeds = _integer(row, "seeds", path, line, minimum=1) if given("seeds") else 1
        sea = dataclasses.replace(base, **values)
        if sea.dt_s >= sea.duration_s:
            raise InputError(f"dt_s ({sea.dt_s}) must be smaller than duration_s ({sea.duration_s})",
                             file=path, line=line)
        cases.append(SeaStateCase(name=name, sea=sea, seeds=tuple(range(sea.seed, sea.seed + seeds))))
    return tuple(cases)
