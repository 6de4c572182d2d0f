"""A sample's height profile h(x) along a scan line, made of exact analytic pieces.

The pieces tile the whole line, -inf to +inf, each on ``[start, end)``: straight lines
(``Line``, constant levels and slopes; infinite pieces are level), upper circle arcs
(``Arc``) and raised cosines (``Wave``). A jump between pieces (a step's edge) is a
vertical wall: the solid is everything below the profile, so the corner at the top of a
wall belongs to it, which is what the tip convolution (``convolution.py``) touches.
``material`` lists the open intervals of x whose material is the feature's.

Units: SI (m) throughout.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple, Union

import numpy as np

__all__ = ["Line", "Arc", "Wave", "Piece", "Profile", "Surface"]


class Surface(NamedTuple):
    """What a scan meets at each position x: the height, where the tip touches, and
    whether the feature's material is there."""

    height: np.ndarray       # [m]: h(x), or the convolved h*(x)
    contact: np.ndarray      # [m]: x, or the contact point x*
    material: np.ndarray     # bool: the feature's material at the contact point


@dataclass(frozen=True)
class Line:
    """``z = level + slope (x - anchor)`` on [start, end); anchor = start, or end for a
    piece from -inf, or 0 for the whole line. Infinite pieces must be level."""

    start: float
    end: float
    level: float
    slope: float = 0.0

    @property
    def anchor(self) -> float:
        if math.isfinite(self.start):
            return self.start
        return self.end if math.isfinite(self.end) else 0.0

    def height(self, x):
        return self.level + self.slope * (np.asarray(x, dtype=float) - self.anchor)


@dataclass(frozen=True)
class Arc:
    """The upper half of a circle: ``z = zc + sqrt(r^2 - (x - xc)^2)`` on [start, end]
    (within xc +- r)."""

    start: float
    end: float
    xc: float
    zc: float
    r: float

    def height(self, x):
        u = np.asarray(x, dtype=float) - self.xc
        return self.zc + np.sqrt(np.maximum(self.r**2 - u * u, 0.0))


@dataclass(frozen=True)
class Wave:
    """A raised cosine: ``z = base + height (1 - cos(2 pi (x - x0) / period)) / 2`` on
    [start, end] (valleys at x0 + n period, at ``base``; crests ``height`` above)."""

    start: float
    end: float
    x0: float
    period: float
    base: float
    height_pp: float          # peak to peak

    @property
    def k(self) -> float:
        return 2.0 * math.pi / self.period

    def height(self, x):
        return self.base + 0.5 * self.height_pp * (1.0 - np.cos(self.k * (np.asarray(x, dtype=float) - self.x0)))

    def slope(self, x):
        return 0.5 * self.height_pp * self.k * np.sin(self.k * (np.asarray(x, dtype=float) - self.x0))


Piece = Union[Line, Arc, Wave]


@dataclass(frozen=True)
class _Lines:
    """Every Line piece of a profile as arrays (sorted by start), for vectorised use."""

    start: np.ndarray
    end: np.ndarray
    level: np.ndarray
    slope: np.ndarray
    anchor: np.ndarray

    @classmethod
    def of(cls, lines) -> "_Lines":
        return cls(*(np.array([getattr(p, a) for p in lines], dtype=float)
                     for a in ("start", "end", "level", "slope", "anchor")))


