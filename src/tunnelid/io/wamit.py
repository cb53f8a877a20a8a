"""Readers of WAMIT numeric output: ``.1`` (radiation), ``.3`` (excitation), ``.hst``, ``.12d/.12s``.

Every reader returns a frozen dataclass of **dimensional SI** arrays. WAMIT writes its results
nondimensionalised by the fluid density ρ, the gravity g, the length scale L (``ULEN``) and, for
excitation, the wave amplitude A (WAMIT User Manual v7, §4.1–4.3 and §4.12, [1]):

=========================  ===========================================  ==========================
file                       dimensional value                            exponent
=========================  ===========================================  ==========================
``.1`` added mass          A_ij = Ā_ij ρ L^k                            k = 3, 4, 5 for
``.1`` damping             B_ij = B̄_ij ρ ω L^k                          trans–trans, trans–rot,
                                                                        rot–rot
``.3`` excitation          X_i = X̄_i ρ g A L^m                          m = 2 forces, 3 moments
``.hst`` restoring         C_ij = C̄_ij ρ g L^k                          k = 2, 3, 4 (as ``.1``−1)
``.12d/.12s`` QTF          F_i = F̄_i ρ g A² L^m                         m = 1 forces, 2 moments
=========================  ===========================================  ==========================

In ``.1`` the period ``PER = -1`` labels the zero-frequency and ``PER = 0`` the infinite-frequency
added mass (WAMIT's convention; Capytaine's own WAMIT export swaps the two labels, which is why
:mod:`tunnelid.io.capytaine` reads Capytaine's datasets directly). Phases are in degrees with the
time dependence e^{+iωt}: x(t) = Re(X e^{iωt}), tunnelid's phasor convention, so no conjugation is
needed. Dofs are numbered 1–6 in the files (surge, sway, heave, roll, pitch, yaw) and 0–5 in the
arrays returned here.

Every bad line (too few numbers, text where a number is expected, NaN or infinity) raises
:class:`~tunnelid.errors.DataError` naming the file and the line.

References
----------
.. [1] WAMIT, Inc. (2020) WAMIT User Manual, version 7.4, chapter 4 "Output files".
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tunnelid.conventions import RIGID_BODY_DOFS
from tunnelid.errors import DataError, OptionError

__all__ = [
    "DOF_NAMES",
    "WamitRadiation",
    "WamitExcitation",
    "WamitHydrostatics",
    "WamitQTF",
    "read_wamit_1",
    "read_wamit_3",
    "read_wamit_hst",
    "read_wamit_12",
    "radiation_exponent",
]

#: Names of the six rigid-body dofs in the order of WAMIT's indices 1–6 (array index 0–5).
DOF_NAMES = RIGID_BODY_DOFS

_GRAVITY = 9.80665


def radiation_exponent(i: int, j: int) -> int:
    """Exponent k of L in A_ij = Ā_ij ρ L^k for 0-based dofs i, j (3, 4 or 5).

    Parameters
    ----------
    i, j : int
        0-based dofs (0 surge ... 5 yaw).

    Returns
    -------
    int
        k, 3 to 5.
    """
    return 3 + int(i >= 3) + int(j >= 3)


def _force_exponent(i: int) -> int:
    """Exponent m of L in X_i = X̄_i ρ g A L^m for a 0-based dof (2 forces, 3 moments)."""
    return 2 + int(i >= 3)


# --------------------------------------------------------------------------------------- results
@dataclass(frozen=True)
class WamitRadiation:
    """Radiation coefficients of a ``.1`` file (dimensional, SI).

    Attributes
    ----------
    omega : ndarray [n_omega]
        Finite, positive wave frequencies, ascending. [rad/s]
    added_mass : ndarray [n_omega, 6, 6]
        A(ω). [kg, kg m, kg m²]
    damping : ndarray [n_omega, 6, 6]
        B(ω). [kg/s, kg m/s, kg m²/s]
    added_mass_zero : ndarray [6, 6] or None
        A(0) from the ``PER = -1`` rows, ``None`` when the file has none.
    added_mass_infinite : ndarray [6, 6] or None
        A(∞) from the ``PER = 0`` rows, ``None`` when the file has none.
    present : ndarray [6, 6] of bool
        Pairs the file lists (WAMIT leaves out pairs that are zero by symmetry).
    rho, ulen : float
        Density [kg/m³] and length scale [m] used to dimensionalise.
    source : str
        The file read.
    """

    omega: np.ndarray
    added_mass: np.ndarray
    damping: np.ndarray
    added_mass_zero: np.ndarray | None
    added_mass_infinite: np.ndarray | None
    present: np.ndarray
    rho: float
    ulen: float
    source: str = ""

    @property
    def periods(self) -> np.ndarray:
        """Wave periods 2π/ω of the finite frequencies. [s]"""
        return 2.0 * np.pi / self.omega


@dataclass(frozen=True)
class WamitExcitation:
    """First-order wave excitation of a ``.3`` file, per unit wave amplitude (SI).

    Attributes
    ----------
    omega : ndarray [n_omega]
        Wave frequencies, ascending. [rad/s]
    headings : ndarray [n_beta]
        Wave headings β, ascending, as in the file but in radians. [rad]
    force : ndarray [n_omega, n_beta, 6] complex
        X(ω, β) with F(t) = Re(X A e^{iωt}) for a wave of amplitude A at the origin. [N/m, N m/m]
    present : ndarray [6] of bool
        Dofs the file lists (missing ones are zero).
    rho, ulen, gravity : float
        Values used to dimensionalise. [kg/m³], [m], [m/s²]
    source : str
    """

    omega: np.ndarray
    headings: np.ndarray
    force: np.ndarray
    present: np.ndarray
    rho: float
    ulen: float
    gravity: float
    source: str = ""

    @property
    def periods(self) -> np.ndarray:
        """Wave periods. [s]"""
        return 2.0 * np.pi / self.omega


@dataclass(frozen=True)
class WamitHydrostatics:
    """Hydrostatic restoring matrix of a ``.hst`` file (SI).

    Attributes
    ----------
    stiffness : ndarray [6, 6]
        C. [N/m, N, N m/rad]
    rho, ulen, gravity : float
    source : str
    """

    stiffness: np.ndarray
    rho: float
    ulen: float
    gravity: float
    source: str = ""


@dataclass(frozen=True)
class WamitQTF:
    """Second-order quadratic transfer functions of a ``.12d`` (difference) or ``.12s`` (sum) file.

    Attributes
    ----------
    omega : ndarray [n_omega]
        The distinct wave frequencies of the file, ascending. [rad/s]
    headings : ndarray [n_pairs, 2]
        The distinct heading pairs (β1, β2). [rad]
    qtf : ndarray [n_omega, n_omega, n_pairs, 6] complex
        Q(ω1, ω2, β1, β2) per unit amplitude squared [N/m², N m/m²], WAMIT's sign and phase
        (e^{+iωt}). The file lists one triangle; the other is filled by symmetry:
        Q(ω2, ω1) = conj(Q(ω1, ω2)) for the difference, Q(ω2, ω1) = Q(ω1, ω2) for the sum
        frequency (only for heading pairs with β1 = β2; other entries the file lacks are NaN).
    kind : str
        ``"difference"`` or ``"sum"``.
    present : ndarray [6] of bool
    rho, ulen, gravity : float
    source : str
    """

    omega: np.ndarray
    headings: np.ndarray
    qtf: np.ndarray
    kind: str
    present: np.ndarray
    rho: float
    ulen: float
    gravity: float
    source: str = ""


# ------------------------------------------------------------------------------------ line parser
def _check_scales(rho, ulen, gravity=_GRAVITY):
    for name, value in (("rho", rho), ("ulen", ulen), ("gravity", gravity)):
        if not (isinstance(value, (int, float, np.floating, np.integer)) and math.isfinite(value)
                and value > 0):
            raise OptionError(f"{name} must be a positive finite number, got {value!r}")


def _read_rows(path: Path, widths: tuple[int, ...], *, allow_header: bool = False):
    """Rows of numbers of a whitespace table; each row must have one of ``widths`` numbers.

    Returns a list of ``(line_number, values)``. A non-numeric first line is skipped when
    ``allow_header`` (the optional text header of ``.12d``/``.12s`` files).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as error:
        raise DataError(f"cannot read: {error.strerror}", file=str(path)) from None
    rows = []
    for number, line in enumerate(text.splitlines(), start=1):
        fields = line.split()
        if not fields:
            continue
        try:
            values = [float(f) for f in fields]
        except ValueError:
            if allow_header and not rows and number == 1:
                continue
            raise DataError(f"expected numbers, got {line.strip()[:60]!r}",
                            file=str(path), line=number) from None
        if len(values) not in widths:
            expected = " or ".join(str(w) for w in widths)
            raise DataError(f"expected {expected} numbers, got {len(values)} (truncated line?)",
                            file=str(path), line=number)
        if not all(math.isfinite(v) for v in values):
            raise DataError("NaN or infinite value", file=str(path), line=number)
        rows.append((number, values))
    if not rows:
        raise DataError("no data rows", file=str(path))
    return rows


