"""The Z solve of the steady-state method (manual III E): at each setpoint A_1/A0_1 the
residual (A_1/A0_1 of the steady-state equation at Z) - setpoint is bracketed from the
previous solution and solved by Brent's method (Brent, Algorithms for Minimization Without
Derivatives, 1973, ch. 4); with a second drive the second amplitude is solved for at
every Z (secant-accelerated fixed point, bisection where its equation jumps)."""
from __future__ import annotations

import math

from ...numerics.jit import kernel
from .kernel import ratios, _integrals
from .layout import *  # noqa: F401,F403  (the array layouts)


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
    z1 = z2 = z3 = math.nan       # the last three solutions, at setpoints s1, s2, s3
    s1 = s2 = s3 = 1.0
    for k in range(setpoints.size):
        s = setpoints[k]
        evals[0] = 0
        best[B_RES] = math.inf
        ds = (s1 - s) if k > 0 else 0.1
        step = max(ds, 1e-3) * a01
        f_lo = math.nan
        if k == 0:
            z_hi, z_lo = 1.05 * a01, s * a01
            f_hi = residual(z_hi, s, n, d, tr, ct, p0, p, x0, x, work, branch, rec, rec_x, out, evals, best)
        else:
            # the curve Z(s) extrapolated from the last solutions (quadratic from the third
            # on; first Z falls as A: dZ/ds = A0); within tolerance there, one cycle
            if k == 1:
                z_pred = z1 - a01 * (s1 - s)
            elif k == 2:
                z_pred = z1 + (z1 - z2) / (s1 - s2) * (s - s1)
            else:
                z_pred = (z1 * (s - s2) * (s - s3) / ((s1 - s2) * (s1 - s3))
                          + z2 * (s - s1) * (s - s3) / ((s2 - s1) * (s2 - s3))
                          + z3 * (s - s1) * (s - s2) / ((s3 - s1) * (s3 - s2)))
            z_pred = min(z_pred, z1)
            w = 0.1 * step
            f0 = residual(z_pred, s, n, d, tr, ct, p0, p, x0, x, work, branch, rec, rec_x, out, evals, best)
            if not f0 < 0.0 or abs(f0) <= tol:       # above the solution (or on it, or NaN)
                z_hi, f_hi, z_lo = z_pred, f0, z_pred - w
            else:                                    # below it: the bracket's upper end
                z_lo, f_lo, z_hi = z_pred, f0, z_pred + w
                f_hi = residual(z_hi, s, n, d, tr, ct, p0, p, x0, x, work, branch, rec, rec_x, out, evals,
                                best)
        status = OK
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
        z3, s3, z2, s2 = z2, s2, z1, s1
        z1, s1 = z_sol, s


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
