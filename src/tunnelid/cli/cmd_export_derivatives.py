"""``tunnelid export derivatives TABLE -o OUT``: the derivative table on a common V* grid."""

from __future__ import annotations

from pathlib import Path

from tunnelid.cli._write import add_output_arguments, check_target, finish
from tunnelid.errors import OptionError

GROUP = "export"
NAME = "derivatives"
HELP = "flutter derivatives on a common V* grid (with standard errors) in Scanlan, PoliMi, NTNU, Scanlan-Tomko"


def parse_grid(text: str) -> tuple:
    """``START:STOP:STEP`` (both ends included when on the step) or a comma-separated list of V*.

    Parameters
    ----------
    text : str
        The ``--grid`` option.

    Returns
    -------
    tuple of float
        The grid.
    """
    import numpy as np

    try:
        if ":" in text:
            start, stop, step = (float(x) for x in text.split(":"))
            if not step > 0 or not stop >= start:
                raise ValueError
            return tuple(float(x) for x in np.arange(start, stop + 1e-9 * step, step))
        return tuple(float(x) for x in text.split(","))
    except ValueError:
        raise OptionError(f"--grid: '{text}' is not START:STOP:STEP (STEP > 0) or a list V1,V2,...") from None


def register(parser) -> None:
    from tunnelid.pipelines.derivative_export import DEFAULT_STEP, NOTATIONS, ExportOptions

    defaults = ExportOptions()
    parser.add_argument("table", type=Path, help="tidy Scanlan derivative table (flutter_derivatives.csv)")
    parser.add_argument("--grid", default=None,
                        help=f"V* grid: START:STOP:STEP or V1,V2,... (default: steps of {DEFAULT_STEP} "
                             "over the measured range)")
    parser.add_argument("--notation", default=",".join(defaults.notations),
                        help=f"comma-separated notations among {', '.join(NOTATIONS)} "
                             f"(default {','.join(defaults.notations)})")
    parser.add_argument("--interpolation", choices=("pchip", "linear"), default=defaults.interpolation,
                        help=f"interpolation of K^n H, as the stability solver (default {defaults.interpolation})")
    parser.add_argument("--extrapolate", action="store_true",
                        help="hold K^n H beyond each derivative's range (flagged) instead of leaving it empty")
    parser.add_argument("--mean-angle", type=float, default=None, help="mean angle to select [deg]")
    add_output_arguments(parser, figures=False)
    parser.set_defaults(handler=handle)


def handle(args) -> int:
    from tunnelid.pipelines import derivative_export

    check_target(args, inputs=[args.table])
    options = derivative_export.ExportOptions(
        grid=parse_grid(args.grid) if args.grid is not None else None,
        notations=tuple(n.strip() for n in args.notation.split(",") if n.strip()),
        interpolation=args.interpolation, extrapolate=args.extrapolate, mean_angle_deg=args.mean_angle)
    return finish(derivative_export.run(args.table, options), args)