@dataclass(frozen=True)
class Profile:
    """A height profile along x: pieces tiling (-inf, inf), and where the feature's
    material is. Build one with ``Profile(pieces, material)`` or ``Profile.polyline``."""

    pieces: tuple
    material: tuple = ()          # open intervals (a, b) of the feature's material
    _lines: _Lines = field(init=False, repr=False, compare=False)
    _starts: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        pieces = tuple(sorted(self.pieces, key=lambda p: p.start))
        if not pieces or pieces[0].start != -math.inf or pieces[-1].end != math.inf:
            raise ValueError("a profile's pieces must cover the whole line, -inf to +inf")
        for left, right in zip(pieces, pieces[1:]):
            if left.end != right.start:
                raise ValueError(f"profile pieces must meet: one ends at x = {left.end!r} m, the next "
                                 f"starts at {right.start!r} m")
        for p in pieces:
            if not p.start < p.end:
                raise ValueError(f"a profile piece must have start < end, got {p.start!r}, {p.end!r}")
            if isinstance(p, Line) and p.slope != 0 and not (math.isfinite(p.start) and math.isfinite(p.end)):
                raise ValueError("an infinite profile piece must be level (slope 0)")
            if not isinstance(p, Line) and not (math.isfinite(p.start) and math.isfinite(p.end)):
                raise ValueError("only a level line may extend to infinity")
        material = tuple(sorted((float(a), float(b)) for a, b in self.material))
        object.__setattr__(self, "pieces", pieces)
        object.__setattr__(self, "material", material)
        object.__setattr__(self, "_lines", _Lines.of([p for p in pieces if isinstance(p, Line)]))
        object.__setattr__(self, "_starts", np.array([p.start for p in pieces]))

    @classmethod
    def flat(cls, level: float = 0.0) -> "Profile":
        """A flat sample at height `level` [m]."""
        return cls((Line(-math.inf, math.inf, level),))

    @classmethod
    def polyline(cls, x, z, material=()) -> "Profile":
        """Straight segments through the nodes (x_i, z_i) [m] (x increasing), level beyond
        the first and last node (the profile's edges continue flat)."""
        x = np.asarray(x, dtype=float)
        z = np.asarray(z, dtype=float)
        if x.ndim != 1 or x.shape != z.shape or x.size < 1:
            raise ValueError("polyline: x and z must be 1-D arrays of the same length")
        if np.any(np.diff(x) <= 0):
            raise ValueError("polyline: x must increase strictly")
        pieces = [Line(-math.inf, x[0], z[0])]
        slopes = np.diff(z) / np.diff(x)
        pieces += [Line(x[i], x[i + 1], z[i], slopes[i]) for i in range(x.size - 1)]
        pieces.append(Line(x[-1], math.inf, z[-1]))
        return cls(tuple(pieces), material)

    @property
    def breakpoints(self) -> np.ndarray:
        """x [m] where one piece meets the next (edges, kinks, possible jumps)."""
        return self._starts[1:].copy()

    # ---- evaluation ----------------------------------------------------------------------
    def height(self, x) -> np.ndarray:
        """h(x) [m] (vectorised; exactly at a jump, the value of the piece to the right)."""
        x = np.asarray(x, dtype=float)
        which = np.searchsorted(self._starts, x, side="right") - 1
        out = np.empty(x.shape)
        for i in np.unique(which):
            mask = which == i
            out[mask] = self.pieces[i].height(x[mask])
        return out

    def material_at(self, x) -> np.ndarray:
        """True where x lies on the feature's material (an open interval), else False."""
        x = np.asarray(x, dtype=float)
        if not self.material:
            return np.zeros(x.shape, dtype=bool)
        a = np.array([m[0] for m in self.material])
        b = np.array([m[1] for m in self.material])
        i = np.searchsorted(a, x, side="left") - 1          # the last interval starting below x
        ok = i >= 0
        return ok & (x < b[np.maximum(i, 0)])

    def convolved(self, x, tip_radius: float):
        """The surface a spherical tip of radius `tip_radius` [m] images, and where it
        touches: ``Convolution(height, contact)`` at each x (manual IV H, fig. 94)."""
        from .convolution import convolve
        return convolve(self, x, tip_radius)

    def surface(self, x, tip_radius: float | None = None) -> Surface:
        """``Surface(height, contact, material)`` at x [m]: the profile itself, or with a
        `tip_radius` [m] the convolved surface, its contact points and the material there
        (VEDA's "Include geometric convolution")."""
        x = np.asarray(x, dtype=float)
        if tip_radius is None:
            return Surface(self.height(x), x.copy(), self.material_at(x))
        from .convolution import convolve_with_probe
        h, contact, probe = convolve_with_probe(self, x, tip_radius)
        return Surface(h, contact, self.material_at(probe))
