"""Radau IIA of order 5 (3 stages): the stiff (implicit) method of the integrate loop.

Physics-free. One step ``radau_step`` fills the same outputs as a DOP853 step (y_new,
f_new, an error norm) and its dense output in DOP853's coefficient layout (F[0:7],
numerics.dop853), so the loop's event location, monitors and time histories work on
it unchanged. Method and constants: Hairer & Wanner, "Solving ODEs II", sec. IV.8
(RADAU5): simplified Newton iterations on the transformed stage system (one real and
one complex linear system per iteration, here the complex one as a real 2n system),
the embedded error estimate filtered through (gamma/h - J)^-1, and the collocation
polynomial as the continuous extension. The constants are the ones scipy's Radau uses.

Only the first ``n_d`` components (the dynamic states the right-hand side reads) take
part in the Newton iteration and the error control; the remaining components are
quadratures (write-only) and are integrated with the same collocation weights from
the converged stage derivatives. The Jacobian of the dynamic part is formed by forward
differences (n_d evaluations), kept while Newton converges well, and formed anew after
a failed iteration or when the caller invalidates it (``stiff_invalidate``, after a
branch change at an event). The LU factors are rebuilt whenever h changes.

Memory: ``stiff_work(n, n_d)`` allocates the flat work array the step uses.
"""
from __future__ import annotations

import math

import numpy as np

from .jit import generic, kernel
from .linalg import lu_factor, lu_solve

__all__ = ["radau_step", "stiff_work", "stiff_invalidate", "RADAU_ERROR_EXPONENT"]

S6 = math.sqrt(6.0)
C1, C2 = (4.0 - S6) / 10.0, (4.0 + S6) / 10.0
E0, E1, E2 = (-13.0 - 7.0 * S6) / 3.0, (-13.0 + 7.0 * S6) / 3.0, -1.0 / 3.0
MU_REAL = 3.0 + 3.0 ** (2.0 / 3.0) - 3.0 ** (1.0 / 3.0)
MU_RE = 3.0 + 0.5 * (3.0 ** (1.0 / 3.0) - 3.0 ** (2.0 / 3.0))
MU_IM = -0.5 * (3.0 ** (5.0 / 6.0) + 3.0 ** (7.0 / 6.0))
T = np.array([[0.09443876248897524, -0.14125529502095421, 0.03002919410514742],
              [0.25021312296533332, 0.20412935229379994, -0.38294211275726192],
              [1.0, 1.0, 0.0]])
TI = np.array([[4.17871859155190428, 0.32768282076106237, 0.52337644549944951],
               [-4.17871859155190428, -0.32768282076106237, 0.47662355450055044],
               [0.50287263494578682, -2.57192694985560522, 0.59603920482822492]])
# Radau IIA coefficient matrix (for the quadrature components) and the interpolation
# matrix of the collocation polynomial: Z_i = h sum_j A_ij f_j; y(t + th h) - y =
# sum_k Q_k th^(k+1) with Q = Z^T P
A = np.array([[(88.0 - 7.0 * S6) / 360.0, (296.0 - 169.0 * S6) / 1800.0, (-2.0 + 3.0 * S6) / 225.0],
              [(296.0 + 169.0 * S6) / 1800.0, (88.0 + 7.0 * S6) / 360.0, (-2.0 - 3.0 * S6) / 225.0],
              [(16.0 - S6) / 36.0, (16.0 + S6) / 36.0, 1.0 / 9.0]])
P = np.array([[13.0 / 3.0 + 7.0 * S6 / 3.0, -23.0 / 3.0 - 22.0 * S6 / 3.0, 10.0 / 3.0 + 5.0 * S6],
              [13.0 / 3.0 - 7.0 * S6 / 3.0, -23.0 / 3.0 + 22.0 * S6 / 3.0, 10.0 / 3.0 - 5.0 * S6],
              [1.0 / 3.0, -8.0 / 3.0, 10.0 / 3.0]])
NEWTON_MAXITER = 6
EPS = 2.220446049250313e-16
RADAU_ERROR_EXPONENT = -0.25     # step-size controller: err^(-1/(error order + 1))
NEWTON_FAILED = 10.5             # error norm reported for a failed Newton iteration (h/2)

# header of the work array
SW_JAC_VALID, SW_LU_H, SW_HEADER = 0, 1, 8


def stiff_work(n: int, n_d: int) -> np.ndarray:
    """Work array of radau_step for n states of which the first n_d are dynamic."""
    return np.zeros(_offsets(n, n_d)[-1] + n_d)     # the last block (error vector) is n_d


@kernel
def stiff_invalidate(sw):
    """The Jacobian no longer holds (the right-hand side changed, e.g. a branch)."""
    sw[SW_JAC_VALID] = 0.0


