"""Force Viewer (manual III H): F_ts and k_int = -dF/dd along a prescribed gap program.

There is no cantilever: the tip-sample gap d(t) and its rate are prescribed, and the
force of the ``[sample]`` model (every component: contact model plus additive forces) is
evaluated along that path. The path is parametrised by u = t / T in [0, 1] and is
piecewise analytic (``GapProgram``):

* ``quasi-static``: d = d0 + (df - d0) u, rate 0 (one sweep from gap_start to gap_end);
* ``triangle``: d0 -> df -> d0 at constant speed 2 |df - d0| / T, instant reversal;
* ``sine``: d = d0 + (df - d0) (1 - cos(2 pi u)) / 2, VEDA's "half-sine" tap;
* ``rounded-triangle``: the triangle with a parabolic turnaround: the rate ramps linearly
  from +v to -v over 2 h T around T/2, h = ``rounding`` (VEDA's centred moving average of
  half-width rounding % of the points, made continuous); the apex is df - (df - d0) h.

Branches (the models' discrete states, interactions/base.py) are walked along the exact
path, never decided at the output samples: each smooth piece of the path is scanned on a
fixed internal grid (at most 1 pm of gap per interval, at least 64 intervals, independent
of ``points``), every sign change of the current branch's switch() is located by
``scipy.optimize.brentq`` on the analytic d(u), rate(u) (to ~1e-15 in u), next_branch()
is applied there and the scan resumes from the event. A negative switch value at a
restart point (a rate jump at the triangle's apex, or rounding after an event) is an
immediate exit only if the branch is still left 1e-12 (in u) later.

Models whose force depends on their history in time (internal states such as a relaxing
sample's creep, or memory) need a timed program: each component is integrated along
the path on the engine's integrate loop (engine.path: the same event location, the work
and virial carried as exact integrals), and k_int is -dF/dd at each sample's state
(branch, internal states and memory held).

Within a branch k_int = -dF/dd at the sample's (fixed) rate is a central difference of
the same branch with a step of 1e-6 max(|d|, 1 nm) (one-sided, three points, where the
central step would leave the branch). For the time programs, the dissipated energy
-closed-integral F dd and VEDA's virial -(1/T) int F (d - (d0 + df)/2) dt, and for all
programs the extreme forces, are computed on the exact path, piece by piece between the
events (adaptive quadrature, bounded minimisation), not from the samples.

References
----------
Manual III H (Force Viewer, examples 1-3); VEDA ``src/force_viewer.f90`` as described in
docs/veda-algorithms.md section 5.2 (programs, k_int sign, virial and dissipation).
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Callable, Literal

import numba as nb
import numpy as np
import xarray as xr
from pydantic import Field

from ..config.errors import ConfigError
from ..config.fields import Quantity, Strict, quantity
from ..engine.path import R_AUX, R_BRANCH, R_FORCE, R_GAP, R_RATE, R_STIFF, path_gap_array, program_params
from ..interactions.kernels import (entry_address, model_force, model_initial_branch,
                                    model_next_branch, model_switch)
from ..numerics.status import CHATTER, SimulationError
from ..results.dataset import surface_variables, variable
from ..units import format_length_nm as nm
from .base import TOOLS, ParsedConfig, Progress, Tool, unused_setting

__all__ = ["MotionConfig", "GapProgram", "run_force_viewer", "walk_branches"]

SCAN_GAP = 1e-12        # [m] largest gap change between two scan points of the switch search
SCAN_MIN, SCAN_MAX = 64, 200_000   # scan intervals per smooth piece
RESTART = 1e-12         # [u] probe after a restart point (see module docstring)
MAX_ZERO_LENGTH = 16    # consecutive zero-length events before giving up (chatter)
DIFF_REL, DIFF_MIN = 1e-6, 1e-9    # k_int step = DIFF_REL * max(|d|, DIFF_MIN [m])
AUX = np.zeros(0)

# what _evaluate computes
_FORCE, _SWITCH, _DFDD, _INITIAL, _NEXT = 0, 1, 2, 3, 4


class MotionConfig(Strict):
    """Prescribed tip motion of the Force Viewer (manual III H; VEDA's operating conditions).

    ``gap_start``/``gap_end`` are VEDA's initial and final gap (Z0, Zf); ``duration`` is
    the length of the whole approach-retract program (VEDA's "Duration"); ``rounding``
    is VEDA's "moving average filter length" of the rounded triangle.
    """

    program: Literal["quasi-static", "triangle", "sine", "rounded-triangle"] = Field(
        "quasi-static", description="gap program: quasi-static sweep (rate 0), or a timed "
        "approach-retract: triangle, sine (half-sine tap), rounded-triangle")
    gap_start: Quantity("nm") = quantity("3 nm", "initial tip-sample gap d0 (Z0)")
    gap_end: Quantity("nm") = quantity("-1 nm", "final gap df (Zf); the turning point of the "
                                       "timed programs; negative = indentation")
    duration: Quantity("us", gt=0) = quantity(
        "1 s", "duration T of the approach-retract program (timed programs only)")
    points: int = Field(1000, ge=2, le=10**6, description="number of output samples")
    rounding: Quantity("percent", gt=0, le=50) = quantity(
        1.0, "rounded-triangle: half-width of the turnaround, % of the duration")


def _stateful(cfg: ParsedConfig) -> list[bool]:
    """Per force component (contact model first, then the additive forces, the order of
    SampleSpec.components): whether its force depends on internal states integrated in
    time or on remembered events."""
    from ..interactions import ADDITIVE_FORCES, MODELS
    from ..interactions.base import n_internal_states
    sample = cfg.sample
    parts = [(MODELS.get(sample.model), sample.params)]
    parts += [(ADDITIVE_FORCES.get(name), p) for name, p in sample.additive]
    return [n_internal_states(params) > 0 or entry.memory for entry, params in parts]


def _check(cfg: ParsedConfig) -> None:
    m = cfg.motion
    if m.gap_end == m.gap_start:
        raise ConfigError(f"motion.gap_end = motion.gap_start = {nm(m.gap_start)}: the gap "
                          "range is empty (VEDA: 'Initial and final Z separations are the same')")
    if any(_stateful(cfg)) and m.program == "quasi-static":
        raise ConfigError(
            f"motion.program = 'quasi-static': the force of sample {cfg.sample.model!r} depends "
            "on its history in time (internal states or memory); choose a timed program: "
            "triangle, sine or rounded-triangle")
    if m.program == "quasi-static":
        unused_setting(cfg, "motion.duration", "the quasi-static sweep has no time (rate 0)")
    if m.program != "rounded-triangle":
        unused_setting(cfg, "motion.rounding", f"only the rounded-triangle program has a "
                       f"turnaround (program = {m.program!r})")


# ---- the prescribed path ---------------------------------------------------------

@dataclass(frozen=True)
class Piece:
    """A smooth piece u in [ua, ub] of the path: d(u) [m] and dd/du [m]."""

    ua: float
    ub: float
    gap: Callable
    slope: Callable


class GapProgram:
    """The prescribed gap d(u), u = t / T in [0, 1], as smooth analytic pieces (the timed
    programs' formulas are engine.path.path_gap's)."""

    def __init__(self, motion: MotionConfig):
        gs, ge, prog = motion.gap_start, motion.gap_end, motion.program
        dg = ge - gs
        self.program, self.gap_start, self.gap_end = prog, gs, ge
        self.timed = prog != "quasi-static"
        self.duration = motion.duration if self.timed else None
        if not self.timed:
            self.params = None
            pieces = [Piece(0.0, 1.0, lambda u: gs + dg * u, lambda u: dg + 0.0 * u)]
        else:
            self.params = program_params(prog, gs, ge, motion.duration, motion.rounding)
            # knots where the formula changes, and the sine's rate peaks (monotone pieces)
            first = {"triangle": [0.0, 0.5], "sine": [0.0, 0.25, 0.5],
                     "rounded-triangle": [0.0, 0.5 - motion.rounding, 0.5]}[prog]
            knots = sorted({u for u in first if u >= 0.0} | {1.0 - u for u in first})
            pieces = [Piece(a, b, self._gap, self._slope) for a, b in zip(knots[:-1], knots[1:])]
        self.pieces = pieces
        self.breaks = np.array([p.ua for p in pieces] + [1.0])

    def _evaluate(self, u):
        u = np.asarray(u, dtype=float)
        flat = np.ascontiguousarray(np.atleast_1d(u).ravel())
        gap, slope = np.empty_like(flat), np.empty_like(flat)
        path_gap_array(flat, self.params, gap, slope)
        return gap.reshape(u.shape), slope.reshape(u.shape)

    def _gap(self, u):
        return self._evaluate(u)[0]

    def _slope(self, u):
        return self._evaluate(u)[1]

    def piece_index(self, u, side: str = "right") -> np.ndarray:
        """Piece of each u: a break belongs to the piece that starts there (``side="left"``:
        to the one that ends there); u = 0 to the first, u = 1 to the last."""
        return np.clip(np.searchsorted(self.breaks, u, side=side) - 1, 0, len(self.pieces) - 1)

    def gap(self, u, k: int):
        return self.pieces[k].gap(u)

    def rate(self, u, k: int):
        """Gap rate [m/s] on piece k (0 for the quasi-static sweep)."""
        if not self.timed:
            return 0.0 * np.asarray(u, dtype=float)
        return self.pieces[k].slope(u) / self.duration

    def scan_grid(self, k: int) -> np.ndarray:
        p = self.pieces[k]
        span = abs(float(p.gap(p.ub)) - float(p.gap(p.ua)))
        n = int(min(SCAN_MAX, max(SCAN_MIN, math.ceil(span / SCAN_GAP))))
        return np.linspace(p.ua, p.ub, n + 1)

    def direction(self, u) -> np.ndarray:
        """'approach' while the gap decreases, else 'retract' (by half of the program)."""
        first = "approach" if self.gap_end < self.gap_start else "retract"
        other = "retract" if first == "approach" else "approach"
        u = np.asarray(u)
        if not self.timed:
            return np.full(u.shape, first, dtype=object)
        return np.where(u < 0.5, first, other).astype(object)


# ---- compiled evaluation of one force component ---------------------------------

@nb.njit(cache=True)
def _evaluate(what, entry, branches, gaps, rates, aux, p, out):
    """Force, switch value, dF/dd (same branch), initial or next branch, per sample."""
    for i in range(gaps.size):
        b, d, r = branches[i], gaps[i], rates[i]
        if what == 0:
            out[i] = model_force(entry, b, d, r, aux, p)
        elif what == 1:
            out[i] = model_switch(entry, b, d, r, aux, p)
        elif what == 3:
            out[i] = model_initial_branch(entry, d, r, aux, p)
        elif what == 4:
            out[i] = model_next_branch(entry, b, d, r, aux, p)
        else:
            h = DIFF_REL * max(abs(d), DIFF_MIN)
            xp, xm = d + h, d - h
            inp = model_switch(entry, b, xp, r, aux, p) >= 0.0
            inm = model_switch(entry, b, xm, r, aux, p) >= 0.0
            if inp == inm:     # both inside (or a branch narrower than 2h): central
                out[i] = (model_force(entry, b, xp, r, aux, p) - model_force(entry, b, xm, r, aux, p)) / (xp - xm)
                continue
            x1, x2 = (xp, d + 2.0 * h) if inp else (xm, d - 2.0 * h)
            f0 = model_force(entry, b, d, r, aux, p)
            f1 = model_force(entry, b, x1, r, aux, p)
            f2 = model_force(entry, b, x2, r, aux, p)
            # derivative at d of the parabola through (d, f0), (x1, f1), (x2, f2)
            out[i] = (f0 * (2.0 * d - x1 - x2) / ((d - x1) * (d - x2))
                      + f1 * (d - x2) / ((x1 - d) * (x1 - x2))
                      + f2 * (d - x1) / ((x2 - d) * (x2 - x1)))


def _eval(what, comp, branches, gaps, rates) -> np.ndarray:
    gaps = np.atleast_1d(np.asarray(gaps, dtype=float))
    rates = np.broadcast_to(np.asarray(rates, dtype=float), gaps.shape).copy()
    br = np.broadcast_to(np.asarray(branches, dtype=np.int64), gaps.shape).copy()
    out = np.empty(gaps.shape)
    _evaluate(what, entry_address(comp.kernel_id), br, gaps, rates, AUX, comp.params, out)
    return out


# ---- the branch walk ----------------------------------------------------------------

def walk_branches(comp, path: GapProgram) -> list[tuple[float, int, int]]:
    """Branch switches of one force component along the path: [(u, before, after), ...].

    The branch at u = 0 is ``initial_branch`` (the first element, with before = after);
    see the module docstring for how each switch is located.
    """
    from scipy import optimize

    def g_at(u, k, b):
        return float(_eval(_SWITCH, comp, b, path.gap(u, k), path.rate(u, k))[0])

    def state(u, k):
        return float(path.gap(u, k)), float(path.rate(u, k))

    b = int(_eval(_INITIAL, comp, 0, *state(0.0, 0))[0])
    events = [(0.0, b, b)]
    last, zero_run = -1.0, 0
    for k, piece in enumerate(path.pieces):
        grid = path.scan_grid(k)
        gaps, rates = path.gap(grid, k), np.broadcast_to(path.rate(grid, k), grid.shape)
        t = piece.ua
        while True:
            k0 = int(np.searchsorted(grid, t, side="right"))
            if k0 >= grid.size:
                break
            vals = _eval(_SWITCH, comp, b, gaps[k0:], rates[k0:])
            neg = np.flatnonzero(vals < 0.0)
            if neg.size == 0:
                break
            j = k0 + int(neg[0])
            lo, hi = (grid[j - 1], grid[j]) if j > k0 else (t, grid[j])
            ue = None
            if g_at(lo, k, b) < 0.0:          # only possible at the restart point t
                probe = min(t + RESTART, hi)
                if g_at(probe, k, b) < 0.0:
                    ue = t                     # left immediately
                else:
                    lo = probe
            if ue is None:
                ue = optimize.brentq(g_at, lo, hi, args=(k, b), xtol=1e-16, rtol=4 * np.finfo(float).eps)
            nb_ = int(_eval(_NEXT, comp, b, *state(ue, k))[0])
            zero_run = zero_run + 1 if ue - last <= RESTART else 0
            if zero_run > MAX_ZERO_LENGTH:
                raise SimulationError(CHATTER, f"force-viewer: {comp.name} switches branch "
                                      f"{MAX_ZERO_LENGTH} times at gap {nm(state(ue, k)[0])}")
            events.append((float(ue), b, nb_))
            b, t, last = nb_, float(ue), float(ue)
    return events


def _branch_at(events, u, side: str = "right") -> np.ndarray:
    """Branch of a component at each u: right limit (an event at u already applies) or,
    with ``side="left"``, the left limit."""
    ev_u = np.array([e[0] for e in events[1:]])
    after = np.array([events[0][2]] + [e[2] for e in events[1:]], dtype=np.int64)
    return after[np.searchsorted(ev_u, u, side=side)]


# ---- exact path integrals and extremes ----------------------------------------------

def _smooth_pieces(path, walks):
    """(ua, ub, path piece, branches) between consecutive breaks and events."""
    knots = sorted(set(path.breaks.tolist()) | {e[0] for ev in walks for e in ev[1:]})
    out = []
    for ua, ub in zip(knots[:-1], knots[1:]):
        if ub - ua <= 0.0:
            continue
        mid = 0.5 * (ua + ub)
        k = int(path.piece_index(mid))
        out.append((ua, ub, k, [int(_branch_at(ev, mid)) for ev in walks]))
    return out


def _total_force(comps, branches, path, u, k):
    u = np.atleast_1d(np.asarray(u, dtype=float))
    gaps, rates = path.gap(u, k), path.rate(u, k)
    return sum(_eval(_FORCE, c, b, gaps, rates) for c, b in zip(comps, branches))


def _path_integrals(comps, path, pieces):
    """Dissipated energy -closed-int F dd [J] and virial -(1/T) int F (d - d_mid) dt [J]."""
    mid = 0.5 * (path.gap_start + path.gap_end)
    work = vir = 0.0
    from scipy import integrate       # (here: a quasi-static sweep never needs it)
    opts = dict(epsabs=0.0, epsrel=1e-12, limit=500)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", integrate.IntegrationWarning)
        for ua, ub, k, br in pieces:
            def fdd(u):
                return float(_total_force(comps, br, path, u, k)[0] * path.pieces[k].slope(u))

            def fd(u):
                return float(_total_force(comps, br, path, u, k)[0] * (path.gap(u, k) - mid))
            work += integrate.quad(fdd, ua, ub, **opts)[0]
            vir += integrate.quad(fd, ua, ub, **opts)[0]
    return -work, -vir


def _extremes(comps, path, pieces):
    """Exact (min, max) of the force along the path (one-sided limits at the events)."""
    from scipy import optimize
    fmin, fmax = math.inf, -math.inf
    for ua, ub, k, br in pieces:
        grid = path.scan_grid(k)
        u = np.concatenate([[ua], grid[(grid > ua) & (grid < ub)], [ub]])
        f = _total_force(comps, br, path, u, k)
        for sign, j in ((1.0, int(np.argmin(f))), (-1.0, int(np.argmax(f)))):
            best = f[j]
            if 0 < j < u.size - 1:
                res = optimize.minimize_scalar(
                    lambda x: sign * float(_total_force(comps, br, path, x, k)[0]),
                    bounds=(u[j - 1], u[j + 1]), method="bounded", options={"xatol": 1e-15})
                best = min(sign * best, res.fun) * sign
            if sign > 0:
                fmin = min(fmin, best)
            else:
                fmax = max(fmax, best)
    return fmin, fmax


# ---- the tool -----------------------------------------------------------------------

def _undefined(cfg, where: str):
    raise ConfigError(f"motion.gap_end: the force of model {cfg.sample.model!r} is not defined at "
                      f"{where} (e.g. Lennard-Jones, Morse and electrostatic models need gap > 0); "
                      "choose motion.gap_start and motion.gap_end where it is")


@dataclass
class ViewerResult:
    """What both routes compute: samples at u (force, -dF/dd, branches per component),
    the exact extremes, the timed programs' energy integrals, and the branch switches
    as (u, component, before, after, gap, total force before, total force after)."""

    u: np.ndarray
    gaps: np.ndarray
    rates: np.ndarray
    branches: np.ndarray
    force: np.ndarray
    stiffness: np.ndarray
    fmin: float
    fmax: float
    dissipated: float | None
    virial: float | None
    events: list
    surface: np.ndarray | None = None     # (samples, n_aux) internal states of a surface model


def _static(cfg, path, comps, points, progress) -> ViewerResult:
    """Memory-less components: branches walked on the analytic path, forces evaluated."""
    walks = []
    for comp in comps:
        walks.append(walk_branches(comp, path))
        progress.update()
    u = np.linspace(0.0, 1.0, points)
    kp = path.piece_index(u)
    gaps, rates = np.empty_like(u), np.empty_like(u)
    for k in np.unique(kp):
        sel = kp == k
        gaps[sel] = path.gap(u[sel], k)
        rates[sel] = path.rate(u[sel], k)
    branches = np.stack([_branch_at(ev, u) for ev in walks], axis=1)
    force = np.zeros_like(u)
    dfdd = np.zeros_like(u)
    for c, comp in enumerate(comps):
        force += _eval(_FORCE, comp, branches[:, c], gaps, rates)
        dfdd += _eval(_DFDD, comp, branches[:, c], gaps, rates)
    bad = ~(np.isfinite(force) & np.isfinite(dfdd))
    if bad.any():
        _undefined(cfg, f"gap {nm(gaps[np.argmax(bad)])}")
    pieces = _smooth_pieces(path, walks)
    fmin, fmax = _extremes(comps, path, pieces)
    diss = vir = None
    if path.timed:
        diss, vir = _path_integrals(comps, path, pieces)
    ev = sorted((e[0], c, e[1], e[2]) for c, w in enumerate(walks) for e in w[1:])
    events = []
    for ue, c, before, after in ev:
        lim = [float(_total_force(comps, [int(_branch_at(w, ue, side)) for w in walks], path,
                                  ue, int(path.piece_index(ue, side)))[0]) for side in ("left", "right")]
        events.append((ue, c, before, after, float(path.gap(ue, int(path.piece_index(ue)))), *lim))
    return ViewerResult(u, gaps, rates, branches, force, -dfdd, fmin, fmax, diss, vir, events)


def _integrated(cfg, path, comps, points, progress) -> ViewerResult:
    """Components with internal states or memory, integrated along the timed path on the
    engine's loop (engine.path); the others go the same way (one mechanism per run). The
    extremes: of one component, its force at every accepted step, event and sample; of
    several, the samples of their sum."""
    from ..engine.path_run import integrate_path      # (its loop: only the stateful samples)
    T = path.duration
    runs = []
    for comp in comps:
        runs.append(integrate_path(comp, path.params, points))
        progress.update()
    rows = [r["rows"] for r in runs]
    total = sum(r[:, R_FORCE] for r in rows)
    if not np.all(np.isfinite(total)):
        _undefined(cfg, f"gap {nm(rows[0][np.argmax(~np.isfinite(total)), R_GAP])}")
    t = runs[0]["t"]
    events = []
    for c, r in enumerate(runs):
        others = total - rows[c][:, R_FORCE]
        for te, before, after, f_before, f_after in r["events"]:
            rest = float(np.interp(te, t, others))
            events.append((te / T, c, int(before), int(after), float(path._gap(te / T)),
                           rest + f_before, rest + f_after))
    events.sort()
    if len(runs) == 1:
        fmin, fmax = runs[0]["fmin"], runs[0]["fmax"]
    else:
        fmin, fmax = float(total.min()), float(total.max())
    return ViewerResult(t / T, rows[0][:, R_GAP], rows[0][:, R_RATE],
                        np.stack([r[:, R_BRANCH].astype(np.int64) for r in rows], axis=1), total,
                        sum(r[:, R_STIFF] for r in rows), fmin, fmax,
                        -sum(r["work"] for r in runs), -sum(r["virial_integral"] for r in runs) / T,
                        events, rows[0][:, R_AUX:])


def run_force_viewer(cfg: ParsedConfig, progress: Progress | None = None) -> xr.Dataset:
    """Force and interaction stiffness along the prescribed gap program (SI Dataset).

    Layout: the quasi-static sweep has dimension ``gap``; the timed programs dimension
    ``time`` with ``gap`` a coordinate on it. Both carry ``direction`` ('approach' /
    'retract'), variables ``force``, ``interaction_stiffness``, ``gap_rate`` and
    ``branch`` (dim ``component`` too), the exact ``peak_force_attractive`` /
    ``peak_force_repulsive`` and the branch switches on dimension ``event``
    (``event_gap``, ``event_component``, ``event_branch_before``/``_after``, the total
    force's one-sided limits ``event_force_before``/``_after`` and, timed, ``event_time``);
    timed programs add ``dissipated_energy`` and ``virial`` (scalars, J). Components with
    internal states or memory are integrated along the path on the engine's loop.
    """
    progress = progress or Progress()
    m = cfg.motion
    path = GapProgram(m)
    comps = cfg.sample.components()
    progress.start(len(comps) + 1, cfg.tool)
    route = _integrated if any(_stateful(cfg)) else _static
    res = route(cfg, path, comps, m.points, progress)
    dim = "time" if path.timed else "gap"
    coords = {"gap": variable("gap", dim, res.gaps),
              "direction": xr.Variable(dim, path.direction(res.u).astype(str),
                                       {"long_name": "half of the program: approach (gap decreasing) or retract",
                                        "units": "1"}),
              "component": xr.Variable("component", [c.name for c in comps],
                                       {"long_name": "force component (contact model, additive forces)",
                                        "units": "1"})}
    if path.timed:
        coords["time"] = variable("time", dim, res.u * path.duration,
                                  long_name="time since the start of the program")
    data = {
        "force": variable("force", dim, res.force),
        "interaction_stiffness": variable("interaction_stiffness", dim, res.stiffness),
        "gap_rate": variable("gap_rate", dim, res.rates),
        "branch": xr.Variable((dim, "component"), res.branches.astype(np.int32),
                              {"units": "1", "long_name": "branch (discrete state) of each force component"}),
    }
    # a model that resolves the sample surface (Attard): u(r, t), and u at the centre
    more_coords, more_data, attrs = surface_variables(cfg.sample.params, res.surface, dim)
    coords.update(more_coords)
    data.update(more_data)
    if not (math.isfinite(res.fmin) and math.isfinite(res.fmax)):
        _undefined(cfg, "a gap between two samples")
    data["peak_force_attractive"] = variable("peak_force_attractive", (), res.fmin,
                                             long_name="minimum force along the path")
    data["peak_force_repulsive"] = variable("peak_force_repulsive", (), res.fmax,
                                            long_name="maximum force along the path")
    if path.timed:
        data["dissipated_energy"] = variable(
            "dissipated_energy", (), res.dissipated, long_name="tip-sample energy dissipated over "
            "the approach-retract program, -closed integral F dd")
        data["virial"] = variable("virial", (), res.virial, long_name="tip-sample virial "
                                  "-(1/T) int F (d - (gap_start + gap_end)/2) dt")
    ev = res.events
    for j, name in ((5, "before"), (6, "after")):
        data[f"event_force_{name}"] = xr.Variable(
            "event", np.array([e[j] for e in ev], dtype=float),
            {"units": "N", "long_name": f"total force {name} the switch (one-sided limit)"})
    data["event_gap"] = xr.Variable("event", np.array([e[4] for e in ev], dtype=float),
                                    {"units": "m", "long_name": "gap at a branch switch"})
    data["event_component"] = xr.Variable("event", np.array([comps[e[1]].name for e in ev], dtype=str),
                                          {"units": "1", "long_name": "force component that switched"})
    data["event_branch_before"] = xr.Variable("event", np.array([e[2] for e in ev], dtype=np.int32),
                                              {"units": "1", "long_name": "branch before the switch"})
    data["event_branch_after"] = xr.Variable("event", np.array([e[3] for e in ev], dtype=np.int32),
                                             {"units": "1", "long_name": "branch after the switch"})
    if path.timed:
        data["event_time"] = xr.Variable("event", np.array([e[0] * path.duration for e in ev], dtype=float),
                                         {"units": "s", "long_name": "time of a branch switch"})
    progress.update()
    progress.close()
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update({
        "tool": cfg.tool, "title": f"force viewer: {cfg.sample.model}, {m.program}",
        "program": m.program, "gap_start_m": m.gap_start, "gap_end_m": m.gap_end,
        "duration_s": path.duration if path.timed else 0.0,
        "rounding": m.rounding if m.program == "rounded-triangle" else 0.0,
        "stiffness_step_rel": DIFF_REL, **attrs,
    })
    return ds


def _figure(ds):
    from ..results.figures import force_viewer_figure
    return force_viewer_figure(ds)


TOOLS.add("force-viewer", Tool(
    "force-viewer", "tip-sample force and interaction stiffness vs gap for a prescribed "
    "tip motion, no cantilever (manual III H)",
    {"motion": MotionConfig}, run_force_viewer, _figure, needs_sample=True,
    reference="manual III H", checks=(_check,), movie=True,
    plot_variables=("force", "interaction_stiffness"), plot_x="gap"))
