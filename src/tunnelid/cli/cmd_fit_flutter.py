"""``tunnelid fit flutter CAMPAIGN -o OUT``: the 18 flutter derivatives from forced-motion runs."""

from __future__ import annotations

import sys
from pathlib import Path

from tunnelid.errors import OptionError

GROUP = "fit"
NAME = "flutter"
HELP = "flutter derivatives (Scanlan's H*, A*, P*) from forced-motion and tare runs"

_NOTATIONS = ("polimi", "polimi_k2", "ntnu")


def register(parser) -> None:
    parser.add_argument("campaign", type=Path, nargs="+",
                        help="campaign folder (campaign.toml, runs.csv, data/); several: one OUT/<name>/ each "
                             "and OUT/batch.csv (docs/batch.md)")
    parser.add_argument("-o", "--output", type=Path, required=True, help="output folder")
    parser.add_argument("--harmonics", type=int, default=3, help="harmonics fitted per channel (default 3)")
    parser.add_argument("--settle-tolerance", type=float, default=0.03,
                        help="cycle amplitudes within this fraction of the plateau are settled (default 0.03)")
    parser.add_argument("--frequency-tolerance", type=float, default=0.05,
                        help="largest relative mismatch of runs.csv frequency_hz and the measured one (default 0.05)")
    parser.add_argument("--loads", default=None,
                        help="loads to identify, comma-separated (default: those of lift, drag, moment "
                             "that the channel map has)")
    parser.add_argument("--notation", default="",
                        help="extra tables in other notations, comma-separated: polimi, polimi_k2, ntnu (docs/notation.md)")
    parser.add_argument("--format", choices=("csv", "parquet"), default="csv", help="table format (default csv)")
    parser.add_argument("--no-figure", action="store_true", help="do not draw flutter_derivatives.png")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bar or summary")
    parser.set_defaults(handler=handle)


def _notations(text: str) -> tuple:
    names = tuple(n.strip().lower() for n in text.split(",") if n.strip())
    bad = [n for n in names if n not in _NOTATIONS]
    if bad:
        raise OptionError(f"--notation: unknown notation(s) {', '.join(bad)}; expected {', '.join(_NOTATIONS)}")
    return names


def handle(args) -> int:
    if isinstance(args.campaign, list):  # several campaigns: one job each (tunnelid.batch)
        if len(args.campaign) > 1:
            from tunnelid.cli.cmd_batch import run_shorthand

            return run_shorthand(args, "campaign")
        args.campaign = args.campaign[0]
    from tunnelid.pipelines import flutter
    from tunnelid.tables import staged_output

    notations = _notations(args.notation)
    options = flutter.FlutterOptions(harmonics=args.harmonics, settle_tolerance=args.settle_tolerance,
                                     frequency_tolerance=args.frequency_tolerance,
                                     loads=None if args.loads is None else
                                     tuple(s.strip() for s in args.loads.split(",") if s.strip()))
    progress = None
    if not args.quiet and sys.stderr.isatty():
        from tqdm import tqdm

        progress = lambda runs, total: tqdm(runs, total=total, desc="forced runs", unit="run", file=sys.stderr)  # noqa: E731
    result = flutter.run(args.campaign, options, progress=progress)
    table = result.to_frame()
    extra_tables = {}
    if notations:
        from tunnelid.aero import notation as notation_module

        for name in notations:
            extra_tables[name] = notation_module.convert_table(table, to=name)
    figure = None
    if not args.no_figure:
        from tunnelid.plotting.flutter_derivatives import plot_flutter_derivatives

        figure = plot_flutter_derivatives(table, title=f"{result.campaign_title}: flutter derivatives (Scanlan)")
    suffix = ".csv" if args.format == "csv" else ".parquet"
    with staged_output(args.output) as out:
        out.write_table("flutter_derivatives" + suffix, table)
        for name, frame in extra_tables.items():
            out.write_table(f"flutter_derivatives_{name}" + suffix, frame)
        out.write_table("quality" + suffix, result.quality_frame())
        out.write_json("metadata.json", result.provenance.to_dict())
        if figure is not None:
            out.save_figure("flutter_derivatives.png", figure)
    if not args.quiet:
        warnings = int((result.quality_frame()["severity"] == "warning").sum())
        print(f"{len(result.runs)} forced runs, {len(table)} derivatives -> {args.output}"
              f" ({warnings} quality warnings in quality{suffix})")
    return 0
