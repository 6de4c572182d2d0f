"""The compiled core of the steady-state method (manual III E): the tip-sample force along
a prescribed single-harmonic trajectory, its cycle integrals, and the Z that balances them
at each amplitude setpoint.

Trajectory (drive at the natural frequency of each driven mode; Z the rest separation of
the tip from the undeformed surface):

    q_1 = A_1 cos(w_1 t),  q_2 = A_2 cos(w_2 t),  d = Z + q_1 + q_2,  d' = q_1' + q_2'

sampled at ``n`` points over the common period of the drives (the winding number q of
cycles of drive 1, p of drive 2; one cycle with one drive), starting at the top of the
motion. Along it the force components are evaluated with their branch (discrete state):
where a switching function (interactions/base.py) changes sign between two samples the
crossing is located on the trajectory and the interval split there, so every integral
runs over smooth pieces only. The internal states of the models that have them (Attard's
surface, relaxing samples) are integrated along the trajectory (the prescribed motion
makes them an ODE in time alone) by Dormand-Prince 5(4) with error control (tolerance
simulation.rtol), its steps independent of the samples and interpolated (cubic Hermite)
at them; a branch change restarts it at the located event. The cycle starts from the model's initial state at the
top (the surface at rest: the method assumes it relaxes between taps, as VEDA does).

Cycle integrals (trapezoid rule on each smooth piece), per mode i:

    V_i = -(1/T) int F q_i dt        (virial, manual IV K: VEDA's sign)
    D_i = -int_cycle F q_i' dt       (energy the mode loses to the sample per own cycle)

and the steady state of a mode driven at resonance, from the projections of its equation
of motion on cos and sin of its phase (harmonic balance with F_0 = k A_0 / Q):

    A / A_0 = (1/Q) / sqrt((1/Q + D / (pi k A^2))^2 + (2 V / (k A^2))^2)
    tan(phase) = (1/Q + D / (pi k A^2)) / (2 V / (k A^2))       (90 deg free, > 90 attractive)

(Kiracofe's VEDA, the manual's Ref. [33]; Rajabifar et al., Macromolecules 2018, eq. 4).
At each setpoint s = A_1 / A0_1 the residual r(Z) = A_1/A0_1 (of the equation) - s is
solved for Z by a bracket search from the previous solution and Brent's method; with a
second drive the inner problem A_2/A0_2 = (its equation at A_2) is solved at every Z by
secant-accelerated fixed-point iteration (it is nearly independent of A_2 for a small
second amplitude).
"""
from __future__ import annotations

import math

import numpy as np

from ...interactions.calls import (model_aux_rhs, model_force, model_initial_branch,
                                   model_next_branch, model_switch)
from ...numerics.jit import kernel

# drive parameters (float array d)
D_A01, D_A02, D_INVQ1, D_INVQ2, D_K1, D_K2, D_DT, D_CYC1, D_CYC2, D_TOL, D_A2GUESS, D_W1, D_W2 = range(13)
D_SIZE = 13
# component table (int array ct, one row per force component)
C_ENTRY, C_AUX, C_P0, C_NP, C_X0, C_NX = range(6)
# cycle sums (array out)
S_F, S_FQ1, S_FV1, S_FQ2, S_FV2, S_FMAX, S_FMIN, S_GMIN, S_CONTACT, S_FAIL, S_STEPS, S_REJECTED = range(12)
S_SIZE = 12
# solution row per setpoint (array rows)
R_Z, R_S1, R_S2, R_V1, R_D1, R_V2, R_D2, R_FMEAN, R_FMAX, R_FMIN, R_GMIN, R_CONTACT, R_RES, R_EVALS, \
    R_STATUS = range(15)
R_SIZE = 15
# the best evaluation of a setpoint (array best)
B_Z, B_RES, B_S2, B_SIGNED, B_OUT = range(5)
B_SIZE = B_OUT + S_SIZE
# status codes of a setpoint
OK, NO_UPPER, NO_LOWER, NO_CONVERGENCE, NOT_FINITE, FOLD = 0, 1, 2, 3, 4, 5
FATAL = (NO_UPPER, NO_LOWER, NO_CONVERGENCE, NOT_FINITE)
MAX_BRENT = 100
MAX_SEARCH = 60
MAX_INNER = 60
MAX_INNER_SECANT = 12
S2_MIN, S2_MAX = 1e-6, 2.0     # bounds of A_2/A0_2 in the inner solve
MAX_BRANCH_CHANGES = 5
MAX_EVENTS = 8          # branch changes located within one sample interval
MAX_LOCATE = 80
LOCATE_TOL = 1e-13      # of the sample interval