def _dof(value: float, path: Path, number: int) -> int:
    index = int(round(value))
    if index != value or not 1 <= index <= 6:
        raise DataError(f"dof index {value:g} is not one of 1..6", file=str(path), line=number)
    return index - 1


def _check_monotonic(periods: list[float], path: Path) -> None:
    """Periods of the finite frequencies must appear in one strictly monotonic order."""
    p = np.asarray(periods)
    if p.size < 2:
        return
    d = np.diff(p)
    if not (np.all(d < 0) or np.all(d > 0)):
        k = int(np.argmax(d >= 0) if d[0] < 0 else np.argmax(d <= 0)) + 1
        raise DataError(f"periods are not monotonic (period {p[k]:g} s after {p[k - 1]:g} s, "
                        "or repeated)", file=str(path))


def _blocks(rows, path: Path, key):
    """Group consecutive rows by ``key(values)``; a key must not come back after it ended."""
    order, groups = [], {}
    last = None
    for number, values in rows:
        k = key(values)
        if k != last:
            if k in groups:
                raise DataError(f"rows of period {k:g} s are not contiguous", file=str(path),
                                line=number)
            groups[k] = []
            order.append(k)
            last = k
        groups[k].append((number, values))
    return order, groups


# ------------------------------------------------------------------------------------------- .1
def read_wamit_1(path, *, rho: float = 1025.0, ulen: float = 1.0) -> WamitRadiation:
    """Read a WAMIT ``.1`` file: added mass and radiation damping.

    Parameters
    ----------
    path : path-like
        The ``.1`` file: rows ``PER I J Ā [B̄]``; ``PER = -1`` zero and ``PER = 0`` infinite
        frequency (added mass only).
    rho : float, keyword-only
        Water density. [kg/m³]
    ulen : float, keyword-only
        WAMIT's length scale ULEN. [m]

    Returns
    -------
    WamitRadiation
        Dimensional A(ω), B(ω) on ascending ω (seed Eq. 10 uses them), A(0), A(∞).

    Raises
    ------
    DataError
        A bad line, non-monotonic or repeated periods, a pair listed at some periods but not at
        others, a finite period without damping values, or no finite period at all.
    """
    _check_scales(rho, ulen)
    path = Path(path)
    rows = _read_rows(path, (4, 5))
    order, groups = _blocks(rows, path, key=lambda v: v[0])
    finite = [p for p in order if p > 0]
    if any(p < 0 and p != -1.0 for p in order):
        bad = next(p for p in order if p < 0 and p != -1.0)
        raise DataError(f"negative period {bad:g} (only -1, zero frequency, is allowed)",
                        file=str(path))
    if not finite:
        raise DataError("no finite-frequency rows (only PER = -1 / 0)", file=str(path))
    _check_monotonic(finite, path)

    scale = np.array([[rho * ulen ** radiation_exponent(i, j) for j in range(6)]
                      for i in range(6)])

    def added_mass_only(period):
        matrix = np.zeros((6, 6))
        seen = np.zeros((6, 6), dtype=bool)
        for number, v in groups[period]:
            i, j = _dof(v[1], path, number), _dof(v[2], path, number)
            if seen[i, j]:
                raise DataError(f"pair ({i + 1},{j + 1}) repeated at period {period:g}", file=str(path),
                                line=number)
            seen[i, j] = True
            matrix[i, j] = v[3] * scale[i, j]
        return matrix

    a_zero = added_mass_only(-1.0) if -1.0 in groups else None
    a_inf = added_mass_only(0.0) if 0.0 in groups else None

    n = len(finite)
    omega = 2.0 * np.pi / np.asarray(finite)
    added = np.zeros((n, 6, 6))
    damping = np.zeros((n, 6, 6))
    pair_sets = []
    for k, period in enumerate(finite):
        seen = np.zeros((6, 6), dtype=bool)
        for number, v in groups[period]:
            if len(v) != 5:
                raise DataError("a finite-period row needs 5 numbers (PER I J A B)",
                                file=str(path), line=number)
            i, j = _dof(v[1], path, number), _dof(v[2], path, number)
            if seen[i, j]:
                raise DataError(f"pair ({i + 1},{j + 1}) repeated at period {period:g} s",
                                file=str(path), line=number)
            seen[i, j] = True
            added[k, i, j] = v[3] * scale[i, j]
            damping[k, i, j] = v[4] * scale[i, j] * omega[k]
        pair_sets.append(seen)
    present = pair_sets[0]
    for period, seen in zip(finite, pair_sets):
        if not np.array_equal(seen, present):
            missing = np.argwhere(present & ~seen)
            extra = np.argwhere(seen & ~present)
            which = missing[0] if missing.size else extra[0]
            what = "missing" if missing.size else "not listed at the first period but present"
            raise DataError(f"pair ({which[0] + 1},{which[1] + 1}) {what} at period {period:g} s",
                            file=str(path))
    order_idx = np.argsort(omega)
    return WamitRadiation(
        omega=omega[order_idx], added_mass=added[order_idx], damping=damping[order_idx],
        added_mass_zero=a_zero, added_mass_infinite=a_inf, present=present,
        rho=float(rho), ulen=float(ulen), source=str(path),
    )


