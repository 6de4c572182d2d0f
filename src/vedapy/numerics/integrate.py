"""The integrate loop: adaptive DOP853 with event location, period by period.

Physics-free. A *system* is seven jitted functions sharing an opaque ``sys`` tuple:

``rhs(t, y, sys, dydt)``
    Right-hand side. Discrete states (branches) live in ``sys`` and are held fixed
    within a step: a branch is never decided by a stage evaluation. ``dydt`` may hold
    only the first ``quad_start`` components (DOP853's stages 2-5, whose derivatives
    enter no quadrature sum); the quadratures' integrands are then not computed.
``switches(t, ys, sys, g)``
    ``g[c]`` for every component c < n_comp is its switching function, >= 0 inside the
    current branch; ``g[n_comp]`` is a *watch* scalar whose zero crossings are located
    and handed to ``monitor`` (e.g. the gap rate: turning points, peak force). ``ys`` is
    the first ``n_sw`` state components.
``on_event(t, y, sys, c, mon) -> int``
    Discrete update at a located zero of g[c] (changes the branch in ``sys``); returns
    an action: ACT_CONTINUE, ACT_END_PERIOD (a period that ends at an event: a
    trigger, a drive phase) or ACT_STOP (the caller acts on the event, e.g. changes the
    protocol's parameters in ``sys``, and calls again to go on, as after a pause).
``on_period_start(t, ys, sys, mon)``
    Resets the per-period monitors at the start of every period.
``monitor(t, ys, sys, mon) -> int``
    Per-period running extrema, called with samples (step ends, dense-output samples
    near boundaries, events, watch zeros). A non-zero return stops the run with that
    status.
``sample(t, y, sys, row)``
    One row of a time history.
``on_period_end(t, y, sys, mon)``
    Called at the end of every period (t exactly on the period grid), before the
    quadratures and monitors are stored; may adjust the state (e.g. re-normalise carried
    phases) and keep values of the end state in the monitors.

Components ``y[quad_start:]`` are quadratures: the right-hand side never reads them
(their stage values are not even formed), they are integrated with the rest, excluded
from error control, written to ``quad_out[k]`` and reset to zero at the end of period
k, so per-period integrals (Fourier coefficients, mean force, work) are exact integrals.

Event location follows the lessons of the prototype recorded in DESIGN.md. Each
accepted step is screened with the cubic Hermite interpolant (free: y and f at both
ends); only a step that comes near a switching boundary, holds a watch zero or a
time-history sample gets the 7th-order dense output (3 more RHS evaluations). There,
crossings are bracketed from samples of the interpolant and located by Illinois; a
grazing touch is found from the interpolated minimum of g; the restart point after an
event counts as inside the new branch, a tangential touch is an immediate exit, and
repeated zero-length events stop the run. A rejected trial step that left its branch
is retried aimed just past the predicted crossing.

*Time events.* A switching function that the caller declares a function of time alone,
``g = T - t`` (work_array's ``time_events``: a sampled controller's clock), is not
located: its root is known, T = t + g(t). The step is cut to end exactly at T, as at a
period end, and ``on_event`` is called there (no dense output, no root search, no
wasted rest of the step); the step after it takes up the size the controller had
proposed before the cut. A time event returns +inf when nothing is due.

Where the caller says the motion repeats from period to period (work_array's
``step_memory``), each period's accepted steps cap the steps proposed at the same phase
of the next one (numerics.step_memory): most of the trials the controller would
otherwise learn from by rejection are not tried.
"""
from __future__ import annotations

import numpy as np

from typing import NamedTuple

from .dop853 import (N_STAGES_EXTENDED, dense_coefficients, dense_eval, dense_eval_prefix, dense_fill,
                     error_norm, rk_step)
from .event_location import N_SAMPLES, first_crossing, hermite_crossing, illinois
from .jit import generic, kernel
from .radau import RADAU_ERROR_EXPONENT, radau_step, stiff_invalidate
from .status import CHATTER, EVENT_STOP, MAX_STEPS, NON_FINITE, OK, PAUSED, STEP_TOO_SMALL
from .step_memory import MEMORY_MISS, STEP_MEMORY, memory_cap, memory_new_period, memory_record

