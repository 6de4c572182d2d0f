"""Dormand-Prince 8(5,3) Runge-Kutta step, error norm and 7th-order dense output.

Physics-free numba kernels. The tableau is Hairer's DOP853 (Hairer, Norsett & Wanner,
"Solving Ordinary Differential Equations I", 2nd ed., sec. II.10), taken from
scipy's coefficient table so that it is written down only once.

The right-hand side is any jitted ``rhs(t, y, sys, dydt)`` where ``sys`` is an opaque
tuple of arrays passed through unchanged. Functions that take a function argument are
``generic`` (numerics.jit): numba cannot cache a specialisation on a function argument
across processes, so a cached caller that names the system's functions as globals
(engine.loop) carries their compiled code.
"""
from __future__ import annotations

import numpy as np
from scipy.integrate._ivp import dop853_coefficients as _c
from .jit import kernel, generic
# The stage sums, written out over the tableau's nonzeros (gen_dop853 writes them from
# the table above):
#   rk_step(rhs, t, y, f0, h, sys, K, y_new, f_new, tmp, n_dyn): one step of size h
#     from (t, y) with f0 = rhs(t, y); fills K[0:13] (K[12] = f_new, FSAL), y_new,
#     f_new. Only the first n_dyn components feed back into the right-hand side; the
#     others are quadratures (write-only), so stage states are formed for n_dyn only,
#     and stages 2-5 (zero weight in the new state and the dense output) pass the
#     right-hand side a dydt of n_dyn components: it skips the quadratures' integrands.
#   extra_stages(...): stages 14-16 of the continuous extension.
#   error_norm(K, h, y, y_new, n_ctrl, rtol, atol): Hairer's combined 5th/3rd-order
#     error norm over the first n_ctrl components (quadratures are not controlled);
#     atol[i] is the absolute tolerance of component i.
#   dense_fill(K, F, y, y_new, f_new, h, start, stop): dense-output coefficients of
#     components start..stop-1.
from .dop853_unrolled import dense_fill, error_norm, extra_stages, rk_step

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


@generic
def dense_coefficients(rhs, t, y, y_new, f_new, h, sys, K, F, tmp, n_dyn, n_fill):
    """Coefficients F[0:7] of the 7th-order continuous extension of the last step, for
    the first n_fill components (dense_fill adds the others when they are needed).

    Costs three extra right-hand-side evaluations (stages 14-16); stage states for the
    first n_dyn components only (see rk_step).
    """
    extra_stages(rhs, t, y, h, sys, K, tmp, n_dyn)
    # np.int64: a literal 0 would make numba compile a second copy of dense_fill
    dense_fill(K, F, y, y_new, f_new, h, np.int64(0), n_fill)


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