def trajectory_table(w1: float, w2: float, dt: float, n: int) -> np.ndarray:
    """cos(w_1 t), -w_1 sin(w_1 t), cos(w_2 t), -w_2 sin(w_2 t) at the samples t = j dt / 2,
    j even (j = 0 .. 2n - 1; the odd columns are the midpoints)."""
    t = np.arange(2 * n) * (0.5 * dt)
    return np.ascontiguousarray(np.vstack([np.cos(w1 * t), -w1 * np.sin(w1 * t),
                                           np.cos(w2 * t), -w2 * np.sin(w2 * t)]))


@kernel(inline=True)
def _point(z, a1, a2, tr, j):
    """(gap, rate) at half-sample j of the trajectory (the table)."""
    return (z + a1 * tr[0, j] + a2 * tr[2, j], a1 * tr[1, j] + a2 * tr[3, j])


@kernel(inline=True)
def _at(z, a1, a2, w1, w2, t):
    """(gap, rate, q1, q1', q2, q2') at time t."""
    c1, s1 = math.cos(w1 * t), math.sin(w1 * t)
    c2, s2 = math.cos(w2 * t), math.sin(w2 * t)
    q1, v1, q2, v2 = a1 * c1, -w1 * a1 * s1, a2 * c2, -w2 * a2 * s2
    return z + q1 + q2, v1 + v2, q1, v1, q2, v2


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
# rows of the work array (n_aux columns each)
W_K = 0                 # the seven stages, rows 0-6
W_XN, W_XS, W_FS, W_XE, W_FE, W_TMP, W_XA, W_ATOL, W_XI, W_RTOL = range(7, 17)
W_ROWS = 17           # (W_ATOL, W_RTOL: the tolerances of each internal state, set by the caller)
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


@kernel(inline=True)
def _force(g, r, ct, branch, x, p):
    """Total force [N] at (g, r) in the components' current branches."""
    f = 0.0
    for c in range(ct.shape[0]):
        ps, pn, xs, xn = ct[c, C_P0], ct[c, C_NP], ct[c, C_X0], ct[c, C_NX]
        f += model_force(ct[c, C_ENTRY], branch[c], g, r, x[xs:xs + xn], p[ps:ps + pn])
    return f


@kernel(inline=True)
def _min_switch(g, r, ct, branch, x, p):
    """(smallest switching function, its component) at (g, r)."""
    lo, who = math.inf, -1
    for c in range(ct.shape[0]):
        ps, pn, xs, xn = ct[c, C_P0], ct[c, C_NP], ct[c, C_X0], ct[c, C_NX]
        v = model_switch(ct[c, C_ENTRY], branch[c], g, r, x[xs:xs + xn], p[ps:ps + pn])
        if v < lo:
            lo, who = v, c
    return lo, who


@kernel(inline=True)
def _switch_at(z, a1, a2, w1, w2, t, c, ct, branch, x, p, xa, xb, xi, ta, tb):
    """Switching function of component c at time t, its internal states interpolated
    linearly between xa (at ta) and xb (at tb) into xi."""
    xs, xn, ps, pn = ct[c, C_X0], ct[c, C_NX], ct[c, C_P0], ct[c, C_NP]
    u = (t - ta) / (tb - ta)
    for k in range(xs, xs + xn):
        xi[k] = xa[k] + u * (xb[k] - xa[k])
    g, r, _, _, _, _ = _at(z, a1, a2, w1, w2, t)
    return model_switch(ct[c, C_ENTRY], branch[c], g, r, xi[xs:xs + xn], p[ps:ps + pn])