SAFETY = 0.9
MIN_FACTOR = 0.2
MIN_FACTOR_OBSERVED = 1e-3   # smallest step cut from an observed error order
MAX_FACTOR = 10.0
MAX_ZERO_LENGTH_EVENTS = 50
WATCH_TOL = 1e-10      # step fraction to which a watch zero (turning point) is located
MAX_REJECTIONS_IN_A_ROW = 100   # a step that cannot be taken at all stops the run

# rows of the work array
W_K, W_F, W_F0, W_YNEW, W_FNEW, W_TMP, W_YFULL, W_YS, W_G, W_GSAMP = 0, 16, 23, 24, 25, 26, 27, 28, 29, 30
METHOD_DOP853, METHOD_RADAU = 0, 1
# indices into the stats array
ST_RHS, ST_STEPS, ST_REJECTED, ST_EVENTS = 0, 1, 2, 3
# columns of the resume row (the work array's last row): a call that has taken its step
# budget pauses at a step boundary and keeps there what the next call needs to go on
(R_BUDGET, R_PAUSED, R_PERIOD, R_T, R_H, R_NEXT_HIST, R_J_MEM, R_TRUST, R_CAPPED, R_ZERO_EVENTS,
 R_RETRIED, R_N_REJ, R_H_REJ, R_ERR_REJ, R_G_START_VALID, R_T_BASE, R_K_BASE, R_EVENT) = range(18)
RESUME_WIDTH = 18
# what on_event asks of the loop after a discrete update
ACT_CONTINUE = 0       # go on
ACT_END_PERIOD = 1     # the current period ends here (its quadratures are stored; the next
#                        starts now and lasts a period unless an event ends it earlier)
ACT_STOP = 2           # return EVENT_STOP to the caller now; called again, the loop goes on


class LoopOptions(NamedTuple):
    """The loop's settings for a run (make them with :func:`loop_options`)."""

    n_ctrl: int          # states under error control: the first n_ctrl
    n_sw: int            # states the switching functions read: the first n_sw
    n_comp: int          # switching functions (g[n_comp] is the watch)
    quad_start: int      # the first quadrature: y[quad_start:]
    rtol: float          # relative tolerance
    atol: np.ndarray     # absolute tolerance of each of the first n_ctrl states
    max_steps: int       # trial steps, all calls together, before MAX_STEPS
    ev_tol: float        # a switching function above -ev_tol is still inside its branch


def loop_options(*, n_ctrl, n_sw, n_comp, quad_start, rtol, atol, max_steps, ev_tol) -> LoopOptions:
    """LoopOptions with the types the compiled loop was built for (one specialisation)."""
    return LoopOptions(int(n_ctrl), int(n_sw), int(n_comp), int(quad_start), float(rtol),
                       np.ascontiguousarray(atol, dtype=np.float64), int(max_steps), float(ev_tol))


class LoopRecord(NamedTuple):
    """The arrays the loop writes its results into, one row per period of a call."""

    quad_out: np.ndarray     # (n_periods, n_state - quad_start): each period's quadratures
    mon: np.ndarray          # the running monitors of the current period (kept between calls)
    mon_out: np.ndarray      # (n_periods, n_monitors): the monitors at each period's end
    hist_index: np.ndarray   # (n_periods,) int64: row of hist_out a period is sampled into, or -1
    hist_out: np.ndarray     # (rows, samples per period, width): time histories
    stats: np.ndarray        # (4,) int64: counters ST_* (kept between calls)


def work_array(n_state: int, n_comp: int, step_memory: bool = False, time_events=()) -> np.ndarray:
    """Scratch memory for the integrate loops, allocated by the caller (the compiled loop
    runs without numba's reference counting and so does not allocate).

    After the rows named W_*, a row of flags, 1 for the switching functions listed in
    ``time_events``: those of the form g = T - t (+inf when nothing is due), whose steps
    the loop lands on T instead of locating it (see the module docstring). Then the
    step memory (numerics.step_memory): a row of counts and its switch, then STEP_MEMORY rows for the previous period's accepted steps and
    as many for the current one's, three columns each. ``step_memory``: use it, for a motion
    that repeats from period to period (a driven cantilever); leave it off where a
    "period" is only an output interval (force-distance curves). The last row is the
    resume row (R_*): the step budget of a call (:func:`set_step_budget`) and the loop's
    state when a call paused."""
    rows = W_GSAMP + n_comp + 1 + 1 + 1 + 2 * STEP_MEMORY + 1
    work = np.zeros((rows, max(n_state, N_SAMPLES + 1, n_comp + 1, RESUME_WIDTH)))
    for c in time_events:
        if not 0 <= c < n_comp:
            raise ValueError(f"time event {c}: not a switching function (0 .. {n_comp - 1})")
        work[W_GSAMP + n_comp + 1, c] = 1.0
    work[W_GSAMP + n_comp + 2, 2] = 1.0 if step_memory else 0.0
    return work


