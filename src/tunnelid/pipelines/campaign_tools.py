"""What a campaign holds and its canonical copy: the pipelines of ``tunnelid inspect`` and ``convert``.

Chains :func:`tunnelid.io.campaign.read_campaign` with the tables and the writer of
:mod:`tunnelid.io.inspect`, so that the command line (above the pipelines) needs no io import.
"""

from __future__ import annotations

from tunnelid.io.campaign import read_campaign
from tunnelid.io.inspect import channel_table, convert_campaign, run_table

__all__ = ["read_campaign", "channel_table", "run_table", "convert_campaign"]
