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

from ...interactions.calls import (model_aux_rhs, model_force, model_initial_branch,
                                   model_next_branch, model_switch)
from ...numerics.jit import kernel
from .layout import *  # noqa: F401,F403  (the array layouts)
from .states import _dp_step, _ensure, _interp, _restart, _rhs_all
from .trajectory import _at, _point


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
    Dormand-Prince segments, interpolated at the samples, restarted at every event.
    ``rec`` (4, n) receives gap, rate, force and the contact model's branch at the samples
    when it has n columns, ``rec_x`` (n, n_aux) the internal states (else both are empty);
    out[S_STEPS], out[S_REJECTED] count the internal states' steps."""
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
        lo_sw, _ = _min_switch(gb, rb, ct, branch, x, p)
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
            lo_sw, _ = _min_switch(gb, rb, ct, branch, x, p)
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
