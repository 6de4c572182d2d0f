"""Shared constants and input checks of :mod:`vedapy.cantilever`.

References
----------
VEDA manual, section IV C (eqs. 89-91).
"""

from __future__ import annotations

import math
from numbers import Integral, Real

import numpy as np

MAX_MODES = 9
"""Largest number of eigenmodes supported (VEDA allows up to 9)."""

MAX_TIP_MASS_RATIO = 1000.0
"""Largest tip-mass ratio ``m_tip / m_c`` accepted."""


def _check_tip_mass(tip_mass_ratio: float) -> float:
    if isinstance(tip_mass_ratio, bool) or not isinstance(tip_mass_ratio, Real):
        raise ValueError(
            f"tip_mass_ratio must be a real number in [0, {MAX_TIP_MASS_RATIO:g}], "
            f"got {tip_mass_ratio!r}"
        )
    value = float(tip_mass_ratio)
    if not (math.isfinite(value) and 0.0 <= value <= MAX_TIP_MASS_RATIO):
        raise ValueError(
            f"tip_mass_ratio must be in [0, {MAX_TIP_MASS_RATIO:g}], got {tip_mass_ratio!r}"
        )
    return value


def _check_n_modes(n_modes: int) -> int:
    if (
        isinstance(n_modes, bool)
        or not isinstance(n_modes, Integral)
        or not 1 <= int(n_modes) <= MAX_MODES
    ):
        raise ValueError(
            f"n_modes must be an integer from 1 to {MAX_MODES}, got {n_modes!r}"
        )
    return int(n_modes)


def _freeze(a) -> np.ndarray:
    arr = np.array(a, dtype=float)
    arr.setflags(write=False)
    return arr
