"""One force component along a prescribed gap program, on the engine's integrate loop.

The force viewer's timed programs (tools/force_viewer.py) prescribe the gap d(t) over a
duration T; a model with internal states or memory is integrated along it here, with
the same DOP853 loop, event location and restart rules as the cantilever system
(numerics.integrate), compiled once and cached.

The program, u = t / T in [0, 1] (the formulas the viewer's GapProgram evaluates too):
    sine:             d = d0 + (df - d0) (1 - cos 2 pi u) / 2
    triangle:         d = d0 + 2 (df - d0) u,  mirrored about u = 1/2
    rounded-triangle: the triangle with the slope ramping linearly to zero over
                      [1/2 - h, 1/2] (h = rounding), mirrored
Its knots (1/2; 1/2 - h, 1/2, 1/2 + h), where the rate or its slope jumps, are a second
switching function, so no step spans one.

State: the model's internal states (SI; one dummy state if it has none), then the
quadratures int F d' dt and int F (d - d_mid) dt. The system is the tuple (fp, ip, ev):
fp the program then the component's packed parameters (its memory), ip the integers
below, ev the event records (t, branch before, after, force before, after).
"""
from __future__ import annotations

import math

import numpy as np

from ..interactions.calls import model_force, model_initial_branch, model_next_branch, model_switch
from ..numerics.fnptr import call_aux_entry
from ..numerics.integrate import ACT_CONTINUE
from ..numerics.jit import kernel
from ..numerics.status import OK

SINE, TRIANGLE, ROUNDED = 0, 1, 2
PROGRAMS = {"sine": SINE, "triangle": TRIANGLE, "rounded-triangle": ROUNDED}
# fp: duration, d0, df - d0, program, rounding, d_mid, number of knots, knots (u)
F_T, F_D0, F_DG, F_PROG, F_H, F_MID, F_NKNOT, F_KNOTS = range(8)
MAX_KNOTS = 3
F_COMP = F_KNOTS + MAX_KNOTS          # the component's packed parameters
# ip: entry, derivative entry, internal states, branch, knots passed, events, capacity
I_ENTRY, I_AUX, I_NAUX, I_BRANCH, I_KNOT, I_NEV, I_CAP = range(7)
EV_WIDTH = 5
# history row: gap, rate, force, branch, -dF/dd, then the internal states
R_GAP, R_RATE, R_FORCE, R_BRANCH, R_STIFF, R_AUX = range(6)
STIFFNESS_STEP = 1e-6      # central-difference step of -dF/dd, relative to max(|d|, 1 nm)
MON_FMIN, MON_FMAX = 0, 1


def program_params(program: str, gap_start: float, gap_end: float, duration: float,
                   rounding: float) -> np.ndarray:
    """The program part of fp (SI; rounding as a fraction of the duration)."""
    fp = np.zeros(F_COMP)
    fp[F_T], fp[F_D0], fp[F_DG] = duration, gap_start, gap_end - gap_start
    fp[F_PROG], fp[F_H], fp[F_MID] = PROGRAMS[program], rounding, 0.5 * (gap_start + gap_end)
    knots = {"sine": [], "triangle": [0.5], "rounded-triangle": [0.5 - rounding, 0.5, 0.5 + rounding]}
    k = [u for u in knots[program] if 0.0 < u < 1.0]
    fp[F_NKNOT] = len(k)
    fp[F_KNOTS:F_KNOTS + len(k)] = k
    return fp


@kernel(inline=True)
def path_gap(u, fp):
    """d(u) [m] and dd/du [m] of the program."""
    d0, dg = fp[F_D0], fp[F_DG]
    prog = fp[F_PROG]
    if prog == SINE:
        return d0 + 0.5 * dg * (1.0 - math.cos(2.0 * math.pi * u)), math.pi * dg * math.sin(2.0 * math.pi * u)
    sign = 1.0
    if u > 0.5:                       # the retract mirrors the approach
        u = 1.0 - u
        sign = -1.0
    if prog == TRIANGLE:
        return d0 + 2.0 * dg * u, sign * 2.0 * dg
    h = fp[F_H]
    u1 = 0.5 - h
    if u < u1:
        return d0 + 2.0 * dg * u, sign * 2.0 * dg
    s = u - u1
    return d0 + 2.0 * dg * (u1 + s - s * s / (2.0 * h)), sign * 2.0 * dg * (1.0 - s / h)


@kernel
def path_gap_array(u, fp, gap, slope):
    """path_gap at every u (the viewer's GapProgram)."""
    for i in range(u.size):
        gap[i], slope[i] = path_gap(u[i], fp)


@kernel(inline=True)
def _gap_rate(t, fp):
    T = fp[F_T]
    d, s = path_gap(t / T, fp)
    return d, s / T


