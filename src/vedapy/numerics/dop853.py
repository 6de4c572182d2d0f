"""Dormand-Prince 8(5,3) Runge-Kutta step, error norm and 7th-order dense output.

Physics-free numba kernels. The tableau is Hairer's DOP853 (Hairer, Norsett & Wanner,
"Solving Ordinary Differential Equations I", 2nd ed., sec. II.10), taken from
scipy's coefficient table so that it is written down only once.

The right-hand side is any jitted ``rhs(t, y, sys, dydt)`` where ``sys`` is an opaque
tuple of arrays passed through unchanged. Functions that take a function argument are
``inline="always"`` and not cached themselves: numba cannot cache a specialisation on a
function argument across processes, so they are meant to be inlined into a cached
caller that names the system's functions as globals (engine.loop).
"""
from __future__ import annotations

import numpy as np
from scipy.integrate._ivp import dop853_coefficients as _c
from .jit import kernel, generic

N_STAGES = 12
N_STAGES_EXTENDED = 16
A = np.ascontiguousarray(_c.A, dtype=np.float64)
B = np.ascontiguousarray(_c.B, dtype=np.float64)
C = np.ascontiguousarray(_c.C, dtype=np.float64)
E3 = np.ascontiguousarray(_c.E3, dtype=np.float64)
E5 = np.ascontiguousarray(_c.E5, dtype=np.float64)
D = np.ascontiguousarray(_c.D, dtype=np.float64)
ORDER = 8
ERROR_ORDER = 7  # exponent used for the step-size controller (error estimator order + 1 = 8)

__all__ = ["rk_step", "error_norm", "dense_coefficients", "dense_fill", "dense_eval", "dense_eval_prefix",
           "N_STAGES", "N_STAGES_EXTENDED", "ORDER"]


@kernel(inline=True)
def stage_state(K, y, h, s, n_dyn, tmp):
    """State of stage s: y + h sum_j A[s, j] K[j], first n_dyn components."""
    for i in range(n_dyn):
        acc = 0.0
        for j in range(s):
            acc += A[s, j] * K[j, i]
        tmp[i] = y[i] + h * acc


@generic
def rk_step(rhs, t, y, f0, h, sys, K, y_new, f_new, tmp, n_dyn):
    """One DOP853 step of size h from (t, y) with f0 = rhs(t, y).

    Fills K[0:13] with the stages (K[12] = f_new, FSAL), y_new and f_new. Only the
    first n_dyn components feed back into the right-hand side; the others are
    quadratures (write-only), so the stage states are formed for the first n_dyn only.
    """
    n = y.shape[0]
    for i in range(n):
        K[0, i] = f0[i]
    for s in range(1, N_STAGES):
        stage_state(K, y, h, s, n_dyn, tmp)
        rhs(t + C[s] * h, tmp, sys, K[s])
    for i in range(n):
        acc = 0.0
        for j in range(N_STAGES):
            acc += B[j] * K[j, i]
        y_new[i] = y[i] + h * acc
    rhs(t + h, y_new, sys, f_new)
    for i in range(n):
        K[N_STAGES, i] = f_new[i]


@kernel
def error_norm(K, h, y, y_new, n_ctrl, rtol, atol):
    """Hairer's combined 5th/3rd-order error norm over the first n_ctrl components.

    Components beyond n_ctrl (quadrature states) are integrated but not controlled.
    """
    err5 = 0.0
    err3 = 0.0
    for i in range(n_ctrl):
        sc = atol + rtol * max(abs(y[i]), abs(y_new[i]))
        e5 = 0.0
        e3 = 0.0
        for j in range(N_STAGES + 1):
            e5 += E5[j] * K[j, i]
            e3 += E3[j] * K[j, i]
        e5 /= sc
        e3 /= sc
        err5 += e5 * e5
        err3 += e3 * e3
    if err5 == 0.0 and err3 == 0.0:
        return 0.0
    denom = err5 + 0.01 * err3
    return abs(h) * err5 / np.sqrt(denom * n_ctrl)


@generic
def dense_coefficients(rhs, t, y, y_new, f_new, h, sys, K, F, tmp, n_dyn, n_fill):
    """Coefficients F[0:7] of the 7th-order continuous extension of the last step, for
    the first n_fill components (dense_fill adds the others when they are needed).

    Costs three extra right-hand-side evaluations (stages 14-16); stage states for the
    first n_dyn components only (see rk_step).
    """
    for s in range(N_STAGES + 1, N_STAGES_EXTENDED):
        stage_state(K, y, h, s, n_dyn, tmp)
        rhs(t + C[s] * h, tmp, sys, K[s])
    dense_fill(K, F, y, y_new, f_new, h, 0, n_fill)


@kernel
def dense_fill(K, F, y, y_new, f_new, h, start, stop):
    """Dense-output coefficients of components start..stop-1 from the stages in K."""
    for i in range(start, stop):
        dy = y_new[i] - y[i]
        F[0, i] = dy
        F[1, i] = h * K[0, i] - dy
        F[2, i] = 2.0 * dy - h * (f_new[i] + K[0, i])
        for r in range(4):
            acc = 0.0
            for j in range(N_STAGES_EXTENDED):
                acc += D[r, j] * K[j, i]
            F[3 + r, i] = h * acc


@kernel
def dense_eval_prefix(F, y, theta, m, out):
    """Interpolated state at fraction theta of the step, first m components only."""
    x1 = 1.0 - theta
    for i in range(m):
        v = F[6, i]
        v = v * theta + F[5, i]
        v = v * x1 + F[4, i]
        v = v * theta + F[3, i]
        v = v * x1 + F[2, i]
        v = v * theta + F[1, i]
        v = v * x1 + F[0, i]
        out[i] = y[i] + v * theta


@kernel
def dense_eval(F, y, theta, out):
    """Interpolated full state at fraction theta in [0, 1] of the step."""
    dense_eval_prefix(F, y, theta, y.shape[0], out)