@kernel(inline=True)
def _crossing(z, a1, a2, w1, w2, c, ct, branch, x, p, xa, xb, xi, ta, tb, g0):
    """The time in (ta, tb] just past where component c's switching function falls below
    g0 (< 0 at tb): Illinois regula falsi to 1e-13 of the interval, the end below."""
    lo, hi = ta, tb
    f_lo = _switch_at(z, a1, a2, w1, w2, lo, c, ct, branch, x, p, xa, xb, xi, ta, tb) - g0
    f_hi = _switch_at(z, a1, a2, w1, w2, hi, c, ct, branch, x, p, xa, xb, xi, ta, tb) - g0
    if f_lo < 0.0:          # outside at the start already (a rounding error past a restart)
        return lo
    side = 0
    for _ in range(MAX_LOCATE):
        if hi - lo <= LOCATE_TOL * (tb - ta):
            break
        t = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
        if not lo < t < hi:
            t = 0.5 * (lo + hi)
        f = _switch_at(z, a1, a2, w1, w2, t, c, ct, branch, x, p, xa, xb, xi, ta, tb) - g0
        if f < 0.0:
            hi, f_hi = t, f
            if side == -1:
                f_lo *= 0.5
            side = -1
        else:
            lo, f_lo = t, f
            if side == 1:
                f_hi *= 0.5
            side = 1
    return hi


