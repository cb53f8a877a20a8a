"""Pipeline: a design table (sea states, wind speeds × seeds ...) to one tidy statistics table.

Generic over the model: a *case simulator* turns one case into its channels' histories, one per
seed; each case is one task (serial or on Dask, :mod:`tunnelid.batch.executors`), and the worker
reduces the histories to statistics (:func:`tunnelid.signal.design_loads.design_load_statistics`)
so that only a few numbers per channel travel back and at most one case's histories are in a
worker's memory. Rows come back in the table's order whatever the executor, so a run on a cluster
gives the same table as a serial one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from tunnelid.errors import OptionError
from tunnelid.signal.design_loads import design_load_statistics

__all__ = ["StatisticsOptions", "CaseHistories", "run_design_table", "statistics_columns"]


@dataclass(frozen=True)
class StatisticsOptions:
    """Which statistics the table has.

    Attributes
    ----------
    percentiles : tuple of float
        In (0, 100).
    wohler_exponents : tuple of float
        Wöhler exponents m of the damage-equivalent loads (> 0).
    equivalent_frequency_hz : float
        f_eq of N_eq = f_eq × seeds × duration. [Hz]
    """

    percentiles: tuple = (5.0, 50.0, 95.0)
    wohler_exponents: tuple = (3.0, 5.0, 10.0)
    equivalent_frequency_hz: float = 1.0

    def __post_init__(self):
        if any(not 0.0 < p < 100.0 for p in self.percentiles):
            raise OptionError(f"percentiles must be between 0 and 100, got {self.percentiles}")
        if any(not m > 0 for m in self.wohler_exponents):
            raise OptionError(f"Wöhler exponents must be positive, got {self.wohler_exponents}")
        if not self.equivalent_frequency_hz > 0:
            raise OptionError(f"the DEL reference frequency must be positive, got {self.equivalent_frequency_hz}")


@dataclass(frozen=True)
class CaseHistories:
    """What a case simulator returns for one case.

    Attributes
    ----------
    case : str
        The case's name.
    channels : dict
        Channel name -> list of 1-D arrays (one per seed), in a fixed channel order.
    duration_s : float
        Duration of each history. [s]
    parameters : dict
        The case's inputs, repeated on its rows after the statistics (e.g. ``hs_m``).
    """

    case: str
    channels: dict
    duration_s: float
    parameters: dict


def _label(value: float) -> str:
    text = f"{value:g}".replace(".", "_")
    return text.zfill(2) if value < 10 else text


def statistics_columns(options: StatisticsOptions, case_column: str, channel_column: str) -> list[str]:
    """The statistics columns in table order.

    Parameters
    ----------
    options : StatisticsOptions
    case_column, channel_column : str
        Names of the first two columns (e.g. ``sea_state``, ``dof``).

    Returns
    -------
    list of str
        ``case, channel, mean, std, min, max, p<q>..., expected_max, expected_min,
        gumbel_location_max, gumbel_scale_max, del_m<m>..., seeds, equivalent_cycles``.
    """
    return [case_column, channel_column, "mean", "std", "min", "max",
            *[f"p{_label(p)}" for p in options.percentiles], "expected_max", "expected_min",
            "gumbel_location_max", "gumbel_scale_max", *[f"del_m{_label(m)}" for m in options.wohler_exponents],
            "seeds", "equivalent_cycles"]


class _CaseTask:
    """Simulate one case and reduce it to rows (a picklable callable for Dask workers)."""

    def __init__(self, simulate, options: StatisticsOptions):
        self.simulate, self.options = simulate, options

    def __call__(self, case) -> list[dict]:
        histories = self.simulate(case)
        rows = []
        for channel, records in histories.channels.items():
            s = design_load_statistics(records, duration_s=histories.duration_s,
                                       percentiles=self.options.percentiles,
                                       wohler_exponents=self.options.wohler_exponents,
                                       equivalent_frequency_hz=self.options.equivalent_frequency_hz)
            rows.append({"case": histories.case, "channel": channel, "mean": s.mean, "std": s.std,
                         "min": s.minimum, "max": s.maximum, **{f"p{_label(p)}": v for p, v in s.percentiles.items()},
                         "expected_max": s.expected_max, "expected_min": s.expected_min,
                         "gumbel_location_max": s.gumbel_location_max, "gumbel_scale_max": s.gumbel_scale_max,
                         **{f"del_m{_label(m)}": v for m, v in s.dels.items()}, "seeds": s.seeds,
                         "equivalent_cycles": s.equivalent_cycles, **histories.parameters})
        return rows


def run_design_table(cases, simulate, executor, options: StatisticsOptions = StatisticsOptions(), *,
                     case_column: str = "case", channel_column: str = "channel", progress=None) -> pd.DataFrame:
    """Simulate every case and tabulate its statistics.

    Parameters
    ----------
    cases : sequence
        The cases (picklable), in table order.
    simulate : callable
        ``simulate(case) -> CaseHistories``; picklable (a module-level function or a small class),
        deterministic (its seeds come from the case).
    executor : object
        ``map_unordered(function, items)`` (:func:`tunnelid.batch.executors.make_executor`).
    options : StatisticsOptions
    case_column, channel_column : str
        Names of the first two columns.
    progress : callable, optional
        Called as ``progress(iterable, total=n)`` around the finished cases.

    Returns
    -------
    DataFrame
        One row per case and channel, columns :func:`statistics_columns` then the case parameters.
    """
    rows: list = [None] * len(cases)
    finished = executor.map_unordered(_CaseTask(simulate, options), list(cases))
    if progress is not None:
        finished = progress(finished, total=len(cases))
    for index, case_rows in finished:
        rows[index] = case_rows
    frame = pd.DataFrame([row for case_rows in rows for row in case_rows])
    frame = frame.rename(columns={"case": case_column, "channel": channel_column})
    first = statistics_columns(options, case_column, channel_column)
    frame["seeds"] = frame["seeds"].astype(np.int64)
    return frame[first + [c for c in frame.columns if c not in first]]
