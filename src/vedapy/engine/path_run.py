"""The Python driver of the prescribed-path system (engine.path): one component along a
gap program, integrated by its cached loop (engine.loop) and sampled (the force viewer's
history-dependent models). Apart from engine.path, whose kernels the loop compiles in.
"""
from __future__ import annotations

import numpy as np

from ..numerics.integrate import LoopRecord, loop_options, work_array
from ..numerics.status import check
from .loop import path_integrate_explicit
from .path import (EV_WIDTH, F_T, I_CAP, I_NEV, MON_FMAX, MON_FMIN, R_AUX, R_FORCE, initial_state,
                   path_sample)

__all__ = ["integrate_path", "MAX_EVENTS"]

MAX_EVENTS = 200_000


def integrate_path(component, program: np.ndarray, points: int, *, rtol: float = 1e-10,
                   max_steps: int = 10**7):
    """Integrate ``component`` (config.sample.Component) along the program (from
    program_params) and sample it at ``points`` equally spaced times, both ends included.

    Returns a dict: ``t`` [s], ``rows`` (points, R_AUX + n_aux) in the history row layout
    above, ``events`` (n, 5): t, branch before, after, force before, after;
    ``work`` int F d' dt [J], ``virial_integral`` int F (d - d_mid) dt [J s];
    ``fmin``, ``fmax`` the force's extremes at the integrator's checks and samples.
    """
    fp = np.ascontiguousarray(np.concatenate([program, component.params]), dtype=np.float64)
    y, ip = initial_state(component, fp)
    ev = np.zeros((MAX_EVENTS, EV_WIDTH))
    ip[I_CAP] = MAX_EVENTS
    n_state = y.size
    nq = n_state - 2
    scales = np.asarray(component.aux_scales if component.aux_initial else [1.0], dtype=float)
    atol = np.ascontiguousarray(rtol * scales)
    T = float(fp[F_T])
    hist_n = points - 1
    width = R_AUX + len(component.aux_initial)
    hist = np.zeros((1, hist_n, width))
    quad_out = np.zeros((1, 2))
    mon = np.zeros(2)
    mon_out = np.zeros((1, 2))
    stats = np.zeros(4, dtype=np.int64)
    sys = (fp, ip, ev)
    opts = loop_options(n_ctrl=nq, n_sw=nq, n_comp=2, quad_start=nq, rtol=rtol, atol=atol,
                        max_steps=max_steps, ev_tol=1e-21)
    rec = LoopRecord(quad_out, mon, mon_out, np.zeros(1, dtype=np.int64), hist, stats)
    status, t, _ = path_integrate_explicit(y, 0.0, T / 200.0, T, 1, sys, opts, rec,
                                           work_array(n_state, 3), np.zeros(1))
    check(status, f"force viewer, at t = {t:.6g} s of the program")
    last = np.zeros(width)
    path_sample(T, y, sys, last)
    rows = np.vstack([hist[0], last])
    n_ev = min(int(ip[I_NEV]), MAX_EVENTS)
    return {"t": np.linspace(0.0, T, points), "rows": rows, "events": ev[:n_ev].copy(),
            "work": float(quad_out[0, 0]), "virial_integral": float(quad_out[0, 1]),
            "fmin": min(float(mon_out[0, MON_FMIN]), float(rows[:, R_FORCE].min())),
            "fmax": max(float(mon_out[0, MON_FMAX]), float(rows[:, R_FORCE].max())),
            "stats": stats.copy()}
