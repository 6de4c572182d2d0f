"""Compiled loops that call one part of the engine many times (count_instructions.py).

In a module of their own so that numba caches them (a cached function needs a file)."""
from __future__ import annotations

import numba

from vedapy.engine import system as S
from vedapy.numerics.dop853 import error_norm, rk_step

_OPTS = dict(cache=True, error_model="numpy", _nrt=False)


@numba.njit(**_OPTS)
def many_rhs(t, y, sys, dydt, n):
    """n right-hand sides at times t + 1e-6 k (all components)."""
    for k in range(n):
        S.afm_rhs(t + 1e-6 * k, y, sys, dydt)


@numba.njit(**_OPTS)
def many_switches(t, ys, sys, g, n):
    for k in range(n):
        S.afm_switches(t + 1e-6 * k, ys, sys, g)


@numba.njit(**_OPTS)
def many_monitor(t, ys, sys, mon, n):
    for k in range(n):
        S.afm_monitor(t + 1e-6 * k, ys, sys, mon)


@numba.njit(**_OPTS)
def many_steps(t, y, sys, f0, K, y_new, f_new, tmp, n_ctrl, rtol, atol, n):
    """n DOP853 steps of 1e-3 from the same state, each with its error norm."""
    err = 0.0
    for _ in range(n):
        rk_step(S.afm_rhs, t, y, f0, 1e-3, sys, K, y_new, f_new, tmp, n_ctrl)
        err += error_norm(K, 1e-3, y, y_new, n_ctrl, rtol, atol)
    return err