@kernel
def cycle(z, a1, a2, n, d, tr, ct, p0, p, x0, x, work, branch, rec, rec_x, out):
    """The force along the trajectory at rest separation z [m] with amplitudes a1, a2 [m]
    over n samples (the common period); the integrals and extrema into ``out`` (S_*).

    Between samples the force is integrated by the trapezoid rule on each smooth piece:
    where a component's switching function changes sign the crossing is located on the
    trajectory (Illinois), the piece ends there in the old branch, the branch changes
    (next_branch) and the next piece starts in the new one, so a force jump (a capillary
    neck forming) or kink (DMT's contact) costs no accuracy. Internal states: adaptive
    Dormand-Prince segments, interpolated at the samples, restarted at every event. ``rec`` (4, n) receives gap, rate, force and the contact model's
    branch at the samples when it has n columns, ``rec_x`` (n, n_aux) the internal states
    (else both are empty)."""
    dt = d[D_DT]
    w1, w2 = d[D_W1], d[D_W2]
    nc = ct.shape[0]
    nx = x0.size
    for i in range(p0.size):
        p[i] = p0[i]
    for i in range(nx):
        x[i] = x0[i]
    xa, xi = work[W_XA], work[W_XI]
    g, r = _point(z, a1, a2, tr, 0)
    for c in range(nc):
        ps, pn, xs, xn = ct[c, C_P0], ct[c, C_NP], ct[c, C_X0], ct[c, C_NX]
        branch[c] = model_initial_branch(ct[c, C_ENTRY], g, r, x[xs:xs + xn], p[ps:ps + pn])
    # internal states: adaptive segments [t_s, t_e] (h the next step, at most 50 samples)
    t_s = t_e = 0.0
    h = dt
    h_max = 50.0 * dt
    if nx > 0:
        _restart(z, a1, a2, w1, w2, 0.0, ct, branch, x, p, work)
    recording = rec.shape[1] == n
    # the start: q1 = a1, q2 = a2, rates 0
    f = _force(g, r, ct, branch, x, p)
    pf, pq1, pv1, pq2, pv2 = f, f * a1, 0.0, f * a2, 0.0
    s_f = s_fq1 = s_fv1 = s_fq2 = s_fv2 = 0.0
    fmax, fmin, gmin = f, f, g
    t_contact = 0.0
    fail = 0.0
    n_steps = n_rejected = 0
    if recording:
        rec[0, 0], rec[1, 0], rec[2, 0], rec[3, 0] = g, r, f, branch[0]
        for k in range(nx):
            rec_x[0, k] = x[k]
    for i in range(n):
        ta = i * dt
        tb = ta + dt
        jb = 2 * i + 2 if i + 1 < n else 0
        if nx > 0:
            for k in range(nx):
                xa[k] = x[k]
            t_s, t_e, h, ok, ns, nr = _ensure(z, a1, a2, w1, w2, tb, t_s, t_e, h, h_max, ct, branch, p, work)
            n_steps += ns
            n_rejected += nr
            if not ok:
                fail = 1.0
                break
            _interp(tb, t_s, t_e, work, x)
        gb, rb = _point(z, a1, a2, tr, jb)
        lo_sw, who = _min_switch(gb, rb, ct, branch, x, p)
        t0 = ta
        events = 0
        while lo_sw < 0.0 and events < MAX_EVENTS:
            events += 1
            # the earliest crossing among the components outside their branch at tb
            te = tb
            for c in range(nc):
                ps, pn, xs, xn = ct[c, C_P0], ct[c, C_NP], ct[c, C_X0], ct[c, C_NX]
                if model_switch(ct[c, C_ENTRY], branch[c], gb, rb, x[xs:xs + xn], p[ps:ps + pn]) < 0.0:
                    tc = _crossing(z, a1, a2, w1, w2, c, ct, branch, x, p, xa, x, xi, t0, tb, 0.0)
                    te = min(te, tc)
            # the internal states at te (from t0, old branches)
            if nx > 0:             # one step from t0 to the event, in the old branches
                for k in range(nx):
                    x[k] = xa[k]
                if te > t0:
                    _rhs_all(z, a1, a2, w1, w2, t0, ct, branch, x, p, work[W_K])
                    _dp_step(z, a1, a2, w1, w2, t0, te - t0, ct, branch, x, p, work)
                    for k in range(nx):
                        x[k] = work[W_XN, k]
            ge, re, q1, v1, q2, v2 = _at(z, a1, a2, w1, w2, te)
            fe = _force(ge, re, ct, branch, x, p)
            hw = 0.5 * (te - t0)
            s_f += hw * (pf + fe)
            s_fq1 += hw * (pq1 + fe * q1)
            s_fv1 += hw * (pv1 + fe * v1)
            s_fq2 += hw * (pq2 + fe * q2)
            s_fv2 += hw * (pv2 + fe * v2)
            if branch[0] >= 1:
                t_contact += te - t0
            fmax, fmin, gmin = max(fmax, fe), min(fmin, fe), min(gmin, ge)
            # the discrete update there, then on from te in the new branches
            for c in range(nc):
                ps, pn, xs, xn = ct[c, C_P0], ct[c, C_NP], ct[c, C_X0], ct[c, C_NX]
                e = ct[c, C_ENTRY]
                for _ in range(MAX_BRANCH_CHANGES):
                    if model_switch(e, branch[c], ge, re, x[xs:xs + xn], p[ps:ps + pn]) >= 0.0:
                        break
                    b = model_next_branch(e, branch[c], ge, re, x[xs:xs + xn], p[ps:ps + pn])
                    if b == branch[c]:
                        break
                    branch[c] = b
            fe = _force(ge, re, ct, branch, x, p)
            fmax, fmin = max(fmax, fe), min(fmin, fe)
            pf, pq1, pv1, pq2, pv2 = fe, fe * q1, fe * v1, fe * q2, fe * v2
            t0 = te
            if nx > 0:             # a new segment from the event, in the new branches
                for k in range(nx):
                    xa[k] = x[k]
                _restart(z, a1, a2, w1, w2, te, ct, branch, x, p, work)
                t_s = t_e = te
                t_s, t_e, h, ok, ns, nr = _ensure(z, a1, a2, w1, w2, tb, t_s, t_e, min(h, dt), h_max, ct,
                                                  branch, p, work)
                n_steps += ns
                n_rejected += nr
                if not ok:
                    fail = 1.0
                    break
                _interp(tb, t_s, t_e, work, x)
            lo_sw, who = _min_switch(gb, rb, ct, branch, x, p)
            if te >= tb:
                break
        if fail:
            break
        fb = _force(gb, rb, ct, branch, x, p)
        q1, v1 = a1 * tr[0, jb], a1 * tr[1, jb]
        q2, v2 = a2 * tr[2, jb], a2 * tr[3, jb]
        hw = 0.5 * (tb - t0)
        s_f += hw * (pf + fb)
        s_fq1 += hw * (pq1 + fb * q1)
        s_fv1 += hw * (pv1 + fb * v1)
        s_fq2 += hw * (pq2 + fb * q2)
        s_fv2 += hw * (pv2 + fb * v2)
        if branch[0] >= 1:
            t_contact += tb - t0
        pf, pq1, pv1, pq2, pv2 = fb, fb * q1, fb * v1, fb * q2, fb * v2
        fmax, fmin, gmin = max(fmax, fb), min(fmin, fb), min(gmin, gb)
        if not math.isfinite(fb):
            fail = 1.0
            break
        if recording and i + 1 < n:
            rec[0, i + 1], rec[1, i + 1], rec[2, i + 1], rec[3, i + 1] = gb, rb, fb, branch[0]
            for k in range(nx):
                rec_x[i + 1, k] = x[k]
    out[S_F], out[S_FQ1], out[S_FV1], out[S_FQ2], out[S_FV2] = s_f, s_fq1, s_fv1, s_fq2, s_fv2
    out[S_FMAX], out[S_FMIN], out[S_GMIN], out[S_CONTACT], out[S_FAIL] = fmax, fmin, gmin, t_contact, fail
    out[S_STEPS], out[S_REJECTED] = n_steps, n_rejected