def set_step_budget(work: np.ndarray, steps: int) -> None:
    """Let each call of the loop take at most `steps` trial steps (0: no limit) before it
    returns PAUSED at a step boundary; called again with the same arguments, the loop goes
    on from there exactly as if it had not stopped (same steps, same results). The caller
    chooses the budget so that a call returns within a fraction of a second whatever the
    parameters, and Ctrl-C and progress reports are never far away."""
    work[-1, R_BUDGET] = float(steps)


@kernel
def _save_resume(resume, k, t, h, next_hist, j_mem, trust, capped, zero_events, retried, n_rej,
                 h_rej, err_rej, g_start_valid, t_base, k_base):
    """Keep in the resume row what the next call of the loop needs to go on from the top
    of a step in period k (see set_step_budget)."""
    resume[R_PAUSED] = 1.0
    resume[R_PERIOD] = k
    resume[R_T] = t
    resume[R_H] = h
    resume[R_NEXT_HIST] = next_hist
    resume[R_J_MEM] = j_mem
    resume[R_TRUST] = 1.0 if trust else 0.0
    resume[R_CAPPED] = 1.0 if capped else 0.0
    resume[R_ZERO_EVENTS] = zero_events
    resume[R_RETRIED] = 1.0 if retried else 0.0
    resume[R_N_REJ] = n_rej
    resume[R_H_REJ] = h_rej
    resume[R_ERR_REJ] = err_rej
    resume[R_G_START_VALID] = 1.0 if g_start_valid else 0.0
    resume[R_T_BASE] = t_base
    resume[R_K_BASE] = k_base
    resume[R_EVENT] = -1.0        # (a stop at an event sets its component)


@kernel
def _observed_order_step(h, err, h_prev, err_prev, h_proposed):
    """The step after a second rejection in a row at the same point, from the order the
    error estimate showed between the two trials.

    The controller's exponent assumes err ~ h^8 (DOP853; Radau's its own). Right after
    an event where the force is not smooth in time (Kelvin-Voigt's -eta d' sqrt(delta)
    grows like sqrt(t) from the contact onset) the error shrinks much more slowly, like
    h^2.5, and the 1/8 power needed a dozen rejections to get there. Two rejected trials
    measure the exponent: q = log(err_prev / err) / log(h_prev / h). Used only when it is
    lower than the assumed one; clipped to >= 1 and to a factor >= 1e-3 of h.
    """
    if err_prev <= err or h_prev <= h:
        return h_proposed
    q = np.log(err_prev / err) / np.log(h_prev / h)
    h_obs = h * max(MIN_FACTOR_OBSERVED, (SAFETY / err) ** (1.0 / max(q, 1.0)))
    return min(h_proposed, h_obs)


@generic(inline=True)   # (every step: a call cost measurably more)
def _switches_into(switches, t, y, sys, n_sw, n_comp, ys, g, gs, j):
    """All switching functions (and the watch) at the state y, into column j of gs."""
    for i in range(n_sw):
        ys[i] = y[i]
    switches(t, ys, sys, g)
    for c in range(n_comp + 1):
        gs[c, j] = g[c]


@kernel(inline=True)   # (every step: a call cost measurably more)
def _time_event_due(gs, tev, n_comp):
    """The time event due first and its time from now, g = T - t (-1, inf: none)."""
    c_due = np.int64(-1)
    wait = np.inf
    for c in range(n_comp):
        if tev[c] != 0.0 and gs[c, 0] < wait:
            c_due = c
            wait = gs[c, 0]
    return c_due, wait