@kernel(inline=True)
def _offsets(n, n_d):
    """Offsets of the work array's blocks: Jacobian, real LU and pivots, complex LU (as a
    real 2n system) and pivots, Z, W, stage derivatives, stage state, a derivative,
    and three vectors (real, complex, error)."""
    o_jac = SW_HEADER
    o_lur = o_jac + n_d * n_d
    o_pivr = o_lur + n_d * n_d
    o_luc = o_pivr + n_d
    o_pivc = o_luc + 4 * n_d * n_d
    o_z = o_pivc + 2 * n_d
    o_w = o_z + 3 * n
    o_fs = o_w + 3 * n_d
    o_ys = o_fs + 3 * n
    o_fp = o_ys + n
    o_vr = o_fp + n
    o_vc = o_vr + n_d
    o_ve = o_vc + 2 * n_d
    return o_jac, o_lur, o_pivr, o_luc, o_pivc, o_z, o_w, o_fs, o_ys, o_fp, o_vr, o_vc, o_ve


@generic
def radau_step(rhs, t, y, f0, h, sys, n_d, rtol, atol, sw, y_new, f_new, F):
    """One Radau IIA step of size h from (t, y), f0 = rhs(t, y); atol[i] is the absolute
    tolerance of component i.

    Fills y_new, f_new = rhs(t + h, y_new) and the dense coefficients F[0:7] of every
    component. Returns (error norm, right-hand-side evaluations); a failed Newton
    iteration returns NEWTON_FAILED (the loop halves the step) with y_new = y.
    """
    n = y.shape[0]
    (o_jac, o_lur, o_pivr, o_luc, o_pivc, o_z, o_w, o_fs, o_ys, o_fp, o_vr, o_vc,
     o_ve) = _offsets(n, n_d)
    evals = 0
    ys = sw[o_ys:o_ys + n]
    fp = sw[o_fp:o_fp + n]
    # ---- Jacobian of the dynamic part (forward differences) --------------------------
    if sw[SW_JAC_VALID] == 0.0:
        for i in range(n):
            ys[i] = y[i]
        for j in range(n_d):
            # increment on the state's own scale (atol/rtol: a model's SI states are tiny)
            d = 1.4901161193847656e-08 * max(abs(y[j]), atol[j] / rtol)
            ys[j] = y[j] + d
            rhs(t, ys, sys, fp)
            evals += 1
            for i in range(n_d):
                sw[o_jac + i * n_d + j] = (fp[i] - f0[i]) / d
            ys[j] = y[j]
        sw[SW_JAC_VALID] = 1.0
        sw[SW_LU_H] = 0.0
    # ---- LU factors of (mu/h - J), real and complex (as a real 2n system) -------------
    if sw[SW_LU_H] != h:
        ar = MU_REAL / h
        cr = MU_RE / h
        ci = MU_IM / h
        m2 = 2 * n_d
        for i in range(n_d):
            for j in range(n_d):
                jij = sw[o_jac + i * n_d + j]
                sw[o_lur + i * n_d + j] = -jij
                sw[o_luc + i * m2 + j] = -jij                     # [[a - J, -b],
                sw[o_luc + (i + n_d) * m2 + j + n_d] = -jij       #  [b, a - J]]
                sw[o_luc + i * m2 + j + n_d] = 0.0
                sw[o_luc + (i + n_d) * m2 + j] = 0.0
            sw[o_lur + i * n_d + i] += ar
            sw[o_luc + i * m2 + i] += cr
            sw[o_luc + (i + n_d) * m2 + i + n_d] += cr
            sw[o_luc + i * m2 + i + n_d] = -ci
            sw[o_luc + (i + n_d) * m2 + i] = ci
        ok = lu_factor(sw, o_lur, n_d, sw, o_pivr)
        ok = lu_factor(sw, o_luc, m2, sw, o_pivc) and ok
        if not ok:
            return _failed(sw, y, f0, y_new, f_new), evals
        sw[SW_LU_H] = h
    # ---- simplified Newton on the transformed stage system ----------------------------
    tol = max(10.0 * EPS / rtol, min(0.03, math.sqrt(rtol)))
    for r in range(3):
        for i in range(n):
            sw[o_z + r * n + i] = 0.0
        for i in range(n_d):
            sw[o_w + r * n_d + i] = 0.0
    converged = False
    norm_old = -1.0
    rate = 1.0
    for k in range(NEWTON_MAXITER):
        for r in range(3):
            cr_ = C1 if r == 0 else (C2 if r == 1 else 1.0)
            for i in range(n):
                ys[i] = y[i] + sw[o_z + r * n + i]
            rhs(t + cr_ * h, ys, sys, sw[o_fs + r * n:o_fs + (r + 1) * n])
            evals += 1
        finite = True
        for r in range(3):
            for i in range(n_d):
                if not np.isfinite(sw[o_fs + r * n + i]):
                    finite = False
        if not finite:
            break
        for i in range(n_d):
            f1 = sw[o_fs + i]
            f2 = sw[o_fs + n + i]
            f3 = sw[o_fs + 2 * n + i]
            w0 = sw[o_w + i]
            w1 = sw[o_w + n_d + i]
            w2 = sw[o_w + 2 * n_d + i]
            sw[o_vr + i] = TI[0, 0] * f1 + TI[0, 1] * f2 + TI[0, 2] * f3 - MU_REAL / h * w0
            sw[o_vc + i] = (TI[1, 0] * f1 + TI[1, 1] * f2 + TI[1, 2] * f3
                            - (MU_RE * w1 - MU_IM * w2) / h)
            sw[o_vc + n_d + i] = (TI[2, 0] * f1 + TI[2, 1] * f2 + TI[2, 2] * f3
                                  - (MU_IM * w1 + MU_RE * w2) / h)
        lu_solve(sw, o_lur, n_d, sw, o_pivr, sw, o_vr)
        lu_solve(sw, o_luc, 2 * n_d, sw, o_pivc, sw, o_vc)
        acc = 0.0
        for i in range(n_d):
            sc = atol[i] + rtol * abs(y[i])
            acc += ((sw[o_vr + i] / sc) ** 2 + (sw[o_vc + i] / sc) ** 2
                    + (sw[o_vc + n_d + i] / sc) ** 2)
        dw_norm = math.sqrt(acc / (3 * n_d))
        if norm_old > 0.0:
            rate = dw_norm / norm_old
            if rate >= 1.0 or rate ** (NEWTON_MAXITER - k) / (1.0 - rate) * dw_norm > tol:
                break
        for i in range(n_d):
            sw[o_w + i] += sw[o_vr + i]
            sw[o_w + n_d + i] += sw[o_vc + i]
            sw[o_w + 2 * n_d + i] += sw[o_vc + n_d + i]
        for r in range(3):
            for i in range(n_d):
                sw[o_z + r * n + i] = (T[r, 0] * sw[o_w + i] + T[r, 1] * sw[o_w + n_d + i]
                                       + T[r, 2] * sw[o_w + 2 * n_d + i])
        if dw_norm == 0.0 or (norm_old > 0.0 and rate / (1.0 - rate) * dw_norm < tol):
            converged = True
            break
        norm_old = dw_norm
    if not converged:
        return _failed(sw, y, f0, y_new, f_new), evals
    # ---- quadratures from the converged stages; the new point ---------------------------
    for r in range(3):
        for i in range(n_d, n):
            sw[o_z + r * n + i] = h * (A[r, 0] * sw[o_fs + i] + A[r, 1] * sw[o_fs + n + i]
                                       + A[r, 2] * sw[o_fs + 2 * n + i])
    for i in range(n):
        y_new[i] = y[i] + sw[o_z + 2 * n + i]
    rhs(t + h, y_new, sys, f_new)
    evals += 1
    # ---- error estimate (Hairer's, filtered through the real factor) --------------------
    for i in range(n_d):
        ze = (E0 * sw[o_z + i] + E1 * sw[o_z + n + i] + E2 * sw[o_z + 2 * n + i]) / h
        sw[o_ve + i] = ze
        sw[o_vr + i] = f0[i] + ze
    lu_solve(sw, o_lur, n_d, sw, o_pivr, sw, o_vr)
    err = _scaled_norm(sw, o_vr, y, y_new, n_d, rtol, atol)
    if err > 1.0:
        # one more filtering pass (Hairer: for the first and rejected steps)
        for i in range(n):
            ys[i] = y[i] + (sw[o_vr + i] if i < n_d else 0.0)
        rhs(t, ys, sys, fp)
        evals += 1
        for i in range(n_d):
            sw[o_vr + i] = fp[i] + sw[o_ve + i]
        lu_solve(sw, o_lur, n_d, sw, o_pivr, sw, o_vr)
        err = _scaled_norm(sw, o_vr, y, y_new, n_d, rtol, atol)
    # ---- dense output: the collocation cubic in DOP853's nested form ------------------
    for i in range(n):
        z1 = sw[o_z + i]
        z2 = sw[o_z + n + i]
        z3 = sw[o_z + 2 * n + i]
        q0 = P[0, 0] * z1 + P[1, 0] * z2 + P[2, 0] * z3
        q1 = P[0, 1] * z1 + P[1, 1] * z2 + P[2, 1] * z3
        q2 = P[0, 2] * z1 + P[1, 2] * z2 + P[2, 2] * z3
        # y(th) - y = q0 th + q1 th^2 + q2 th^3 = th (F0 + (1-th) (F1 + th F2))
        F[0, i] = q0 + q1 + q2
        F[1, i] = -q1 - q2
        F[2, i] = -q2
        for r in range(3, 7):
            F[r, i] = 0.0
    return err, evals


@kernel
def _failed(sw, y, f0, y_new, f_new):
    """A step that cannot be taken: a fresh Jacobian next time, the state unchanged."""
    sw[SW_JAC_VALID] = 0.0
    for i in range(y.shape[0]):
        y_new[i] = y[i]
        f_new[i] = f0[i]
    return NEWTON_FAILED


@kernel
def _scaled_norm(v, off, y, y_new, n_d, rtol, atol):
    acc = 0.0
    for i in range(n_d):
        sc = atol[i] + rtol * max(abs(y[i]), abs(y_new[i]))
        acc += (v[off + i] / sc) ** 2
    return math.sqrt(acc / n_d)
