"""Balances that record raw signals: ``[[balances]]`` of campaign.toml, calibration and transfer.

A balance's loads in its own axes are ``F, M = C v + Q (v_i v_j)_{i<=j}`` (v: the zeroed raw
inputs, C the 6×n linear calibration matrix with cross-talk, Q the optional second-order
interaction terms, as six-component balance calibrations provide them; AIAA R-091-2003,
"Calibration and Use of Internal Strain-Gage Balances"). The loads at the model's reference point
are the sum over balances of F and of M + r × F (r: the balance's ``position_m``). Balance axes are
right-handed, x downwind (drag), z up (lift), y = z × x, so that My is the nose-up moment.
"""

from __future__ import annotations

import math

import numpy as np

from tunnelid.errors import CampaignError
from tunnelid.records.balance import BALANCE_COMPONENTS, BalanceSpec

__all__ = ["INPUT_UNITS", "parse_balances", "calibrate", "transfer_to_reference", "quadratic_terms"]

INPUT_UNITS = ("V", "mV", "counts")
_KEYS = ("name", "inputs", "input_unit", "calibration", "calibration_quadratic", "position_m", "box", "delay_s")


def _matrix(value, rows: int, columns: int, what: str, where: str) -> np.ndarray:
    shape_text = f"{rows}x{columns}"
    if not isinstance(value, list) or not all(isinstance(row, list) for row in value):
        raise CampaignError(f"{where} {what} must be a list of {rows} rows ({shape_text})", file="campaign.toml")
    got = f"{len(value)}x{'/'.join(sorted({str(len(row)) for row in value})) or 0}"
    if len(value) != rows or any(len(row) != columns for row in value):
        raise CampaignError(f"{where} {what} is {got}, expected {shape_text} (rows {', '.join(BALANCE_COMPONENTS)}; "
                            f"one column per input)", file="campaign.toml")
    if not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
               for row in value for x in row):
        raise CampaignError(f"{where} {what} must hold finite numbers", file="campaign.toml")
    return np.array(value, dtype=float)


def parse_balances(settings: dict) -> tuple[BalanceSpec, ...]:
    """Validate the ``[[balances]]`` array of campaign.toml.

    Parameters
    ----------
    settings : dict
        The parsed campaign.toml.

    Returns
    -------
    tuple of BalanceSpec
        One per balance, in file order (empty when the campaign declares none).

    Raises
    ------
    CampaignError
        A one-line message naming the balance and the key at fault (e.g. a calibration matrix of
        the wrong shape).
    """
    entries = settings.get("balances", [])
    if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
        raise CampaignError("balances must be an array of tables [[balances]]", file="campaign.toml")
    balances, names = [], set()
    for index, entry in enumerate(entries):
        name = entry.get("name", f"#{index + 1}")
        where = f"[[balances]] '{name}'"
        if not isinstance(name, str) or not name:
            raise CampaignError(f"[[balances]] #{index + 1} 'name' must be a non-empty string", file="campaign.toml")
        if name in names:
            raise CampaignError(f"{where} is declared twice", file="campaign.toml")
        names.add(name)
        unknown = sorted(set(entry) - set(_KEYS))
        if unknown:
            raise CampaignError(f"{where} has unknown key(s) {', '.join(unknown)}; expected {', '.join(_KEYS)}",
                                file="campaign.toml")
        for key in ("inputs", "input_unit", "calibration", "position_m"):
            if key not in entry:
                raise CampaignError(f"{where} has no '{key}'", file="campaign.toml")
        inputs = entry["inputs"]
        if not isinstance(inputs, list) or not inputs or not all(isinstance(c, str) and c for c in inputs):
            raise CampaignError(f"{where} 'inputs' must be a list of channel names", file="campaign.toml")
        if len(set(inputs)) != len(inputs):
            raise CampaignError(f"{where} 'inputs' names a channel twice", file="campaign.toml")
        unit = entry["input_unit"]
        if unit not in INPUT_UNITS:
            raise CampaignError(f"{where} input_unit must be one of {', '.join(INPUT_UNITS)}, got {unit!r}",
                                file="campaign.toml")
        n = len(inputs)
        calibration = _matrix(entry["calibration"], 6, n, "calibration", where)
        if np.linalg.matrix_rank(calibration) < min(6, n):
            raise CampaignError(f"{where} calibration matrix is singular (rank {np.linalg.matrix_rank(calibration)})",
                                file="campaign.toml")
        quadratic = None
        if "calibration_quadratic" in entry:
            quadratic = _matrix(entry["calibration_quadratic"], 6, n * (n + 1) // 2, "calibration_quadratic", where)
        position = entry["position_m"]
        if (not isinstance(position, list) or len(position) != 3
                or not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in position)):
            raise CampaignError(f"{where} position_m must be three numbers [x, y, z] in m, got {position!r}",
                                file="campaign.toml")
        box = entry.get("box")
        if box is not None and (not isinstance(box, str) or not box):
            raise CampaignError(f"{where} 'box' must be a non-empty string", file="campaign.toml")
        delay = entry.get("delay_s", 0.0)
        if isinstance(delay, bool) or not isinstance(delay, (int, float)) or not math.isfinite(delay):
            raise CampaignError(f"{where} delay_s must be a number of seconds, got {delay!r}", file="campaign.toml")
        balances.append(BalanceSpec(name=name, inputs=tuple(inputs), input_unit=unit, calibration=calibration,
                                    quadratic=quadratic, position_m=np.array(position, dtype=float), box=box,
                                    delay_s=float(delay)))
    return tuple(balances)


