"""How a result was obtained: method, options, inputs and toolkit version (DESIGN: conventions)."""

from __future__ import annotations

import datetime as _dt
import platform
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
import scipy

from tunnelid._version import __version__

__all__ = ["Provenance", "InputFile", "CONVENTIONS", "DIGEST_ALGORITHM"]

#: The hash function of the input digests written now (``metadata.json``: ``"digest"``).
DIGEST_ALGORITHM = "blake3"

#: The conventions every result is expressed in (docs/conventions.md).
CONVENTIONS = {
    "units": "SI",
    "axes": "tunnel axes: x downwind, z up; sway/drag/u downwind, heave/lift/w up, pitch/moment nose up",
    "loads": "per unit span",
    "phasor": "x(t) = Re(X exp(i omega t)); a positive phase leads",
    "flutter_derivatives": "Scanlan (Simiu & Scanlan 1996): h and L_S downward, K = B omega / U",
    "reduced_velocity": "V* = U / (f B)",
}


@dataclass(frozen=True)
class InputFile:
    """One input file and its digest, ``"<algorithm>:<hex>"`` (e.g. ``"blake3:af13..."``)."""

    path: str
    digest: str
    role: str = "input"

    @property
    def algorithm(self) -> str:
        """The hash function's name, the part of :attr:`digest` before the colon."""
        return self.digest.split(":", 1)[0]


@dataclass(frozen=True)
class Provenance:
    """Stamped on every result: enough to reproduce it."""

    method: str
    options: dict = field(default_factory=dict)
    inputs: tuple[InputFile, ...] = ()
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """The ``metadata.json`` document.

        Returns
        -------
        dict
            Version, creation time (UTC), method, options, conventions, inputs and environment.
        """
        return {
            "tunnelid_version": __version__,
            "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "method": self.method,
            "options": dict(self.options),
            "conventions": dict(CONVENTIONS),
            # the algorithm by name; each input's digest is "<algorithm>:<hex>" (results written
            # before BLAKE3 carry a bare SHA-256 under "sha256" instead; io.provenance reads both)
            "digest": DIGEST_ALGORITHM,
            "inputs": [
                {"path": f.path, "digest": f.digest, "role": f.role} for f in self.inputs
            ],
            "environment": {
                "python": platform.python_version(),
                "numpy": np.__version__,
                "scipy": scipy.__version__,
                "pandas": pd.__version__,
            },
            **self.extra,
        }
