"""The axisymmetric surface-displacement kernel of Attard's model (manual eq. 56-57, 64).

A pressure P(s) on an elastic half-space displaces its surface by
u(r) = -(1/E*) int_0^inf P(s) k(r, s) s ds with (manual eq. 64)

    k(r, s) = 4 / (pi r) K(s^2 / r^2)    s < r
    k(r, s) = 4 / (pi s) K(r^2 / s^2)    s > r

K(m) the complete elliptic integral of the first kind of parameter m (scipy.special.ellipk).
k has a logarithmic singularity at s = r, integrable: the discrete kernel uses the cell
average of k(r_i, s) s over each radial cell (exact quadrature where the cell is at or
next to r_i, the midpoint value elsewhere), times the trapezoid weight of the cell, so
that u_i = -(1/E*) sum_j W_ij P_j. This replaces VEDA's closed-form diagonal (its
reference [75]) by the quadrature it approximates.
"""
from __future__ import annotations

import functools
import math

import numpy as np
from scipy import integrate, special

__all__ = ["radial_mesh", "kernel", "kernel_matrix"]


def radial_mesh(extent: float, points: int):
    """VEDA's mesh: r_i = (i - 1/2) dr, dr = extent / (points - 1), i = 1..points
    (shifted by half a cell from r = 0), and the trapezoid weights."""
    dr = extent / (points - 1)
    r = (np.arange(points) + 0.5) * dr
    w = np.full(points, dr)
    w[0] = w[-1] = 0.5 * dr
    return r, w


def kernel(r: float, s):
    """k(r, s) s of manual eq. 64 (k with its 4/pi), vectorised over s != r."""
    s = np.asarray(s, dtype=float)
    inner = s < r
    out = np.empty_like(s)
    out[inner] = 4.0 / (math.pi * r) * special.ellipk((s[inner] / r) ** 2) * s[inner]
    out[~inner] = 4.0 / math.pi * special.ellipk((r / s[~inner]) ** 2)
    return out


def kernel_matrix(extent: float, points: int) -> np.ndarray:
    """W_ij = w_j <k(r_i, s) s>_cell j [m] on radial_mesh(extent, points): u = -(1/E*) W P
    for pressures P_j [Pa]. W scales with the extent (k s is dimensionless), so the unit
    mesh is computed once per number of points."""
    return extent * _unit_kernel_matrix(int(points))


@functools.lru_cache(maxsize=8)
def _unit_kernel_matrix(points: int) -> np.ndarray:
    r, w = radial_mesh(1.0, points)
    n = r.size
    dr = r[1] - r[0]
    out = np.empty((n, n))
    for i in range(n):
        out[i] = kernel(r[i], np.where(np.arange(n) == i, r[i] + 0.25 * dr, r))
        for j in range(max(0, i - 1), min(n, i + 2)):
            lo, hi = r[j] - 0.5 * dr, r[j] + 0.5 * dr
            val, _ = integrate.quad(lambda s: float(kernel(r[i], [s])[0]) if s != r[i] else 0.0,
                                    lo, hi, points=[r[i]] if lo < r[i] < hi else None,
                                    limit=200, epsabs=0.0, epsrel=1e-10)
            out[i, j] = val / dr
    return out * w[None, :]
