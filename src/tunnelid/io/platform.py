"""Reader of the numerical-floater platform file (``PLATFORM.toml``, spec "The numerical floater").

The file describes one floating body at full scale: its WAMIT files (stem beside the file), the
fluid, mass properties about the centre of mass, added stiffness (mooring) and damping, optional
Morison members, and the sea state to simulate. Every key is checked; a missing, unknown or
malformed key raises :class:`~tunnelid.errors.InputError` naming the file and the key.

Extensions of the spec (documented in docs/floater.md):

- ``radiation_ss = "x.ss"``: use an existing HydroDyn state-space file instead of fitting ``.1``.
- ``damping = [[6×6]]`` as an alternative to ``damping_diagonal``.
- ``[sea]``: ``kind = "white_noise"`` (``hs_m``, ``omega_low_rad_s``, ``omega_high_rad_s``),
  ``"still"``; ``omega_low_rad_s``/``omega_high_rad_s`` spectrum cut-offs for JONSWAP too;
  ``rayleigh_amplitudes``; ``second_order_cutoff_rad_s``; ``offset_deg`` for rotational decays;
  ``start = "rest"`` or ``"steady"`` (regular waves: start on the periodic response).
- ``[rao]``: ``omega_min_rad_s``, ``omega_max_rad_s``, ``n``.
- ``[[morison]]``: members ``start_m``, ``end_m``, ``diameter_m`` (or ``diameter_start_m``,
  ``diameter_end_m``), ``cd``, ``cax``; ``morison_strip_length_m`` at the top level.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tunnelid.conventions import RIGID_BODY_DOFS
from tunnelid.errors import InputError
from tunnelid.io.validate import number, read_toml

__all__ = ["SeaSpec", "MorisonMemberSpec", "PlatformSpec", "read_platform", "DOF_NAMES", "SEA_KINDS"]

DOF_NAMES = RIGID_BODY_DOFS
SEA_KINDS = ("jonswap", "white_noise", "regular", "decay", "still")
SECOND_ORDER = ("none", "newman", "full")

_TOP_KEYS = {
    "wamit", "water_density_kg_m3", "gravity_m_s2", "water_depth_m", "ulen_m", "mass_kg",
    "center_of_mass_m", "inertia_kg_m2", "reference_point_m", "stiffness", "stiffness_diagonal",
    "damping_diagonal", "damping", "quadratic_damping_diagonal", "radiation_ss", "sea", "rao",
    "morison", "morison_strip_length_m", "title",
}
_SEA_KEYS = {
    "kind", "hs_m", "tp_s", "gamma", "heading_deg", "duration_s", "dt_s", "seed", "second_order",
    "height_m", "period_s", "dof", "offset", "offset_deg", "omega_low_rad_s", "omega_high_rad_s",
    "rayleigh_amplitudes", "second_order_cutoff_rad_s", "start",
}
_RAO_KEYS = {"omega_min_rad_s", "omega_max_rad_s", "n"}
_MORISON_KEYS = {"start_m", "end_m", "diameter_m", "diameter_start_m", "diameter_end_m", "cd", "cax"}


@dataclass(frozen=True)
class SeaSpec:
    """The ``[sea]`` table (SI; heading in rad)."""

    kind: str
    duration_s: float
    dt_s: float
    heading_rad: float = 0.0
    hs_m: float | None = None
    tp_s: float | None = None
    gamma: float | None = None
    seed: int = 0
    second_order: str = "none"
    height_m: float | None = None
    period_s: float | None = None
    decay_dof: int | None = None
    decay_offset: float | None = None
    omega_low_rad_s: float = 0.0
    omega_high_rad_s: float | None = None
    rayleigh_amplitudes: bool = False
    second_order_cutoff_rad_s: float | None = None
    start: str = "rest"


@dataclass(frozen=True)
class MorisonMemberSpec:
    """One ``[[morison]]`` member."""

    start_m: tuple
    end_m: tuple
    diameter_start_m: float
    diameter_end_m: float
    cd: float
    cax: float = 0.0


@dataclass(frozen=True)
class PlatformSpec:
    """Everything a platform file says, paths resolved, SI units.

    Attributes (all SI): ``wamit_stem`` (Path without suffix), ``radiation_ss`` (Path or None),
    ``density``, ``gravity``, ``depth`` (None: deep water), ``ulen``, ``mass``,
    ``center_of_mass`` (3,), ``inertia`` (3,), ``reference_point`` (3,), ``stiffness`` (6, 6),
    ``damping`` (6, 6), ``quadratic_damping`` (6,), ``sea``, ``rao_omega`` (grid or None),
    ``morison`` (members), ``morison_strip_length``, ``path``.
    """

    path: Path
    wamit_stem: Path
    density: float
    gravity: float
    depth: float | None
    ulen: float
    mass: float
    center_of_mass: np.ndarray
    inertia: np.ndarray
    reference_point: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    quadratic_damping: np.ndarray
    sea: SeaSpec
    radiation_ss: Path | None = None
    rao_omega: np.ndarray | None = None
    morison: tuple = field(default_factory=tuple)
    morison_strip_length: float = 1.0
    title: str = ""

    def wamit_file(self, suffix: str) -> Path:
        """The WAMIT file with this suffix (".1", ".3", ".hst", ".12d").

        Parameters
        ----------
        suffix : str
            WAMIT file suffix, with its dot.

        Returns
        -------
        Path
            The file next to ``wamit_stem``.
        """
        return self.wamit_stem.with_name(self.wamit_stem.name + suffix)


class _Reader:
    def __init__(self, path: Path):
        self.path = path

    def fail(self, message: str):
        raise InputError(message, file=str(self.path))

    def unknown(self, table: dict, allowed: set, where: str):
        extra = sorted(set(table) - allowed)
        if extra:
            self.fail(f"{where}unknown key(s) {', '.join(extra)}; expected some of {', '.join(sorted(allowed))}")

    def number(self, table: dict, key: str, where: str = "", *, default=None, positive=False,
               non_negative=False, required=True, minimum=None, maximum=None):
        return number(table, key, where.strip(), file=str(self.path), required=required and default is None,
                      default=default, positive=positive, non_negative=non_negative,
                      minimum=minimum, maximum=maximum)

    def _finite_list(self, value, size: int) -> bool:
        if not isinstance(value, list) or len(value) != size:
            return False
        for v in value:
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                return False
            try:
                if not math.isfinite(float(v)):
                    return False
            except OverflowError:  # an integer too large for a float
                return False
        return True

    def vector(self, table: dict, key: str, size: int, where: str = "", *, default=None):
        if key not in table:
            if default is None:
                self.fail(f"{where}missing '{key}' ({size} numbers)")
            return np.asarray(default, dtype=float)
        value = table[key]
        if not self._finite_list(value, size):
            self.fail(f"{where}'{key}' must be a list of {size} finite numbers, got {_short(value)}")
        return np.asarray(value, dtype=float)

    def matrix6(self, table: dict, key: str):
        value = table[key]
        if not isinstance(value, list) or len(value) != 6:
            self.fail(f"'{key}' must be 6 rows of 6 numbers")
        rows = []
        for i, row in enumerate(value):
            if not self._finite_list(row, 6):
                self.fail(f"'{key}' row {i + 1} must be 6 finite numbers, got {_short(row)}")
            rows.append(row)
        return np.asarray(rows, dtype=float)


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


#: Plausible density of the water of a platform file [kg/m^3]: fresh water ~998, sea water ~1025;
#: outside the range the value is not water (air ~1.2 is off by ~1000, g/cm^3 gives ~1).
WATER_DENSITY_RANGE_KG_M3 = (950.0, 1100.0)
#: Largest RAO grid (a typo such as n = 10**9 would exhaust the memory before any error).
MAX_RAO_POINTS = 100_000


def _read_sea(r: _Reader, sea) -> SeaSpec:
    w = "[sea] "
    if not isinstance(sea, dict):
        r.fail("missing [sea] table")
    r.unknown(sea, _SEA_KEYS, w)
    kind = sea.get("kind")
    if kind not in SEA_KINDS:
        r.fail(f"{w}'kind' must be one of {', '.join(SEA_KINDS)}, got {kind!r}")
    duration = r.number(sea, "duration_s", w, positive=True)
    dt = r.number(sea, "dt_s", w, positive=True)
    if dt >= duration:
        r.fail(f"{w}'dt_s' ({dt}) must be smaller than 'duration_s' ({duration})")
    second = sea.get("second_order", "none")
    if second not in SECOND_ORDER:
        r.fail(f"{w}'second_order' must be one of {', '.join(SECOND_ORDER)}, got {second!r}")
    seed = sea.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2 ** 63:
        r.fail(f"{w}'seed' must be a non-negative integer below 2**63, got {_short(seed)}")
    start = sea.get("start", "steady" if kind == "regular" else "rest")
    if start not in ("rest", "steady"):
        r.fail(f"{w}'start' must be 'rest' or 'steady', got {start!r}")
    if start == "steady" and kind != "regular":
        r.fail(f"{w}'start = \"steady\"' is only for regular waves")
    rayleigh = sea.get("rayleigh_amplitudes", False)
    if not isinstance(rayleigh, bool):
        r.fail(f"{w}'rayleigh_amplitudes' must be true or false, got {rayleigh!r}")
    values = dict(
        kind=kind, duration_s=duration, dt_s=dt,
        heading_rad=math.radians(r.number(sea, "heading_deg", w, default=0.0, required=False)),
        seed=seed, second_order=second, start=start, rayleigh_amplitudes=rayleigh,
        omega_low_rad_s=r.number(sea, "omega_low_rad_s", w, default=0.0, required=False, non_negative=True),
        omega_high_rad_s=r.number(sea, "omega_high_rad_s", w, required=False, positive=True),
        second_order_cutoff_rad_s=r.number(sea, "second_order_cutoff_rad_s", w, required=False, positive=True),
    )
    wave_only = {"hs_m", "tp_s", "gamma", "height_m", "period_s"}
    if kind in ("jonswap", "white_noise"):
        values["hs_m"] = r.number(sea, "hs_m", w, positive=True)
    if kind == "jonswap":
        values["tp_s"] = r.number(sea, "tp_s", w, positive=True)
        gamma = r.number(sea, "gamma", w, required=False)
        if gamma is not None and not (1.0 <= gamma <= 7.0):
            r.fail(f"{w}'gamma' must be in [1, 7], got {gamma}")
        values["gamma"] = gamma
    if kind == "white_noise":
        if "omega_high_rad_s" not in sea:
            r.fail(f"{w}white noise needs 'omega_low_rad_s' and 'omega_high_rad_s'")
        if values["omega_high_rad_s"] <= values["omega_low_rad_s"]:
            r.fail(f"{w}'omega_high_rad_s' must exceed 'omega_low_rad_s'")
    if kind == "regular":
        values["height_m"] = r.number(sea, "height_m", w, non_negative=True)
        values["period_s"] = r.number(sea, "period_s", w, positive=True)
    if kind == "decay":
        dof = sea.get("dof")
        if dof not in DOF_NAMES:
            r.fail(f"{w}'dof' must be one of {', '.join(DOF_NAMES)}, got {dof!r}")
        index = DOF_NAMES.index(dof)
        if ("offset" in sea) == ("offset_deg" in sea):
            r.fail(f"{w}give exactly one of 'offset' (m or rad) and 'offset_deg'")
        if "offset_deg" in sea:
            if index < 3:
                r.fail(f"{w}'offset_deg' is for roll, pitch or yaw; give 'offset' in m for {dof}")
            offset = math.radians(r.number(sea, "offset_deg", w))
        else:
            offset = r.number(sea, "offset", w)
        values["decay_dof"], values["decay_offset"] = index, offset
        if second != "none":
            r.fail(f"{w}a decay has no waves: 'second_order' must be 'none'")
    if kind in ("decay", "still"):
        given = sorted(wave_only & set(sea))
        if given:
            r.fail(f"{w}kind '{kind}' takes no wave parameters, got {', '.join(given)}")
    if kind in ("regular", "white_noise") and "gamma" in sea:
        r.fail(f"{w}'gamma' is only for kind 'jonswap'")
    return SeaSpec(**values)


def read_platform(path) -> PlatformSpec:
    """Read and check a platform file.

    Parameters
    ----------
    path : str or Path
        The TOML file; the WAMIT stem and ``radiation_ss`` are relative to its folder.

    Returns
    -------
    PlatformSpec

    Raises
    ------
    InputError
        Any missing, unknown or malformed key, or a WAMIT file that is not there.
    """
    path = Path(path)
    r = _Reader(path)
    if not path.is_file():
        r.fail("platform file not found")
    doc = read_toml(path)
    r.unknown(doc, _TOP_KEYS, "")
    stem = doc.get("wamit")
    if not isinstance(stem, str) or not stem:
        r.fail("missing 'wamit' (stem of the WAMIT files beside this file)")
    wamit_stem = (path.parent / stem)
    for suffix in (".1", ".3", ".hst"):
        f = wamit_stem.with_name(wamit_stem.name + suffix)
        if not f.is_file():
            r.fail(f"WAMIT file '{f.name}' not found beside the platform file (wamit = {stem!r})")
    if "stiffness" in doc and "stiffness_diagonal" in doc:
        r.fail("give 'stiffness' (6x6) or 'stiffness_diagonal' (6), not both")
    if "damping" in doc and "damping_diagonal" in doc:
        r.fail("give 'damping' (6x6) or 'damping_diagonal' (6), not both")
    stiffness = (r.matrix6(doc, "stiffness") if "stiffness" in doc
                 else np.diag(r.vector(doc, "stiffness_diagonal", 6, default=np.zeros(6))))
    damping = (r.matrix6(doc, "damping") if "damping" in doc
               else np.diag(r.vector(doc, "damping_diagonal", 6, default=np.zeros(6))))
    quadratic = r.vector(doc, "quadratic_damping_diagonal", 6, default=np.zeros(6))
    if np.any(quadratic < 0):
        r.fail("'quadratic_damping_diagonal' must not be negative")
    inertia = r.vector(doc, "inertia_kg_m2", 3)
    if np.any(inertia <= 0):
        r.fail("'inertia_kg_m2' must be positive")
    depth = r.number(doc, "water_depth_m", default=None, required=False, positive=True)
    reference = r.vector(doc, "reference_point_m", 3, default=np.zeros(3))
    if np.any(reference != 0.0):
        # WAMIT's matrices are about the body origin; moving them to another point is not done here
        r.fail("'reference_point_m' must be the WAMIT body origin [0, 0, 0]; transforming the WAMIT "
               "matrices to another point is not supported")
    radiation_ss = None
    if "radiation_ss" in doc:
        if not isinstance(doc["radiation_ss"], str):
            r.fail("'radiation_ss' must be a file name")
        radiation_ss = path.parent / doc["radiation_ss"]
        if not radiation_ss.is_file():
            r.fail(f"radiation_ss file '{doc['radiation_ss']}' not found beside the platform file")
    rao_omega = None
    if "rao" in doc:
        rao = doc["rao"]
        if not isinstance(rao, dict):
            r.fail("[rao] must be a table")
        r.unknown(rao, _RAO_KEYS, "[rao] ")
        lo = r.number(rao, "omega_min_rad_s", "[rao] ", positive=True)
        hi = r.number(rao, "omega_max_rad_s", "[rao] ", positive=True)
        n = rao.get("n", 200)
        if isinstance(n, bool) or not isinstance(n, int) or not 2 <= n <= MAX_RAO_POINTS:
            r.fail(f"[rao] 'n' must be an integer from 2 to {MAX_RAO_POINTS}, got {_short(n)}")
        if hi <= lo:
            r.fail("[rao] 'omega_max_rad_s' must exceed 'omega_min_rad_s'")
        rao_omega = np.linspace(lo, hi, n)
    members = []
    raw_members = doc.get("morison", [])
    if not isinstance(raw_members, list):
        r.fail("'morison' must be an array of tables ([[morison]])")
    for i, m in enumerate(raw_members):
        w = f"[[morison]] #{i + 1} "
        if not isinstance(m, dict):
            r.fail(f"{w}must be a table")
        r.unknown(m, _MORISON_KEYS, w)
        if "diameter_m" in m:
            if "diameter_start_m" in m or "diameter_end_m" in m:
                r.fail(f"{w}give 'diameter_m' or 'diameter_start_m'/'diameter_end_m', not both")
            d0 = d1 = r.number(m, "diameter_m", w, positive=True)
        else:
            d0 = r.number(m, "diameter_start_m", w, positive=True)
            d1 = r.number(m, "diameter_end_m", w, positive=True)
        start = r.vector(m, "start_m", 3, w)
        end = r.vector(m, "end_m", 3, w)
        if np.allclose(start, end):
            r.fail(f"{w}has zero length")
        members.append(MorisonMemberSpec(
            start_m=tuple(start), end_m=tuple(end), diameter_start_m=d0, diameter_end_m=d1,
            cd=r.number(m, "cd", w, non_negative=True),
            cax=r.number(m, "cax", w, default=0.0, required=False, non_negative=True)))
    sea = _read_sea(r, doc.get("sea"))
    if sea.second_order != "none":
        qtf = wamit_stem.with_name(wamit_stem.name + ".12d")
        if not qtf.is_file():
            r.fail(f"[sea] second_order = '{sea.second_order}' needs '{qtf.name}' beside the platform file")
    title = doc.get("title", "")
    if not isinstance(title, str):
        r.fail("'title' must be a string")
    return PlatformSpec(
        path=path, wamit_stem=wamit_stem, title=title,
        density=r.number(doc, "water_density_kg_m3", default=1025.0, required=False,
                         minimum=WATER_DENSITY_RANGE_KG_M3[0], maximum=WATER_DENSITY_RANGE_KG_M3[1]),
        gravity=r.number(doc, "gravity_m_s2", default=9.80665, required=False, positive=True),
        depth=depth,
        ulen=r.number(doc, "ulen_m", default=1.0, required=False, positive=True),
        mass=r.number(doc, "mass_kg", positive=True),
        center_of_mass=r.vector(doc, "center_of_mass_m", 3),
        inertia=inertia,
        reference_point=reference,
        stiffness=stiffness, damping=damping, quadratic_damping=quadratic,
        sea=sea,
        radiation_ss=radiation_ss, rao_omega=rao_omega, morison=tuple(members),
        morison_strip_length=r.number(doc, "morison_strip_length_m", default=1.0, required=False, positive=True),
    )
