"""The integrate loop specialised on the AFM system and cached on disk.

numerics.integrate's loops are generic over the system's functions; here they are bound
to the functions of engine.system as globals, which lets numba cache the compiled result
across processes (a function *argument* would defeat the cache). One kernel per method:
a run compiles only the loop of the method it uses.
"""
from __future__ import annotations


from ..numerics.integrate import integrate_periods_explicit, integrate_periods_implicit
from . import path as P
from . import system as S
from ..numerics.jit import kernel


@kernel
def afm_integrate_explicit(y, t0, h0, period, n_periods, sys, opts, rec, work, stiff):
    """numerics.integrate's DOP853 loop for the cantilever-sample system."""
    return integrate_periods_explicit(
        S.afm_rhs, S.afm_switches, S.afm_on_event, S.afm_on_period_start, S.afm_monitor,
        S.afm_sample, S.afm_on_period_end, y, t0, h0, period, n_periods, sys, opts, rec, work, stiff)


@kernel
def afm_integrate_implicit(y, t0, h0, period, n_periods, sys, opts, rec, work, stiff):
    """numerics.integrate's Radau IIA loop for the cantilever-sample system (compiled the
    first time a run asks for it)."""
    return integrate_periods_implicit(
        S.afm_rhs, S.afm_switches, S.afm_on_event, S.afm_on_period_start, S.afm_monitor,
        S.afm_sample, S.afm_on_period_end, y, t0, h0, period, n_periods, sys, opts, rec, work, stiff)


@kernel
def path_integrate_explicit(y, t0, h0, period, n_periods, sys, opts, rec, work, stiff):
    """numerics.integrate's DOP853 loop for one force component along a prescribed gap
    program (engine.path: the force viewer's history-dependent models)."""
    return integrate_periods_explicit(
        P.path_rhs, P.path_switches, P.path_on_event, P.path_on_period_start, P.path_monitor,
        P.path_sample, P.path_on_period_end, y, t0, h0, period, n_periods, sys, opts, rec, work, stiff)
