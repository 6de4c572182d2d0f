"""A sphere resting on a height map, along a scan line: the compiled kernel behind
``HeightMap.convolved_line`` (manual IV H in 3-D).

The map's rows are polylines through the pixel centres (level beyond the first and last
centre). A sphere of radius R with its apex above (x, y) meets row j (at y_j, within R of
y) in a circle of radius R_j = sqrt(R^2 - (y_j - y)^2); resting on that row its apex is at

    max over x' of [ z_j(x') + sqrt(R_j^2 - (x - x')^2) - R ],

and on the map at the largest of these over the rows (and over the line at y itself, its
rows interpolated). Each straight segment's maximum is exact (the term is concave along a
line: its maximum at x' - x = s R_j / sqrt(1 + s^2), clipped to the segment and the
window |x' - x| <= R_j), as in convolution.py for one profile.

The work is samples x rows x segments within R; blocks of segments whose highest node
cannot lift the sphere above the best value found so far are skipped (a flat substrate
costs a comparison per block).
"""
from __future__ import annotations

import math

import numpy as np

from ..numerics.jit import kernel

__all__ = ["rest_on_rows"]

BLOCK = 16          # segments per pruning block


@kernel
def _rest(xs, z, radius, row_max, block_max, dx, R, best, cx, crow):
    """For each x of `xs`: the apex height of the sphere on the profiles `z` (rows k,
    nodes at (i + 1/2) dx, each cut by the sphere in a circle of radius[k]), where it
    touches (x', profile); profiles in order, the first best kept (strictly larger wins)."""
    n_prof, n = z.shape
    x0 = 0.5 * dx
    x_last = (n - 0.5) * dx
    for m in range(xs.shape[0]):
        x = xs[m]
        for k in range(n_prof):
            r = radius[k]
            if row_max[k] + r - R <= best[m]:
                continue            # (no point of this profile can lift the sphere)
            lo = x - r
            hi = x + r
            # the level ends of the profile
            if lo <= x0:
                xp = x if x < x0 else x0
                u = x - xp
                v = z[k, 0] + math.sqrt(max(r * r - u * u, 0.0)) - R
                if v > best[m]:
                    best[m], cx[m], crow[m] = v, xp, k
            if hi >= x_last:
                xp = x if x > x_last else x_last
                u = x - xp
                v = z[k, n - 1] + math.sqrt(max(r * r - u * u, 0.0)) - R
                if v > best[m]:
                    best[m], cx[m], crow[m] = v, xp, k
            if n < 2:
                continue
            # the segments [i, i + 1] that reach into the window
            i0 = max(int(math.floor(lo / dx - 0.5)), 0)
            i1 = min(int(math.ceil(hi / dx - 0.5)), n - 1)
            i = i0
            while i < i1:
                b = i // BLOCK
                if block_max[k, b] + r - R <= best[m]:
                    i = (b + 1) * BLOCK         # (nothing in this block can lift the sphere)
                    continue
                xa = (i + 0.5) * dx
                xb = xa + dx
                a0 = max(xa, lo)
                b0 = min(xb, hi)
                if a0 <= b0:
                    s = (z[k, i + 1] - z[k, i]) / dx
                    xp = x + s * r / math.sqrt(1.0 + s * s)
                    xp = min(max(xp, a0), b0)
                    u = x - xp
                    v = z[k, i] + s * (xp - xa) + math.sqrt(max(r * r - u * u, 0.0)) - R
                    if v > best[m]:
                        best[m], cx[m], crow[m] = v, xp, k
                i += 1


def rest_on_rows(x, profiles, radii, dx: float, R: float):
    """(height, contact x, profile index) of a sphere of radius R [m] resting on the
    `profiles` (k, nodes; each met in a circle of radius radii[k] [m]), at positions x [m]
    (module docstring); the first profile's value is the starting point (it must be the
    line itself, radius R)."""
    x = np.ascontiguousarray(x, dtype=float).ravel()
    z = np.ascontiguousarray(profiles, dtype=float)
    radii = np.ascontiguousarray(radii, dtype=float)
    n_prof, n = z.shape
    n_blocks = max(1, -(-(n - 1) // BLOCK))
    block_max = np.full((n_prof, n_blocks), -np.inf)
    for b in range(n_blocks):
        seg = z[:, b * BLOCK:min((b + 1) * BLOCK + 1, n)]
        block_max[:, b] = seg.max(axis=1)
    best = np.full(x.size, -np.inf)
    cx = x.copy()
    crow = np.zeros(x.size, dtype=np.int64)
    _rest(x, z, radii, z.max(axis=1), block_max, float(dx), float(R), best, cx, crow)
    return best, cx, crow
