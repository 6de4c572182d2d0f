"""The integrate loop bound to the test systems of integrator_systems, cached on disk.

The systems are named as module attributes (``S.sys_rhs``), as engine.loop names the
engine's: so named, numba compiles them in as constants; imported by name and passed on,
they were embedded as Python objects ("dynamic globals") and the loop could not be cached.
"""
from vedapy.numerics.integrate import integrate_periods_explicit, integrate_periods_implicit
from vedapy.numerics.jit import kernel

from tests.unit import integrator_systems as S


@kernel
def _explicit(y, t0, period, n_periods, sys, n_ctrl, n_sw, n_comp, quad_start, rtol, atol, h0, max_steps,
              ev_tol, quad_out, mon, mon_out, hist_index, hist_n, hist_out, stats, work, stiff):
    return integrate_periods_explicit(
        S.sys_rhs, S.sys_switches, S.sys_on_event, S.sys_period_start, S.sys_monitor, S.sys_sample,
        S.sys_period_end, y, t0, period, n_periods, sys, n_ctrl, n_sw, n_comp, quad_start, rtol, atol, h0, max_steps,
              ev_tol, quad_out, mon, mon_out, hist_index, hist_n, hist_out, stats, work, stiff)


@kernel
def _implicit(y, t0, period, n_periods, sys, n_ctrl, n_sw, n_comp, quad_start, rtol, atol, h0, max_steps,
              ev_tol, quad_out, mon, mon_out, hist_index, hist_n, hist_out, stats, work, stiff):
    return integrate_periods_implicit(
        S.sys_rhs, S.sys_switches, S.sys_on_event, S.sys_period_start, S.sys_monitor, S.sys_sample,
        S.sys_period_end, y, t0, period, n_periods, sys, n_ctrl, n_sw, n_comp, quad_start, rtol, atol, h0, max_steps,
              ev_tol, quad_out, mon, mon_out, hist_index, hist_n, hist_out, stats, work, stiff)


LOOPS = {"dop853": _explicit, "radau": _implicit}


def loop(method, *args):
    """numerics.integrate's loop ("dop853" or "radau") over these systems; ``args`` are
    the loop's arguments after the seven system functions."""
    return LOOPS[method](*args)
