"""A force component along any prescribed gap history d(t), with scipy: internal states
integrated, branches switched at located events. The plain-scipy counterpart of the
compiled engine.path (which runs the force viewer's programs): the model tests drive
the kernels with it along arbitrary paths, and it checks engine.path.

The cantilever is absent: the gap and its rate are given functions of time, smooth on
each of one or more pieces. A model's internal states (viscoelastic creep, ...) are
integrated with scipy's DOP853 (or Radau) at tight tolerances; the branch is held fixed
within each integration segment and every zero of its switching function is located by
scipy's event search (``max_step`` keeps steps short enough that no boundary is stepped
over unseen), just past the crossing as in the engine, where ``next_branch`` applies the
discrete update (including a model's memory, kept in this run's own copy of the packed
parameters) and integration restarts. A restart a rounding error outside the new branch
counts as inside (the event is where the switch falls below its start). Models without
internal states integrate a dummy state, so memory-only models take the same path.
Integrals of the force against given weights (int F w(t) dt: work, virial) are carried as
extra states, so they are exact integrals, not sums over samples.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numba as nb
import numpy as np
from scipy.integrate import solve_ivp

from ..numerics.status import CHATTER, SimulationError
from .kernels import (aux_entry_address, entry_address, model_aux_rhs, model_force,
                      model_initial_branch, model_next_branch, model_switch)

__all__ = ["PathPiece", "PrescribedPath", "integrate_prescribed"]


@nb.njit(cache=True)
def _forces(entry, branch, gaps, rates, aux, p, force, stiffness):
    """Force and -dF/dd (central difference, state held) at each sample (rows of aux)."""
    for i in range(gaps.size):
        a = aux[i]
        d, r = gaps[i], rates[i]
        force[i] = model_force(entry, branch, d, r, a, p)
        h = STIFFNESS_STEP * max(abs(d), 1e-9)
        stiffness[i] = -(model_force(entry, branch, d + h, r, a, p)
                         - model_force(entry, branch, d - h, r, a, p)) / (2.0 * h)

MAX_ZERO_LENGTH = 16
STIFFNESS_STEP = 1e-6    # central-difference step of -dF/dd, relative to max(|d|, 1 nm)


@dataclass(frozen=True)
class PathPiece:
    """d(t) [m] and d'(t) [m/s], smooth for t_start <= t <= t_end [s]."""

    t_start: float
    t_end: float
    gap: Callable[[float], float]
    rate: Callable[[float], float]


@dataclass
class PrescribedPath:
    """Samples along the path: time [s], gap [m], rate [m/s], force [N], branch, and the
    internal states (n_samples, n_aux); ``stiffness`` -dF/dd [N/m] at each sample's
    state (branch, internal states and memory held); ``events`` lists (t, old branch,
    new branch, force before, force after); ``integrals`` the int F w_i dt of the
    weights; ``params`` the packed parameters at the end (with the model's memory)."""

    t: np.ndarray
    gap: np.ndarray
    rate: np.ndarray
    force: np.ndarray
    stiffness: np.ndarray
    branch: np.ndarray
    aux: np.ndarray
    events: list
    integrals: np.ndarray
    params: np.ndarray


