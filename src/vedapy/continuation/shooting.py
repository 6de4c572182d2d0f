"""Shooting: periodic orbits as fixed points of the period map, by Newton's method.

The monodromy matrix M = dP/dx (and dP/dp, for continuation) is taken by central
finite differences of the period map.

Why finite differences are valid with a non-smooth force: the engine locates every
contact event (a zero of gap - a0) on the dense output and restarts the step there, so
within one period P is the composition of smooth flows between events whose times
depend smoothly on the start state (implicit function theorem: the crossing is
transversal, d(gap)/dt != 0 at it). P is therefore smooth wherever the sequence of
events does not change, i.e. everywhere except at grazing orbits (a touch with zero
gap rate), where an event appears or disappears. Between grazings a difference step of
~1e-5 of the state stays inside one smooth piece; the saltation of the force's kink is
in the located event times, not smoothed. At a grazing the derivative does not exist
(it is infinite for a square-root singularity): the continuation reports the grazing
and steps across it.

The difference step balances the integrator's error against the central difference's
truncation (step^2 times the third derivative). The integrator's error is smooth in x
as long as the step sequence does not change under the perturbation, but it is not
exactly so (an accepted/rejected decision can flip), which puts noise of ~rtol / step
into M: at rtol 1e-11 a step of 1e-6 of the state's scale errs by ~5e-7 on the free
two-mode cantilever's multipliers, 1e-5 by ~2e-8 and 1e-4 by 2e-9, while on the DMT
tapping branch of am-approach-basic/1 truncation takes over at 1e-4 (det M off by
5e-6, against 3e-7 at 1e-5). 1e-5 it is (tests/physics/test_continuation.py).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .period_map import Orbit, PeriodMap

__all__ = ["NewtonResult", "monodromy", "parameter_derivative", "newton_fixed_point", "FD_STEP"]

FD_STEP = 1e-5       # central-difference step, relative to max(1, |x_j|) (states ~ 1: / A0)


def _step(v: float) -> float:
    return FD_STEP * max(1.0, abs(v))


def monodromy(pm: PeriodMap, x: np.ndarray) -> np.ndarray:
    """dP/dx at x (the monodromy matrix of the orbit through x if x is a fixed point)."""
    m = x.size
    J = np.empty((m, m))
    for j in range(m):
        h = _step(x[j])
        xp = x.copy()
        xm = x.copy()
        xp[j] += h
        xm[j] -= h
        J[:, j] = (pm(xp) - pm(xm)) / (2.0 * h)
    return J


def parameter_derivative(pm: PeriodMap, x: np.ndarray) -> np.ndarray:
    """dP/dp at x (the parameter restored afterwards)."""
    p = pm.p
    h = _step(p)
    try:
        pm.set_p(p + h)
        fp = pm(x)
        pm.set_p(p - h)
        fm = pm(x)
    finally:
        pm.set_p(p)
    return (fp - fm) / (2.0 * h)


@dataclass
class NewtonResult:
    x: np.ndarray
    converged: bool
    iterations: int
    residual: float
    orbit: Orbit | None
    reason: str = ""


def newton_fixed_point(pm: PeriodMap, x0: np.ndarray, *, tol: float = 1e-9,
                       max_iterations: int = 12) -> NewtonResult:
    """Solve P(x) = x at the map's current parameter (Newton on (M - I) dx = x - P(x))."""
    x = np.asarray(x0, dtype=float).copy()
    res = np.inf
    for it in range(1, max_iterations + 1):
        orb = pm.orbit(x)
        r = orb.x_end - x
        res = float(np.max(np.abs(r)))
        if res < tol:
            return NewtonResult(x, True, it - 1, res, orb)
        A = monodromy(pm, x) - np.eye(x.size)
        try:
            dx = np.linalg.solve(A, -r)
        except np.linalg.LinAlgError:
            return NewtonResult(x, False, it, res, None, "singular Jacobian (a fold: continue by arclength)")
        x = x + dx
    return NewtonResult(x, False, max_iterations, res, None,
                        f"no convergence in {max_iterations} Newton iterations (residual {res:.2g})")