@kernel(inline=True)   # (every step: a call cost measurably more)
def _near_a_boundary(gs, tev, n_comp, ev_tol):
    """Screen a step at its endpoints: does any switching function come near zero (or
    cross it)? Time events are skipped: steps end on them, none crosses one.

    No interior screening: a dip of a gap-based switching function inside the step needs
    a turning point, which the watch's sign change at the endpoints already reports;
    steps resolve the fastest mode, so two turning points never fall within one step."""
    for c in range(n_comp):
        if tev[c] != 0.0:
            continue
        g0 = gs[c, 0]
        g1 = gs[c, N_SAMPLES]
        if min(g0, g1) <= 0.25 * abs(g1 - g0) or min(g0, g1) <= ev_tol:
            return True
    return False


@generic
def _locate(switches, F, y, t, h, sys, n_sw, n_comp, ys, g, gs, tev, ev_tol):
    """Sample every switching function on the dense output at theta = j / N_SAMPLES and
    find the earliest crossing: (theta, component), (2.0, -1) where none leaves."""
    for j in range(1, N_SAMPLES):
        th = j / N_SAMPLES
        dense_eval_prefix(F, y, th, n_sw, ys)
        switches(t + th * h, ys, sys, g)
        for c in range(n_comp + 1):
            gs[c, j] = g[c]
    theta_ev = 2.0
    c_ev = np.int64(-1)    # (a literal -1 would compile a second on_event)
    for c in range(n_comp):
        if tev[c] != 0.0:
            continue
        th = first_crossing(switches, F, y, t, h, sys, c, n_sw, ys, g, ev_tol, gs[c])
        if th < theta_ev:
            theta_ev = th
            c_ev = c
    return theta_ev, c_ev


@generic
def _monitor_within(switches, monitor, sample, F, y, t, h, sys, n_sw, ys, g, gs, nw, mon,
                    theta_end, located, t_start, period, slot, next_hist, hist_out, yfull):
    """Hand the monitor the dense samples and the watch's zeros (turning points) of a step
    before theta_end, and take the time-history samples due there. Returns (status, time
    of a sample whose monitor stopped the run, next history sample)."""
    for j in range(N_SAMPLES):
        th_a = j / N_SAMPLES
        th_b = (j + 1.0) / N_SAMPLES
        if th_a >= theta_end:
            break
        wa = gs[nw, j]
        wb = gs[nw, j + 1]
        if (wa > 0.0 and wb < 0.0) or (wa < 0.0 and wb > 0.0):
            # an extremum's value is insensitive to its time (the error is quadratic in
            # it): a 1e-10 step fraction is far more than enough
            thw = illinois(switches, F, y, t, h, sys, nw, n_sw, ys, g, th_a, wa, th_b, wb, WATCH_TOL)
            if thw < theta_end:
                dense_eval_prefix(F, y, thw, n_sw, ys)
                st = monitor(t + thw * h, ys, sys, mon)
                if st != OK:
                    return st, t + thw * h, next_hist
        if th_b < theta_end:
            dense_eval_prefix(F, y, th_b, n_sw, ys)
            st = monitor(t + th_b * h, ys, sys, mon)
            if st != OK:
                return st, t + th_b * h, next_hist
    if slot >= 0:
        hist_n = hist_out.shape[1]
        while next_hist < hist_n:
            ts = t_start + next_hist * (period / hist_n)
            th = (ts - t) / h
            if th >= theta_end or (not located and th >= 1.0):
                break
            dense_eval(F, y, max(th, 0.0), yfull)
            sample(ts, yfull, sys, hist_out[slot, next_hist])
            next_hist += 1
    return OK, t, next_hist


@generic
def _discrete_update(on_event, monitor, t, y, sys, c, mon, ys, n_sw, before):
    """The event of component c at t: the monitor sees the state (before the update
    too, where ``before``: a located crossing), on_event updates the discrete state.
    Returns (status, action)."""
    if before:
        for i in range(n_sw):
            ys[i] = y[i]
        st = monitor(t, ys, sys, mon)
        if st != OK:
            return st, ACT_CONTINUE
    act = on_event(t, y, sys, c, mon)
    for i in range(n_sw):
        ys[i] = y[i]
    return monitor(t, ys, sys, mon), act


