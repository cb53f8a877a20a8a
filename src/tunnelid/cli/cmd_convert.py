"""``tunnelid convert CAMPAIGN -o OUT``: the campaign in canonical signals, as a Parquet campaign."""

from __future__ import annotations

from pathlib import Path

NAME = "convert"
HELP = ("rewrite a campaign (any recording format, balances in volts, zeros, delays) as a Parquet "
        "campaign in canonical SI signals")


def register(parser) -> None:
    parser.add_argument("campaign", type=Path, help="campaign folder (campaign.toml, runs.csv, data/)")
    parser.add_argument("-o", "--output", type=Path, required=True, help="the new campaign folder")
    parser.add_argument("--overwrite", action="store_true", help="replace OUT if it exists")
    parser.add_argument("-q", "--quiet", action="store_true", help="no summary")
    parser.set_defaults(handler=handle)


def handle(args) -> int:
    from tunnelid.pipelines.campaign_tools import convert_campaign, read_campaign

    campaign = read_campaign(args.campaign)
    out = convert_campaign(campaign, args.output, overwrite=args.overwrite)
    if not args.quiet:
        runs = sum(1 for info in campaign.runs if info.kind != "zero")
        print(f"{runs} runs -> {out} (Parquet, canonical SI signals)")
    return 0
