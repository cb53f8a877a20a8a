"""Benchmark of the flutter-derivative pipeline (run on demand, not a test).

    python benchmarks/bench_flutter.py [--runs 100] [--samples 100000]

1. A campaign of 100 runs (50 forced + 50 tare) x 12 channels x 1e5 samples in Parquet: the time to
   read the files alone (the baseline, measured in the same run: pyarrow reading every channel
   the pipeline needs) and the time of the whole fit (reading included). Target: fit <= 1.3 x read. Also SHA-256 vs
   BLAKE3 of the same files (the provenance digest).
2. One 1e7-sample record (motion and three loads) reduced to phasors. Target: < 1 s.
"""

from __future__ import annotations

import argparse
import shutil
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from tunnelid.io.campaign import read_campaign
from tunnelid.io.provenance import file_digest
from tunnelid.pipelines import flutter
from tunnelid.signal.harmonic_run import reduce_harmonic_record
from tunnelid.synth.forced import ForcedCampaignSpec, write_forced_campaign

WORK = Path(__file__).resolve().parent / "_work"


def make_campaign(runs: int, samples: int) -> Path:
    folder = WORK / f"flutter_{runs}x{samples}"
    if (folder / "runs.csv").exists():
        return folder
    shutil.rmtree(folder, ignore_errors=True)
    per_dof = runs // 2 // 2
    spec = ForcedCampaignSpec(reduced_velocities=tuple(np.linspace(3, 16, per_dof)), dofs=("heave", "pitch"),
                              sample_rate=1000.0, duration=samples / 1000.0, file_format="parquet", seed=1)
    write_forced_campaign(folder, spec)
    # a twelfth channel, as a lab records it (e.g. a temperature the pipeline does not need)
    for path in (folder / "data").glob("*.parquet"):
        table = pq.read_table(path)
        table = table.append_column("T_air", pa.array(np.full(table.num_rows, 20.0)))
        pq.write_table(table, path)
    return folder


def time_read(folder: Path) -> float:
    campaign = read_campaign(folder)
    columns = {}
    for info in campaign.runs:
        needed = ["time", "wind_speed", info.dof, "lift", "drag", "moment"]
        columns[info.file] = [c for name in needed for c in campaign.channels[name].columns]
    start, cpu = time.perf_counter(), time.process_time()
    for file, cols in columns.items():
        table = pq.read_table(folder / file, columns=cols)
        for name in cols:
            table.column(name).to_numpy()
    return time.perf_counter() - start, time.process_time() - cpu


def time_hash(folder: Path, algorithm: str) -> float:
    campaign = read_campaign(folder)
    start, cpu = time.perf_counter(), time.process_time()
    for info in campaign.runs:
        file_digest(folder / info.file, algorithm)
    return time.perf_counter() - start, time.process_time() - cpu


def time_fit(folder: Path) -> float:
    start, cpu = time.perf_counter(), time.process_time()
    flutter.run(folder)
    return time.perf_counter() - start, time.process_time() - cpu


def time_long_record(samples: int = 10**7) -> float:
    rng = np.random.default_rng(0)
    t = np.arange(samples) / 1000.0
    motion = 0.01 * np.cos(2 * np.pi * 2.37 * t) + 1e-6 * rng.standard_normal(samples)
    loads = {name: 3.0 * motion + 0.01 * rng.standard_normal(samples) for name in ("lift", "drag", "moment")}
    start = time.perf_counter()
    reduce_harmonic_record(t, motion, loads, frequency_hint=2.4)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=int, default=100)
    parser.add_argument("--samples", type=int, default=100_000)
    args = parser.parse_args()
    folder = make_campaign(args.runs, args.samples)
    time_read(folder)  # warm the file cache so that both timings see the same disk state
    read = min(time_read(folder) for _ in range(3))
    sha = min(time_hash(folder, "sha256") for _ in range(2))
    digest = min(time_hash(folder, "blake3") for _ in range(3))
    fit = min(time_fit(folder) for _ in range(3))
    print(f"campaign: {args.runs} runs x 12 channels x {args.samples} samples (Parquet)")
    print("  (wall s; CPU s of all threads in brackets: steadier on a shared machine)")
    print(f"  read alone (baseline):            {read[0]:8.3f} s [{read[1]:7.3f}]")
    print(f"  SHA-256 of the raw files alone:   {sha[0]:8.3f} s [{sha[1]:7.3f}]  (the digest before BLAKE3, for comparison)")
    print(f"  BLAKE3 of the raw files alone:    {digest[0]:8.3f} s [{digest[1]:7.3f}]  (in the fit: taken while the bytes are read)")
    print(f"  whole fit (read, hash, reduce):   {fit[0]:8.3f} s [{fit[1]:7.3f}]  ratio fit/read = {fit[0] / read[0]:5.2f} "
          f"(target <= 1.30); CPU ratio {fit[1] / read[1]:5.2f}")
    long = min(time_long_record() for _ in range(3))
    print(f"one 1e7-sample record (motion + 3 loads): {long:6.3f} s  (target < 1 s, ratio {long:5.2f})")


if __name__ == "__main__":
    main()
