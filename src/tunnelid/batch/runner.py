"""Run the jobs of a batch: each in-process through ``tunnelid.cli.main.main``, each to its own
all-or-nothing folder, a failure kept to its job, finished jobs skipped on a rerun.

Layout of a batch's output folder ``OUT``::

    OUT/batch.csv          job, status, wall_s, message (rewritten as jobs finish, at most once a second)
    OUT/<job>/             the job's output, exactly as the command writes it (opaque here)
    OUT/.batch/<job>.json  the job's command line when its output was written
    OUT/.batch/staging/    jobs being written; promoted to OUT/<job>/ by a rename on success

A job is *up to date* when ``OUT/<job>/metadata.json`` exists, its command line is the one recorded
and every input listed in the metadata still has its recorded digest.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import shutil
import time
import traceback
from dataclasses import asdict, dataclass
from pathlib import Path

import pandas as pd

from tunnelid.batch.jobs import Job

__all__ = ["JobOutcome", "BATCH_COLUMNS", "run_job", "run_batch", "is_up_to_date", "write_batch_table"]

#: Columns of ``OUT/batch.csv`` (campaign-format contract, "Batches").
BATCH_COLUMNS = ("job", "status", "wall_s", "message")
_STATE = ".batch"


@dataclass(frozen=True)
class JobOutcome:
    """What became of one job.

    Attributes
    ----------
    job : str
        The job's name.
    status : {"ok", "failed", "skipped"}
        ``skipped``: its output was complete and up to date; nothing was run.
    wall_s : float
        Wall time of the job (s), including the up-to-date check.
    message : str
        The error line of a failed job; empty otherwise.
    """

    job: str
    status: str
    wall_s: float
    message: str = ""


def _input_candidates(job: Job, recorded: str) -> list[Path]:
    """Where a path recorded in metadata.json may be: absolute, or relative to the job's input."""
    p = Path(recorded)
    if p.is_absolute():
        return [p]
    base = job.input if job.input.is_dir() else job.input.parent
    return [base / p, Path.cwd() / p]


def is_up_to_date(job: Job, out_root) -> bool:
    """Whether the job's output is complete and still describes its inputs.

    Parameters
    ----------
    job : Job
    out_root : str or Path
        The batch's output folder.

    Returns
    -------
    bool
        True when ``OUT/<job>/metadata.json`` exists, the recorded command line equals the job's,
        and every input listed in the metadata has its recorded digest (BLAKE3, or the SHA-256 of
        older results).
    """
    from tunnelid.io.provenance import verify_digest

    out_root = Path(out_root)
    metadata, record = out_root / job.name / "metadata.json", out_root / _STATE / f"{job.name}.json"
    if not (metadata.is_file() and record.is_file()):
        return False
    try:
        if json.loads(record.read_text(encoding="utf-8")).get("command") != job.signature():
            return False
        inputs = json.loads(metadata.read_text(encoding="utf-8")).get("inputs") or []
    except (OSError, ValueError):
        return False
    if not inputs:
        return False
    for entry in inputs:
        candidates = [p for p in _input_candidates(job, str(entry.get("path", ""))) if p.is_file()]
        if not candidates or not verify_digest(candidates[0], entry):
            return False
    return True


def _error_line(stderr: str, code) -> str:
    lines = [s.strip() for s in stderr.splitlines() if s.strip()]
    for text in reversed(lines):
        if text.startswith("tunnelid: error:"):
            return text[len("tunnelid: error:"):].strip()
    return lines[-1] if lines else f"exit status {code}"


def _promote(staged: Path, target: Path, trash: Path) -> None:
    """Replace ``target`` by ``staged`` with renames: a reader sees the old folder or the new one."""
    shutil.rmtree(trash, ignore_errors=True)
    if target.exists():
        os.replace(target, trash)
    os.replace(staged, target)
    shutil.rmtree(trash, ignore_errors=True)