def integrate_prescribed(component, gap, rate=None, t_eval=None, *, rtol: float = 1e-10,
                         max_step: float | None = None, method: str = "DOP853",
                         weights: Sequence[Callable[[float, float, float], float]] = ()) -> PrescribedPath:
    """Integrate ``component`` (a config.sample.Component) along a prescribed gap.

    Parameters
    ----------
    gap, rate
        d(t) [m] and d'(t) [m/s] of a smooth path; or ``gap`` a list of PathPiece (then
        ``rate`` is None), consecutive, covering t_eval's span.
    t_eval
        Increasing sample times [s]; the path runs from t_eval[0] to t_eval[-1]. A sample
        at a piece boundary belongs to the earlier piece.
    rtol, max_step, method
        scipy tolerances (atol = rtol x the states' typical sizes), the largest step
        (default: 1/2000 of the span) and "DOP853" or "Radau" (very fast relaxations).
    weights
        Functions w_i(t, d, d') of the time and the path; ``integrals[i]`` = int F w_i dt
        over the span.
    """
    t_eval = np.asarray(t_eval, dtype=float)
    t0, t1 = float(t_eval[0]), float(t_eval[-1])
    pieces = list(gap) if rate is None else [PathPiece(t0, t1, gap, rate)]
    p = np.array(component.params, dtype=float)          # this run's memory
    entry = entry_address(component.kernel_id)
    n_aux = len(component.aux_initial)
    n_w = len(weights)
    aux_entry = aux_entry_address(component.kernel_id) if n_aux else 0
    n_state = max(n_aux, 1)
    y = np.zeros(n_state + n_w)
    y[:n_aux] = component.aux_initial
    scales = np.ones(n_state + n_w)
    scales[:n_aux] = component.aux_scales
    scales[n_state:] = np.inf            # quadratures: no error control
    max_step = max_step if max_step is not None else (t1 - t0) / 2000.0

    def aux_of(state):
        return np.ascontiguousarray(state[:n_aux])

    first = pieces[0]
    branch = model_initial_branch(entry, first.gap(t0), first.rate(t0), aux_of(y), p)
    n = t_eval.size
    out_f, out_k, out_b = np.zeros(n), np.zeros(n), np.zeros(n, dtype=np.int64)
    out_aux, out_g, out_r = np.zeros((n, n_aux)), np.zeros(n), np.zeros(n)
    events = []
    k, zero_run = 0, 0
    for i_piece, piece in enumerate(pieces):
        d_of, r_of = piece.gap, piece.rate
        t, t_end = max(piece.t_start, t0), min(piece.t_end, t1)
        last_piece = i_piece == len(pieces) - 1
        # a new piece may start outside the branch (a rate jump at the turning point of
        # a triangle): an immediate event there, not a restart
        while i_piece > 0 and model_switch(entry, branch, d_of(t), r_of(t), aux_of(y), p) < 0.0:
            zero_run += 1
            if zero_run > MAX_ZERO_LENGTH:
                raise SimulationError(CHATTER, f"prescribed path at t = {t:.6g} s")
            before = p.copy()
            d, r = d_of(t), r_of(t)
            f_before = model_force(entry, branch, d, r, aux_of(y), p)
            b, branch = branch, model_next_branch(entry, branch, d, r, aux_of(y), p)
            if branch == b and np.array_equal(before, p):
                break                  # the model keeps its state there (a touch)
            events.append((t, b, branch, f_before, model_force(entry, branch, d, r, aux_of(y), p)))
        after_event = False
        while True:
            b = branch

            def rhs(tt, s, b=b):
                ds = np.zeros_like(s)
                d, r = d_of(tt), r_of(tt)
                if n_aux:
                    model_aux_rhs(aux_entry, b, d, r, np.ascontiguousarray(s[:n_aux]), p, ds[:n_aux])
                if n_w:
                    f = model_force(entry, b, d, r, aux_of(s), p)
                    for j, w in enumerate(weights):
                        ds[n_state + j] = f * w(tt, d, r)
                return ds

            # the restart counts as inside even a rounding error outside: the event is
            # where the switch falls below its start (as the engine's loop)
            g0 = min(model_switch(entry, b, d_of(t), r_of(t), aux_of(y), p), 0.0) if after_event else 0.0

            def leave(tt, s, b=b, g0=g0):
                return model_switch(entry, b, d_of(tt), r_of(tt), aux_of(s), p) - g0
            leave.terminal, leave.direction = True, -1

            sol = solve_ivp(rhs, (t, t_end), y, method=method, dense_output=True, events=leave,
                            rtol=rtol, atol=rtol * scales, max_step=max_step)
            if sol.status < 0:
                raise SimulationError(0, f"prescribed path: {sol.message}")
            t_stop = t_end
            if sol.status == 1:
                # like the engine, stop just past the crossing (the switch < 0): there the
                # boundary reached is unambiguous and the new branch starts inside
                t_stop, dt = sol.t_events[0][0], 1e-15 * (t1 - t0)
                while leave(t_stop, sol.sol(t_stop)) >= 0.0 and dt < 1e-6 * (t1 - t0):
                    t_stop += dt
                    dt *= 2.0
            k_end = k
            while k_end < n and (t_eval[k_end] <= t_stop or
                                 (last_piece and sol.status == 0 and k_end == n - 1)):
                k_end += 1
            if k_end > k:                    # the samples of this segment, in one batch
                ts = t_eval[k:k_end]
                states = np.atleast_2d(sol.sol(ts).T)
                out_aux[k:k_end] = states[:, :n_aux]
                out_b[k:k_end] = b
                out_g[k:k_end] = [d_of(x) for x in ts]
                out_r[k:k_end] = [r_of(x) for x in ts]
                _forces(entry, b, out_g[k:k_end], out_r[k:k_end],
                        np.ascontiguousarray(states[:, :n_aux]), p, out_f[k:k_end], out_k[k:k_end])
                k = k_end
            y = sol.sol(t_stop)
            if sol.status == 0:
                break
            zero_run = zero_run + 1 if t_stop - t <= 1e-15 * max(abs(t1), 1e-30) else 0
            if zero_run > MAX_ZERO_LENGTH:
                raise SimulationError(CHATTER, f"prescribed path at t = {t_stop:.6g} s")
            t = t_stop
            d, r = d_of(t), r_of(t)
            f_before = model_force(entry, b, d, r, aux_of(y), p)
            branch = model_next_branch(entry, b, d, r, aux_of(y), p)
            events.append((t, b, branch, f_before, model_force(entry, branch, d, r, aux_of(y), p)))
            after_event = True
    return PrescribedPath(t_eval, out_g, out_r, out_f, out_k, out_b, out_aux, events,
                          y[n_state:].copy(), p)
