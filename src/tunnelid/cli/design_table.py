"""The design-table options of ``simulate floater`` (``--sea-states TABLE.csv``) and their handler."""

from __future__ import annotations

import sys
from pathlib import Path

from tunnelid.errors import OptionError

__all__ = ["register_sea_states", "handle_sea_states", "parse_numbers"]


def parse_numbers(text: str, option: str) -> tuple:
    """``"3,5,10"`` -> ``(3.0, 5.0, 10.0)``; a one-line OptionError naming ``option`` otherwise.

    Parameters
    ----------
    text : str
        Comma-separated numbers.
    option : str
        The option's name, for the error.

    Returns
    -------
    tuple of float
    """
    try:
        values = tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise OptionError(f"{option}: expected comma-separated numbers, got {text!r}") from None
    if not values:
        raise OptionError(f"{option}: expected at least one number")
    return values


def register_sea_states(parser) -> None:
    """Add ``--sea-states``, the statistics options and the executor options.

    Parameters
    ----------
    parser : argparse.ArgumentParser
    """
    from tunnelid.cli.cmd_batch import add_executor_options

    group = parser.add_argument_group("design table (--sea-states)")
    group.add_argument("--sea-states", type=Path, default=None, metavar="TABLE.csv",
                       help="sea_state, hs_m, tp_s[, gamma, heading_deg, duration_s, dt_s, seed, seeds]: "
                            "one simulation per sea state and seed -> OUT/statistics.csv (docs/batch.md)")
    group.add_argument("--wohler", default="3,5,10",
                       help="Wöhler exponents m of the damage-equivalent loads, comma-separated (default 3,5,10)")
    group.add_argument("--percentiles", default="5,50,95", help="percentiles, comma-separated (default 5,50,95)")
    group.add_argument("--del-frequency", type=float, default=1.0,
                       help="reference frequency f_eq of the DELs: N_eq = f_eq x seeds x duration (default 1 Hz)")
    add_executor_options(group)


def handle_sea_states(args, options) -> int:
    """Run the design table; write ``statistics.csv`` and ``metadata.json``, all or nothing.

    Parameters
    ----------
    args : argparse.Namespace
    options : tunnelid.pipelines.floater.FloaterOptions

    Returns
    -------
    int
        0.
    """
    from tunnelid.batch import make_executor
    from tunnelid.cli.cmd_batch import check_executor_options
    from tunnelid.pipelines.design_table import StatisticsOptions
    from tunnelid.pipelines.floater_design import run_sea_states
    from tunnelid.tables import staged_output

    check_executor_options(args)
    statistics = StatisticsOptions(percentiles=parse_numbers(args.percentiles, "--percentiles"),
                                   wohler_exponents=parse_numbers(args.wohler, "--wohler"),
                                   equivalent_frequency_hz=args.del_frequency)
    progress = None
    if not args.quiet:
        from tqdm import tqdm

        progress = lambda items, total: tqdm(items, total=total, desc="sea states", unit="case", file=sys.stderr)  # noqa: E731
    executor = make_executor(args.workers, args.scheduler, args.memory_limit)
    try:
        result = run_sea_states(args.platform, args.sea_states, executor, options, statistics, progress=progress)
    finally:
        executor.close()
    ext = args.format
    with staged_output(args.output, overwrite=args.overwrite, argv=args.argv) as out:
        out.write_table(f"statistics.{ext}", result.table)
        out.write_json("metadata.json", result.provenance.to_dict())
    if not args.quiet:
        cases = result.table["sea_state"].nunique()
        print(f"{cases} sea states, {len(result.table)} rows -> {args.output / ('statistics.' + ext)}")
    return 0
