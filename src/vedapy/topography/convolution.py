"""Tip-sample geometry convolution for a spherical tip (manual IV H, fig. 94).

A sphere of radius R above the point x rests on the sample where it first touches it: its
apex is then at

    h*(x) = max over |x' - x| <= R of [ h(x') + sqrt(R^2 - (x - x')^2) - R ],

and the maximising x' is the contact position x* (the sphere's lower half lies above
the solid below h; only the end of the tip is modelled, as in VEDA). h* >= h, with
equality where the tip touches straight below its apex (flat parts, crests).

VEDA finds the maximum "by iteration" over 701 tip angles; here it is found exactly,
piece by piece of the profile (profile.py), each piece's window clipped to [x - R, x + R]:

* a straight piece z = c + s x': the term is concave, its maximum at x' - x =
  s R / sqrt(1 + s^2) (the sphere's normal along the line's), clipped to the window. A
  level piece gives the nearest x' (a step's edge: the circle arc of the corner), so
  steps and sharp edges are exact, not sampled;
* a circle arc (radius r, centre xc): concave; contact on the line of centres,
  x' = xc + r (x - xc) / (r + R), clipped;
* a raised cosine: not concave where its curvature exceeds the tip's; its term is sampled
  across the window (at least 16 points per period and 64 per tip radius), every local
  maximum of that grid (one per crest basin: a sharp crest's grid value may be low) is
  polished by bisection on the derivative to machine precision, and x' = x itself is a
  candidate (so h* >= h exactly).

Units: SI (m). References: manual IV H; Villarrubia, J. Res. NIST 102, 425 (1997)
(the morphological dilation of a surface by a tip).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .profile import Arc, Line, Wave

__all__ = ["Convolution", "convolve", "convolve_with_probe"]

_CHUNK = 1 << 20            # elements per vectorised block (bounds the memory of a call)
_PER_PERIOD = 16            # grid points per period of a raised cosine (one per crest basin)
_PER_RADIUS = 64            # and per tip radius
_BISECTIONS = 64


class Convolution(NamedTuple):
    """The imaged surface and where the tip touches, at each scan position."""

    height: np.ndarray      # h*(x) [m], apex height of the resting sphere
    contact: np.ndarray     # x* [m], where the sphere touches the sample


def _sphere(x, xs, R):
    """sqrt(R^2 - (x - xs)^2) - R: the sphere's lower surface below its apex (<= 0)."""
    u = x - xs
    return np.sqrt(np.maximum(R * R - u * u, 0.0)) - R


def _update(state, sl, value, where, start, end):
    """Keep, per position, the best candidate: its value, contact point and a point just
    inside the touched piece (at a jump the contact is shared by two pieces; the probe
    tells which one, and so whose material, the tip rests on)."""
    best, arg, probe = (a[sl] for a in state)
    better = value > best
    best[better] = value[better]
    arg[better] = where[better]
    inner = np.clip(where, np.nextafter(start, np.inf), np.nextafter(end, -np.inf))
    probe[better] = np.broadcast_to(inner, better.shape)[better]


