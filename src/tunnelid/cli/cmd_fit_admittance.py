"""``tunnelid fit admittance CAMPAIGN -o OUT``: the six aerodynamic admittances from gust runs."""

from __future__ import annotations

from pathlib import Path

from tunnelid.cli._write import add_output_arguments, check_target, finish, progress_for
from tunnelid.errors import OptionError
from tunnelid.pipelines.contract import build_options, option_default

GROUP = "fit"
NAME = "admittance"
HELP = "aerodynamic admittances (seed Eq. 5: chi_Du ... chi_Mw) from active-turbulence gust runs"

FLAGS = {"resolution_hz": "--resolution", "min_averages": "--min-averages", "estimator": "--estimator",
         "noise_levels": "--noise-levels", "tone_method": "--tone-method",
         "min_reduced_velocity": "--min-reduced-velocity", "frequency_tolerance": "--frequency-tolerance",
         "quasi_steady": "--quasi-steady"}


def register(parser) -> None:
    from tunnelid.pipelines.admittance import AdmittanceOptions as O

    parser.add_argument("campaign", type=Path, help="campaign folder (campaign.toml, runs.csv, data/)")
    parser.add_argument("--resolution", type=float, default=option_default(O, "resolution_hz"),
                        help="frequency resolution of broadband spectra in Hz (default %(default)s)")
    parser.add_argument("--min-averages", type=int, default=option_default(O, "min_averages"),
                        help="fewest Welch segments a broadband run must give (default %(default)s)")
    parser.add_argument("--estimator", choices=("H1", "Hv"), default=option_default(O, "estimator"),
                        help="broadband estimator: H1 (noise on the loads) or Hv (total least squares)")
    parser.add_argument("--noise-levels", default="",
                        help="Hv only: noise std of u,w [m/s] and drag,lift,moment [N/m, N m/m], "
                             "e.g. u=0.01,w=0.01,drag=0.02,lift=0.02,moment=0.002")
    parser.add_argument("--tone-method", choices=("auto", "regression", "equal_normalized"),
                        default=option_default(O, "tone_method"),
                        help="tone runs: two-input regression across the runs of one frequency, or one "
                             "normalised admittance per load (default auto: regression where u, w separate)")
    parser.add_argument("--min-reduced-velocity", type=float, default=option_default(O, "min_reduced_velocity"),
                        help="broadband bins are reported up to f = U/(B V*) (default V* = %(default)s)")
    parser.add_argument("--frequency-tolerance", type=float, default=option_default(O, "frequency_tolerance"),
                        help="largest relative mismatch of runs.csv frequency_hz and the measured one "
                             "(default %(default)s)")
    parser.add_argument("--quasi-steady", choices=("auto", "static", "table"), default=option_default(O, "quasi_steady"),
                        help="source of chi_qs: the campaign's static runs, the [quasi_steady] table of "
                             "campaign.toml, or auto (default: the static runs when there are any)")
    add_output_arguments(parser)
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


def figure_makers(result) -> dict:
    """admittance.png, drawn on demand."""
    from tunnelid.pipelines import admittance
    from tunnelid.plotting.admittance import plot_admittance

    return {"admittance.png": lambda: plot_admittance(result.to_frame(), theory=admittance.reference_admittances,
                                                      chord=result.provenance.extra["chord_m"],
                                                      title=f"{result.campaign_title}: aerodynamic admittance")}


def handle(args) -> int:
    from tunnelid.pipelines import admittance

    check_target(args, inputs=[args.campaign])
    options = build_options(admittance.AdmittanceOptions, FLAGS, resolution_hz=args.resolution,
                            min_averages=args.min_averages, estimator=args.estimator,
                            noise_levels=_noise_levels(args.noise_levels), tone_method=args.tone_method,
                            min_reduced_velocity=args.min_reduced_velocity,
                            frequency_tolerance=args.frequency_tolerance, quasi_steady=args.quasi_steady)
    result = admittance.run(args.campaign, options, progress=progress_for(args, "gust runs"))
    return finish(result, args, figures=lambda: figure_makers(result))