@kernel(inline=True)
def ratio_of(v, dis, inv_q, k, a):
    """A / A0 of a mode driven at resonance with virial v [J] and dissipation dis [J per
    cycle of its drive] at amplitude a [m] (module docstring)."""
    ka2 = k * a * a
    return inv_q / math.sqrt((inv_q + dis / (math.pi * ka2)) ** 2 + (2.0 * v / ka2) ** 2)


@kernel(inline=True)
def _integrals(n, d, out):
    """(V1, D1, V2, D2) from the cycle sums."""
    period = n * d[D_DT]
    return (-out[S_FQ1] / period, -out[S_FV1] / d[D_CYC1],
            -out[S_FQ2] / period, -out[S_FV2] / d[D_CYC2])


@kernel
def ratios(z, a1, a2, n, d, tr, ct, p0, p, x0, x, work, branch, rec, rec_x, out):
    """(A_1/A0_1, A_2/A0_2) the steady-state equations give for the trajectory (z, a1, a2);
    NaN where the cycle failed (non-finite state)."""
    cycle(z, a1, a2, n, d, tr, ct, p0, p, x0, x, work, branch, rec, rec_x, out)
    if out[S_FAIL] != 0.0:
        return math.nan, math.nan
    v1, d1, v2, d2 = _integrals(n, d, out)
    s1 = ratio_of(v1, d1, d[D_INVQ1], d[D_K1], a1)
    s2 = ratio_of(v2, d2, d[D_INVQ2], d[D_K2], a2) if a2 > 0.0 else 0.0
    return s1, s2


@kernel
def residual(z, s1, n, d, tr, ct, p0, p, x0, x, work, branch, rec, rec_x, out, evals, best):
    """A_1/A0_1 from the equations at (z, s1 A0_1) minus the setpoint s1, with the second
    amplitude (bimodal) solved for at this z (d[D_A2GUESS]: its start, updated). The
    evaluation with the smallest |residual| so far is kept in ``best`` (B_*)."""
    res = _residual(z, s1, n, d, tr, ct, p0, p, x0, x, work, branch, rec, rec_x, out, evals, best)
    if math.isfinite(res) and abs(res) < best[B_RES]:
        best[B_Z], best[B_RES], best[B_S2] = z, abs(res), d[D_A2GUESS]
        best[B_SIGNED] = res
        for i in range(S_SIZE):
            best[B_OUT + i] = out[i]
    return res


