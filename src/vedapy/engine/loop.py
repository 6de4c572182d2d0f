"""The integrate loop specialised on the AFM system and cached on disk.

numerics.integrate_periods is generic over the system's functions; here it is bound to
the functions of engine.system as globals, which lets numba inline it and cache the
compiled result across processes (a function *argument* would defeat the cache).
"""
from __future__ import annotations

import warnings

from numba.core.errors import NumbaExperimentalFeatureWarning

from ..numerics.integrate import integrate_periods
from . import system as S
from ..numerics.jit import kernel


# Compiling the loop with both steppers (DOP853, Radau) makes numba's type inference
# unify the system's function arguments across the stepper branches, which it flags as
# its experimental first-class-function feature although every call resolves to the
# same compiled function (the loop is exercised by the integrator and engine tests).
warnings.filterwarnings("ignore", message="First-class function type feature is experimental",
                        category=NumbaExperimentalFeatureWarning)


@kernel
def afm_integrate_periods(y, t0, period, n_periods, sys, n_ctrl, n_sw, n_comp, quad_start,
                          rtol, atol, h0, max_steps, ev_tol, quad_out, mon, mon_out,
                          hist_index, hist_n, hist_out, stats, work, method, stiff):
    """numerics.integrate.integrate_periods for the cantilever-sample system."""
    return integrate_periods(S.afm_rhs, S.afm_switches, S.afm_on_event, S.afm_on_period_start,
                             S.afm_monitor,
                             S.afm_sample, S.afm_on_period_end, y, t0, period, n_periods, sys,
                             n_ctrl, n_sw, n_comp, quad_start, rtol, atol, h0, max_steps,
                             ev_tol, quad_out, mon, mon_out, hist_index, hist_n, hist_out, stats, work,
                             method, stiff)
