"""``tunnelid flutter --bridge BRIDGE -o OUT``: multimode flutter of a bridge model (see cmd_flutter)."""

from __future__ import annotations

from tunnelid.errors import OptionError


def handle_bridge(args, speeds) -> int:
    """Run the multimode flutter analysis for the ``flutter`` command's ``--bridge`` option.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed ``flutter`` options.
    speeds : tuple of float
        The wind-speed sweep. [m/s]

    Returns
    -------
    int
        Exit status 0.
    """
    from tunnelid.pipelines import bridge
    from tunnelid.tables import staged_output

    clashing = [name for name, given in (("DERIVATIVES", args.derivatives is not None),
                                         ("--structure", args.structure is not None),
                                         ("--model", args.model not in (None, "table")),
                                         ("--static", args.static is not None),
                                         ("--mean-angle", args.mean_angle is not None)) if given]
    if clashing:
        raise OptionError(f"--bridge reads its own tables: do not give {', '.join(clashing)}")
    outcome = bridge.run_flutter(args.bridge, wind_speeds=speeds, interpolation=args.interpolation,
                                 zero_missing=args.zero_missing)
    document = bridge.bridge_flutter_document(outcome)
    with staged_output(args.output) as out:
        out.write_table("modes_in_wind.csv", bridge.modes_in_wind_frame(outcome))
        out.write_json("flutter.json", document)
        out.write_json("metadata.json", outcome.provenance.to_dict())
    if not args.quiet:
        if document["flutter_speed_m_s"] is None:
            print(f"stable from {speeds[0]:.4g} to {speeds[-1]:.4g} m/s -> {args.output}")
        else:
            print(f"flutter at {document['flutter_speed_m_s']:.2f} m/s, {document['flutter_frequency_hz']:.4f} Hz "
                  f"(branch of mode {document['critical_mode']}) -> {args.output}")
        if document["divergence_speed_m_s"] is not None:
            print(f"static divergence at {document['divergence_speed_m_s']:.2f} m/s")
        for note in outcome.notes:
            print(f"note: {note}")
    return 0