# ------------------------------------------------------------------------------------------- .3
def read_wamit_3(path, *, rho: float = 1025.0, ulen: float = 1.0,
                 gravity: float = _GRAVITY) -> WamitExcitation:
    """Read a WAMIT ``.3`` (or ``.2``) file: first-order wave excitation.

    Parameters
    ----------
    path : path-like
        Rows ``PER BETA I Mod Pha Re Im`` (β and phase in degrees, e^{+iωt}).
    rho, ulen, gravity : float, keyword-only
        [kg/m³], [m], [m/s²]

    Returns
    -------
    WamitExcitation
        X[ω, β, dof] = (Re + i Im) ρ g L^m per unit wave amplitude, ω ascending (only
        positive finite periods are kept; a ``PER = 0`` or ``-1`` row raises).

    Raises
    ------
    DataError
        A bad line, a non-positive period, a (period, heading) combination missing, or a
        repeated entry.
    """
    _check_scales(rho, ulen, gravity)
    path = Path(path)
    rows = _read_rows(path, (7,))
    periods, headings = {}, {}
    for number, v in rows:
        if v[0] <= 0:
            raise DataError(f"period {v[0]:g} is not a finite wave period", file=str(path),
                            line=number)
        periods.setdefault(v[0], len(periods))
        headings.setdefault(v[1], len(headings))
    per_in_order = list(periods)
    _check_monotonic(per_in_order, path)
    omega = 2.0 * np.pi / np.asarray(per_in_order)
    beta = np.asarray(list(headings))
    force = np.zeros((len(omega), len(beta), 6), dtype=complex)
    seen = np.zeros(force.shape, dtype=bool)
    scale = np.array([rho * gravity * ulen ** _force_exponent(i) for i in range(6)])
    for number, v in rows:
        p, b, i = periods[v[0]], headings[v[1]], _dof(v[2], path, number)
        if seen[p, b, i]:
            raise DataError(f"dof {i + 1} repeated at period {v[0]:g} s, heading {v[1]:g} deg",
                            file=str(path), line=number)
        seen[p, b, i] = True
        force[p, b, i] = complex(v[5], v[6]) * scale[i]
    present = seen.any(axis=(0, 1))
    incomplete = ~seen[:, :, present].all(axis=2)
    if incomplete.any():
        p, b = np.argwhere(incomplete)[0]
        raise DataError(f"no row for some dof at period {per_in_order[p]:g} s, "
                        f"heading {beta[b]:g} deg", file=str(path))
    if not seen.any(axis=2).all():
        p, b = np.argwhere(~seen.any(axis=2))[0]
        raise DataError(f"period {per_in_order[p]:g} s has no row for heading {beta[b]:g} deg",
                        file=str(path))
    io = np.argsort(omega)
    ib = np.argsort(beta)
    return WamitExcitation(
        omega=omega[io], headings=np.deg2rad(beta[ib]), force=force[io][:, ib],
        present=present, rho=float(rho), ulen=float(ulen), gravity=float(gravity),
        source=str(path),
    )


