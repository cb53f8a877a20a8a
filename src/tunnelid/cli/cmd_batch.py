"""``tunnelid batch JOBS.csv -o OUT``: many commands as one resumable batch, serially or on Dask."""

from __future__ import annotations

import sys
from pathlib import Path

from tunnelid.errors import OptionError

NAME = "batch"
HELP = "run the jobs of JOBS.csv (job, command, input, options), each to OUT/<job>/, on a local or remote Dask cluster"


def add_executor_options(parser) -> None:
    """The ``--workers / --scheduler / --memory-limit`` options (shared with other batch-like commands).

    Parameters
    ----------
    parser : argparse.ArgumentParser
    """
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None,
                       help="worker processes of a local Dask cluster, one thread each (default: the CPUs; "
                            "0: serially in this process)")
    where.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="address of a running Dask scheduler (e.g. tcp://head:8786); its workers must "
                            "see the same paths")
    parser.add_argument("--memory-limit", default="auto",
                        help="memory limit per local worker, e.g. 4GB (default auto: the RAM shared among the workers)")


def check_executor_options(args) -> None:
    """One-line errors for a bad ``--workers``.

    Parameters
    ----------
    args : argparse.Namespace
    """
    if args.workers is not None and args.workers < 0:
        raise OptionError(f"--workers must be 0 or more, got {args.workers}")


def register(parser) -> None:
    parser.add_argument("jobs", type=Path, help="JOBS.csv: job, command, input (relative to it), options")
    parser.add_argument("-o", "--output", type=Path, required=True,
                        help="output folder: OUT/<job>/ per job and OUT/batch.csv")
    add_executor_options(parser)
    parser.add_argument("--rerun", action="store_true", help="run every job, also those up to date")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bar or summary")
    parser.set_defaults(handler=handle)


def run_and_report(jobs, args) -> int:
    """Run ``jobs`` into ``args.output`` with the executor the options ask for; print a summary.

    Parameters
    ----------
    jobs : sequence of tunnelid.batch.Job
    args : argparse.Namespace
        ``output``, ``workers``, ``scheduler``, ``memory_limit``, ``quiet`` and optionally ``rerun``.

    Returns
    -------
    int
        0 when every job is ok or skipped, 1 when one failed.
    """
    from tunnelid.batch import make_executor, run_batch

    progress = None
    if not args.quiet:
        from tqdm import tqdm

        progress = lambda items, total: tqdm(items, total=total, desc="jobs", unit="job", file=sys.stderr)  # noqa: E731
    executor = make_executor(args.workers, args.scheduler, args.memory_limit)
    try:
        outcomes = run_batch(jobs, args.output, executor, rerun=getattr(args, "rerun", False), progress=progress)
    finally:
        executor.close()
    failed = [o for o in outcomes if o.status == "failed"]
    if not args.quiet:
        counts = {s: sum(o.status == s for o in outcomes) for s in ("ok", "skipped", "failed")}
        print(f"{len(outcomes)} jobs: {counts['ok']} ok, {counts['skipped']} skipped (up to date), "
              f"{counts['failed']} failed -> {args.output / 'batch.csv'}")
        for outcome in failed:
            print(f"  {outcome.job}: {outcome.message}", file=sys.stderr)
    return 1 if failed else 0


def handle(args) -> int:
    from tunnelid.batch import read_jobs

    check_executor_options(args)
    jobs = read_jobs(args.jobs)
    return run_and_report(jobs, args)


def run_shorthand(args, inputs_dest: str) -> int:
    """``tunnelid COMMAND INPUT1 INPUT2 ... -o OUT``: one job per input, ``OUT/<input name>/`` each.

    Called by a command whose input takes ``nargs="+"`` when it got more than one; the jobs run
    serially in this process (use ``tunnelid batch`` for a cluster).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line; it must carry ``tunnelid_argv`` (set by :func:`tunnelid.cli.main.main`).
    inputs_dest : str
        The attribute holding the inputs.

    Returns
    -------
    int
        The batch's exit status (0 all ok, 1 some failed).
    """
    from argparse import Namespace

    from tunnelid.batch import jobs_for_inputs

    argv = list(getattr(args, "tunnelid_argv", None) or [])
    command = [w for w in (getattr(args, "command", None), getattr(args, "subcommand", None)) if w]
    if argv[:len(command)] != command:
        raise OptionError(f"several inputs to '{' '.join(command)}' need the command line (run it through tunnelid.cli.main.main)")
    rest, inputs, skip = [], [str(p) for p in getattr(args, inputs_dest)], False
    pending = list(inputs)
    for token in argv[len(command):]:
        if skip:
            skip = False
        elif token in ("-o", "--output"):
            skip = True
        elif token.startswith("--output=") or (token.startswith("-o") and len(token) > 2):
            pass
        elif token in pending:
            pending.remove(token)
        else:
            rest.append(token)
    jobs = jobs_for_inputs(command, inputs, rest)
    quiet = bool(getattr(args, "quiet", False))
    return run_and_report(jobs, Namespace(output=args.output, workers=0, scheduler=None, memory_limit="auto",
                                          quiet=quiet, rerun=False))
