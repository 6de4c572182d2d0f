"""Pseudo-arclength continuation of the fixed points of the period map.

Unknowns u = (x, s) with s = (p - p_start) / (p_end - p_start) the parameter scaled to
run from 0 to 1 (the states x are ~1 already: / A0). From a point u_k with unit tangent
t_k, the predictor u_k + ds t_k is corrected by Newton on

    P(x; p) - x = 0,      t_k . (u - u_k) - ds = 0

whose Jacobian [[M - I, dP/ds], [t_k]] stays regular at a fold (where M - I alone is
singular): the branch goes around its folds onto the unstable part and on. The new
tangent solves [[M - I, dP/ds], [t_k]] t = [0, 1] (its sign keeps the direction).

A fold (saddle-node) is where the tangent's parameter component changes sign; it is
located by Brent's method in the arclength for the zero of that component and
inserted as a point of its own (bifurcation = "fold"). A period doubling or a torus
bifurcation (stability.crossing_kind: a multiplier through -1, or a complex pair through
the unit circle) is located the same way, on the modulus of the multiplier that crosses,
and inserted too. The step grows after easy corrections,
shrinks after hard ones, and a corrector that fails, or turns the tangent by more than
MAX_TURN, is retried at half the step; below min_step the continuation stops, keeping
the branch so far, with a status that says where and why.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from ..numerics.status import SimulationError
from .period_map import Orbit, PeriodMap
from .shooting import monodromy, newton_fixed_point, parameter_derivative
from .stability import crossing_kind, unstable_count

__all__ = ["BranchPoint", "Branch", "continue_branch", "ContinuationSettings", "period_doubled_start", "parameter_text"]

SWITCH_STEPS = (1e-3, 3e-4, 3e-3)   # arclength from a period doubling onto the doubled branch
GRAZING_HINT = 0.01     # of the length scale (A0): an orbit this close to contact grazes
MAX_TURN = 0.9          # cos of the largest turn of the tangent between two points (~26 deg)
GROW, SHRINK = 1.6, 0.5
LOCATE_ITERATIONS = 40
LOCATE_XTOL = 1e-10      # of the step: where a bifurcation is located along it
FOLD_TANGENT_TOL = 1e-5  # |parameter component of the tangent| that counts as the fold
MULTIPLIER_TOL = 1e-5    # ||mu| - 1| of the crossing multiplier that counts as the crossing


@dataclass(frozen=True)
class ContinuationSettings:
    """Steps are in the scaled parameter s (0 to 1 over the range); tol on |P(x) - x|."""

    step: float
    min_step: float
    max_step: float
    tol: float = 1e-9
    max_points: int = 2000
    max_newton: int = 8


@dataclass
class BranchPoint:
    x: np.ndarray               # the orbit's start state (shooting state)
    p: float                    # the parameter (nondim)
    orbit: Orbit                # its period: quadratures and monitors
    monodromy: np.ndarray       # dP/dx
    tangent: np.ndarray         # unit tangent in (x, s)
    bifurcation: str = ""       # "fold", "period_doubling", "torus", "branch_point" (located here), or ""
    newton_iterations: int = 0

    @property
    def fold(self) -> bool:
        return self.bifurcation == "fold"

    @property
    def multipliers(self) -> np.ndarray:
        """Floquet multipliers: the eigenvalues of the monodromy matrix."""
        return np.linalg.eigvals(self.monodromy)


@dataclass
class Branch:
    points: list = field(default_factory=list)
    status: str = "ok"          # "ok", or "stopped: ..." (where and why)
    reached_end: bool = False
    periods: int = 1            # drive periods of its orbits
    stopped_at_min_step: bool = False   # a step below min_step failed (it may go on past a gap)


class _Problem:
    """The extended system in (x, s) for one period map and parameter range."""

    def __init__(self, pm: PeriodMap, p_start: float, p_end: float):
        self.pm, self.p0, self.span = pm, p_start, p_end - p_start

    def p_of(self, s: float) -> float:
        return self.p0 + s * self.span

    def s_of(self, p: float) -> float:
        return (p - self.p0) / self.span

    def jacobian(self, x: np.ndarray, s: float):
        """(M, dP/ds) at (x, s)."""
        self.pm.set_p(self.p_of(s))
        return monodromy(self.pm, x), parameter_derivative(self.pm, x) * self.span

    def tangent(self, M, Ps, t_ref):
        m = M.shape[0]
        A = np.zeros((m + 1, m + 1))
        A[:m, :m] = M - np.eye(m)
        A[:m, m] = Ps
        A[m] = t_ref
        rhs = np.zeros(m + 1)
        rhs[m] = 1.0
        t = np.linalg.solve(A, rhs)
        t /= np.linalg.norm(t)
        return t if t @ t_ref >= 0 else -t

    def correct(self, u_pred: np.ndarray, t: np.ndarray, cfg: ContinuationSettings):
        """Newton on the extended system from u_pred, the constraint t . (u - u_pred) = 0.
        Returns (u, orbit, iterations) or raises _NoConvergence."""
        u = u_pred.copy()
        m = u.size - 1
        for it in range(1, cfg.max_newton + 1):
            self.pm.set_p(self.p_of(u[m]))
            orb = self.pm.orbit(u[:m])
            r = orb.x_end - u[:m]
            c = float(t @ (u - u_pred))
            res = float(np.max(np.abs(r)))
            if res < cfg.tol and abs(c) < cfg.tol:
                return u, orb, it - 1
            M, Ps = self.jacobian(u[:m], u[m])
            A = np.zeros((m + 1, m + 1))
            A[:m, :m] = M - np.eye(m)
            A[:m, m] = Ps
            A[m] = t
            try:
                du = np.linalg.solve(A, -np.append(r, c))
            except np.linalg.LinAlgError:
                raise _NoConvergence("singular extended Jacobian") from None
            if not np.all(np.isfinite(du)):
                raise _NoConvergence("non-finite Newton step")
            u = u + du
        raise _NoConvergence(f"no convergence in {cfg.max_newton} Newton iterations "
                             f"(residual {res:.2g})")

    def point(self, u, orb, t_ref, iterations) -> BranchPoint:
        m = u.size - 1
        M, Ps = self.jacobian(u[:m], u[m])
        t = self.tangent(M, Ps, t_ref)
        return BranchPoint(u[:m].copy(), self.p_of(u[m]), orb, M, t, newton_iterations=iterations)


class _NoConvergence(Exception):
    pass


def continue_branch(pm: PeriodMap, x0: np.ndarray, p_start: float, p_end: float,
                    cfg: ContinuationSettings, on_point=None) -> Branch:
    """Continue the periodic orbit through (about) x0 at p_start towards p_end, around
    folds, until the parameter leaves [p_start, p_end], max_points, or a step below
    cfg.min_step fails. ``on_point(point)`` is called for each point (progress)."""
    prob = _Problem(pm, p_start, p_end)
    branch = Branch(periods=pm.periods)
    pm.set_p(p_start)
    try:
        first = newton_fixed_point(pm, x0, tol=cfg.tol, max_iterations=4 * cfg.max_newton)
    except SimulationError as err:
        branch.status = f"stopped at the start ({parameter_text(pm, p_start)}): {err}"
        return branch
    if not first.converged:
        branch.status = f"stopped at the start ({parameter_text(pm, p_start)}): the shooting did not converge: {first.reason}"
        return branch
    m = x0.size
    t_ref = np.zeros(m + 1)
    t_ref[m] = 1.0
    u = np.append(first.x, 0.0)
    pt = prob.point(u, first.orbit, t_ref, first.iterations)
    branch.points.append(pt)
    if on_point:
        on_point(pt)
    ds = cfg.step
    while len(branch.points) < cfg.max_points:
        prev = branch.points[-1]
        u_prev = np.append(prev.x, prob.s_of(prev.p))
        try:
            u_new, orb, its = prob.correct(u_prev + ds * prev.tangent, prev.tangent, cfg)
            new = prob.point(u_new, orb, prev.tangent, its)
            if new.tangent @ prev.tangent < MAX_TURN:
                raise _NoConvergence(f"the tangent turned by {np.degrees(np.arccos(np.clip(new.tangent @ prev.tangent, -1, 1))):.0f} deg in one step")
        except (_NoConvergence, SimulationError, np.linalg.LinAlgError) as err:
            ds *= SHRINK
            if ds < cfg.min_step:
                branch.status = (f"stopped at {parameter_text(pm, prev.p)} after {len(branch.points)} points: "
                                 f"the step fell below continuation.min_step; last failure: {err}"
                                 f"{_grazing_hint(pm, prev)}")
                branch.stopped_at_min_step = True
                return branch
            continue
        kind = ("fold" if np.sign(new.tangent[m]) != np.sign(prev.tangent[m]) and prev.tangent[m] != 0.0
                else crossing_kind(prev.multipliers, new.multipliers))
        if kind == "fold" and np.sign(new.tangent[m]) == np.sign(prev.tangent[m]):
            kind = "branch_point"     # a multiplier through +1 where the branch does not turn
        if kind:
            located = _locate(prob, prev, new, ds, cfg, kind)
            if located is not None:
                branch.points.append(located)
                if on_point:
                    on_point(located)
            elif kind != "fold":
                new.bifurcation = kind      # (not located: marked where it was seen)
        s_new = u_new[m]
        if s_new > 1.0:
            new = _at_end(prob, prev, new, cfg) or new
        branch.points.append(new)
        if on_point:
            on_point(new)
        if s_new >= 1.0 or s_new < -0.05:
            branch.reached_end = s_new >= 1.0
            if not branch.reached_end:
                branch.status = (f"stopped at {parameter_text(pm, new.p)}: the branch turned back out of the "
                                 f"range before its end")
            return branch
        ds = min(cfg.max_step, ds * (GROW if its <= 2 else 1.0 if its <= 4 else SHRINK))
    branch.status = f"stopped at {parameter_text(pm, branch.points[-1].p)}: continuation.max_points ({cfg.max_points}) reached"
    return branch


def _at_end(prob: _Problem, prev: BranchPoint, new: BranchPoint, cfg: ContinuationSettings):
    """The orbit exactly at the range's end (s = 1), between prev and new (which passed
    it): the corrector with the constraint s = 1; None if it does not converge."""
    m = prev.x.size
    s_prev, s_new = prob.s_of(prev.p), prob.s_of(new.p)
    f = (1.0 - s_prev) / (s_new - s_prev)
    u0 = np.append(prev.x + f * (new.x - prev.x), 1.0)
    e = np.zeros(m + 1)
    e[m] = 1.0
    try:
        u, orb, its = prob.correct(u0, e, cfg)
        return prob.point(u, orb, new.tangent, its)
    except (_NoConvergence, SimulationError, np.linalg.LinAlgError):
        return None


def _test_function(kind: str, a: BranchPoint, b: BranchPoint):
    """The scalar whose zero is the bifurcation `kind` between points a and b: the
    tangent's parameter component (fold), or |mu| - 1 of the multiplier that crosses,
    the k-th largest where k - 1 are outside at the more stable end (the rest)."""
    if kind == "fold":
        return lambda pt: pt.tangent[-1], FOLD_TANGENT_TOL
    k = min(unstable_count(a.multipliers), unstable_count(b.multipliers))
    return (lambda pt: float(np.sort(np.abs(pt.multipliers))[::-1][k]) - 1.0), MULTIPLIER_TOL


def _locate(prob: _Problem, prev: BranchPoint, new: BranchPoint, ds: float, cfg: ContinuationSettings,
            kind: str):
    """The bifurcation `kind` between prev and new (at arclength ds from prev): the zero of
    its test function along the arclength (Brent's method on the bracket [0, ds]: the
    multipliers' moduli have a kink where a complex pair meets the real axis, which the
    bracket survives); None if not found."""
    test, tol = _test_function(kind, prev, new)
    m = prev.x.size
    u_prev = np.append(prev.x, prob.s_of(prev.p))
    found = {}

    def f(c):
        if c <= 0.0:
            return test(prev)
        if c >= ds:
            return test(new)
        u, orb, its = prob.correct(u_prev + c * prev.tangent, prev.tangent, cfg)
        pt = prob.point(u, orb, prev.tangent, its)
        found[c] = pt
        return test(pt)
    try:
        if not f(0.0) * f(ds) < 0.0:
            return None
        c = brentq(f, 0.0, ds, xtol=LOCATE_XTOL * ds, maxiter=LOCATE_ITERATIONS)
        pt = found.get(c)
        if pt is None:
            f(c)
            pt = found[c]
    except (_NoConvergence, SimulationError, np.linalg.LinAlgError, RuntimeError, KeyError):
        return None
    if abs(test(pt)) > tol:
        return None
    pt.bifurcation = kind
    return pt


def period_doubled_start(pm: PeriodMap, p_start: float, p_end: float, pd: BranchPoint,
                         cfg: ContinuationSettings):
    """A first orbit of the branch of twice the period that starts at the period doubling
    `pd` (of a branch of pm.periods periods): (x, p), or None.

    For the map of twice the periods the period doubling is a pitchfork: the doubled
    branch leaves it along the eigenvector v of the multiplier -1, at right angles to the
    parameter. A step from pd along (v, 0), corrected on the extended system with that
    direction as the constraint's normal, lands on it (or back on the branch of pd,
    which the check that P(x) != x refuses); both signs and a few step sizes are tried."""
    k = pm.periods
    mu, vecs = np.linalg.eig(pd.monodromy)
    v = vecs[:, int(np.argmin(np.abs(mu + 1.0)))].real
    v /= np.linalg.norm(v)
    prob = _Problem(pm, p_start, p_end)
    u_pd = np.append(pd.x, prob.s_of(pd.p))
    t = np.append(v, 0.0)
    try:
        for ds in SWITCH_STEPS:
            for sign in (1.0, -1.0):
                pm.periods = 2 * k
                try:
                    u, _, _ = prob.correct(u_pd + sign * ds * t, sign * t, cfg)
                except (_NoConvergence, SimulationError, np.linalg.LinAlgError):
                    continue
                pm.periods = k
                pm.set_p(prob.p_of(u[-1]))
                try:
                    split = float(np.max(np.abs(pm(u[:-1]) - u[:-1])))
                except SimulationError:
                    continue
                if split > 0.1 * ds:
                    return u[:-1].copy(), prob.p_of(u[-1])
    finally:
        pm.periods = k
    return None


def _grazing_hint(pm: PeriodMap, pt: BranchPoint) -> str:
    """Where the orbit grazes the contact boundary: a note that the period map may not be
    continuous there (a force that jumps at contact); '' elsewhere."""
    s = pm.setup
    if not s.n_components:
        return ""
    from ..engine import system as S
    gap = float(np.min(s.layout.get("monitor", pt.orbit.mon, "gap_min")))
    contact = float(s.fp[S.FP_CONTACT_GAP])
    if abs(gap - contact) > GRAZING_HINT * s.length_scale:
        return ""
    return (f" (the orbit grazes the sample there: its smallest gap {gap * 1e9:.4g} nm, contact at "
            f"{contact * 1e9:.4g} nm; a force that jumps at contact makes the period map discontinuous)")


def parameter_text(pm: PeriodMap, p: float) -> str:
    """The parameter value in words (SI)."""
    s = pm.setup
    if pm.parameter == "z":
        return f"Z = {p * s.length_scale * 1e9:.4g} nm"
    return f"f = {p * s.time_scale / (2 * np.pi) / 1e3:.6g} kHz"
