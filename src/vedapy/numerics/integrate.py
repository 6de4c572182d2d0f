"""The integrate loop: adaptive DOP853 with event location, period by period.

Physics-free. A *system* is six jitted functions sharing an opaque ``sys`` tuple:

``rhs(t, y, sys, dydt)``
    Right-hand side. Discrete states (branches) live in ``sys`` and are held fixed
    within a step: the branch is never decided by a stage evaluation.
``switches(t, ys, sys, g)``
    Switching function of every component, g[c] >= 0 inside the current branch;
    ``ys`` is the first ``n_sw`` state components.
``on_event(t, y, sys, c, mon)``
    Discrete update at a located zero of g[c] (changes the branch in ``sys``).
``monitor(t, ys, sys, mon, reset) -> int``
    Per-period running extrema; called with reset=True at each period start and with
    samples (step ends, interior dense-output samples, events, zeros of ``watch``).
    A non-zero return stops the run with that status.
``watch(t, ys, sys) -> float``
    A scalar whose zero crossings are located and handed to ``monitor`` (e.g. the gap
    rate, so that the turning point and the peak force are found exactly).
``sample(t, y, sys, row)``
    One row of a time history.

Components ``y[quad_start:]`` are quadratures: integrated with the rest, excluded from
error control, written to ``quad_out[k]`` and reset to zero at the end of period k, so
per-period integrals (Fourier coefficients, mean force, work) are exact integrals.

Event location follows the lessons of the prototype recorded in DESIGN.md: the
restart point counts as inside the new branch; crossings are bracketed from dense
output samples, grazing touches are found from the interpolated minimum of g; a
tangential touch is an immediate exit; repeated zero-length events stop the run.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from .dop853 import N_STAGES_EXTENDED, dense_coefficients, dense_eval, dense_eval_prefix, error_norm, rk_step
from .status import CHATTER, MAX_STEPS, NON_FINITE, OK, STEP_TOO_SMALL

N_SAMPLES = 4          # interior dense-output samples per step for bracketing (incl. the end)
SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
MAX_ZERO_LENGTH_EVENTS = 50

# indices into the stats array
ST_RHS, ST_STEPS, ST_REJECTED, ST_EVENTS = 0, 1, 2, 3


@nb.njit(inline="always", error_model="numpy")
def _g_at(switches, F, y, theta, t, h, sys, c, n_sw, ys, g):
    dense_eval_prefix(F, y, theta, n_sw, ys)
    switches(t + theta * h, ys, sys, g)
    return g[c]


@nb.njit(inline="always", error_model="numpy")
def _w_at(watch, F, y, theta, t, h, sys, n_sw, ys):
    dense_eval_prefix(F, y, theta, n_sw, ys)
    return watch(t + theta * h, ys, sys)


@nb.njit(inline="always", error_model="numpy")
def _illinois_g(switches, F, y, t, h, sys, c, n_sw, ys, g, a, b, gb):
    """Zero of g[c] in (a, b] with g(a) >= 0 > g(b): returns the last theta with g >= 0
    side ... i.e. the located crossing (right-biased so the event lies on the exit side)."""
    ga = 0.0
    side = 0
    for _ in range(100):
        if b - a <= 1e-15 * max(1.0, abs(b)):
            break
        if ga == gb:
            m = 0.5 * (a + b)
        else:
            m = b - gb * (b - a) / (gb - ga)
            if not (a < m < b):
                m = 0.5 * (a + b)
        gm = _g_at(switches, F, y, m, t, h, sys, c, n_sw, ys, g)
        if gm >= 0.0:
            a = m
            ga = gm
            if side == 1:
                gb *= 0.5
            side = 1
        else:
            b = m
            gb = gm
            if side == -1:
                ga *= 0.5
            side = -1
    return b


@nb.njit(inline="always", error_model="numpy")
def _illinois_w(watch, F, y, t, h, sys, n_sw, ys, a, wa, b, wb):
    """Zero of the watch function in (a, b) where wa and wb have opposite signs."""
    side = 0
    for _ in range(100):
        if b - a <= 1e-14 * max(1.0, abs(b)):
            break
        m = b - wb * (b - a) / (wb - wa)
        if not (a < m < b):
            m = 0.5 * (a + b)
        wm = _w_at(watch, F, y, m, t, h, sys, n_sw, ys)
        if wm == 0.0:
            return m
        if (wm > 0.0) == (wa > 0.0):
            a = m
            wa = wm
            if side == 1:
                wb *= 0.5
            side = 1
        else:
            b = m
            wb = wm
            if side == -1:
                wa *= 0.5
            side = -1
    return 0.5 * (a + b)


@nb.njit(inline="always", error_model="numpy")
def _golden_min(switches, F, y, t, h, sys, c, n_sw, ys, g, a, b):
    """Minimum of g[c] on [a, b] (golden section); returns (theta, g_min)."""
    r = 0.6180339887498949
    x1 = b - r * (b - a)
    x2 = a + r * (b - a)
    f1 = _g_at(switches, F, y, x1, t, h, sys, c, n_sw, ys, g)
    f2 = _g_at(switches, F, y, x2, t, h, sys, c, n_sw, ys, g)
    for _ in range(40):
        if f1 < f2:
            b = x2
            x2 = x1
            f2 = f1
            x1 = b - r * (b - a)
            f1 = _g_at(switches, F, y, x1, t, h, sys, c, n_sw, ys, g)
        else:
            a = x1
            x1 = x2
            f1 = f2
            x2 = a + r * (b - a)
            f2 = _g_at(switches, F, y, x2, t, h, sys, c, n_sw, ys, g)
    if f1 < f2:
        return x1, f1
    return x2, f2


@nb.njit(inline="always", error_model="numpy")
def _first_crossing(switches, F, y, t, h, sys, c, n_sw, ys, g, ev_tol, gsamp):
    """Earliest theta in (0, 1] where g[c] leaves its branch, or 2.0 if it does not.

    gsamp[j] holds g[c] at theta = (j+1)/N_SAMPLES (gsamp[N_SAMPLES-1] is the step end).
    """
    prev = 0.0
    for j in range(N_SAMPLES):
        th = (j + 1.0) / N_SAMPLES
        if gsamp[j] < -ev_tol:
            a = prev
            if j == 0:
                # the start is inside by convention; find a point that is robustly inside
                a = -1.0
                s = th
                for _ in range(30):
                    s *= 0.5
                    if _g_at(switches, F, y, s, t, h, sys, c, n_sw, ys, g) >= 0.0:
                        a = s
                        break
                if a < 0.0:
                    return 0.0  # tangential touch: immediate exit
            return _illinois_g(switches, F, y, t, h, sys, c, n_sw, ys, g, a, th, gsamp[j])
        prev = th
    # no sample outside: look for a grazing minimum between samples
    jmin = 0
    for j in range(1, N_SAMPLES):
        if gsamp[j] < gsamp[jmin]:
            jmin = j
    if jmin < N_SAMPLES - 1:
        lo = jmin / N_SAMPLES
        hi = (jmin + 2.0) / N_SAMPLES
    else:
        d = 1e-3 / N_SAMPLES
        if _g_at(switches, F, y, 1.0 - d, t, h, sys, c, n_sw, ys, g) >= gsamp[N_SAMPLES - 1]:
            return 2.0  # still decreasing at the end: the next step looks further
        lo = (N_SAMPLES - 1.0) / N_SAMPLES
        hi = 1.0
    thm, gm = _golden_min(switches, F, y, t, h, sys, c, n_sw, ys, g, lo, hi)
    if gm < -ev_tol:
        a = lo if jmin > 0 or lo > 0.0 else 0.0
        ga = _g_at(switches, F, y, a, t, h, sys, c, n_sw, ys, g) if a > 0.0 else 0.0
        if ga < 0.0:
            a = 0.0
        return _illinois_g(switches, F, y, t, h, sys, c, n_sw, ys, g, a, thm, gm)
    return 2.0


@nb.njit(inline="always", error_model="numpy")
def _hermite_crossing(switches, y, f0, y1, f1, t, h, sys, n_sw, n_comp, ys, g):
    """Earliest fraction of a trial step at which a switch leaves its branch, predicted
    by cubic Hermite interpolation of the first n_sw components (1.0 if none)."""
    best = 1.0
    for c in range(n_comp):
        _hermite(y, f0, y1, f1, h, 1.0, n_sw, ys)
        switches(t + h, ys, sys, g)
        if not g[c] < 0.0:
            continue
        a = 0.0
        b = 1.0
        for _ in range(40):
            m = 0.5 * (a + b)
            _hermite(y, f0, y1, f1, h, m, n_sw, ys)
            switches(t + m * h, ys, sys, g)
            if g[c] < 0.0:
                b = m
            else:
                a = m
            if b - a < 1e-6:
                break
        if b < best:
            best = b
    return best


@nb.njit(cache=True, error_model="numpy", inline="always")
def _hermite(y0, f0, y1, f1, h, th, m, out):
    h00 = (1.0 + 2.0 * th) * (1.0 - th) ** 2
    h10 = th * (1.0 - th) ** 2
    h01 = th * th * (3.0 - 2.0 * th)
    h11 = th * th * (th - 1.0)
    for i in range(m):
        out[i] = h00 * y0[i] + h10 * h * f0[i] + h01 * y1[i] + h11 * h * f1[i]


@nb.njit(inline="always", error_model="numpy")
def integrate_periods(rhs, switches, on_event, monitor, watch, sample,
                      y, t0, period, n_periods, sys,
                      n_ctrl, n_sw, n_comp, quad_start, rtol, atol, h0, max_steps, ev_tol,
                      quad_out, mon, mon_out, hist_index, hist_n, hist_out, stats):
    """Integrate n_periods periods from t0; y is advanced in place.

    Returns (status, t, h): the status code (numerics.status), the time reached and
    the step size proposed for the next call.
    """
    n = y.shape[0]
    K = np.empty((N_STAGES_EXTENDED, n))
    F = np.empty((7, n))
    f0 = np.empty(n)
    y_new = np.empty(n)
    f_new = np.empty(n)
    tmp = np.empty(n)
    ys = np.empty(n_sw)
    yfull = np.empty(n)
    g = np.empty(n_comp)
    gsamp = np.empty((n_comp, N_SAMPLES))
    wsamp = np.empty(N_SAMPLES + 1)
    t = t0
    h = h0
    rhs(t, y, sys, f0)
    stats[ST_RHS] += 1
    zero_events = 0
    retried_crossing = False
    n_rej_here = 0
    hmin = 1e-14 * period
    for k in range(n_periods):
        t_start = t0 + k * period
        t_end = t0 + (k + 1) * period
        for i in range(n_sw):
            ys[i] = y[i]
        monitor(t, ys, sys, mon, True)
        st = monitor(t, ys, sys, mon, False)
        if st != OK:
            return st, t, h
        slot = hist_index[k]
        next_hist = 0
        while t < t_end - 1e-13 * period:
            if stats[ST_STEPS] >= max_steps:
                return MAX_STEPS, t, h
            if t + h >= t_end - 1e-9 * period:
                h = t_end - t
            rk_step(rhs, t, y, f0, h, sys, K, y_new, f_new, tmp)
            stats[ST_RHS] += 12
            err = error_norm(K, h, y, y_new, n_ctrl, rtol, atol)
            if not np.isfinite(err):
                stats[ST_REJECTED] += 1
                h *= MIN_FACTOR
                if h < hmin:
                    return NON_FINITE, t, h
                continue
            if err > 1.0:
                stats[ST_REJECTED] += 1
                # a repeated rejection means the local error does not scale like h^8
                # (e.g. the (a0 - d)^1.5 Hertz onset right after a contact event):
                # assume a low effective order and cut harder
                # A trial step that leaves the branch integrates across the kink of the
                # force's continuation and is rejected; instead of shrinking blindly, aim
                # the retry just past the predicted crossing (cubic Hermite on the trial).
                n_rej_here += 1
                h_err = h * max(MIN_FACTOR, SAFETY * err ** (-1.0 / 8.0))
                th_c = _hermite_crossing(switches, y, f0, y_new, f_new, t, h, sys, n_sw, n_comp, ys, g)
                if stats.shape[0] > 6:
                    if th_c < 1.0:
                        stats[4] += 1
                    if sys[2][0] == 1:
                        stats[5] += 1
                    if retried_crossing:
                        stats[6] += 1
                if th_c < 1.0 and not retried_crossing:
                    retried_crossing = True
                    h = max(th_c * h * 1.001, hmin * 10)
                else:
                    h = min(h_err, th_c * h * 1.001) if th_c < 1.0 else h_err
                if h < hmin:
                    return STEP_TOO_SMALL, t, h
                continue
            stats[ST_STEPS] += 1
            retried_crossing = False
            factor = MAX_FACTOR if err == 0.0 else min(MAX_FACTOR, SAFETY * err ** (-1.0 / 8.0))
            if n_rej_here > 0:
                factor = min(factor, 1.0)  # no growth right after a rejection (Hairer)
            n_rej_here = 0
            # Screen the step with the cubic Hermite interpolant (free: y and f at both
            # ends). The 7th-order dense output (3 more RHS evaluations) is built only when
            # the step needs it: a time-history sample, a turning point of the watch, or a
            # switching function that comes near zero relative to its variation.
            for i in range(n_sw):
                ys[i] = y[i]
            wsamp[0] = watch(t, ys, sys)
            need_dense = slot >= 0 and next_hist < hist_n and t_start + next_hist * (period / hist_n) < t + h
            for j in range(N_SAMPLES):
                th = (j + 1.0) / N_SAMPLES
                _hermite(y, f0, y_new, f_new, h, th, n_sw, ys)
                switches(t + th * h, ys, sys, g)
                for c in range(n_comp):
                    gsamp[c, j] = g[c]
                wsamp[j + 1] = watch(t + th * h, ys, sys)
                if (wsamp[j] > 0.0) != (wsamp[j + 1] > 0.0):
                    need_dense = True
            for c in range(n_comp):
                gmin = gsamp[c, 0]
                gmax = gsamp[c, 0]
                for j in range(1, N_SAMPLES):
                    gmin = min(gmin, gsamp[c, j])
                    gmax = max(gmax, gsamp[c, j])
                if gmin <= 0.25 * (gmax - gmin) or gmin <= ev_tol:
                    need_dense = True
            if need_dense:
                dense_coefficients(rhs, t, y, y_new, f_new, h, sys, K, F, tmp)
                stats[ST_RHS] += 3
                for j in range(N_SAMPLES):
                    th = (j + 1.0) / N_SAMPLES
                    dense_eval_prefix(F, y, th, n_sw, ys)
                    switches(t + th * h, ys, sys, g)
                    for c in range(n_comp):
                        gsamp[c, j] = g[c]
                    wsamp[j + 1] = watch(t + th * h, ys, sys)
            theta_ev = 2.0
            c_ev = -1
            if need_dense:
                for c in range(n_comp):
                    th = _first_crossing(switches, F, y, t, h, sys, c, n_sw, ys, g, ev_tol, gsamp[c])
                    if th < theta_ev:
                        theta_ev = th
                        c_ev = c
            theta_end = theta_ev if c_ev >= 0 else 1.0
            # monitor: interior samples and watch zeros before the end of this (partial) step
            if need_dense:
                for j in range(N_SAMPLES):
                    th_a = j / N_SAMPLES
                    th_b = (j + 1.0) / N_SAMPLES
                    if th_a >= theta_end:
                        break
                    wa = wsamp[j]
                    wb = wsamp[j + 1]
                    if (wa > 0.0 and wb < 0.0) or (wa < 0.0 and wb > 0.0):
                        thw = _illinois_w(watch, F, y, t, h, sys, n_sw, ys, th_a, wa, th_b, wb)
                        if thw < theta_end:
                            dense_eval_prefix(F, y, thw, n_sw, ys)
                            st = monitor(t + thw * h, ys, sys, mon, False)
                            if st != OK:
                                return st, t + thw * h, h
                    if th_b < theta_end:
                        dense_eval_prefix(F, y, th_b, n_sw, ys)
                        st = monitor(t + th_b * h, ys, sys, mon, False)
                        if st != OK:
                            return st, t + th_b * h, h
            else:
                for j in range(N_SAMPLES - 1):
                    th = (j + 1.0) / N_SAMPLES
                    _hermite(y, f0, y_new, f_new, h, th, n_sw, ys)
                    st = monitor(t + th * h, ys, sys, mon, False)
                    if st != OK:
                        return st, t + th * h, h
            # time-history samples
            if slot >= 0:
                while next_hist < hist_n:
                    ts = t_start + next_hist * (period / hist_n)
                    th = (ts - t) / h
                    if th >= theta_end or (c_ev < 0 and th >= 1.0):
                        break
                    dense_eval(F, y, max(th, 0.0), yfull)
                    sample(ts, yfull, sys, hist_out[slot, next_hist])
                    next_hist += 1
            if c_ev >= 0:
                stats[ST_EVENTS] += 1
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
                for i in range(n_sw):
                    ys[i] = y[i]
                st = monitor(t, ys, sys, mon, False)
                if st != OK:
                    return st, t, h
                on_event(t, y, sys, c_ev, mon)
                st = monitor(t, ys, sys, mon, False)
                if st != OK:
                    return st, t, h
                rhs(t, y, sys, f0)
                stats[ST_RHS] += 1
                if theta_ev > 0.0:
                    h = h * min(factor, 1.0)
                if h < hmin:
                    h = hmin * 10
            else:
                zero_events = 0
                t = t + h
                for i in range(n):
                    y[i] = y_new[i]
                    f0[i] = f_new[i]
                for i in range(n_sw):
                    ys[i] = y[i]
                st = monitor(t, ys, sys, mon, False)
                if st != OK:
                    return st, t, h
                h = h * factor
            for i in range(n_ctrl):
                if not np.isfinite(y[i]):
                    return NON_FINITE, t, h
        # period complete
        t = t_end
        if slot >= 0:
            while next_hist < hist_n:  # (only if a sample fell exactly on the end)
                sample(t, y, sys, hist_out[slot, next_hist])
                next_hist += 1
        for i in range(quad_start, n):
            quad_out[k, i - quad_start] = y[i]
            y[i] = 0.0
        for i in range(mon.shape[0]):
            mon_out[k, i] = mon[i]
    return OK, t, h
