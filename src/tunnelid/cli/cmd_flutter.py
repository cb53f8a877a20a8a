"""``tunnelid flutter DERIVATIVES.csv --structure STRUCTURE.toml -o OUT``: p-k flutter analysis."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tunnelid.errors import OptionError

GROUP = None
NAME = "flutter"
HELP = "flutter stability of a sectional model (p-k): damping and frequency against wind speed"


def register(parser) -> None:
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
    parser.add_argument("-o", "--output", type=Path, required=True, help="output folder")
    parser.add_argument("--model", choices=("table", "theodorsen", "quasi-steady"), default=None,
                        help="derivative source (default: table if DERIVATIVES is given, else an error)")
    parser.add_argument("--speeds", default="5:150:200",
                        help="wind speed sweep START:STOP:COUNT in m/s (default 5:150:200)")
    parser.add_argument("--interpolation", choices=("pchip", "linear"), default="pchip",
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
    parser.add_argument("--drag", type=float, default=0.0, help="quasi-steady C_D (default 0)")
    parser.add_argument("--lift", type=float, default=0.0, help="quasi-steady C_L (default 0)")
    parser.add_argument("--moment", type=float, default=0.0, help="quasi-steady C_M (default 0)")
    parser.add_argument("--drag-slope", type=float, default=0.0, help="quasi-steady dC_D/dalpha [1/rad] (default 0)")
    parser.add_argument("--pitch-rate", choices=("none", "three_quarter_chord", "thin_aerofoil"), default="none",
                        help="quasi-steady pitch-rate terms (default none: H2 = A2 = 0)")
    parser.add_argument("--pk-frequency", choices=("modulus", "imaginary"), default="modulus",
                        help="frequency at which p-k evaluates the derivatives (default |lambda|)")
    parser.add_argument("--no-figure", action="store_true", help="do not draw stability.png")
    parser.add_argument("-q", "--quiet", action="store_true", help="no summary")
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


def handle(args) -> int:
    from tunnelid.pipelines import stability
    from tunnelid.tables import staged_output

    if args.bridge is not None:
        from tunnelid.cli._flutter_bridge import handle_bridge

        return handle_bridge(args, _speeds(args.speeds))
    if args.structure is None:
        raise OptionError("give --structure STRUCTURE.toml (or --bridge BRIDGE)")
    if args.uncertainty is not None:
        raise OptionError("--uncertainty works with --bridge (a section: a bridge folder of one node)")
    model = args.model or ("table" if args.derivatives is not None else None)
    if model is None:
        raise OptionError("give a derivative table (DERIVATIVES.csv) or --model theodorsen|quasi-steady")
    options = stability.StabilityOptions(
        wind_speeds=_speeds(args.speeds), model=model, interpolation=args.interpolation,
        zero_missing=args.zero_missing, mean_angle_deg=args.mean_angle, lift_slope=args.lift_slope,
        moment_slope=args.moment_slope, drag=args.drag, lift=args.lift, moment=args.moment,
        drag_slope=args.drag_slope, pitch_rate=args.pitch_rate, pk_frequency=args.pk_frequency)
    outcome = stability.run(args.structure, args.derivatives, options, static_path=args.static)
    figure = None
    if not args.no_figure:
        from tunnelid.plotting.stability import plot_stability

        figure = plot_stability(outcome.result, title=outcome.title or "flutter stability (p-k)")
    document = stability.flutter_document(outcome)
    with staged_output(args.output) as out:
        out.write_table("stability.csv", stability.stability_frame(outcome.result))
        out.write_json("flutter.json", document)
        out.write_json("metadata.json", outcome.provenance.to_dict())
        if figure is not None:
            out.save_figure("stability.png", figure)
    if not args.quiet:
        r = outcome.result
        if r.flutter_speed_m_s is None:
            print(f"stable from {r.wind_speed[0]:.4g} to {r.wind_speed[-1]:.4g} m/s -> {args.output}")
        else:
            print(f"flutter at {r.flutter_speed_m_s:.2f} m/s, {r.flutter_frequency_hz:.4f} Hz "
                  f"({r.critical_mode} branch) -> {args.output}")
        for note in outcome.notes:
            print(f"note: {note}")
    return 0
