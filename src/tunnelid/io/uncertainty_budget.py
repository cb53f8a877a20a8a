"""The ``[uncertainty]`` table of campaign.toml: declared systematic standard uncertainties.

Every key is optional; an unknown key is an error (a misspelt budget entry would silently count as
zero). Units are in the key names: ``_rel`` a fraction, ``_k`` kelvin, ``_pa`` pascal, ``_m``
metres, ``_deg`` degrees. The propagation is :mod:`tunnelid.aero.uncertainty`.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

from tunnelid.records.uncertainty import UncertaintyBudget
from tunnelid.errors import CampaignError

__all__ = ["budget_from_settings", "read_uncertainty_budget", "BUDGET_KEYS"]

#: The keys of ``[uncertainty]``.
BUDGET_KEYS = tuple(f.name for f in dataclasses.fields(UncertaintyBudget))


def budget_from_settings(settings: dict, *, file="campaign.toml") -> UncertaintyBudget | None:
    """The budget declared in a parsed campaign.toml, or None when it has no ``[uncertainty]``.

    Parameters
    ----------
    settings : dict
        The parsed campaign.toml.
    file : str or Path, optional
        Its name, for error messages.

    Returns
    -------
    UncertaintyBudget or None
        The declared standard uncertainties.

    Raises
    ------
    CampaignError
        For a key that is not a budget entry, a value that is not a finite number >= 0, or both
        wind_speed_rel and dynamic_pressure_rel.
    """
    table = settings.get("uncertainty")
    if table is None:
        return None
    if not isinstance(table, dict):
        raise CampaignError(f"file '{file}': [uncertainty] must be a table")
    values = {}
    for key, value in table.items():
        where = f"file '{file}': [uncertainty] {key}"
        if key not in BUDGET_KEYS:
            raise CampaignError(f"{where}: unknown entry (expected one of {', '.join(BUDGET_KEYS)})")
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise CampaignError(f"{where}: must be a number, got {value!r}")
        try:
            number = float(value)
        except OverflowError:
            raise CampaignError(f"{where}: {value} is too large") from None
        if not math.isfinite(number) or number < 0:
            raise CampaignError(f"{where}: must be a finite number >= 0, got {value!r}")
        values[key] = number
    try:
        return UncertaintyBudget(**values)
    except ValueError as error:
        raise CampaignError(f"file '{file}': {error}") from None


def read_uncertainty_budget(campaign) -> UncertaintyBudget | None:
    """The budget of a campaign folder (its campaign.toml), or None when none is declared.

    Parameters
    ----------
    campaign : str or Path
        The campaign folder.

    Returns
    -------
    UncertaintyBudget or None
        The declared standard uncertainties.
    """
    from tunnelid.io.validate import read_toml

    path = Path(campaign) / "campaign.toml"
    return budget_from_settings(read_toml(path, error_type=CampaignError), file=path)
