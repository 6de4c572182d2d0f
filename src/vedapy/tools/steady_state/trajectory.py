"""The prescribed single-harmonic tip motion of the steady-state method (manual III E):
d = Z + A_1 cos(w_1 t) + A_2 cos(w_2 t), tabulated at the samples or at any time."""
from __future__ import annotations

import math

import numpy as np

from ...numerics.jit import kernel


def trajectory_table(w1: float, w2: float, dt: float, n: int) -> np.ndarray:
    """cos(w_1 t), -w_1 sin(w_1 t), cos(w_2 t), -w_2 sin(w_2 t) at the samples t = j dt / 2,
    j even (j = 0 .. 2n - 1; the odd columns are the midpoints)."""
    t = np.arange(2 * n) * (0.5 * dt)
    return np.ascontiguousarray(np.vstack([np.cos(w1 * t), -w1 * np.sin(w1 * t),
                                           np.cos(w2 * t), -w2 * np.sin(w2 * t)]))


@kernel(inline=True)
def _point(z, a1, a2, tr, j):
    """(gap, rate) at half-sample j of the trajectory (the table)."""
    return (z + a1 * tr[0, j] + a2 * tr[2, j], a1 * tr[1, j] + a2 * tr[3, j])


@kernel(inline=True)
def _at(z, a1, a2, w1, w2, t):
    """(gap, rate, q1, q1', q2, q2') at time t."""
    c1, s1 = math.cos(w1 * t), math.sin(w1 * t)
    c2, s2 = math.cos(w2 * t), math.sin(w2 * t)
    q1, v1, q2, v2 = a1 * c1, -w1 * a1 * s1, a2 * c2, -w2 * a2 * s2
    return z + q1 + q2, v1 + v2, q1, v1, q2, v2