def run_job(job: Job, out_root, *, rerun: bool = False) -> JobOutcome:
    """Run one job (unless it is up to date) into ``OUT/<job>/``, all or nothing.

    Parameters
    ----------
    job : Job
    out_root : str or Path
        The batch's output folder.
    rerun : bool
        Run even when the output is up to date.

    Returns
    -------
    JobOutcome
        Never raises for a failing command: its error line is the outcome's message (a
        ``TunnelidError``'s one line, the last line argparse printed, or ``Type: message`` of an
        unexpected exception). ``KeyboardInterrupt`` propagates.
    """
    from tunnelid.cli.main import main

    start = time.perf_counter()
    out_root = Path(out_root)
    if not rerun and is_up_to_date(job, out_root):
        return JobOutcome(job.name, "skipped", time.perf_counter() - start)
    state = out_root / _STATE
    staging = state / "staging" / job.name
    shutil.rmtree(staging, ignore_errors=True)          # left by a killed batch
    staging.mkdir(parents=True)
    staged = staging / "out"
    stdout, stderr = io.StringIO(), io.StringIO()
    try:
        with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
            try:
                code = main(job.argv(staged))
            except SystemExit as exit_:             # argparse: bad option
                code = exit_.code if isinstance(exit_.code, int) else 2
        if code == 0 and not staged.is_dir():
            code, message = 1, "the command exited 0 but wrote no output folder"
        else:
            message = "" if code == 0 else _error_line(stderr.getvalue(), code)
        if code == 0:
            _promote(staged, out_root / job.name, state / "staging" / f"{job.name}.old")
            record = state / f"{job.name}.json"
            record.write_text(json.dumps({"command": job.signature()}, indent=1) + "\n", encoding="utf-8")
            return JobOutcome(job.name, "ok", time.perf_counter() - start)
        return JobOutcome(job.name, "failed", time.perf_counter() - start, message)
    except KeyboardInterrupt:
        raise
    except Exception as error:  # a bug in a command: reported as this job's failure, not the batch's
        last = traceback.extract_tb(error.__traceback__)[-1]
        text = str(error).splitlines()[0] if str(error) else ""
        return JobOutcome(job.name, "failed", time.perf_counter() - start,
                          f"{type(error).__name__}: {text} ({Path(last.filename).name}:{last.lineno})")
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def write_batch_table(out_root, outcomes) -> Path:
    """Write ``OUT/batch.csv`` atomically (a reader never sees half a table).

    Parameters
    ----------
    out_root : str or Path
    outcomes : iterable of JobOutcome
        In job-list order.

    Returns
    -------
    Path
        The table's path.
    """
    out_root = Path(out_root)
    frame = pd.DataFrame([asdict(o) for o in outcomes], columns=list(BATCH_COLUMNS))
    target, temporary = out_root / "batch.csv", out_root / ".batch.csv.partial"
    frame.to_csv(temporary, index=False, float_format="%.3f")
    os.replace(temporary, target)
    return target


def run_batch(jobs, out_root, executor, *, rerun: bool = False, progress=None) -> tuple[JobOutcome, ...]:
    """Run every job; write ``OUT/batch.csv`` as jobs finish (at most once a second) and at the end.

    Parameters
    ----------
    jobs : sequence of Job
    out_root : str or Path
        The batch's output folder (created).
    executor : object
        Has ``map_unordered(function, items)`` yielding ``(index, result)`` as results arrive
        (:func:`tunnelid.batch.executors.make_executor`).
    rerun : bool
        Run up-to-date jobs again.
    progress : callable, optional
        Called as ``progress(iterable, total=n)`` around the finished jobs (e.g. ``tqdm.tqdm``).

    Returns
    -------
    tuple of JobOutcome
        In job-list order.
    """
    out_root = Path(out_root).resolve()
    (out_root / _STATE).mkdir(parents=True, exist_ok=True)
    outcomes: list[JobOutcome | None] = [None] * len(jobs)
    finished = executor.map_unordered(_JobCall(out_root, rerun), list(jobs))
    if progress is not None:
        finished = progress(finished, total=len(jobs))
    last = time.monotonic()
    try:
        for index, result in finished:
            outcomes[index] = result
            if time.monotonic() - last > 1.0:  # the table so far, at most once a second (1000 short jobs)
                write_batch_table(out_root, [o for o in outcomes if o is not None])
                last = time.monotonic()
    finally:  # also when interrupted: the jobs finished so far
        write_batch_table(out_root, [o for o in outcomes if o is not None])
    return tuple(outcomes)


class _JobCall:
    """``run_job`` with its output folder bound (a picklable callable for Dask workers)."""

    def __init__(self, out_root: Path, rerun: bool):
        self.out_root, self.rerun = out_root, rerun

    def __call__(self, job: Job) -> JobOutcome:
        return run_job(job, self.out_root, rerun=self.rerun)

    def failed(self, job: Job, message: str) -> JobOutcome:
        """The outcome of a job whose worker died (e.g. killed above its memory limit)."""
        return JobOutcome(job.name, "failed", float("nan"), message)