def _lines(profile, x, R, state):
    """Every straight piece within reach of each x, all at once (windowed gather)."""
    L = profile._lines
    if L.start.size == 0:
        return
    k_lo = np.searchsorted(L.end, x - R, side="left")           # first piece ending at/after x - R
    k_hi = np.searchsorted(L.start, x + R, side="right") - 1     # last piece starting at/before x + R
    width = int(np.max(k_hi - k_lo + 1, initial=1))
    step = max(1, _CHUNK // max(width, 1))
    n = L.start.size
    for i0 in range(0, x.size, step):
        sl = slice(i0, i0 + step)
        xi = x[sl, None]
        idx = k_lo[sl, None] + np.arange(width)[None, :]
        valid = idx <= k_hi[sl, None]
        idx = np.minimum(idx, n - 1)
        s = L.slope[idx]
        lo = np.maximum(L.start[idx], xi - R)
        hi = np.minimum(L.end[idx], xi + R)
        valid &= lo <= hi
        xs = np.clip(xi + s * R / np.sqrt(1.0 + s * s), lo, hi)
        value = L.level[idx] + s * (xs - L.anchor[idx]) + _sphere(xi, xs, R)
        value = np.where(valid, value, -np.inf)
        j = np.argmax(value, axis=1)
        rows = np.arange(j.size)
        k = idx[rows, j]
        _update(state, sl, value[rows, j], xs[rows, j], L.start[k], L.end[k])


def _window(piece, x, R):
    lo = np.maximum(piece.start, x - R)
    hi = np.minimum(piece.end, x + R)
    return lo, hi, lo <= hi


def _arc(piece: Arc, x, R, state):
    lo, hi, ok = _window(piece, x, R)
    xs = np.clip(piece.xc + piece.r * (x - piece.xc) / (piece.r + R), lo, hi)
    value = np.where(ok, piece.height(xs) + _sphere(x, xs, R), -np.inf)
    _update(state, slice(None), value, xs, piece.start, piece.end)


def _wave(piece: Wave, x, R, state):
    lo, hi, ok = _window(piece, x, R)
    span = min(2.0 * R, piece.end - piece.start)
    spacing = min(piece.period / _PER_PERIOD, R / _PER_RADIUS)
    m = int(min(max(math.ceil(span / spacing) + 1, 3), 1 << 16))
    t = np.linspace(0.0, 1.0, m)
    step = max(1, _CHUNK // m)
    for i0 in range(0, x.size, step):
        sl = slice(i0, i0 + step)
        xv = x[sl]
        nodes = lo[sl, None] + (hi[sl, None] - lo[sl, None]) * t[None, :]
        f = piece.height(nodes) + _sphere(xv[:, None], nodes, R)
        # every local maximum of the grid (a sharp crest's basin may hold the best point
        # although its grid value is not the best), polished between its neighbours
        peak = np.ones(f.shape, dtype=bool)
        peak[:, 1:] &= f[:, 1:] >= f[:, :-1]
        peak[:, :-1] &= f[:, :-1] >= f[:, 1:]
        rows, cols = np.nonzero(peak)
        left = nodes[rows, np.maximum(cols - 1, 0)]
        right = nodes[rows, np.minimum(cols + 1, m - 1)]
        xr = xv[rows]
        with np.errstate(divide="ignore", invalid="ignore"):
            for _ in range(_BISECTIONS):        # the derivative's zero between the neighbours
                mid = 0.5 * (left + right)
                u = xr - mid
                rising = piece.slope(mid) + u / np.sqrt(R * R - u * u) > 0
                left = np.where(rising, mid, left)
                right = np.where(rising, right, mid)
        polished = 0.5 * (left + right)
        candidates = [(piece.height(polished) + _sphere(xr, polished, R), polished, rows),
                      (f[rows, cols], nodes[rows, cols], rows)]
        # straight below the apex is a candidate too: h* >= h holds exactly
        inside = np.flatnonzero((xv >= piece.start) & (xv <= piece.end))
        candidates.append((piece.height(xv[inside]), xv[inside], inside))
        value = np.concatenate([c[0] for c in candidates])
        where = np.concatenate([c[1] for c in candidates])
        row = np.concatenate([c[2] for c in candidates])
        order = np.lexsort((value, row))             # by row, the best last in each row
        last = order[np.r_[row[order][1:] != row[order][:-1], True]]
        top = np.full(xv.size, -np.inf)
        at = xv.copy()
        top[row[last]], at[row[last]] = value[last], where[last]
        top[~ok[sl]] = -np.inf
        _update(state, sl, top, at, piece.start, piece.end)


def convolve(profile, x, tip_radius: float) -> Convolution:
    """The surface imaged by a spherical tip of radius `tip_radius` [m] at positions x
    [m] (any shape), and the contact positions (module docstring)."""
    height, contact, _ = convolve_with_probe(profile, x, tip_radius)
    return Convolution(height, contact)


def convolve_with_probe(profile, x, tip_radius: float):
    """(h*, x*, probe): as ``convolve``, plus a point just inside the touched piece."""
    R = float(tip_radius)
    if not (R > 0 and math.isfinite(R)):
        raise ValueError(f"tip_radius = {tip_radius!r} m: expected a positive, finite radius")
    x = np.asarray(x, dtype=float)
    shape = x.shape
    x = x.ravel()
    if not np.all(np.isfinite(x)):
        raise ValueError("convolve: every scan position x must be finite")
    state = (np.full(x.size, -np.inf), x.copy(), x.copy())     # best, contact, probe
    _lines(profile, x, R, state)
    for piece in profile.pieces:
        if isinstance(piece, Arc):
            _arc(piece, x, R, state)
        elif isinstance(piece, Wave):
            _wave(piece, x, R, state)
        elif not isinstance(piece, Line):
            raise TypeError(f"unknown profile piece {piece!r}")
    return tuple(a.reshape(shape) for a in state)
