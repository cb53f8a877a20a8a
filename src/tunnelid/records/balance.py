"""A six-component balance as campaign.toml's ``[[balances]]`` declares it (validated by io.balance)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["BALANCE_COMPONENTS", "BalanceSpec"]

#: Rows of a calibration matrix: forces [N] and moments [N m] in balance axes.
BALANCE_COMPONENTS = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")


@dataclass(frozen=True, eq=False)
class BalanceSpec:
    """One balance: raw input channels, calibration, position.

    Attributes
    ----------
    name : str
        The balance's name (unique in the campaign).
    inputs : tuple of str
        Raw channels (volts, counts), in the calibration matrix's column order.
    input_unit : str
        ``V``, ``mV`` or ``counts``: what the calibration multiplies.
    calibration : ndarray, shape (6, n)
        Linear calibration: loads (Fx, Fy, Fz [N], Mx, My, Mz [N m]) per input unit, cross-talk
        in the off-diagonal terms.
    quadratic : ndarray, shape (6, n(n+1)/2), or None
        Second-order interaction terms, multiplying v_i v_j (i <= j) in the order
        (1,1), (1,2), ..., (1,n), (2,2), ..., (n,n).
    position_m : ndarray, shape (3,)
        The balance's load centre relative to the model's reference point, balance axes. [m]
    box : str or None
        The box (of a multi-box deck) whose load this balance measures.
    delay_s : float
        Delay of the balance's conditioning (removed from every input before calibration). [s]
    """

    name: str
    inputs: tuple
    input_unit: str
    calibration: np.ndarray
    quadratic: np.ndarray | None
    position_m: np.ndarray
    box: str | None = None
    delay_s: float = 0.0