@kernel(inline=True)
def _force(gap, rate, y, fp, ip):
    n = ip[I_NAUX]
    return model_force(ip[I_ENTRY], ip[I_BRANCH], gap, rate, y[:n], fp[F_COMP:])


@kernel
def path_rhs(t, y, sys, dydt):
    fp, ip, _ = sys
    gap, rate = _gap_rate(t, fp)
    n = ip[I_NAUX]
    if n > 0:
        call_aux_entry(ip[I_AUX], ip[I_BRANCH], gap, rate, y[:n], fp[F_COMP:], dydt[:n])
    else:
        dydt[0] = 0.0
    q = max(n, 1)
    if dydt.shape[0] <= q:
        return      # a stage no quadrature needs (rhs contract, numerics.integrate)
    f = _force(gap, rate, y, fp, ip)
    dydt[q] = f * rate
    dydt[q + 1] = f * (gap - fp[F_MID])


@kernel
def path_switches(t, ys, sys, g):
    """The model's switching function, the next knot of the program, the rate (watch)."""
    fp, ip, _ = sys
    gap, rate = _gap_rate(t, fp)
    n = ip[I_NAUX]
    g[0] = model_switch(ip[I_ENTRY], ip[I_BRANCH], gap, rate, ys[:n], fp[F_COMP:])
    k = ip[I_KNOT]
    g[1] = fp[F_KNOTS + k] * fp[F_T] - t if k < fp[F_NKNOT] else 1.0
    g[2] = rate


@kernel
def path_on_event(t, y, sys, c, mon):
    fp, ip, ev = sys
    if c == 1:
        ip[I_KNOT] += 1
        return ACT_CONTINUE
    gap, rate = _gap_rate(t, fp)
    n = ip[I_NAUX]
    before = ip[I_BRANCH]
    f_before = _force(gap, rate, y, fp, ip)
    ip[I_BRANCH] = model_next_branch(ip[I_ENTRY], before, gap, rate, y[:n], fp[F_COMP:])
    j = ip[I_NEV]
    if j < ip[I_CAP]:
        ev[j, 0] = t
        ev[j, 1] = before
        ev[j, 2] = ip[I_BRANCH]
        ev[j, 3] = f_before
        ev[j, 4] = _force(gap, rate, y, fp, ip)
    ip[I_NEV] = j + 1
    return ACT_CONTINUE


@kernel
def path_on_period_start(t, ys, sys, mon):
    mon[MON_FMIN] = 1e300
    mon[MON_FMAX] = -1e300


@kernel
def path_monitor(t, ys, sys, mon):
    fp, ip, _ = sys
    gap, rate = _gap_rate(t, fp)
    f = _force(gap, rate, ys, fp, ip)
    mon[MON_FMIN] = min(mon[MON_FMIN], f)
    mon[MON_FMAX] = max(mon[MON_FMAX], f)
    return OK


@kernel
def path_sample(t, y, sys, row):
    fp, ip, _ = sys
    gap, rate = _gap_rate(t, fp)
    row[R_GAP] = gap
    row[R_RATE] = rate
    f = _force(gap, rate, y, fp, ip)
    row[R_FORCE] = f
    row[R_BRANCH] = ip[I_BRANCH]
    h = STIFFNESS_STEP * max(abs(gap), 1e-9)
    n = ip[I_NAUX]
    row[R_STIFF] = -(model_force(ip[I_ENTRY], ip[I_BRANCH], gap + h, rate, y[:n], fp[F_COMP:])
                     - model_force(ip[I_ENTRY], ip[I_BRANCH], gap - h, rate, y[:n], fp[F_COMP:])) / (2.0 * h)
    for i in range(n):
        row[R_AUX + i] = y[i]


@kernel
def path_on_period_end(t, y, sys, mon):
    return


def initial_state(component, fp: np.ndarray):
    """(y0, ip) of a component at the start of the program, its memory set in fp."""
    from ..interactions.kernels import aux_entry_address, entry_address   # (not at module level:
    # the compiled path must not depend on the models' sources, vedapy._numba_locator)
    n = len(component.aux_initial)
    y = np.zeros(max(n, 1) + 2)
    y[:n] = component.aux_initial
    ip = np.zeros(7, dtype=np.int64)
    ip[I_ENTRY] = entry_address(component.kernel_id)
    ip[I_AUX] = aux_entry_address(component.kernel_id) if n else 0
    ip[I_NAUX] = n
    gap, rate = _gap_rate(0.0, fp)
    ip[I_BRANCH] = model_initial_branch(ip[I_ENTRY], gap, rate, np.ascontiguousarray(y[:n]),
                                        fp[F_COMP:])
    return y, ip
