"""``tunnelid check hil CAMPAIGN --prediction FILE -o OUT``: HIL runs against a numerical prediction."""

from __future__ import annotations

import sys
from pathlib import Path

from tunnelid.errors import OptionError

GROUP = "check"
NAME = "hil"
HELP = "HIL runs against a numerical prediction (OpenFAST .out/.outb or CSV), with Kalman state estimates"

_DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")


def _limit(text: str, name: str):
    if text.strip().lower() in ("none", "off", ""):
        return None
    try:
        return float(text)
    except ValueError:
        raise OptionError(f"--{name} must be a number or 'none', got {text!r}") from None


def register(parser) -> None:
    parser.add_argument("campaign", type=Path, help="campaign folder with hil runs and [scaling] length_scale")
    parser.add_argument("--prediction", type=Path, required=True,
                        help="full-scale prediction: OpenFAST .out/.outb, floater motions.csv, or CSV with --prediction-map")
    parser.add_argument("-o", "--output", type=Path, required=True, help="output folder")
    parser.add_argument("--prediction-map", default=None,
                        help="signal=column:unit pairs, comma-separated (e.g. time=t:s,surge=x:m,pitch=theta:deg)")
    parser.add_argument("--time-offset", type=float, default=0.0,
                        help="full-scale prediction time at the run's time zero [s] (default 0)")
    parser.add_argument("--dofs", default=",".join(_DOFS), help="dofs to check (default all six)")
    parser.add_argument("--max-nrmse", default="0.3", help="largest NRMSE that passes (default 0.3; 'none': unchecked)")
    parser.add_argument("--min-correlation", default="0.9", help="smallest correlation that passes (default 0.9)")
    parser.add_argument("--max-delay", default="none", help="largest actuator delay, model scale [s] (default unchecked)")
    parser.add_argument("--max-tracking", default="0.2",
                        help="largest tracking RMS over the measured std (default 0.2)")
    parser.add_argument("--resolution", type=float, default=None,
                        help="spectral resolution at full scale [Hz] (default: 2 / record length)")
    parser.add_argument("--format", choices=("csv", "parquet"), default="csv", help="table format (default csv)")
    parser.add_argument("--no-figure", action="store_true", help="do not draw the figures")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bar or summary")
    parser.set_defaults(handler=handle)


def handle(args) -> int:
    from tunnelid.hil.metrics import HilTolerances
    from tunnelid.pipelines import hil
    from tunnelid.tables import staged_output

    tolerances = HilTolerances(nrmse=_limit(args.max_nrmse, "max-nrmse"),
                               correlation=_limit(args.min_correlation, "min-correlation"),
                               delay_s=_limit(args.max_delay, "max-delay"),
                               tracking=_limit(args.max_tracking, "max-tracking"))
    options = hil.HilOptions(dofs=tuple(d.strip() for d in args.dofs.split(",") if d.strip()),
                             time_offset=args.time_offset, tolerances=tolerances,
                             prediction_map=args.prediction_map, spectral_resolution_hz=args.resolution)
    progress = None
    if not args.quiet and sys.stderr.isatty():
        from tqdm import tqdm

        progress = lambda runs: tqdm(runs, desc="hil runs", unit="run", file=sys.stderr)  # noqa: E731
    result = hil.run(args.campaign, args.prediction, options, progress=progress)
    figures = {}
    if not args.no_figure:
        from tunnelid.plotting.hil import plot_hil_spectra, plot_hil_timeseries

        for r in result.runs:
            figures[f"hil_timeseries_{r.run_id}.png"] = plot_hil_timeseries(r)
            figures[f"hil_spectra_{r.run_id}.png"] = plot_hil_spectra(r)
    suffix = ".csv" if args.format == "csv" else ".parquet"
    table = result.to_frame()
    with staged_output(args.output) as out:
        out.write_table("hil_metrics" + suffix, table)
        out.write_table("hil_states" + suffix, result.states_frame())
        out.write_table("quality" + suffix, result.quality_frame())
        out.write_json("metadata.json", result.provenance.to_dict())
        for name, figure in figures.items():
            out.save_figure(name, figure)
    passed = int(table["passed"].sum())
    failures = result.consistency_failures()
    if not args.quiet:
        similitude = result.scaling.describe() if result.scaling else f"Froude lambda = {result.length_scale:g}"
        print(f"{len(result.runs)} hil runs, {passed}/{len(table)} dofs passed (full scale, {similitude}) "
              f"-> {args.output}")
        checks = 2 * len(table)
        if failures:
            listed = ", ".join(f"{run} {check}" for run, check in failures)
            print(f"state estimator: {len(failures)}/{checks} consistency checks FAILED ({listed}); "
                  "see quality.csv")
        else:
            print(f"state estimator: {checks}/{checks} consistency checks passed (NIS, innovation whiteness)")
    # 1: the check ran and wrote its tables, but something failed (a dof or the estimator's self-checks)
    return 1 if passed < len(table) or failures else 0
