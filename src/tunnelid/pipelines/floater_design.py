"""Pipeline: the floater over a sea-state table (design loads), one case per sea state.

Each worker process assembles the platform model once (:func:`_platform_model`, kept per process)
and simulates every seed of its sea state with :func:`tunnelid.pipelines.floater.run`; the seeds
are those of the table (``seed, seed+1, ...``), so the table is reproducible run to run and
executor to executor.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from pathlib import Path

from tunnelid.io.platform import DOF_NAMES, read_platform
from tunnelid.io.provenance import describe_inputs
from tunnelid.io.sea_states import SeaStateCase, read_sea_state_table
from tunnelid.pipelines import floater
from tunnelid.pipelines.design_table import CaseHistories, StatisticsOptions, run_design_table
from tunnelid.records.provenance import Provenance

__all__ = ["FloaterCaseSimulator", "SeaStateStatistics", "run_sea_states", "CHANNELS"]

#: Channels of the statistics table: the six motions (m, rad) and the wave elevation (m).
CHANNELS = (*DOF_NAMES, "wave_elevation")


@functools.lru_cache(maxsize=4)
def _platform_model(path: str, options: floater.FloaterOptions):
    return floater.load_platform_model(Path(path), options)


@dataclass(frozen=True)
class FloaterCaseSimulator:
    """Simulate one :class:`SeaStateCase`: every seed of it (picklable; the model is built per process)."""

    platform: str
    options: floater.FloaterOptions

    def __call__(self, case: SeaStateCase) -> CaseHistories:
        model = _platform_model(self.platform, self.options)
        channels = {name: [] for name in CHANNELS}
        for seed in case.seeds:
            motions = floater.run(model, self.options, sea=case.sea_for(seed)).motions
            for name in CHANNELS:
                channels[name].append(motions[name].to_numpy())
        sea = case.sea
        parameters = {"hs_m": sea.hs_m, "tp_s": sea.tp_s, "gamma": sea.gamma,
                      "heading_deg": math.degrees(sea.heading_rad), "duration_s": sea.duration_s,
                      "dt_s": sea.dt_s, "first_seed": case.seeds[0]}
        return CaseHistories(case=case.name, channels=channels, duration_s=sea.duration_s, parameters=parameters)


@dataclass(frozen=True)
class SeaStateStatistics:
    """Result of :func:`run_sea_states`: the tidy table ``statistics.csv`` and its provenance."""

    table: object
    provenance: Provenance


def run_sea_states(platform, table, executor, options: floater.FloaterOptions = floater.FloaterOptions(),
                   statistics: StatisticsOptions = StatisticsOptions(), *, progress=None) -> SeaStateStatistics:
    """Simulate the platform in every sea state of a table and tabulate the statistics.

    Parameters
    ----------
    platform : str or Path
        The platform file.
    table : str or Path
        The sea-state table (:func:`tunnelid.io.sea_states.read_sea_state_table`).
    executor : object
        ``map_unordered(function, items)`` (serial or Dask).
    options : FloaterOptions
    statistics : StatisticsOptions
    progress : callable, optional
        Called as ``progress(iterable, total=n)`` around the finished sea states.

    Returns
    -------
    SeaStateStatistics
        ``table``: ``sea_state, dof, mean, std, min, max, p05, p50, p95, expected_max, ...``.
    """
    platform = Path(platform).resolve()
    spec = read_platform(platform)
    cases = read_sea_state_table(table, spec.sea)
    frame = run_design_table(cases, FloaterCaseSimulator(str(platform), options), executor, statistics,
                             case_column="sea_state", channel_column="dof", progress=progress)
    files = [platform] + [spec.wamit_file(s) for s in (".1", ".3", ".hst")]
    if any(c.sea.second_order != "none" for c in cases):
        files.append(spec.wamit_file(".12d"))
    if spec.radiation_ss is not None:
        files.append(spec.radiation_ss)
    inputs = describe_inputs([Path(p).resolve() for p in files]) + describe_inputs([Path(table).resolve()],
                                                                                   role="sea_states")
    provenance = Provenance(
        method="floater over a sea-state table: per sea state and seed the Cummins time domain "
               "(tunnelid.pipelines.floater); statistics of the pooled seeds, Gumbel fit of the seed "
               "maxima, rainflow DELs (tunnelid.signal.design_loads)",
        options={"method": options.method, "radiation_target": options.radiation_target,
                 **{k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(statistics).items()}},
        inputs=inputs,
        extra={"sea_states": len(cases), "title": spec.title},
    )
    return SeaStateStatistics(table=frame, provenance=provenance)
