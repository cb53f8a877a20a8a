"""``tunnelid fit viv CAMPAIGN -o OUT``: VIV lock-in curves against Scruton number."""

from __future__ import annotations

import functools
import sys
from pathlib import Path

GROUP = "fit"
NAME = "viv"
HELP = "vortex-induced vibration: decay damping, settled amplitudes, lock-in ranges per Scruton number"


def register(parser) -> None:
    parser.add_argument("campaign", type=Path, help="campaign folder (campaign.toml, runs.csv, data/)")
    parser.add_argument("-o", "--output", type=Path, required=True, help="output folder")
    parser.add_argument("--min-cycles", type=float, default=40.0,
                        help="fewest natural periods a viv record must span (default 40)")
    parser.add_argument("--settle-tolerance", type=float, default=0.05,
                        help="largest (max-min)/mean of the segment amplitudes of a settled window (default 0.05)")
    parser.add_argument("--lock-tolerance", type=float, default=0.03,
                        help="largest |f/f_n - 1| of a locked response (default 0.03)")
    parser.add_argument("--noise-factor", type=float, default=3.0,
                        help="lock-in amplitudes exceed this many times the curve's noise amplitude (default 3)")
    parser.add_argument("--peak-fraction", type=float, default=0.1,
                        help="lock-in amplitudes exceed this fraction of the curve's peak (default 0.1)")
    parser.add_argument("--c-lat", type=float, default=1.1,
                        help="lateral force coefficient of the EN 1991-1-4 prediction (default 1.1)")
    parser.add_argument("--strouhal", type=float, default=None,
                        help="Strouhal number of the predictions (default: 1 / onset V_r of each range)")
    parser.add_argument("--format", choices=("csv", "parquet"), default="csv", help="table format (default csv)")
    parser.add_argument("--no-figure", action="store_true", help="do not draw the figures")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bar or summary")
    parser.set_defaults(handler=handle)


def handle(args) -> int:
    from tunnelid.pipelines import viv
    from tunnelid.tables import staged_output

    options = viv.VivOptions(min_cycles=args.min_cycles, settle_tolerance=args.settle_tolerance,
                             lock_tolerance=args.lock_tolerance, noise_factor=args.noise_factor,
                             peak_fraction=args.peak_fraction, lateral_force_coefficient=args.c_lat,
                             strouhal_number=args.strouhal)
    progress = None
    if not args.quiet and sys.stderr.isatty():
        from tqdm import tqdm

        progress = lambda runs: tqdm(runs, desc="viv runs", unit="run", file=sys.stderr)  # noqa: E731
    result = viv.run(args.campaign, options, progress=progress)
    decay, response, lockin = result.decay_frame(), result.response_frame(), result.lockin_frame()
    damping, quality = result.damping_amplitude_frame(), result.quality_frame()
    figures = {}
    if not args.no_figure:
        from tunnelid.plotting.viv import plot_decay_damping, plot_griffin, plot_lockin_curves

        figures["viv_lockin.png"] = plot_lockin_curves(response, lockin, title=result.campaign_title)
        predictions = functools.partial(viv.peak_amplitude_predictions, lateral_force_coefficient=args.c_lat)
        figures["viv_griffin.png"] = plot_griffin(lockin, predictions=predictions)
        figures["decay_damping.png"] = plot_decay_damping(damping)
    suffix = ".csv" if args.format == "csv" else ".parquet"
    with staged_output(args.output) as out:
        out.write_table("decay" + suffix, decay)
        out.write_table("decay_damping" + suffix, damping)
        out.write_table("viv_response" + suffix, response)
        out.write_table("viv_lockin" + suffix, lockin)
        out.write_table("quality" + suffix, quality)
        out.write_json("metadata.json", result.provenance.to_dict())
        for name, figure in figures.items():
            out.save_figure(name, figure)
    if not args.quiet:
        warnings = int((quality["severity"] == "warning").sum())
        print(f"{len(decay)} decay runs, {len(response)} viv runs, {len(lockin)} lock-in ranges -> {args.output}"
              f" ({warnings} quality warnings in quality{suffix})")
    return 0
