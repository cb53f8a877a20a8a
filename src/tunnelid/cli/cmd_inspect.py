"""``tunnelid inspect CAMPAIGN``: what a campaign holds (runs, channels, units, durations, rates, zeros)."""

from __future__ import annotations

from pathlib import Path

NAME = "inspect"
HELP = "list what a campaign holds as tunnelid reads it: channel map, runs, durations, rates, zeros"


def register(parser) -> None:
    parser.add_argument("campaign", type=Path, help="campaign folder (campaign.toml, runs.csv, data/)")
    parser.add_argument("--csv", type=Path, default=None, metavar="FILE",
                        help="also write the run table to FILE (CSV)")
    parser.set_defaults(handler=handle)


def handle(args) -> int:
    import pandas as pd

    from tunnelid.errors import InputError
    from tunnelid.pipelines.campaign_tools import channel_table, read_campaign, run_table

    if args.csv is not None and (args.csv.is_dir() or not args.csv.parent.is_dir()):
        raise InputError("cannot write the run table there (a folder, or its folder does not exist)", file=str(args.csv))
    campaign = read_campaign(args.campaign)
    channels = channel_table(campaign)
    runs = run_table(campaign)
    with pd.option_context("display.max_rows", None, "display.max_columns", None, "display.width", 200):
        print(f"campaign: {campaign.title} ({args.campaign})")
        print(f"{len(campaign.balances)} balance(s), balance axes: {campaign.balance_axes}")
        print("\nchannels:")
        print(channels.to_string(index=False))
        print("\nruns:")
        print(runs.to_string(index=False, float_format=lambda x: f"{x:.4g}"))
    if args.csv is not None:
        runs.to_csv(args.csv, index=False)
    return 0
