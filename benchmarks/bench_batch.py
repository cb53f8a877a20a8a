"""Benchmark of the batch layer on Dask (run on demand, not a test).

    python benchmarks/bench_batch.py [--cases 6] [--duration 1800] [--tasks 1000]

1. A CPU-bound sea-state table (the IEA-15 semi, first-order waves, ``--cases`` sea states of one
   seed each) on a local cluster of 2 worker processes against 1 worker, both started and warmed
   before the clock starts. Target: speed-up >= 1.7 on 2 cores.
2. Scheduler overhead: ``--tasks`` no-op tasks through the executor (tasks/s), and as many short
   batch jobs (a command that fails at once: parse, stage, report) through ``run_batch`` on the
   same cluster (jobs/s); the serial in-process batch is the baseline.
"""

from __future__ import annotations

import argparse
import shutil
import time
from pathlib import Path

from tunnelid.batch import Job, run_batch
from tunnelid.batch.executors import DaskExecutor, SerialExecutor
from tunnelid.pipelines.design_table import StatisticsOptions
from tunnelid.pipelines.floater_design import run_sea_states

ROOT = Path(__file__).resolve().parents[1]
WORK = Path(__file__).resolve().parent / "_work" / "batch"


def fast_platform() -> Path:
    source = ROOT / "sample_data" / "platforms"
    text = (source / "iea15_semi.toml").read_text()
    text = text.replace('wamit = "IEA-15-240-RWT-UMaineSemi"', f'wamit = "{source / "IEA-15-240-RWT-UMaineSemi"}"')
    text = text.replace('# radiation_ss = "IEA-15-240-RWT-UMaineSemi.ss"',
                        f'radiation_ss = "{source / "IEA-15-240-RWT-UMaineSemi.ss"}"')
    text = text.replace('second_order = "full"', 'second_order = "none"')
    path = WORK / "semi.toml"
    path.write_text(text)
    return path


def sea_table(cases: int, duration: float) -> Path:
    path = WORK / "seas.csv"
    lines = ["sea_state,hs_m,tp_s,duration_s,dt_s,seed,seeds"]
    lines += [f"S{k:02d},{2 + 0.5 * k},{8 + 0.5 * k},{duration},0.05,{k},1" for k in range(cases)]
    path.write_text("\n".join(lines) + "\n")
    return path


def _noop(x):
    return x


def warm(executor) -> None:
    list(executor.map_unordered(_noop, list(range(8))))


def time_table(executor, platform, table) -> float:
    run_sea_states(platform, table, executor, statistics=StatisticsOptions())   # builds each worker's model
    start = time.perf_counter()
    run_sea_states(platform, table, executor, statistics=StatisticsOptions())
    return time.perf_counter() - start


def time_tasks(executor, n: int) -> float:
    start = time.perf_counter()
    for _ in executor.map_unordered(_noop, list(range(n))):
        pass
    return time.perf_counter() - start


def time_short_jobs(executor, n: int) -> float:
    jobs = [Job(name=f"j{k:04d}", command=("fit", "static"), input=WORK / "no_such_campaign") for k in range(n)]
    out = WORK / "short_jobs"
    shutil.rmtree(out, ignore_errors=True)
    start = time.perf_counter()
    outcomes = run_batch(jobs, out, executor)
    elapsed = time.perf_counter() - start
    assert all(o.status == "failed" for o in outcomes)
    return elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cases", type=int, default=6)
    parser.add_argument("--duration", type=float, default=1800.0)
    parser.add_argument("--tasks", type=int, default=1000)
    args = parser.parse_args()
    WORK.mkdir(parents=True, exist_ok=True)
    platform, table = fast_platform(), sea_table(args.cases, args.duration)
    with DaskExecutor(1) as one:
        warm(one)
        t1 = time_table(one, platform, table)
    with DaskExecutor(2) as two:
        warm(two)
        t2 = time_table(two, platform, table)
        noop = time_tasks(two, args.tasks)
        short = time_short_jobs(two, args.tasks)
    serial_short = time_short_jobs(SerialExecutor(), args.tasks)
    print(f"sea-state table: {args.cases} sea states x 1 seed x {args.duration:.0f} s at 0.05 s (IEA-15 semi)")
    print(f"  1 worker:  {t1:7.2f} s")
    print(f"  2 workers: {t2:7.2f} s   speed-up {t1 / t2:4.2f}  (target >= 1.70)")
    print(f"scheduler overhead, {args.tasks} tasks on 2 workers:")
    print(f"  no-op tasks:          {noop:6.2f} s  = {args.tasks / noop:7.0f} tasks/s "
          f"({1e3 * noop / args.tasks:.2f} ms per task)")
    print(f"  short batch jobs:     {short:6.2f} s  = {args.tasks / short:7.0f} jobs/s")
    print(f"  same jobs serially:   {serial_short:6.2f} s  = {args.tasks / serial_short:7.0f} jobs/s (in-process baseline)")


if __name__ == "__main__":
    main()