@kernel(inline=True)
def _residual(z, s1, n, d, tr, ct, p0, p, x0, x, work, branch, rec, rec_x, out, evals, best):
    a1 = s1 * d[D_A01]
    if d[D_A02] == 0.0:
        evals[0] += 1
        r1, _ = ratios(z, a1, 0.0, n, d, tr, ct, p0, p, x0, x, work, branch, rec, rec_x, out)
        return r1 - s1
    tol = 0.01 * d[D_TOL]
    a02 = d[D_A02]
    # secant-accelerated fixed point from the last solution (A_2/A0_2 of the equation
    # hardly depends on A_2 for a small second amplitude: two or three evaluations)
    sa = d[D_A2GUESS]
    evals[0] += 1
    r1, r2 = ratios(z, a1, sa * a02, n, d, tr, ct, p0, p, x0, x, work, branch, rec, rec_x, out)
    ha = r2 - sa
    if not math.isfinite(ha):
        return math.nan
    if abs(ha) <= tol:
        return r1 - s1
    sb = min(max(sa + ha, S2_MIN), S2_MAX)
    for _ in range(MAX_INNER_SECANT):
        evals[0] += 1
        r1, r2 = ratios(z, a1, sb * a02, n, d, tr, ct, p0, p, x0, x, work, branch, rec, rec_x, out)
        hb = r2 - sb
        if not math.isfinite(hb):
            return math.nan
        if abs(hb) <= tol:
            d[D_A2GUESS] = sb
            return r1 - s1
        s_new = sb - hb * (sb - sa) / (hb - ha) if hb != ha else sb + hb
        if not S2_MIN <= s_new <= S2_MAX:
            s_new = min(max(sb + hb, S2_MIN), S2_MAX)
        sa, ha, sb = sb, hb, s_new
    # no convergence (the equation jumps with A_2, e.g. a capillary neck forming or not):
    # bisection on [S2_MIN, S2_MAX], where h = (equation) - A_2/A0_2 is > 0 at the low end
    # and < 0 at the high one; a jump ends as the bracket closes on it
    lo, hi = S2_MIN, S2_MAX
    s_mid = 0.5 * (lo + hi)
    for _ in range(MAX_INNER):
        s_mid = 0.5 * (lo + hi)
        evals[0] += 1
        r1, r2 = ratios(z, a1, s_mid * a02, n, d, tr, ct, p0, p, x0, x, work, branch, rec, rec_x, out)
        h = r2 - s_mid
        if not math.isfinite(h):
            return math.nan
        if abs(h) <= tol or hi - lo < 1e-3 * tol:
            break
        if h > 0.0:
            lo = s_mid
        else:
            hi = s_mid
    d[D_A2GUESS] = s_mid
    return r1 - s1


@kernel
def solve_setpoints(setpoints, n, d, tr, ct, p0, p, x0, x, work, branch, rec, rec_x, out, rows, evals, best):
    """Z and the cycle results at every setpoint (rows[i, R_*]); stops at the first
    setpoint that fails (its R_STATUS), the rest left NaN; evals: an int64 scratch of 1."""
    a01 = d[D_A01]
    tol = d[D_TOL]
    z_prev = math.nan
    z_prev2 = math.nan
    s_prev = 1.0
    s_prev2 = 1.0
    for k in range(setpoints.size):
        s = setpoints[k]
        evals[0] = 0
        best[B_RES] = math.inf
        ds = (s_prev - s) if k > 0 else 0.1
        step = max(ds, 1e-3) * a01
        if k == 0:
            z_hi, z_lo = 1.05 * a01, s * a01
        else:
            slope = (z_prev - z_prev2) / (s_prev2 - s_prev) if k > 1 else a01
            z_pred = z_prev - slope * (s_prev - s)
            w = 0.1 * step
            z_hi, z_lo = max(z_pred, z_prev - 0.9 * ds * a01) + w, z_pred - w
            if z_hi > z_prev:
                z_hi = z_prev
            if z_lo >= z_hi:
                z_lo = z_hi - w
        f_hi = residual(z_hi, s, n, d, tr, ct, p0, p, x0, x, work, branch, rec, rec_x, out, evals, best)
        status = OK
        f_lo = math.nan
        m = 1.0
        while f_hi < 0.0 and abs(f_hi) > tol:      # below the solution: move up
            z_lo, f_lo = z_hi, f_hi
            z_hi += m * step
            m *= 2.0
            if z_hi > 100.0 * a01 + 100e-9:
                status = NO_UPPER
                break
            f_hi = residual(z_hi, s, n, d, tr, ct, p0, p, x0, x, work, branch, rec, rec_x, out, evals, best)
        if not math.isfinite(f_hi):
            status = NOT_FINITE
        z_sol, f_sol = z_hi, f_hi
        if status == OK and abs(f_hi) > tol:
            if not math.isfinite(f_lo):
                f_lo = residual(z_lo, s, n, d, tr, ct, p0, p, x0, x, work, branch, rec, rec_x, out, evals, best)
            m = 1.0
            it = 0
            while status == OK and f_lo > 0.0 and abs(f_lo) > tol:   # above it: move down
                z_hi, f_hi = z_lo, f_lo
                z_lo -= m * step
                m *= 2.0
                it += 1
                if it > MAX_SEARCH or z_lo < -1e4 * a01:
                    status = NO_LOWER
                    break
                f_lo = residual(z_lo, s, n, d, tr, ct, p0, p, x0, x, work, branch, rec, rec_x, out, evals, best)
            if not math.isfinite(f_lo):
                status = NOT_FINITE
            if status == OK:
                if abs(f_lo) <= tol:
                    z_sol, f_sol = z_lo, f_lo
                else:
                    z_sol, f_sol, status = _brent(z_lo, f_lo, z_hi, f_hi, s, n, d, tr, ct, p0, p, x0, x,
                                                  work, branch, rec, rec_x, out, evals, best)
        row = rows[k]
        row[R_STATUS] = status
        row[R_EVALS] = evals[0]
        if status != OK and status != FOLD:
            return
        # the solution: the evaluation nearest the setpoint (the root finder's last best)
        z_sol = best[B_Z]
        d[D_A2GUESS] = best[B_S2]
        for i in range(S_SIZE):
            out[i] = best[B_OUT + i]
        v1, d1, v2, d2 = _integrals(n, d, out)
        row[R_Z], row[R_S1], row[R_S2] = z_sol, s, d[D_A2GUESS] if d[D_A02] > 0.0 else 0.0
        row[R_V1], row[R_D1], row[R_V2], row[R_D2] = v1, d1, v2, d2
        row[R_FMEAN], row[R_FMAX], row[R_FMIN] = out[S_F] / (n * d[D_DT]), out[S_FMAX], out[S_FMIN]
        row[R_GMIN], row[R_CONTACT], row[R_RES] = out[S_GMIN], out[S_CONTACT], best[B_SIGNED]
        z_prev2, s_prev2 = z_prev, s_prev
        z_prev, s_prev = z_sol, s