# ----------------------------------------------------------------------------------------- .hst
def read_wamit_hst(path, *, rho: float = 1025.0, ulen: float = 1.0,
                   gravity: float = _GRAVITY) -> WamitHydrostatics:
    """Read a WAMIT ``.hst`` file: the hydrostatic restoring matrix.

    Parameters
    ----------
    path : path-like
        Rows ``I J C̄``.
    rho, ulen, gravity : float, keyword-only
        [kg/m³], [m], [m/s²]

    Returns
    -------
    WamitHydrostatics
        C_ij = C̄_ij ρ g L^k, k = 2, 3, 4 for trans–trans, trans–rot, rot–rot.
    """
    _check_scales(rho, ulen, gravity)
    path = Path(path)
    rows = _read_rows(path, (3,))
    stiffness = np.zeros((6, 6))
    seen = np.zeros((6, 6), dtype=bool)
    for number, v in rows:
        i, j = _dof(v[0], path, number), _dof(v[1], path, number)
        if seen[i, j]:
            raise DataError(f"pair ({i + 1},{j + 1}) repeated", file=str(path), line=number)
        seen[i, j] = True
        stiffness[i, j] = v[2] * rho * gravity * ulen ** (radiation_exponent(i, j) - 1)
    if not seen.all():
        # WAMIT writes all 36 entries; a missing one read as zero would change the restoring
        # (a missing C33 turns a 30 s heave period into 160 s without a word)
        i, j = np.argwhere(~seen)[0]
        raise DataError(f"no row for pair ({i + 1},{j + 1}) ({int((~seen).sum())} of the 36 I J pairs are "
                        "missing; WAMIT writes all 36)", file=str(path))
    _check_floating_restoring(stiffness, path)
    return WamitHydrostatics(stiffness=stiffness, rho=float(rho), ulen=float(ulen),
                             gravity=float(gravity), source=str(path))


