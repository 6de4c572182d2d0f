"""The integrator tests' systems, compiled once into two cached loops.

Each test system used to be its own set of jitted functions, so each combination gave
the generic integrate loop a new specialisation to compile (~25 s each, never cached:
numba cannot cache a function over function arguments). Here the systems are one set of
functions that branch on a kind held in the system tuple, and integrator_loops.loop
calls one of two cached kernels that name them (as engine.loop does for the engine): the
loop compiles twice per source version, once ever on a warm cache (vedapy._numba_cache
keys these files by the vedapy code they import).

The system tuple is ``(fp, br, log)``: float parameters, int64 ``[branch, kind]`` and an
event log ``[count, t_1, t_2, ...]``.

Kinds (the state y = [x, v, quadratures...]):
  OSC           x'' = -x, plus a wall spring fp[0] (-fp[1] - x) in branch 1; switching
                function x + fp[1]; quadratures int x cos t dt and the time in branch 1
  SQRT_WALL     the oscillator against a Hertz wall fp[0] delta^1.5 at x = -fp[1] with a
                damping fp[2] sqrt(delta) delta' while loaded: not smooth at the onset
  DRIVEN_HERTZ  driven at resonance (force fp[2], damping fp[3]) tapping a Hertz wall
  RELAX         x'' = -x and a stiff s' = -fp[0] (s - x); quadrature int s cos t dt;
                nothing is ever crossed
  CHATTER       OSC whose switching function is always negative (every restart exits)
  ACTING        OSC whose events return the action fp[2] (numerics.integrate ACT_*)
  EMERGING      OSC (no wall force) whose event at x = -fp[1] enters branch 1, where the
                switching function restarts outside, -fp[2] + fp[3] (t - t_event), and
                emerges after fp[2] / fp[3] (as a relaxing sample's element that touched
                its boundary and moves back); fp[4] keeps t_event
"""
import math


import numpy as np

from vedapy.numerics.jit import kernel

OSC, SQRT_WALL, DRIVEN_HERTZ, RELAX, CHATTER, ACTING, EMERGING = range(7)


def system(kind, fp, branch=0, log_size=64):
    """The system tuple of a kind."""
    return (np.asarray(fp, dtype=np.float64), np.array([branch, kind], dtype=np.int64),
            np.zeros(log_size))


@kernel
def sys_rhs(t, y, sys, d):
    fp, br, log = sys
    kind = br[1]
    d[0] = y[1]
    if kind == RELAX:
        d[1] = -y[0]
        d[2] = -fp[0] * (y[2] - y[0])
        d[3] = y[2] * math.cos(t)                   # int s cos t dt
        return
    f = -y[0] - fp[3] * y[1] + fp[2] * math.cos(t) if kind == DRIVEN_HERTZ else -y[0]
    if kind == SQRT_WALL:
        if br[0] == 1:
            delta = -fp[1] - y[0]
            if delta > 0.0:
                s = math.sqrt(delta)
                f += fp[0] * delta * s - fp[2] * s * min(y[1], 0.0)
    elif kind == DRIVEN_HERTZ:
        if br[0] == 1:
            f += fp[0] * max(-fp[1] - y[0], 0.0) ** 1.5
    elif br[0] == 1:
        f += fp[0] * (-fp[1] - y[0])
    d[1] = f
    if kind == SQRT_WALL:
        d[2] = 0.0
    else:
        d[2] = y[0] * math.cos(t)                   # int x cos t dt
    d[3] = 1.0 if br[0] == 1 else 0.0               # time spent in branch 1


@kernel
def sys_switches(t, ys, sys, g):
    fp, br, log = sys
    kind = br[1]
    if kind == RELAX:
        g[0] = ys[0] + 10.0                         # never crossed
        g[1] = 1.0
        return
    if kind == CHATTER:
        g[0] = -1.0
    elif kind == EMERGING and br[0] == 1:
        g[0] = -fp[2] + fp[3] * (t - fp[4])
    else:
        g[0] = ys[0] + fp[1] if br[0] == 0 else -fp[1] - ys[0]
    g[1] = ys[1]          # watch: velocity zeros are the turning points


@kernel
def sys_on_event(t, y, sys, c, mon):
    fp, br, log = sys
    if br[1] == RELAX:
        return 0
    br[0] = 1 - br[0]
    if br[1] == EMERGING:
        fp[4] = t
    k = int(log[0])
    if k + 1 < log.shape[0]:
        log[k + 1] = t
        log[0] = k + 1
    mon[1] += 1
    return int(fp[2]) if br[1] == ACTING else 0


@kernel
def sys_period_start(t, ys, sys, mon):
    if sys[1][1] == RELAX:
        return
    mon[0] = 1e300
    mon[1] = 0.0


@kernel
def sys_monitor(t, ys, sys, mon):
    if sys[1][1] != RELAX and ys[0] < mon[0]:
        mon[0] = ys[0]
    return 0


@kernel
def sys_sample(t, y, sys, row):
    if sys[1][1] == RELAX:
        return
    row[0] = t
    row[1] = y[0]


@kernel
def sys_period_end(t, y, sys, mon):
    pass