@kernel
def _brent(a, fa, b, fb, s, n, d, tr, ct, p0, p, x0, x, work, branch, rec, rec_x, out, evals, best):
    """Brent's root finder on [a, b] (residual of opposite signs at the ends), stopping
    when |residual| <= the tolerance; (z, residual, status)."""
    tol_f = d[D_TOL]
    tol_x = 1e-9 * d[D_A01]
    c, fc = a, fa
    e = dd = b - a
    for _ in range(MAX_BRENT):
        if (fb > 0.0) == (fc > 0.0):
            c, fc = a, fa
            e = dd = b - a
        if abs(fc) < abs(fb):
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol1 = 4e-16 * abs(b) + 0.5 * tol_x
        xm = 0.5 * (c - b)
        if abs(fb) <= tol_f:
            return b, fb, OK
        if abs(xm) <= tol1:
            # the bracket closed on a jump of the residual (a fold: no steady state on
            # this branch between the ends): report the end nearest zero
            return b, fb, FOLD
        if abs(e) >= tol1 and abs(fa) > abs(fb):
            r3 = fb / fa
            if a == c:
                pp = 2.0 * xm * r3
                qq = 1.0 - r3
            else:
                qq = fa / fc
                r = fb / fc
                pp = r3 * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0))
                qq = (qq - 1.0) * (r - 1.0) * (r3 - 1.0)
            if pp > 0.0:
                qq = -qq
            pp = abs(pp)
            if 2.0 * pp < min(3.0 * xm * qq - abs(tol1 * qq), abs(e * qq)):
                e = dd
                dd = pp / qq
            else:
                dd = xm
                e = dd
        else:
            dd = xm
            e = dd
        a, fa = b, fb
        b += dd if abs(dd) > tol1 else math.copysign(tol1, xm)
        fb = residual(b, s, n, d, tr, ct, p0, p, x0, x, work, branch, rec, rec_x, out, evals, best)
        if not math.isfinite(fb):
            return b, fb, NOT_FINITE
    return b, fb, NO_CONVERGENCE
