"""Stability and bifurcations along a continued branch of periodic orbits.

Floquet multipliers mu are the eigenvalues of the monodromy matrix M (one drive
period). The orbit is stable when every |mu| < 1 (to UNIT_TOL: the free cantilever's
pair has |mu| = exp(-pi w0 / (Q w_d)), within 1% of 1 at Q = 400). Between two
consecutive points, a change in the number of multipliers outside the unit circle is a
bifurcation, named by where the multiplier crossed:

* at +1: a fold (saddle-node; where the branch turns back, found from the tangent,
  arclength.py), or, where the branch does not turn, a branch point,
* at -1: a period doubling (a flip: the period-2 orbit branches off),
* elsewhere on the circle (a complex pair): a Neimark-Sacker (torus) bifurcation.

A grazing is where the orbit's smallest gap crosses the contact boundary (the contact
model's contact gap: 0, or a0 for DMT-type models), or where a further impact per
period appears: the sequence of contact events changes there and the period map is not
smooth (shooting.py).
"""
from __future__ import annotations

import numpy as np

__all__ = ["UNIT_TOL", "is_stable", "unstable_count", "crossing_kind", "grazings"]

UNIT_TOL = 1e-6       # |mu| - 1 below this counts as inside (finite-difference M: ~1e-9)


def is_stable(mu: np.ndarray) -> bool:
    return bool(np.all(np.abs(mu) < 1.0 + UNIT_TOL))


def unstable_count(mu: np.ndarray) -> int:
    """Multipliers outside the unit circle."""
    return int(np.sum(np.abs(mu) >= 1.0 + UNIT_TOL))


def _outside(mu: np.ndarray) -> np.ndarray:
    return mu[np.abs(mu) >= 1.0 + UNIT_TOL]


def crossing_kind(mu_a: np.ndarray, mu_b: np.ndarray) -> str:
    """The bifurcation between two points with multipliers mu_a and mu_b: "fold",
    "period_doubling", "torus", or "" (no change of stability)."""
    if unstable_count(mu_a) == unstable_count(mu_b):
        return ""
    # the multiplier(s) outside at one end and not at the other: those nearest the circle
    out = _outside(mu_a) if unstable_count(mu_a) > unstable_count(mu_b) else _outside(mu_b)
    crossed = out[np.argmin(np.abs(out)) if out.size else 0] if out.size else None
    if crossed is None:
        return ""
    if abs(crossed.imag) > 1e-6 * max(1.0, abs(crossed)):
        return "torus"
    return "fold" if crossed.real > 0.0 else "period_doubling"


def grazings(min_gap: np.ndarray, contact_gap: float, impacts: np.ndarray | None = None) -> np.ndarray:
    """Per point: True where the smallest gap crossed the contact boundary since the
    previous point, or where the number of impacts per period changed (a further impact
    grazes in: the multiple-impact regimes of am-approach-advanced/1); the later point
    of the pair is marked."""
    side = np.sign(np.asarray(min_gap) - contact_gap)
    out = np.zeros(side.size, dtype=bool)
    out[1:] = (side[1:] != side[:-1]) & (side[1:] != 0) & (side[:-1] != 0)
    if impacts is not None:
        n = np.round(np.asarray(impacts, dtype=float))
        ok = np.isfinite(n)
        out[1:] |= ok[1:] & ok[:-1] & (n[1:] != n[:-1])
    return out
