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
    from tunnelid.cli._write import check_target

    check_target(args, inputs=[args.bridge])
    from tunnelid.pipelines import bridge
    from tunnelid.tables import staged_output

    clashing = [name for name, given in (("DERIVATIVES", args.derivatives is not None),
                                         ("--structure", args.structure is not None),
                                         ("--model", args.model not in (None, "table")),
                                         ("--static", args.static is not None),
                                         ("--mean-angle", args.mean_angle is not None)) if given]
    if args.uncertainty is not None and args.uncertainty < 10:
        raise OptionError(f"--uncertainty: at least 10 Monte Carlo samples, got {args.uncertainty}")
    if clashing:
        raise OptionError(f"--bridge reads its own tables: do not give {', '.join(clashing)}")
    outcome = bridge.run_flutter(args.bridge, wind_speeds=speeds, interpolation=args.interpolation,
                                 zero_missing=args.zero_missing)
    document = bridge.bridge_flutter_document(outcome)
    uncertainty = None
    if args.uncertainty:
        uncertainty = bridge.flutter_uncertainty(outcome, samples=args.uncertainty, seed=args.seed)
        document["uncertainty"] = bridge.uncertainty_document(uncertainty)
    with staged_output(args.output, overwrite=args.overwrite, argv=args.argv) as out:
        if uncertainty is not None:
            out.write_table("flutter_uncertainty.csv", bridge.uncertainty_frame(uncertainty))
        out.write_table("modes_in_wind.csv", bridge.modes_in_wind_frame(outcome))
        out.write_json("flutter.json", document)
        out.write_json("metadata.json", outcome.provenance.to_dict())
    if not args.quiet:
        if document["flutter_speed_m_s"] is None:
            print(f"stable from {speeds[0]:.4g} to {speeds[-1]:.4g} m/s -> {args.output}")
        else:
            print(f"flutter at {document['flutter_speed_m_s']:.2f} m/s, {document['flutter_frequency_hz']:.4f} Hz "
                  f"(branch of mode {document['critical_mode']}) -> {args.output}")
        if uncertainty is not None:
            u = document["uncertainty"]
            print(f"flutter speed {u['nominal_m_s']:.2f} m/s, Monte Carlo {u['monte_carlo_mean_m_s']:.2f} "
                  f"+- {u['monte_carlo_std_m_s']:.2f} m/s ({100 * u['interval_level']:.0f} %: "
                  f"{u['interval_m_s'][0]:.2f}-{u['interval_m_s'][1]:.2f}), linearised +- "
                  f"{u['linearised_std_m_s']:.2f}; dominated by {', '.join(u['dominant_derivatives'])}")
        if document["divergence_speed_m_s"] is not None:
            print(f"static divergence at {document['divergence_speed_m_s']:.2f} m/s")
        for note in outcome.notes:
            print(f"note: {note}")
    return 0
