"""Event location on a step's interpolant: where a switching function leaves its branch.

Physics-free helpers of the integrate loop (numerics.integrate). Every function reads
the step's dense output (or its cubic Hermite interpolant) through ``F`` and the
system's ``switches``; none takes a step.

- :func:`first_crossing`: the earliest fraction of an accepted step where g[c] leaves
  its branch, from samples at theta = j / N_SAMPLES (a crossing bracketed and located by
  Illinois; a grazing dip between samples found from the interpolated minimum);
- :func:`illinois`: the zero of g[c] in a bracket, ending on the new branch's side;
- :func:`hermite_crossing`: for a rejected trial that left its branch, the predicted
  crossing, to aim the retry just past it.
"""
from __future__ import annotations

from .dop853 import dense_eval_prefix
from .jit import generic, kernel

N_SAMPLES = 4          # interpolant samples per step at theta = j/4, j = 1..4


@generic
def _g_at(switches, F, y, theta, t, h, sys, c, n_sw, ys, g):
    """g[c] on the dense output at fraction theta of the step."""
    dense_eval_prefix(F, y, theta, n_sw, ys)
    switches(t + theta * h, ys, sys, g)
    return g[c]


@generic
def illinois(switches, F, y, t, h, sys, c, n_sw, ys, g, a, ga, b, gb, tol):
    """Zero of g[c] between a and b (ga, gb of opposite sign, ga >= 0 > gb for a switch).

    Returns the end of the final bracket on b's side (for a switch: just outside the
    old branch, so the restart lies in the new branch's region).

    Two guards keep the bracket closing once the zero is found (without them, the last
    few ulps of the bracket took bisection steps: 18 evaluations on average instead of
    7): an evaluation that hits the zero exactly on a's side is followed by one half a
    tolerance beyond it (on b's side it ends the search), and no evaluation falls within
    half a tolerance of either end. Where g is exactly zero over a stretch (a function of
    t alone at large t is a staircase of rounding steps), the search bisects.
    """
    side = 0
    zero_hits = 0      # exact zeros in a row on a's side
    for _ in range(100):
        if b - a <= tol:
            break
        if zero_hits == 1:
            m = a + 0.5 * tol
        elif zero_hits > 1:
            m = 0.5 * (a + b)      # g is exactly zero over a stretch (rounding): bisect
        else:
            m = b - gb * (b - a) / (gb - ga) if gb != ga else 0.5 * (a + b)
            if not (a < m < b):
                m = 0.5 * (a + b)
            m = min(max(m, a + 0.5 * tol), b - 0.5 * tol)
        gm = _g_at(switches, F, y, m, t, h, sys, c, n_sw, ys, g)
        if (gm >= 0.0) == (ga >= 0.0):
            a = m
            ga = gm
            zero_hits = zero_hits + 1 if gm == 0.0 else 0
            if side == 1:
                gb *= 0.5
            side = 1
        else:
            b = m
            gb = gm
            if gm == 0.0:
                break     # (only when ga < 0, a watch: an exact zero on b's side)
            if side == -1:
                ga *= 0.5
            side = -1
    return b


@generic
def _golden_min(switches, F, y, t, h, sys, c, n_sw, ys, g, a, b):
    """Minimum of g[c] on [a, b] by golden section; returns (theta, g_min)."""
    r = 0.6180339887498949
    x1 = b - r * (b - a)
    x2 = a + r * (b - a)
    f1 = _g_at(switches, F, y, x1, t, h, sys, c, n_sw, ys, g)
    f2 = _g_at(switches, F, y, x2, t, h, sys, c, n_sw, ys, g)
    for _ in range(40):
        if f1 < f2:
            b, x2, f2 = x2, x1, f1
            x1 = b - r * (b - a)
            f1 = _g_at(switches, F, y, x1, t, h, sys, c, n_sw, ys, g)
        else:
            a, x1, f1 = x1, x2, f2
            x2 = a + r * (b - a)
            f2 = _g_at(switches, F, y, x2, t, h, sys, c, n_sw, ys, g)
    return (x1, f1) if f1 < f2 else (x2, f2)


