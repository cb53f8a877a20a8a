"""``tunnelid simulate floater PLATFORM.toml -o OUT``: time-domain floater motions and RAO (seed Eq. 6)."""

from __future__ import annotations

from pathlib import Path

from tunnelid.errors import OptionError

GROUP = "simulate"
NAME = "floater"
HELP = "floating-platform motions in waves (Cummins equation, WAMIT data) and its RAO"


def register(parser) -> None:
    parser.add_argument("platform", type=Path, help="platform file (TOML; WAMIT files beside it)")
    parser.add_argument("-o", "--output", type=Path, required=True, help="output folder")
    parser.add_argument("--method", choices=("auto", "exact", "etd", "rk4"), default="auto",
                        help="time integrator (default auto: exact for a linear model, else etd; rk4 reference)")
    parser.add_argument("--radiation-target", type=float, default=0.99,
                        help="R² target of the radiation state-space fit (default 0.99)")
    parser.add_argument("--format", choices=("csv", "parquet"), default="csv", help="table format (default csv)")
    parser.add_argument("-q", "--quiet", action="store_true", help="no summary")
    from tunnelid.cli.design_table import register_sea_states

    register_sea_states(parser)
    parser.set_defaults(handler=handle)


def handle(args) -> int:
    from tunnelid.pipelines import floater
    from tunnelid.tables import staged_output

    if not (0.0 < args.radiation_target < 1.0):
        raise OptionError(f"--radiation-target must be between 0 and 1, got {args.radiation_target}")
    options = floater.FloaterOptions(method=args.method, radiation_target=args.radiation_target)
    if args.sea_states is not None:  # a design table: statistics.csv (tunnelid.cli.design_table)
        from tunnelid.cli.design_table import handle_sea_states

        return handle_sea_states(args, options)
    result = floater.run(args.platform, options)
    ext = args.format
    with staged_output(args.output) as out:
        out.write_table(f"motions.{ext}", result.motions)
        out.write_table(f"rao.{ext}", result.rao)
        out.write_table(f"modes.{ext}", result.modes)
        out.write_json("metadata.json", result.provenance.to_dict())
    if not args.quiet:
        m = result.motions
        print(f"{result.platform.spec.title or args.platform.name}: {m['time_s'].iloc[-1]:.0f} s simulated, "
              f"radiation {result.platform.radiation_source}")
        for dof in ("surge", "heave", "pitch"):
            print(f"  {dof:6s} mean {m[dof].mean(): .4g}  std {m[dof].std(): .4g}")
        print(f"wrote motions.{ext}, rao.{ext}, modes.{ext}, metadata.json to {args.output}")
    return 0