@kernel(inline=True)   # (every step: a call cost measurably more)
def _aim_past_crossing(gs, tev, n_comp, ev_tol, dense, h, h_used, hmin):
    """Aim the next step just past a predicted crossing (the slope of g over the last
    quarter step, or the whole step): a step that overshoots deep into the kink of the
    branch's continuation would only be rejected."""
    for c in range(n_comp):
        if tev[c] != 0.0:
            continue
        ge = gs[c, N_SAMPLES]
        if dense:
            slope = (ge - gs[c, N_SAMPLES - 1]) * N_SAMPLES / h_used
        else:
            slope = (ge - gs[c, 0]) / h_used
        if ge > ev_tol and slope < 0.0:
            t_hit = ge / -slope
            if h > 1.05 * t_hit:
                # never below 1/8 of the controller's step: a switching function that
                # creeps towards zero must not make steps shrink without bound (Zeno)
                h = max(1.05 * t_hit, 0.125 * h, hmin * 10)
    return h


@generic
def _retry_size(switches, y, f0, y_new, f_new, t, h, sys, n_sw, n_comp, ys, g, F, tev, err,
                expo, h_rej, err_rej, retried, hmin):
    """The size of the retry after a rejected trial step: the controller's (or the
    observed order's, at a second rejection in a row), or, for a trial that left its
    branch (integrated across the kink of the force's continuation), aimed just past
    the predicted crossing. Returns (h, h_rej, err_rej, retried)."""
    h_err = h * max(MIN_FACTOR, SAFETY * err ** expo)
    th_c = hermite_crossing(switches, y, f0, y_new, f_new, t, h, sys, n_sw, n_comp, ys, g, F, tev)
    if th_c >= 1.0:
        h_err = _observed_order_step(h, err, h_rej, err_rej, h_err)
        h_rej = h
        err_rej = err
    else:
        err_rej = 0.0
    if th_c < 1.0 and not retried:
        return max(th_c * h * 1.001, hmin * 10), h_rej, err_rej, True
    return (min(h_err, th_c * h * 1.001) if th_c < 1.0 else h_err), h_rej, err_rej, retried


@kernel
def _load_resume(resume):
    """The loop's state kept by _save_resume: (period, t, h, next history sample, memory
    cursor, trust, capped, zero-length events, retried, rejections, h and error of the
    last rejection, g at the start valid, t_base, k_base)."""
    return (np.int64(resume[R_PERIOD]), resume[R_T], resume[R_H], np.int64(resume[R_NEXT_HIST]),
            np.int64(resume[R_J_MEM]), resume[R_TRUST] != 0.0, resume[R_CAPPED] != 0.0,
            np.int64(resume[R_ZERO_EVENTS]), resume[R_RETRIED] != 0.0, np.int64(resume[R_N_REJ]),
            resume[R_H_REJ], resume[R_ERR_REJ], resume[R_G_START_VALID] != 0.0, resume[R_T_BASE],
            np.int64(resume[R_K_BASE]))


