"""The integrate loop bound to the test systems of integrator_systems, cached on disk.

The systems are named as module attributes (``S.sys_rhs``), as engine.loop names the
engine's: so named, numba compiles them in as constants; imported by name and passed on,
they were embedded as Python objects ("dynamic globals") and the loop could not be cached.
"""
from vedapy.numerics.integrate import (LoopRecord, integrate_periods_explicit, integrate_periods_implicit,
                                       loop_options)
from vedapy.numerics.jit import kernel

from tests.unit import integrator_systems as S


@kernel
def _explicit(y, t0, h0, period, n_periods, sys, opts, rec, work, stiff):
    return integrate_periods_explicit(
        S.sys_rhs, S.sys_switches, S.sys_on_event, S.sys_period_start, S.sys_monitor, S.sys_sample,
        S.sys_period_end, y, t0, h0, period, n_periods, sys, opts, rec, work, stiff)


@kernel
def _implicit(y, t0, h0, period, n_periods, sys, opts, rec, work, stiff):
    return integrate_periods_implicit(
        S.sys_rhs, S.sys_switches, S.sys_on_event, S.sys_period_start, S.sys_monitor, S.sys_sample,
        S.sys_period_end, y, t0, h0, period, n_periods, sys, opts, rec, work, stiff)


LOOPS = {"dop853": _explicit, "radau": _implicit}


def loop(method, y, t0, h0, period, n_periods, sys, *, n_state, rtol, atol, quad, mon, mon_out,
         hist_index, hist, stats, work, stiff, max_steps=10**7, ev_tol=0.0):
    """numerics.integrate's loop ("dop853" or "radau") over these systems, whose states
    are all switching-function states, the last ``quad.shape[1]`` quadratures, with one
    switching function."""
    nq = n_state - quad.shape[1]
    opts = loop_options(n_ctrl=nq, n_sw=nq, n_comp=1, quad_start=nq, rtol=rtol, atol=atol,
                        max_steps=max_steps, ev_tol=ev_tol)
    rec = LoopRecord(quad, mon, mon_out, hist_index, hist, stats)
    return LOOPS[method](y, t0, h0, period, n_periods, sys, opts, rec, work, stiff)
