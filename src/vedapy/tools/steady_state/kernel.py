"""The compiled core of the steady-state method (manual III E): the tip-sample force along
a prescribed single-harmonic trajectory, its cycle integrals, and the Z that balances them
at each amplitude setpoint.

Trajectory (drive at the natural frequency of each driven mode; Z the rest separation of
the tip from the undeformed surface):

    q_1 = A_1 cos(w_1 t),  q_2 = A_2 cos(w_2 t),  d = Z + q_1 + q_2,  d' = q_1' + q_2'

sampled at ``n`` points over the common period of the drives (the winding number q of
cycles of drive 1, p of drive 2; one cycle with one drive), starting at the top of the
motion. Along it the force components are evaluated at every sample with their branch
(discrete state) updated there from the switching functions (interactions/base.py), and
the internal states of the models that have them (Attard's surface, relaxing samples) are
advanced between samples by the classical 4th-order Runge-Kutta step, the gap taken from
the trajectory at the step's own times (the prescribed motion makes them an ODE in time
alone). The samples start from the model's initial state at the top (the surface at rest:
the method assumes it relaxes between taps, as VEDA does).

Cycle integrals (periodic trapezoid rule = mean over the samples), per mode i:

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
D_A01, D_A02, D_INVQ1, D_INVQ2, D_K1, D_K2, D_DT, D_CYC1, D_CYC2, D_TOL, D_A2GUESS = range(11)
D_SIZE = 11
# component table (int array ct, one row per force component)
C_ENTRY, C_AUX, C_P0, C_NP, C_X0, C_NX = range(6)
# cycle sums (array out)
S_F, S_FQ1, S_FV1, S_FQ2, S_FV2, S_FMAX, S_FMIN, S_GMIN, S_CONTACT, S_FAIL = range(10)
S_SIZE = 10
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
MAX_BRANCH_CHANGES = 5


def trajectory_table(w1: float, w2: float, dt: float, n: int) -> np.ndarray:
    """cos(w_1 t), -w_1 sin(w_1 t), cos(w_2 t), -w_2 sin(w_2 t) at t = j dt / 2,
    j = 0 .. 2n - 1 (the samples and the midpoints of the RK4 steps)."""
    t = np.arange(2 * n) * (0.5 * dt)
    return np.ascontiguousarray(np.vstack([np.cos(w1 * t), -w1 * np.sin(w1 * t),
                                           np.cos(w2 * t), -w2 * np.sin(w2 * t)]))


@kernel(inline=True)
def _point(z, a1, a2, tr, j):
    """(gap, rate) at half-sample j of the trajectory."""
    return (z + a1 * tr[0, j] + a2 * tr[2, j], a1 * tr[1, j] + a2 * tr[3, j])


@kernel(inline=True)
def _rk4(z, a1, a2, tr, j, dt, entry, branch, x, p, k1, k2, k3, k4, tmp):
    """One classical RK4 step of internal states x from half-sample j to j + 2."""
    m = x.size
    jm = j + 1
    je = (j + 2) % tr.shape[1]
    g, r = _point(z, a1, a2, tr, j)
    model_aux_rhs(entry, branch, g, r, x, p, k1)
    for i in range(m):
        tmp[i] = x[i] + 0.5 * dt * k1[i]
    g, r = _point(z, a1, a2, tr, jm)
    model_aux_rhs(entry, branch, g, r, tmp, p, k2)
    for i in range(m):
        tmp[i] = x[i] + 0.5 * dt * k2[i]
    model_aux_rhs(entry, branch, g, r, tmp, p, k3)
    for i in range(m):
        tmp[i] = x[i] + dt * k3[i]
    g, r = _point(z, a1, a2, tr, je)
    model_aux_rhs(entry, branch, g, r, tmp, p, k4)
    ok = True
    for i in range(m):
        x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        if not math.isfinite(x[i]):
            ok = False
    return ok


@kernel
def cycle(z, a1, a2, n, d, tr, ct, p0, p, x0, x, work, branch, rec, rec_x, out):
    """Sample the force along the trajectory at rest separation z [m] with amplitudes a1,
    a2 [m] over n samples; the sums into ``out`` (S_*). ``rec`` (4, n) receives gap, rate,
    force and the contact model's branch when it has n columns, ``rec_x`` (n, n_aux) the
    internal states (else both are empty)."""
    dt = d[D_DT]
    nc = ct.shape[0]
    for i in range(p0.size):
        p[i] = p0[i]
    for i in range(x0.size):
        x[i] = x0[i]
    g, r = _point(z, a1, a2, tr, 0)
    for c in range(nc):
        ps, pn, xs, xn = ct[c, C_P0], ct[c, C_NP], ct[c, C_X0], ct[c, C_NX]
        branch[c] = model_initial_branch(ct[c, C_ENTRY], g, r, x[xs:xs + xn], p[ps:ps + pn])
    recording = rec.shape[1] == n
    s_f = s_fq1 = s_fv1 = s_fq2 = s_fv2 = 0.0
    fmax, fmin, gmin = -math.inf, math.inf, math.inf
    contact = 0
    fail = 0.0
    for i in range(n):
        j = 2 * i
        g, r = _point(z, a1, a2, tr, j)
        f = 0.0
        for c in range(nc):
            e, ps, pn, xs, xn = ct[c, C_ENTRY], ct[c, C_P0], ct[c, C_NP], ct[c, C_X0], ct[c, C_NX]
            xa = x[xs:xs + xn]
            pa = p[ps:ps + pn]
            for _ in range(MAX_BRANCH_CHANGES):
                if model_switch(e, branch[c], g, r, xa, pa) >= 0.0:
                    break
                b = model_next_branch(e, branch[c], g, r, xa, pa)
                if b == branch[c]:
                    break
                branch[c] = b
            f += model_force(e, branch[c], g, r, xa, pa)
        if branch[0] >= 1:
            contact += 1
        q1, v1 = a1 * tr[0, j], a1 * tr[1, j]
        q2, v2 = a2 * tr[2, j], a2 * tr[3, j]
        s_f += f
        s_fq1 += f * q1
        s_fv1 += f * v1
        s_fq2 += f * q2
        s_fv2 += f * v2
        fmax = max(fmax, f)
        fmin = min(fmin, f)
        gmin = min(gmin, g)
        if recording:
            rec[0, i], rec[1, i], rec[2, i], rec[3, i] = g, r, f, branch[0]
            for k in range(x.size):
                rec_x[i, k] = x[k]
        if not math.isfinite(f):
            fail = 1.0
            break
        for c in range(nc):
            xn = ct[c, C_NX]
            if xn == 0:
                continue
            xs, ps, pn = ct[c, C_X0], ct[c, C_P0], ct[c, C_NP]
            if not _rk4(z, a1, a2, tr, j, dt, ct[c, C_AUX], branch[c], x[xs:xs + xn], p[ps:ps + pn],
                        work[0, xs:xs + xn], work[1, xs:xs + xn], work[2, xs:xs + xn],
                        work[3, xs:xs + xn], work[4, xs:xs + xn]):
                fail = 1.0
        if fail:
            break
    out[S_F], out[S_FQ1], out[S_FV1], out[S_FQ2], out[S_FV2] = s_f, s_fq1, s_fv1, s_fq2, s_fv2
    out[S_FMAX], out[S_FMIN], out[S_GMIN], out[S_CONTACT], out[S_FAIL] = fmax, fmin, gmin, contact, fail


@kernel(inline=True)
def ratio_of(v, dis, inv_q, k, a):
    """A / A0 of a mode driven at resonance with virial v [J] and dissipation dis [J per
    cycle of its drive] at amplitude a [m] (module docstring)."""
    ka2 = k * a * a
    return inv_q / math.sqrt((inv_q + dis / (math.pi * ka2)) ** 2 + (2.0 * v / ka2) ** 2)


@kernel(inline=True)
def _integrals(n, d, out):
    """(V1, D1, V2, D2) from the cycle sums."""
    dt = d[D_DT]
    return (-out[S_FQ1] / n, -out[S_FV1] * dt / d[D_CYC1],
            -out[S_FQ2] / n, -out[S_FV2] * dt / d[D_CYC2])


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
    sa = d[D_A2GUESS]
    evals[0] += 1
    r1, r2 = ratios(z, a1, sa * d[D_A02], n, d, tr, ct, p0, p, x0, x, work, branch, rec, rec_x, out)
    ha = r2 - sa
    if not math.isfinite(ha):
        return math.nan
    sb = min(max(sa + ha, 1e-6), 2.0)
    for _ in range(MAX_INNER):
        if abs(ha) <= tol:
            d[D_A2GUESS] = sa
            return r1 - s1
        evals[0] += 1
        r1, r2 = ratios(z, a1, sb * d[D_A02], n, d, tr, ct, p0, p, x0, x, work, branch, rec, rec_x, out)
        hb = r2 - sb
        if not math.isfinite(hb):
            return math.nan
        s_new = sb - hb * (sb - sa) / (hb - ha) if hb != ha else sb + hb
        if not 0.0 < s_new <= 2.0:
            s_new = min(max(sb + hb, 1e-6), 2.0)
        sa, ha, sb = sb, hb, s_new
    d[D_A2GUESS] = sa
    return math.nan         # the second amplitude did not settle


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
        row[R_FMEAN], row[R_FMAX], row[R_FMIN] = out[S_F] / n, out[S_FMAX], out[S_FMIN]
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
