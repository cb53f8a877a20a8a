"""The structure of a sectional model: mass, inertia and still-air modes per unit length.

The record :func:`tunnelid.io.structure.read_structure` makes from STRUCTURE.toml and
:func:`tunnelid.aero.stability.solve_pk` takes (it is re-exported there). A record, not science:
it validates its fields at construction and states its diagonal structural matrices.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tunnelid.conventions import SECTION_DOFS as DOFS
from tunnelid.errors import OptionError

__all__ = ["StructuralMode", "SectionalStructure"]


@dataclass(frozen=True)
class StructuralMode:
    """One still-air mode of the section (one dof).

    Parameters
    ----------
    dof : {"heave", "pitch", "sway"}
    frequency_hz : float
        Natural frequency without wind. [Hz], > 0
    damping_ratio : float
        Viscous structural damping ratio of the mode. [-], 0 <= zeta < 1
    """

    dof: str
    frequency_hz: float
    damping_ratio: float

    def __post_init__(self):
        if self.dof not in DOFS:
            raise OptionError(f"unknown dof '{self.dof}' (expected heave, pitch or sway)")
        if not (np.isfinite(self.frequency_hz) and self.frequency_hz > 0):
            raise OptionError(f"{self.dof} mode: frequency must be positive, got {self.frequency_hz}")
        if not (np.isfinite(self.damping_ratio) and 0 <= self.damping_ratio < 1):
            raise OptionError(
                f"{self.dof} mode: damping ratio must be in [0, 1), got {self.damping_ratio}")


@dataclass(frozen=True)
class SectionalStructure:
    """A deck section per unit length: chord, air, mass, inertia and its modes.

    Parameters
    ----------
    chord_m : float
        Deck width B. [m]
    air_density_kg_m3 : float
        rho. [kg/m³]
    mass_kg_per_m : float
        Mass per unit length (heave and sway). [kg/m]
    inertia_kg_m2_per_m : float
        Polar mass moment of inertia per unit length about the rotation axis. [kg m²/m]
    modes : tuple of StructuralMode
        One per dof, at most one each; heave and pitch are required, sway optional.
    """

    chord_m: float
    air_density_kg_m3: float
    mass_kg_per_m: float
    inertia_kg_m2_per_m: float
    modes: tuple = field(default_factory=tuple)

    def __post_init__(self):
        for key in ("chord_m", "air_density_kg_m3", "mass_kg_per_m", "inertia_kg_m2_per_m"):
            value = getattr(self, key)
            if not (isinstance(value, (int, float, np.floating)) and np.isfinite(value) and value > 0):
                raise OptionError(f"{key} must be a positive number, got {value!r}")
        modes = tuple(self.modes)
        object.__setattr__(self, "modes", modes)
        dofs = [m.dof for m in modes]
        if len(set(dofs)) != len(dofs):
            raise OptionError(f"each dof may have one mode only, got {', '.join(dofs)}")
        if not {"heave", "pitch"} <= set(dofs):
            raise OptionError("a sectional model needs a heave and a pitch mode")

    @property
    def dofs(self) -> tuple[str, ...]:
        """The dofs in Scanlan's coordinate order (heave, pitch[, sway])."""
        present = {m.dof for m in self.modes}
        return tuple(d for d in DOFS if d in present)

    def mode(self, dof: str) -> StructuralMode:
        """The structural mode of one degree of freedom.

        Parameters
        ----------
        dof : str
            Degree of freedom, ``"heave"``, ``"pitch"`` or ``"sway"``.

        Returns
        -------
        StructuralMode
            The mode of ``dof`` (StopIteration if the structure has none).
        """
        return next(m for m in self.modes if m.dof == dof)

    def matrices(self):
        """Structural mass, damping and stiffness matrices in the order of :attr:`dofs`."""
        mass = {"heave": self.mass_kg_per_m, "pitch": self.inertia_kg_m2_per_m,
                "sway": self.mass_kg_per_m}
        m = np.array([mass[d] for d in self.dofs])
        omega = np.array([2 * np.pi * self.mode(d).frequency_hz for d in self.dofs])
        zeta = np.array([self.mode(d).damping_ratio for d in self.dofs])
        return np.diag(m), np.diag(2.0 * zeta * m * omega), np.diag(m * omega**2)
