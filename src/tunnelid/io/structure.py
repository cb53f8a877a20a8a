"""Reading a sectional structure file (STRUCTURE.toml, spec "Flutter stability").

::

    chord_m = 31.0
    air_density_kg_m3 = 1.22
    mass_kg_per_m = 22740.0          # per unit length (heave and sway)
    inertia_kg_m2_per_m = 2.47e6     # polar mass moment of inertia per unit length
    [[mode]]
    dof = "heave"                    # heave, pitch or sway
    frequency_hz = 0.100
    damping_ratio = 0.003            # viscous, of the still-air mode
    [[mode]]
    dof = "pitch"
    frequency_hz = 0.278
    damping_ratio = 0.003

Optional top-level ``title`` (text). Every missing or bad key is an :class:`~tunnelid.errors.
InputError` naming the file and the key (``[[mode]] 2: frequency_hz`` for the second mode).
"""

from __future__ import annotations

from pathlib import Path

from tunnelid.conventions import SECTION_DOFS as DOFS
from tunnelid.errors import InputError
from tunnelid.io.validate import number as _validated_number
from tunnelid.io.validate import read_toml
from tunnelid.records.structure import SectionalStructure, StructuralMode

__all__ = ["read_structure"]

_TOP_KEYS = ("chord_m", "air_density_kg_m3", "mass_kg_per_m", "inertia_kg_m2_per_m")
_MODE_KEYS = ("dof", "frequency_hz", "damping_ratio")


#: Plausible air density [kg/m^3] (water, ~1000, is off by ~1000).
AIR_DENSITY_RANGE_KG_M3 = (0.5, 2.0)


def _number(table: dict, key: str, *, file, where: str, positive: bool = True) -> float:
    return _validated_number(table, key, f"{where}:", file=file, positive=positive)


def read_structure(path) -> tuple[SectionalStructure, dict]:
    """Read STRUCTURE.toml.

    Parameters
    ----------
    path : path-like

    Returns
    -------
    (SectionalStructure, dict)
        The validated structure and the whole parsed document (for ``title`` and extensions).

    Raises
    ------
    InputError
        Unreadable TOML, a missing or non-positive number, an unknown or repeated dof, a damping
        ratio outside [0, 1), no heave or no pitch mode, an unknown key.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError("structure file not found", file=str(path))
    document = read_toml(path)
    file = str(path)
    unknown = sorted(set(document) - set(_TOP_KEYS) - {"mode", "title"})
    if unknown:
        raise InputError(f"unknown key(s) {', '.join(unknown)} (expected {', '.join(_TOP_KEYS)}, "
                         "title and [[mode]] tables)", file=file)
    values = {key: _number(document, key, file=file, where="top level") for key in _TOP_KEYS}
    low, high = AIR_DENSITY_RANGE_KG_M3
    if not low <= values["air_density_kg_m3"] <= high:
        raise InputError(f"'air_density_kg_m3' {values['air_density_kg_m3']:g} is not air (expected {low:g}-{high:g}, "
                         "about 1.2)", file=file)
    modes_raw = document.get("mode")
    if not isinstance(modes_raw, list) or not modes_raw:
        raise InputError("no [[mode]] table (a sectional model needs a heave and a pitch mode)", file=file)
    modes = []
    seen = {}
    for number, table in enumerate(modes_raw, start=1):
        where = f"[[mode]] {number}"
        if not isinstance(table, dict):
            raise InputError(f"{where} must be a table", file=file)
        extra = sorted(set(table) - set(_MODE_KEYS))
        if extra:
            raise InputError(f"{where}: unknown key(s) {', '.join(extra)} "
                             f"(expected {', '.join(_MODE_KEYS)})", file=file)
        dof = table.get("dof")
        if dof not in DOFS:
            raise InputError(f"{where}: 'dof' must be one of {', '.join(DOFS)}, got {dof!r}", file=file)
        if dof in seen:
            raise InputError(f"{where}: a second '{dof}' mode ([[mode]] {seen[dof]} is one already); "
                             "a sectional model has one mode per dof", file=file)
        seen[dof] = number
        frequency = _number(table, "frequency_hz", file=file, where=where)
        damping = _number(table, "damping_ratio", file=file, where=where, positive=False)
        if not 0.0 <= damping < 1.0:
            raise InputError(f"{where}: 'damping_ratio' must be in [0, 1) (a ratio, not a percentage), "
                             f"got {damping:g}", file=file)
        modes.append(StructuralMode(dof=dof, frequency_hz=frequency, damping_ratio=damping))
    for needed in ("heave", "pitch"):
        if needed not in seen:
            raise InputError(f"no '{needed}' mode: a sectional model needs a heave and a pitch mode", file=file)
    return SectionalStructure(**values, modes=tuple(modes)), document