def _build_loop(implicit: bool):
    """The integrate loop for one method: DOP853 (explicit) or Radau IIA (implicit, for
    stiff systems). Built twice from this one definition, with the method a constant of
    each, so that numba prunes the other method's branches: the explicit loop never
    compiles the implicit stepper."""
    IMPLICIT = implicit

    @generic
    def loop(rhs, switches, on_event, on_period_start, monitor, sample, on_period_end,
             y, t0, h0, period, n_periods, sys, opts, rec, work, stiff):
        """Integrate n_periods periods from t0 (first step h0); y is advanced in place.

        ``opts`` (:class:`LoopOptions`) holds the settings, ``rec``
        (:class:`LoopRecord`) the arrays the loop writes its results into. ``work``
        comes from :func:`work_array`; ``stiff`` from radau.stiff_work for the implicit
        loop, a one-element array for the explicit one. Returns (status, t, h): the
        status code (numerics.status), the time reached and the step size proposed for
        the next call.
        """
        n_ctrl, n_sw, n_comp, quad_start = opts.n_ctrl, opts.n_sw, opts.n_comp, opts.quad_start
        rtol, atol, ev_tol = opts.rtol, opts.atol, opts.ev_tol
        mon, stats, hist_index = rec.mon, rec.stats, rec.hist_index
        n = y.shape[0]
        K = work[W_K:W_K + N_STAGES_EXTENDED]
        F = work[W_F:W_F + 7]
        f0 = work[W_F0]
        y_new = work[W_YNEW]
        f_new = work[W_FNEW]
        tmp = work[W_TMP]
        yfull = work[W_YFULL]
        ys = work[W_YS, :n_sw]
        g = work[W_G, :n_comp + 1]
        gs = work[W_GSAMP:W_GSAMP + n_comp + 1, :N_SAMPLES + 1]   # gs[c, j]: g[c] at theta j/4
        tev = work[W_GSAMP + n_comp + 1]                          # time events' flags
        mem = work[W_GSAMP + n_comp + 2:]                         # the step memory
        resume = work[work.shape[0] - 1]                          # (its last row: R_*)
        remember = mem[0, 2] != 0.0
        nw = n_comp                                              # row of the watch
        n_time = 0
        for c in range(n_comp):
            if tev[c] != 0.0:
                n_time += 1
        hmin = 1e-14 * period
        expo = RADAU_ERROR_EXPONENT if IMPLICIT else -1.0 / 8.0
        budget = np.int64(resume[R_BUDGET])
        pause_at = stats[ST_STEPS] + stats[ST_REJECTED] + budget
        resuming = resume[R_PAUSED] != 0.0
        resume[R_PAUSED] = 0.0
        if resuming:      # go on where the last call paused (f0 and gs[:, 0] kept in work)
            (k_first, t, h, next_hist, j_mem, trust, capped, zero_events, retried_crossing,
             n_rej_here, h_rej, err_rej, g_start_valid, t_base, k_base) = _load_resume(resume)
            if resume[R_EVENT] >= 0.0:
                # after a stop at an event the caller may have changed the system: its
                # derivative at the restart anew
                rhs(t, y, sys, f0)
                stats[ST_RHS] += 1
                resume[R_EVENT] = -1.0
        else:
            k_first = np.int64(0)
            t_base = t0        # periods run from t_base + (k - k_base) period (an event moves it)
            k_base = np.int64(0)
            t = t0
            h = h0
            rhs(t, y, sys, f0)
            stats[ST_RHS] += 1
            next_hist = 0
            j_mem = 0
            trust = remember
            capped = False
            zero_events = np.int64(0)
            retried_crossing = False
            n_rej_here = np.int64(0)
            h_rej = h          # the last rejected trial at this t and its error (0: none)
            err_rej = 0.0
            g_start_valid = False
        for k in range(k_first, n_periods):
            t_start = t_base + (k - k_base) * period
            t_end = t_base + (k - k_base + 1) * period
            slot = hist_index[k]
            if resuming:
                resuming = False
            else:
                for i in range(n_sw):
                    ys[i] = y[i]
                on_period_start(t, ys, sys, mon)
                st = monitor(t, ys, sys, mon)
                if st != OK:
                    return st, t, h
                next_hist = 0
                if remember:
                    memory_new_period(mem)
                j_mem = 0
                trust = remember      # the memory's caps are used until one proves wrong
                capped = False        # the trial step was cut to the memory's allowance
            while t < t_end - 1e-13 * period:
                if stats[ST_STEPS] + stats[ST_REJECTED] >= opts.max_steps:
                    return MAX_STEPS, t, h
                if budget > 0 and stats[ST_STEPS] + stats[ST_REJECTED] >= pause_at:
                    _save_resume(resume, k, t, h, next_hist, j_mem, trust, capped, zero_events,
                                 retried_crossing, n_rej_here, h_rej, err_rej, g_start_valid,
                                 t_base, k_base)
                    return PAUSED, t, h
                h_free = h     # (the controller's proposal, before a cut to a period or time event)
                if t + h >= t_end - 1e-9 * period:
                    h = t_end - t
                c_land = np.int64(-1)      # the time event this step ends on
                if n_time > 0:
                    # ---- time events: g = T - t, so T = t + g(t) is known: land on it ------
                    if not g_start_valid:
                        _switches_into(switches, t, y, sys, n_sw, n_comp, ys, g, gs, 0)
                        g_start_valid = True
                    c_due, wait = _time_event_due(gs, tev, n_comp)
                    if c_due >= 0 and wait <= 1e-12 * period:
                        # due now (where a located event or the start fell on it): no step
                        stats[ST_EVENTS] += 1
                        if IMPLICIT:
                            stiff_invalidate(stiff)
                        zero_events += 1
                        if zero_events > MAX_ZERO_LENGTH_EVENTS:
                            return CHATTER, t, h
                        st, act = _discrete_update(on_event, monitor, t, y, sys, c_due, mon, ys, n_sw,
                                                   False)
                        if st != OK:
                            return st, t, h
                        if act == ACT_END_PERIOD:
                            t_end = t
                        rhs(t, y, sys, f0)
                        stats[ST_RHS] += 1
                        g_start_valid = False
                        h = h_free
                        if act == ACT_STOP:
                            _save_resume(resume, k, t, h, next_hist, j_mem, trust, capped, zero_events,
                                         retried_crossing, n_rej_here, h_rej, err_rej, g_start_valid,
                                         t_base, k_base)
                            resume[R_EVENT] = c_due
                            return EVENT_STOP, t, h
                        continue
                    if c_due >= 0 and t + wait <= t_end and h >= wait - 1e-9 * period:
                        h = wait
                        c_land = c_due
                if IMPLICIT:
                    err, n_ev = radau_step(rhs, t, y, f0, h, sys, n_ctrl, rtol, atol, stiff,
                                           y_new, f_new, F)
                    stats[ST_RHS] += n_ev
                else:
                    rk_step(rhs, t, y, f0, h, sys, K, y_new, f_new, tmp, n_ctrl)
                    stats[ST_RHS] += 12
                    err = error_norm(K, h, y, y_new, n_ctrl, rtol, atol)
                if not err <= 1.0:
                    stats[ST_REJECTED] += 1
                    if not np.isfinite(err):
                        err_rej = 0.0
                        h *= MIN_FACTOR
                        if h < hmin:
                            return NON_FINITE, t, h
                        continue
                    n_rej_here += 1
                    if n_rej_here > MAX_REJECTIONS_IN_A_ROW:
                        return STEP_TOO_SMALL, t, h
                    h, h_rej, err_rej, retried_crossing = _retry_size(
                        switches, y, f0, y_new, f_new, t, h, sys, n_sw, n_comp, ys, g, F, tev, err,
                        expo, h_rej, err_rej, retried_crossing, hmin)
                    if h < hmin:
                        return STEP_TOO_SMALL, t, h
                    continue
                stats[ST_STEPS] += 1
                retried_crossing = False
                err_rej = 0.0
                factor = MAX_FACTOR if err == 0.0 else min(MAX_FACTOR, SAFETY * err ** expo)
                if n_rej_here > 0:
                    factor = min(factor, 1.0)  # no growth right after a rejection (Hairer)
                n_rej_here = 0
                if remember and factor < MAX_FACTOR:   # (at the cap the error says little)
                    memory_record(mem, (t - t_start) / period, (t + h - t_start) / period, h * factor)
                if capped and factor > MEMORY_MISS:
                    # the motion left the previous period's path (an irregular, multi-tap
                    # or changing orbit): the memory would only shrink steps; off until
                    # the next period
                    trust = False
                capped = False

                # ---- screen the step at its endpoints; locate a crossing on dense output ----
                if not g_start_valid:
                    _switches_into(switches, t, y, sys, n_sw, n_comp, ys, g, gs, 0)
                _switches_into(switches, t + h, y_new, sys, n_sw, n_comp, ys, g, gs, N_SAMPLES)
                need_dense = ((slot >= 0 and next_hist < rec.hist_out.shape[1] and
                               t_start + next_hist * (period / rec.hist_out.shape[1]) < t + h)
                              or (gs[nw, 0] > 0.0) != (gs[nw, N_SAMPLES] > 0.0)
                              or _near_a_boundary(gs, tev, n_comp, ev_tol))
                theta_ev = 2.0
                c_ev = np.int64(-1)
                if need_dense:
                    if not IMPLICIT:      # (Radau's step already filled F)
                        dense_coefficients(rhs, t, y, y_new, f_new, h, sys, K, F, tmp, n_ctrl, n_sw)
                        stats[ST_RHS] += 3
                    theta_ev, c_ev = _locate(switches, F, y, t, h, sys, n_sw, n_comp, ys, g, gs, tev,
                                             ev_tol)
                    if (c_ev >= 0 or slot >= 0) and not IMPLICIT:
                        dense_fill(K, F, y, y_new, f_new, h, n_sw, n)   # full state wanted
                    # the monitor's dense samples and watch zeros before the end of the step
                    st, t_st, next_hist = _monitor_within(
                        switches, monitor, sample, F, y, t, h, sys, n_sw, ys, g, gs, nw, mon,
                        theta_ev if c_ev >= 0 else 1.0, c_ev >= 0, t_start, period, slot, next_hist,
                        rec.hist_out, yfull)
                    if st != OK:
                        return st, t_st, h

                landed = c_ev < 0 and c_land >= 0
                if c_ev >= 0 or landed:
                    # ---- event: move to the located crossing (or the time event the step
                    # ended on), switch branch, restart ----------------------------------------
                    stats[ST_EVENTS] += 1
                    if IMPLICIT:
                        stiff_invalidate(stiff)     # the branch (and so the Jacobian) changes
                    if landed:
                        zero_events = 0
                        c_ev = c_land
                        t = t + h
                        for i in range(n):
                            y[i] = y_new[i]
                    else:
                        if theta_ev * h <= 1e-12 * period:
                            zero_events += 1
                            if zero_events > MAX_ZERO_LENGTH_EVENTS:
                                return CHATTER, t, h
                        else:
                            zero_events = 0
                        dense_eval(F, y, theta_ev, yfull)
                        t = t + theta_ev * h
                        for i in range(n):
                            y[i] = yfull[i]
                    st, act = _discrete_update(on_event, monitor, t, y, sys, c_ev, mon, ys, n_sw, True)
                    if st != OK:
                        return st, t, h
                    if act == ACT_END_PERIOD:
                        t_end = t            # (the while ends: the period is complete here)
                    rhs(t, y, sys, f0)
                    stats[ST_RHS] += 1
                    g_start_valid = False
                    if landed:
                        # the cut said nothing about the error: where the short step's own
                        # estimate is clipped, go on with the size proposed before the cut
                        h = max(h * factor, h_free) if factor == MAX_FACTOR else h * factor
                    elif theta_ev > 0.0:
                        h = h * min(factor, 1.0)
                    if trust:
                        h, j_mem, capped = memory_cap(mem, (t - t_start) / period, h, period, j_mem)
                    h = max(h, hmin * 10)
                    if act == ACT_STOP:       # hand the event to the caller, resumable here
                        _save_resume(resume, k, t, h, next_hist, j_mem, trust, capped, zero_events,
                                     retried_crossing, n_rej_here, h_rej, err_rej, g_start_valid,
                                     t_base, k_base)
                        resume[R_EVENT] = c_ev
                        return EVENT_STOP, t, h
                else:
                    zero_events = 0
                    t = t + h
                    for i in range(n):
                        y[i] = y_new[i]
                        f0[i] = f_new[i]
                    for i in range(n_sw):
                        ys[i] = y[i]
                    st = monitor(t, ys, sys, mon)
                    if st != OK:
                        return st, t, h
                    h = _aim_past_crossing(gs, tev, n_comp, ev_tol, need_dense, h * factor, h, hmin)
                    if trust:
                        h, j_mem, capped = memory_cap(mem, (t - t_start) / period, h, period, j_mem)
                    h = max(h, hmin * 10)
                    for c in range(n_comp + 1):
                        gs[c, 0] = gs[c, N_SAMPLES]     # the next step starts here
                    g_start_valid = True
                for i in range(n_ctrl):
                    if not np.isfinite(y[i]):
                        return NON_FINITE, t, h
            # ---- period complete ----------------------------------------------------------
            if t_end != t_base + (k - k_base + 1) * period:   # (ended at an event)
                t_base = t_end
                k_base = k + 1
            t = t_end
            on_period_end(t, y, sys, mon)
            rhs(t, y, sys, f0)
            stats[ST_RHS] += 1
            g_start_valid = False
            if slot >= 0:
                while next_hist < rec.hist_out.shape[1]:  # (only if a sample fell exactly on the end)
                    sample(t, y, sys, rec.hist_out[slot, next_hist])
                    next_hist += 1
            for i in range(quad_start, n):
                rec.quad_out[k, i - quad_start] = y[i]
                y[i] = 0.0
            for i in range(mon.shape[0]):
                rec.mon_out[k, i] = mon[i]
        return OK, t, h

    return loop


integrate_periods_explicit = _build_loop(False)
integrate_periods_implicit = _build_loop(True)
