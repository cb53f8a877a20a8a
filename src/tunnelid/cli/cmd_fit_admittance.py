"""``tunnelid fit admittance CAMPAIGN -o OUT``: the six aerodynamic admittances from gust runs."""

from __future__ import annotations

import sys
from pathlib import Path

from tunnelid.errors import OptionError

GROUP = "fit"
NAME = "admittance"
HELP = "aerodynamic admittances (seed Eq. 5: chi_Du ... chi_Mw) from active-turbulence gust runs"


def register(parser) -> None:
    parser.add_argument("campaign", type=Path, help="campaign folder (campaign.toml, runs.csv, data/)")
    parser.add_argument("-o", "--output", type=Path, required=True, help="output folder")
    parser.add_argument("--resolution", type=float, default=0.25,
                        help="frequency resolution of broadband spectra in Hz (default 0.25)")
    parser.add_argument("--min-averages", type=int, default=16,
                        help="fewest Welch segments a broadband run must give (default 16)")
    parser.add_argument("--estimator", choices=("H1", "Hv"), default="H1",
                        help="broadband estimator: H1 (noise on the loads) or Hv (total least squares)")
    parser.add_argument("--noise-levels", default="",
                        help="Hv only: noise std of u,w [m/s] and drag,lift,moment [N/m, N m/m], "
                             "e.g. u=0.01,w=0.01,drag=0.02,lift=0.02,moment=0.002")
    parser.add_argument("--tone-method", choices=("auto", "regression", "equal_normalized"), default="auto",
                        help="tone runs: two-input regression across the runs of one frequency, or one "
                             "normalised admittance per load (default auto: regression where u, w separate)")
    parser.add_argument("--min-reduced-velocity", type=float, default=1.0,
                        help="broadband bins are reported up to f = U/(B V*) (default V* = 1)")
    parser.add_argument("--frequency-tolerance", type=float, default=0.05,
                        help="largest relative mismatch of runs.csv frequency_hz and the measured one (default 0.05)")
    parser.add_argument("--quasi-steady", choices=("auto", "static", "table"), default="auto",
                        help="source of chi_qs: the campaign's static runs, the [quasi_steady] table of "
                             "campaign.toml, or auto (default: the static runs when there are any)")
    parser.add_argument("--format", choices=("csv", "parquet"), default="csv", help="table format (default csv)")
    parser.add_argument("--no-figure", action="store_true", help="do not draw admittance.png")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bar or summary")
    parser.set_defaults(handler=handle)


def _noise_levels(text: str):
    if not text.strip():
        return None
    levels = {}
    for item in text.split(","):
        key, sep, value = item.partition("=")
        try:
            levels[key.strip()] = float(value)
        except ValueError:
            raise OptionError(f"--noise-levels: '{item}' is not name=number") from None
        if not sep:
            raise OptionError(f"--noise-levels: '{item}' is not name=number")
    return levels


def handle(args) -> int:
    from tunnelid.pipelines import admittance
    from tunnelid.tables import staged_output

    options = admittance.AdmittanceOptions(resolution_hz=args.resolution, min_averages=args.min_averages,
                                           estimator=args.estimator, noise_levels=_noise_levels(args.noise_levels),
                                           tone_method=args.tone_method,
                                           min_reduced_velocity=args.min_reduced_velocity,
                                           frequency_tolerance=args.frequency_tolerance,
                                           quasi_steady=args.quasi_steady)
    progress = None
    if not args.quiet and sys.stderr.isatty():
        from tqdm import tqdm

        progress = lambda runs: tqdm(runs, desc="gust runs", unit="run", file=sys.stderr)  # noqa: E731
    result = admittance.run(args.campaign, options, progress=progress)
    table = result.to_frame()
    figure = None
    if not args.no_figure:
        from tunnelid.plotting.admittance import plot_admittance

        figure = plot_admittance(table, theory=admittance.reference_admittances, chord=result.provenance.extra["chord_m"],
                                 title=f"{result.campaign_title}: aerodynamic admittance")
    suffix = ".csv" if args.format == "csv" else ".parquet"
    with staged_output(args.output) as out:
        out.write_table("admittance" + suffix, table)
        out.write_table("quality" + suffix, result.quality_frame())
        out.write_json("metadata.json", result.provenance.to_dict())
        if figure is not None:
            out.save_figure("admittance.png", figure)
    if not args.quiet:
        warnings = int((result.quality_frame()["severity"] == "warning").sum())
        print(f"{len(result.entries)} admittance estimates ({len(table)} rows) -> {args.output}"
              f" ({warnings} quality warnings in quality{suffix}); chi_qs from {result.quasi_steady_source}")
    return 0
