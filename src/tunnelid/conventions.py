"""The names every layer shares: degrees of freedom, loads, gust components, flutter derivatives.

This module sits under every layer (docs/architecture.md): it holds names and the one rule that
follows from a name (is a platform dof a translation or a rotation), never a formula. Each tuple
is written here once; the modules that need one import it (``records.campaign.DOFS`` is
:data:`SECTION_DOFS`, ``io.wamit.DOF_NAMES`` is :data:`RIGID_BODY_DOFS`, ...).

The axes and signs behind the names are in docs/conventions.md.
"""

from __future__ import annotations

from tunnelid.errors import OptionError

__all__ = [
    "SECTION_DOFS",
    "RIGID_BODY_DOFS",
    "TRANSLATIONS",
    "ROTATIONS",
    "SPAN_LOADS",
    "GUST_COMPONENTS",
    "FLUTTER_DERIVATIVES",
    "dof_kind",
]

#: The dofs of a section model (forced, tare, viv, decay runs), in the order of Scanlan's
#: coordinates (h, alpha, p).
SECTION_DOFS = ("heave", "pitch", "sway")

#: The six rigid-body dofs of a platform, in the WAMIT/OpenFAST order (modes 1 to 6).
RIGID_BODY_DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")
#: The translational rigid-body dofs (positions in m).
TRANSLATIONS = ("surge", "sway", "heave")
#: The rotational rigid-body dofs (positions in rad).
ROTATIONS = ("roll", "pitch", "yaw")

#: The aerodynamic loads of a section, per unit span inside tunnelid.
SPAN_LOADS = ("lift", "drag", "moment")

#: The turbulence components an admittance relates a load to (along-wind u, vertical w).
GUST_COMPONENTS = ("u", "w")

#: Scanlan's 18 flutter-derivative names, H1 ... H6, A1 ... A6, P1 ... P6.
FLUTTER_DERIVATIVES = tuple(f"{letter}{i}" for letter in "HAP" for i in range(1, 7))

_KINDS = {
    "translation": ("length", "velocity", "acceleration"),
    "rotation": ("angle", "angular_velocity", "angular_acceleration"),
}


def dof_kind(dof: str, derivative: int = 0) -> str:
    """Quantity kind of a platform dof's position (0), velocity (1) or acceleration (2).

    Parameters
    ----------
    dof : str
        Platform dof, one of :data:`RIGID_BODY_DOFS` (``"surge"`` ... ``"yaw"``).
    derivative : int, optional
        0 position, 1 velocity, 2 acceleration.

    Returns
    -------
    str
        Quantity kind, e.g. ``"length"`` or ``"angular_velocity"`` (a key of
        :data:`tunnelid.hil.scaling.FROUDE_EXPONENTS`).

    Raises
    ------
    OptionError
        ``dof`` is not a rigid-body dof.
    """
    if dof in TRANSLATIONS:
        return _KINDS["translation"][derivative]
    if dof in ROTATIONS:
        return _KINDS["rotation"][derivative]
    raise OptionError(f"unknown platform dof '{dof}'; expected one of {', '.join(TRANSLATIONS + ROTATIONS)}")
