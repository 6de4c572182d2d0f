"""The internal states of a sample (Attard's surface, relaxing samples) along the
prescribed motion: Dormand-Prince 5(4) with error control (Dormand & Prince, J. Comput.
Appl. Math. 6, 19 (1980)), in segments [t_s, t_e] interpolated by cubic Hermite
polynomials at the force samples, restarted at every branch change. The branches are
held within a step (the caller locates their changes)."""
from __future__ import annotations

import math

from ...interactions.calls import model_aux_rhs
from ...numerics.jit import kernel
from .layout import (C_AUX, C_NP, C_NX, C_P0, C_X0, W_ATOL, W_FE, W_FS, W_K, W_RTOL, W_TMP, W_XE,
                     W_XN, W_XS)
from .trajectory import _at

# Dormand-Prince 5(4) (Dormand & Prince 1980), the 5th-order solution propagated
DP_C = (0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0)
DP_A = ((0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        (0.2, 0.0, 0.0, 0.0, 0.0, 0.0),
        (3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0),
        (44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0),
        (19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0),
        (9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0),
        (35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0))
DP_E = (71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0,
        -1.0 / 40.0)
MAX_STEP_GROWTH = 5.0


@kernel(inline=True)
def _rhs_all(z, a1, a2, w1, w2, t, ct, branch, xin, p, kout):
    """Rates of all internal states at time t (each component its slice)."""
    g, r, _, _, _, _ = _at(z, a1, a2, w1, w2, t)
    for c in range(ct.shape[0]):
        xn = ct[c, C_NX]
        if xn == 0:
            continue
        xs, ps, pn = ct[c, C_X0], ct[c, C_P0], ct[c, C_NP]
        model_aux_rhs(ct[c, C_AUX], branch[c], g, r, xin[xs:xs + xn], p[ps:ps + pn], kout[xs:xs + xn])


@kernel
def _dp_step(z, a1, a2, w1, w2, t, h, ct, branch, x, p, work):
    """One Dormand-Prince step of size h from x (at t, its rate in work[W_K]): the new
    state into work[W_XN], its rate into work[W_K + 6]; returns the error norm (RMS of the
    error estimate over atol + rtol |x|; <= 1 is accepted), inf if not finite."""
    m = x.size
    tmp = work[W_TMP]
    for st in range(1, 7):
        for i in range(m):
            acc = 0.0
            for j in range(st):
                acc += DP_A[st][j] * work[W_K + j, i]
            tmp[i] = x[i] + h * acc
        if st == 6:
            for i in range(m):
                work[W_XN, i] = tmp[i]
        _rhs_all(z, a1, a2, w1, w2, t + DP_C[st] * h, ct, branch, tmp, p, work[W_K + st])
    err = 0.0
    for i in range(m):
        e = 0.0
        for j in range(7):
            e += DP_E[j] * work[W_K + j, i]
        sc = work[W_ATOL, i] + work[W_RTOL, i] * max(abs(x[i]), abs(work[W_XN, i]))
        v = h * e / sc
        err += v * v
    err = math.sqrt(err / max(m, 1))
    return err if math.isfinite(err) else math.inf


@kernel(inline=True)
def _restart(z, a1, a2, w1, w2, t, ct, branch, x, p, work):
    """A new integration segment at t from state x (after an event, or the start)."""
    m = x.size
    for i in range(m):
        work[W_XS, i] = x[i]
        work[W_XE, i] = x[i]
    _rhs_all(z, a1, a2, w1, w2, t, ct, branch, x, p, work[W_FE])
    for i in range(m):
        work[W_FS, i] = work[W_FE, i]


@kernel
def _ensure(z, a1, a2, w1, w2, t_target, t_s, t_e, h, h_max, ct, branch, p, work):
    """Adaptive steps until the segment's end t_e reaches t_target (states in work:
    segment start W_XS/W_FS at t_s, end W_XE/W_FE at t_e); returns (t_s, t_e, h, ok, steps
    accepted, steps rejected)."""
    m = work.shape[1]
    xe = work[W_XE]
    steps = 0
    rejected = 0
    while t_e < t_target:
        for i in range(m):
            work[W_K, i] = work[W_FE, i]
        while True:
            err = _dp_step(z, a1, a2, w1, w2, t_e, h, ct, branch, xe, p, work)
            if err <= 1.0:
                break
            rejected += 1
            h *= max(0.2, 0.9 * err ** -0.2) if math.isfinite(err) else 0.2
            if h < 1e-14 * h_max:
                return t_s, t_e, h, False, steps, rejected
        for i in range(m):
            work[W_XS, i] = xe[i]
            work[W_FS, i] = work[W_FE, i]
            xe[i] = work[W_XN, i]
            work[W_FE, i] = work[W_K + 6, i]
        t_s = t_e
        t_e += h
        steps += 1
        grow = MAX_STEP_GROWTH if err < 1e-10 else min(MAX_STEP_GROWTH, 0.9 * err ** -0.2)
        h = min(h * max(grow, 0.2), h_max)
    return t_s, t_e, h, True, steps, rejected


@kernel(inline=True)
def _interp(t, t_s, t_e, work, x):
    """The states at t in [t_s, t_e] by cubic Hermite interpolation of the segment."""
    hs = t_e - t_s
    if hs <= 0.0:
        for i in range(x.size):
            x[i] = work[W_XE, i]
        return
    th = (t - t_s) / hs
    h00 = (2.0 * th - 3.0) * th * th + 1.0
    h10 = ((th - 2.0) * th + 1.0) * th * hs
    h01 = (3.0 - 2.0 * th) * th * th
    h11 = (th - 1.0) * th * th * hs
    for i in range(x.size):
        x[i] = h00 * work[W_XS, i] + h10 * work[W_FS, i] + h01 * work[W_XE, i] + h11 * work[W_FE, i]