@generic
def first_crossing(switches, F, y, t, h, sys, c, n_sw, ys, g, ev_tol, gs):
    """Earliest theta in [0, 1] where g[c] leaves its branch, or 2.0 if it stays inside.

    gs[j] = g[c] at theta = j/N_SAMPLES on the dense output (gs[0]: the step start,
    inside by convention even if a rounding error makes it slightly negative).

    A step that starts outside (a restart after an event, inside by convention: e.g. a
    relaxing sample's element that touched its boundary and is moving back, emerging
    only after a while) leaves where g does not rise above where it started, until a
    sample shows it inside: g rising towards zero is the emergence, not an exit (taken
    for one, each restart was a zero-length event, and the run stopped chattering once
    the steps were shorter than the emergence, at tight tolerances). A g that stays
    put or falls there still leaves at once (a wrong branch chatters, and is stopped).
    """
    tol = 1e-15
    start_outside = gs[0] < 0.0
    outside = start_outside        # (no sample inside yet)
    for j in range(1, N_SAMPLES + 1):
        if gs[j] >= 0.0:
            outside = False
        if (gs[j] <= gs[0]) if outside else (gs[j] < -ev_tol):
            th = j / N_SAMPLES
            a = (j - 1.0) / N_SAMPLES
            ga = gs[j - 1]
            if ga < 0.0 and (j == 1 or start_outside):
                # find a point robustly inside, or exit at once (tangential touch)
                a = -1.0
                s = th
                for _ in range(30):
                    s *= 0.5
                    gsv = _g_at(switches, F, y, s, t, h, sys, c, n_sw, ys, g)
                    if gsv >= 0.0:
                        a = s
                        ga = gsv
                        break
                if a < 0.0:
                    return 0.0
            return illinois(switches, F, y, t, h, sys, c, n_sw, ys, g, a, max(ga, 0.0), th, gs[j], tol)
    # no sample outside: a grazing dip between samples? Look at the smallest interior
    # sample; refine only if a parabola through its neighbours comes near zero.
    jmin = 1
    for j in range(2, N_SAMPLES + 1):
        if gs[j] < gs[jmin]:
            jmin = j
    if jmin == N_SAMPLES:
        # smallest at the step end: a minimum inside (N-1)/N..1 only if g turns up there
        d = 1e-3 / N_SAMPLES
        ge = gs[N_SAMPLES]
        gd = _g_at(switches, F, y, 1.0 - d, t, h, sys, c, n_sw, ys, g)
        if gd >= ge:
            return 2.0
        # the parabola with g and its slope at the end and g at (N-1)/N, as for an
        # interior minimum: refine only if it comes near zero
        slope = (ge - gd) / d
        curv = N_SAMPLES * N_SAMPLES * (gs[N_SAMPLES - 1] - ge + slope / N_SAMPLES)
        if curv > 0.0 and ge - slope * slope / (4.0 * curv) > 0.5 * ge:
            return 2.0
        lo, hi = (N_SAMPLES - 1.0) / N_SAMPLES, 1.0
    else:
        gl, gm, gr = gs[jmin - 1], gs[jmin], gs[jmin + 1]
        curv = gl - 2.0 * gm + gr
        if not curv > 0.0:
            return 2.0      # flat or concave around the smallest sample: no dip
        if abs(gr - gl) >= 2.0 * curv:
            # the parabola's vertex lies at or beyond a neighbouring sample: g is lowest
            # at a sample (e.g. rising from a restart on the boundary), no dip between
            return 2.0
        pmin = gm - (gr - gl) ** 2 / (8.0 * curv)
        if pmin > 0.5 * gm:
            return 2.0
        lo, hi = (jmin - 1.0) / N_SAMPLES, (jmin + 1.0) / N_SAMPLES
    thm, gmin = _golden_min(switches, F, y, t, h, sys, c, n_sw, ys, g, lo, hi)
    # a dip must go below zero and below where the search starts: a restart a rounding
    # error outside (inside by convention) that only rises is no dip
    ga = _g_at(switches, F, y, lo, t, h, sys, c, n_sw, ys, g) if lo > 0.0 else gs[0]
    if gmin < -ev_tol and gmin < ga - ev_tol:
        return illinois(switches, F, y, t, h, sys, c, n_sw, ys, g, lo, max(ga, 0.0), thm, gmin, tol)
    return 2.0


@kernel(inline=True)
def _hermite_coefficients(y0, f0, y1, f1, h, m, F):
    """The cubic Hermite interpolant of the first m components of a step (y and f at
    both ends, no extra evaluation) in the dense output's form (dense_eval_prefix):
    y(th) = y0 + th (D + (1 - th)(h f0 - D + th (2 D - h (f0 + f1)))), D = y1 - y0."""
    for i in range(m):
        d = y1[i] - y0[i]
        F[0, i] = d
        F[1, i] = h * f0[i] - d
        F[2, i] = 2.0 * d - h * (f0[i] + f1[i])
        for r in range(3, 7):
            F[r, i] = 0.0


@generic
def hermite_crossing(switches, y, f0, y1, f1, t, h, sys, n_sw, n_comp, ys, g, F, tev):
    """Earliest fraction of a trial step at which a switch leaves its branch, predicted
    on the cubic Hermite interpolant (1.0 if none does at the trial end). Time events
    (tev[c] != 0) are not switches here: steps end on them.

    Overwrites F (dense output is formed anew for every accepted step that needs it)."""
    _hermite_coefficients(y, f0, y1, f1, h, n_sw, F)
    best = 1.0
    g_end_valid = False
    for c in range(n_comp):
        if not g_end_valid:     # all components' g at the trial end, anew after a search
            dense_eval_prefix(F, y, 1.0, n_sw, ys)
            switches(t + h, ys, sys, g)
            g_end_valid = True
        gb = g[c]
        if not gb < 0.0 or tev[c] != 0.0:
            continue
        ga = _g_at(switches, F, y, 0.0, t, h, sys, c, n_sw, ys, g)
        g_end_valid = False
        # a prediction to aim a retry at, not an event time: 1e-3 of the trial is enough
        best = min(best, illinois(switches, F, y, t, h, sys, c, n_sw, ys, g, 0.0, max(ga, 0.0), 1.0, gb,
                                   1e-3))
    return best
