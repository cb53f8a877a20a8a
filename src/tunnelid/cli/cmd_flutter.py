"""``tunnelid flutter DERIVATIVES.csv --structure STRUCTURE.toml -o OUT``: p-k flutter analysis."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tunnelid.cli._write import add_output_arguments, check_target, finish
from tunnelid.errors import OptionError
from tunnelid.pipelines.contract import build_options, option_default

GROUP = None
NAME = "flutter"
HELP = "flutter stability of a sectional model (p-k): damping and frequency against wind speed"


FLAGS = {"wind_speeds": "--speeds", "model": "--model", "interpolation": "--interpolation",
         "zero_missing": "--zero-missing", "mean_angle_deg": "--mean-angle", "lift_slope": "--lift-slope",
         "moment_slope": "--moment-slope", "drag": "--drag", "lift": "--lift", "moment": "--moment",
         "drag_slope": "--drag-slope", "pitch_rate": "--pitch-rate", "pk_frequency": "--pk-frequency"}


def _speeds_text(speeds) -> str:
    return f"{speeds[0]:g}:{speeds[-1]:g}:{len(speeds)}"


def register(parser) -> None:
    from tunnelid.pipelines.stability import StabilityOptions as O

    parser.add_argument("derivatives", type=Path, nargs="?",
                        help="tidy flutter-derivative table (Scanlan; reduced_velocity, derivative, value); "
                             "not with --model theodorsen or quasi-steady")
    parser.add_argument("--structure", type=Path, default=None,
                        help="STRUCTURE.toml of the section (required unless --bridge)")
    parser.add_argument("--bridge", type=Path, default=None,
                        help="a bridge model folder: multimode flutter over its still-air modes "
                             "(its own derivative table; not with DERIVATIVES or --structure)")
    parser.add_argument("--uncertainty", type=int, default=None, metavar="N",
                        help="with --bridge: propagate the table's std_error to the flutter speed "
                             "(N Monte Carlo samples and a linearised check; flutter_uncertainty.csv)")
    parser.add_argument("--seed", type=int, default=0, help="seed of --uncertainty (default 0)")
    parser.add_argument("--model", choices=("table", "theodorsen", "quasi-steady"), default=None,
                        help="derivative source (default: table if DERIVATIVES is given, else an error)")
    parser.add_argument("--speeds", default=_speeds_text(option_default(O, "wind_speeds")),
                        help="wind speed sweep START:STOP:COUNT in m/s (default %(default)s)")
    parser.add_argument("--interpolation", choices=("pchip", "linear"), default=option_default(O, "interpolation"),
                        help="interpolation of K·H / K²·H between table points (default pchip)")
    parser.add_argument("--mean-angle", type=float, default=None,
                        help="mean angle [deg]: rows of a table with several, or the angle of --static")
    parser.add_argument("--zero-missing", action="store_true",
                        help="treat derivatives the dofs need but the table lacks as zero (else an error)")
    parser.add_argument("--static", type=Path, default=None,
                        help="a 'tunnelid fit static' output folder: K_L, K_M (and C_D, C_L, C_M, K_D for "
                             "quasi-steady) at --mean-angle (default 0 deg)")
    parser.add_argument("--lift-slope", type=float, default=None,
                        help="K_L = dC_L/dalpha [1/rad]: quasi-steady (required) or scaled Theodorsen")
    parser.add_argument("--moment-slope", type=float, default=None,
                        help="K_M = dC_M/dalpha [1/rad]: quasi-steady (required) or scaled Theodorsen")
    parser.add_argument("--drag", type=float, default=option_default(O, "drag"), help="quasi-steady C_D (default %(default)s)")
    parser.add_argument("--lift", type=float, default=option_default(O, "lift"), help="quasi-steady C_L (default %(default)s)")
    parser.add_argument("--moment", type=float, default=option_default(O, "moment"), help="quasi-steady C_M (default %(default)s)")
    parser.add_argument("--drag-slope", type=float, default=option_default(O, "drag_slope"), help="quasi-steady dC_D/dalpha [1/rad] (default %(default)s)")
    parser.add_argument("--pitch-rate", choices=("none", "three_quarter_chord", "thin_aerofoil"),
                        default=option_default(O, "pitch_rate"),
                        help="quasi-steady pitch-rate terms (default none: H2 = A2 = 0)")
    parser.add_argument("--pk-frequency", choices=("modulus", "imaginary"), default=option_default(O, "pk_frequency"),
                        help="frequency at which p-k evaluates the derivatives (default |lambda|)")
    add_output_arguments(parser)
    parser.set_defaults(handler=handle)


def _speeds(text: str) -> tuple:
    parts = text.split(":")
    try:
        start, stop, count = float(parts[0]), float(parts[1]), int(parts[2])
        if len(parts) != 3:
            raise ValueError
    except (ValueError, IndexError):
        raise OptionError(f"--speeds: expected START:STOP:COUNT (e.g. 5:150:200), got '{text}'") from None
    if not (0 < start < stop) or count < 2:
        raise OptionError(f"--speeds: need 0 < START < STOP and COUNT >= 2, got '{text}'")
    return tuple(np.linspace(start, stop, count))


def figure_makers(outcome) -> dict:
    """stability.png, drawn on demand."""
    from tunnelid.plotting.stability import plot_stability

    # The title says which model and which campaign (two stability figures must not look alike).
    title = f"{outcome.title or 'flutter stability'}: p-k, {outcome.source.kind} derivatives"
    return {"stability.png": lambda: plot_stability(outcome.result, title=title)}


def handle(args) -> int:
    from tunnelid.pipelines import stability

    if args.bridge is not None:
        from tunnelid.cli._flutter_bridge import handle_bridge

        return handle_bridge(args, _speeds(args.speeds))
    if args.structure is None:
        raise OptionError("give --structure STRUCTURE.toml (or --bridge BRIDGE)")
    if args.uncertainty is not None:
        raise OptionError("--uncertainty works with --bridge (a section: a bridge folder of one node)")
    check_target(args, inputs=[p for p in (args.derivatives, args.structure, args.static) if p is not None])
    model = args.model or ("table" if args.derivatives is not None else None)
    if model is None:
        raise OptionError("give a derivative table (DERIVATIVES.csv) or --model theodorsen|quasi-steady")
    options = build_options(
        stability.StabilityOptions, FLAGS,
        wind_speeds=_speeds(args.speeds), model=model, interpolation=args.interpolation,
        zero_missing=args.zero_missing, mean_angle_deg=args.mean_angle, lift_slope=args.lift_slope,
        moment_slope=args.moment_slope, drag=args.drag, lift=args.lift, moment=args.moment,
        drag_slope=args.drag_slope, pitch_rate=args.pitch_rate, pk_frequency=args.pk_frequency)
    outcome = stability.run(args.structure, args.derivatives, options, static_path=args.static)
    return finish(outcome, args, figures=lambda: figure_makers(outcome))