def _check_floating_restoring(stiffness: np.ndarray, path: Path) -> None:
    """A floating body has heave restoring C33 > 0 (the waterplane) and roll/pitch restoring
    C44, C55 != 0 (waterplane inertia + buoyancy moment; WAMIT's .hst may hold them negative when
    the body's weight term is left to the mass properties, as for a spar)."""
    if not stiffness[2, 2] > 0:
        raise DataError(f"C33 = {stiffness[2, 2]:g}: a floating body's heave restoring (waterplane area) must "
                        "be positive", file=str(path))
    for k, name in ((3, "C44"), (4, "C55")):
        if stiffness[k, k] == 0:
            raise DataError(f"{name} = 0: a floating body has roll and pitch hydrostatic restoring",
                            file=str(path))


# ---------------------------------------------------------------------------------- .12d / .12s
def read_wamit_12(path, *, kind: str | None = None, rho: float = 1025.0, ulen: float = 1.0,
                  gravity: float = _GRAVITY) -> WamitQTF:
    """Read a WAMIT ``.12d`` (difference) or ``.12s`` (sum frequency) QTF file.

    Parameters
    ----------
    path : path-like
        Rows ``PER1 PER2 BETA1 BETA2 I Mod Pha Re Im`` after an optional text header line.
    kind : {"difference", "sum"}, optional, keyword-only
        Taken from the suffix (``.12d`` / ``.12s``) when not given.
    rho, ulen, gravity : float, keyword-only
        [kg/m³], [m], [m/s²]

    Returns
    -------
    WamitQTF
        Q = (Re + i Im) ρ g L^m per unit amplitude squared, m = 1 forces, 2 moments.
    """
    _check_scales(rho, ulen, gravity)
    path = Path(path)
    if kind is None:
        suffix = path.suffix.lower()
        kind = {".12d": "difference", ".12s": "sum"}.get(suffix)
        if kind is None:
            raise OptionError(f"cannot tell difference from sum QTF by the suffix '{suffix}'; "
                              "give kind='difference' or kind='sum'")
    if kind not in ("difference", "sum"):
        raise OptionError(f"kind must be 'difference' or 'sum', got {kind!r}")
    rows = _read_rows(path, (9,), allow_header=True)
    periods = sorted({v[0] for _, v in rows} | {v[1] for _, v in rows}, reverse=True)
    if periods[-1] <= 0:
        raise DataError(f"period {periods[-1]:g} is not a finite wave period", file=str(path))
    index = {p: k for k, p in enumerate(periods)}
    pairs = {}
    for _, v in rows:
        pairs.setdefault((v[2], v[3]), len(pairs))
    pair_list = sorted(pairs)
    pair_index = {p: k for k, p in enumerate(pair_list)}
    n = len(periods)
    qtf = np.full((n, n, len(pair_list), 6), np.nan + 0j)
    seen = np.zeros(qtf.shape, dtype=bool)
    scale = np.array([rho * gravity * ulen ** (1 + int(i >= 3)) for i in range(6)])
    for number, v in rows:
        a, b = index[v[0]], index[v[1]]
        h = pair_index[(v[2], v[3])]
        i = _dof(v[4], path, number)
        if seen[a, b, h, i]:
            raise DataError(f"entry repeated (periods {v[0]:g}, {v[1]:g} s, dof {i + 1})",
                            file=str(path), line=number)
        seen[a, b, h, i] = True
        qtf[a, b, h, i] = complex(v[7], v[8]) * scale[i]
    for h, (b1, b2) in enumerate(pair_list):
        if b1 != b2:
            continue
        fill = ~seen[:, :, h, :] & np.swapaxes(seen[:, :, h, :], 0, 1)
        mirrored = np.swapaxes(qtf[:, :, h, :], 0, 1)
        if kind == "difference":
            mirrored = np.conj(mirrored)
        qtf[:, :, h, :] = np.where(fill, mirrored, qtf[:, :, h, :])
    present = seen.any(axis=(0, 1, 2))
    omega = 2.0 * np.pi / np.asarray(periods)        # periods descending -> omega ascending
    return WamitQTF(
        omega=omega, headings=np.deg2rad(np.asarray(pair_list, dtype=float).reshape(-1, 2)),
        qtf=qtf, kind=kind, present=present, rho=float(rho), ulen=float(ulen),
        gravity=float(gravity), source=str(path),
    )