def quadratic_terms(inputs: np.ndarray) -> np.ndarray:
    """The products v_i v_j (i <= j) of a balance's inputs, in calibration_quadratic's column order.

    Parameters
    ----------
    inputs : ndarray, shape (n, N)
        Zeroed raw inputs, one row per input. [input unit]

    Returns
    -------
    ndarray, shape (n(n+1)/2, N)
        Rows (1,1), (1,2), ..., (1,n), (2,2), ..., (n,n). [input unit²]
    """
    i, j = np.triu_indices(inputs.shape[0])
    return inputs[i] * inputs[j]


def calibrate(balance: BalanceSpec, inputs: np.ndarray) -> np.ndarray:
    """Loads in balance axes from zeroed raw inputs: C v (+ Q v⊗v).

    Parameters
    ----------
    balance : BalanceSpec
        The balance (its calibration and optional quadratic terms).
    inputs : ndarray, shape (n, N) or (n,)
        Zeroed raw inputs in the balance's input order. [input unit]

    Returns
    -------
    ndarray, shape (6, N) or (6,)
        Fx, Fy, Fz [N], Mx, My, Mz [N m] in balance axes, at the balance's load centre.
    """
    inputs = np.asarray(inputs, dtype=float)
    vector = inputs.ndim == 1
    v = inputs[:, None] if vector else inputs
    loads = balance.calibration @ v
    if balance.quadratic is not None:
        loads = loads + balance.quadratic @ quadratic_terms(v)
    return loads[:, 0] if vector else loads


def transfer_to_reference(loads: np.ndarray, position_m) -> np.ndarray:
    """Move loads from a balance's load centre to the model's reference point: F, M + r × F.

    Parameters
    ----------
    loads : ndarray, shape (6, N) or (6,)
        Fx, Fy, Fz [N], Mx, My, Mz [N m] at the balance.
    position_m : sequence of 3 float
        r, the balance's load centre relative to the reference point. [m]

    Returns
    -------
    ndarray
        The same forces and the moments about the reference point. [N, N m]
    """
    loads = np.asarray(loads, dtype=float)
    r = np.asarray(position_m, dtype=float)
    force, moment = loads[:3], loads[3:]
    cross = np.cross(r, force, axis=0) if force.ndim == 1 else np.cross(r[:, None], force, axis=0)
    return np.concatenate([force, moment + cross])
