"""The generic integrator: convergence order, event timing, grazing, quadratures.

Test system: a unit harmonic oscillator x'' = -x (+ a wall spring k_w (-c - x) when the
branch is 1) with the switching function x + c, so that crossing times are known in
closed form: x = cos t crosses -c at t = arccos(-c).
"""
import math

import numba as nb
import numpy as np
import pytest

from vedapy.numerics.integrate import set_step_budget, work_array
from vedapy.numerics.radau import stiff_work
from vedapy.numerics.status import CHATTER, OK, PAUSED
from tests.unit.integrator_loops import loop
from tests.unit.integrator_systems import (ACTING, CHATTER as CHATTERING, DRIVEN_HERTZ, EMERGING, OSC, RELAX,
                                           SQRT_WALL, system)


def _stiff_memory(method, n, n_d):
    return stiff_work(n, n_d) if method == "radau" else np.zeros(1)


def run_osc(c, k_wall, n_periods, rtol, y0=(1.0, 0.0), method="dop853", kind=OSC, extra=(),
            step_memory=False, work=None, budget=0, calls=None):
    """The test oscillator (or another `kind` of integrator_systems on its states, with
    `extra` parameters appended to fp = [k_wall, c]); `work` may carry a previous call's
    work array.
    `budget`: trial steps per call of the loop (0: no limit), called again while it
    pauses; the number of calls is appended to the list `calls`."""
    y = np.array([y0[0], y0[1], 0.0, 0.0])
    sys = system(kind, [k_wall, c, *extra])
    log = sys[2]
    quad = np.zeros((n_periods, 2))
    mon = np.zeros(2)
    mon_out = np.zeros((n_periods, 2))
    hist_index = np.zeros(n_periods, dtype=np.int64)
    hist_index[1:] = -1
    hist = np.zeros((1, 8, 2))
    stats = np.zeros(4, dtype=np.int64)
    work = work_array(4, 1, step_memory) if work is None else work
    set_step_budget(work, budget)
    stiff = _stiff_memory(method, 4, 2)
    n_calls = 0
    status = PAUSED
    while status == PAUSED:
        n_calls += 1
        status, t, h = loop(method, y, 0.0, 0.1, 2 * math.pi, n_periods, sys, n_state=4,
                            rtol=rtol, atol=np.full(2, rtol * 1e-3), quad=quad, mon=mon,
                            mon_out=mon_out, hist_index=hist_index, hist=hist, stats=stats,
                            work=work, stiff=stiff)
    if calls is not None:
        calls.append(n_calls)
    return status, y, quad, mon_out, log[1:int(log[0]) + 1], hist, stats


@pytest.mark.parametrize("method", ["dop853", "radau"])
def test_free_oscillator_is_exact_to_tolerance(method):
    status, y, quad, mon, events, hist, stats = run_osc(2.0, 0.0, 5, 1e-10, method=method)
    assert status == OK
    # x = cos t: after 5 periods back at (1, 0)
    assert abs(y[0] - 1.0) < 1e-8 and abs(y[1]) < 1e-8
    # per-period quadrature int_0^2pi cos^2 t dt = pi, exact to the tolerance
    assert np.allclose(quad[:, 0], math.pi, rtol=1e-9)
    # the minimum (x = -1 at t = pi) found exactly from the watch zero (turning point)
    assert np.allclose(mon[:, 0], -1.0, atol=1e-12)
    # time history samples at t = j 2pi/8 are dense-output values of cos t (Radau's
    # continuous extension is the collocation cubic: 1e-6 at its step sizes)
    assert np.allclose(hist[0, :, 1], np.cos(hist[0, :, 0]), atol=1e-8 if method == "dop853" else 1e-6)


@pytest.mark.parametrize("method", ["dop853", "radau"])
def test_event_times_match_closed_form(method):
    """A zero-stiffness wall at x = -c: events at arccos(-c) and 2 pi - arccos(-c)."""
    c = 0.5
    status, y, quad, mon, events, hist, stats = run_osc(c, 0.0, 3, 1e-10, method=method)
    assert status == OK
    t1 = math.acos(-c)
    expected = np.array([t1 + 2 * math.pi * k + s for k in range(3) for s in (0.0, 2 * math.pi - 2 * t1)])
    assert events.size == 6
    assert np.allclose(events, expected, atol=1e-10)
    # time in branch 1 per period = 2 (pi - arccos(-c)), an exact quadrature of the indicator
    assert np.allclose(quad[:, 1], 2 * (math.pi - t1), atol=1e-9)
    assert np.all(mon[:, 1] == 2)


@pytest.mark.parametrize("method", ["dop853", "radau"])
def test_grazing_touch_is_detected(method):
    """Amplitude 1, wall at -(1 - 1e-7): the tip dips 1e-7 below the switching level for
    ~9e-4 rad, far less than a step; the interpolated minimum must still report it."""
    status, y, quad, mon, events, hist, stats = run_osc(1.0 - 1e-7, 0.0, 2, 1e-9, method=method)
    assert status == OK
    assert events.size == 4          # enter + leave in each period
    t1 = math.acos(-(1.0 - 1e-7))
    assert abs(events[0] - t1) < 1e-6 and abs(events[1] - (2 * math.pi - t1)) < 1e-6


@pytest.mark.parametrize("method", ["dop853", "radau"])
def test_stiff_wall_converges_with_tolerance(method):
    """A stiff elastic wall: the state after 5 periods converges as rtol shrinks."""
    finals = []
    for rtol in (1e-6, 1e-8, 1e-10, 1e-12):
        status, y, *_ = run_osc(0.5, 200.0, 5, rtol, method=method)
        assert status == OK
        finals.append(y[:2].copy())
    errs = [np.abs(f - finals[-1]).max() for f in finals[:-1]]
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 1e-8


def test_order_of_accuracy_without_events():
    """Fixed-period error of the adaptive method scales with rtol (tolerance proportionality)."""
    errs = []
    for rtol in (1e-6, 1e-8, 1e-10):
        status, y, *_ = run_osc(2.0, 0.0, 20, rtol)
        errs.append(abs(y[0] - 1.0) + abs(y[1]))
    # each 100x tighter tolerance gives at least 30x smaller error
    assert errs[0] / errs[1] > 30 and errs[1] / errs[2] > 30


def test_chattering_stops_with_status():
    """A wall that pushes the state back across its own boundary at once chatters;
    the loop must stop with CHATTER instead of hanging."""
    y = np.array([1.0, 0.0, 0.0, 0.0])
    stats = np.zeros(4, dtype=np.int64)
    # (CHATTERING: the switching function is always negative, every restart an exit)
    status, t, h = loop(
        "dop853", y, 0.0, 0.1, 2 * math.pi, 1, system(CHATTERING, [0.0, 0.5]), n_state=4,
        rtol=1e-9, atol=np.full(2, 1e-12), max_steps=10**6, quad=np.zeros((1, 2)),
        mon=np.zeros(2), mon_out=np.zeros((1, 2)), hist_index=-np.ones(1, dtype=np.int64),
        hist=np.zeros((1, 8, 2)), stats=stats, work=work_array(4, 1), stiff=np.zeros(1))
    assert status == CHATTER


@pytest.mark.parametrize("method", ["dop853", "radau"])
def test_a_restart_outside_that_emerges_is_not_an_exit(method):
    """After its event the switching function restarts outside (-1e-3) and rises, inside
    after 0.5 time units, far longer than a step's first quarter: one event, no chatter
    (each restart was taken for an exit before: CHATTER; am-scan-basic/2 at rtol 1e-11)."""
    status, y, quad, mon, events, hist, stats = run_osc(0.0, 0.0, 1, 1e-10, method=method, kind=EMERGING,
                                                        y0=(1.0, 0.0), extra=(1e-3, 2e-3, 0.0))
    assert status == OK
    assert events.size == 1 and abs(events[0] - math.pi / 2) < 1e-9          # x = cos t = 0
    assert abs(y[0] - 1.0) < 1e-8 and abs(y[1]) < 1e-8       # the free oscillator, a period on


def test_radau_and_dop853_agree_across_events():
    """An elastic wall (k = 200) the oscillator bounces off 7 times in 5 periods: the two
    methods give the same state, contact times and event times."""
    runs = {}
    for method in ("dop853", "radau"):
        status, y, quad, mon, events, hist, stats = run_osc(0.5, 200.0, 5, 1e-11, method=method)
        assert status == OK and events.size == 14
        runs[method] = (y[:2].copy(), quad[:, 1].copy(), events.copy())
    (y_e, c_e, ev_e), (y_i, c_i, ev_i) = runs["dop853"], runs["radau"]
    assert np.abs(y_e - y_i).max() < 1e-8
    assert np.allclose(c_e, c_i, atol=1e-8)
    assert np.allclose(ev_e, ev_i, atol=1e-8)


@pytest.mark.parametrize("rtol", [1e-6, 1e-9])
def test_radau_on_a_stiff_relaxation_matches_the_closed_form(rtol):
    """x = cos t drives s' = -lambda (s - x), lambda = 1e6, s(0) = 1:
    s = A cos t + B sin t + (1 - A) e^(-lambda t), A = lambda^2/(lambda^2+1),
    B = lambda/(lambda^2+1). Radau's steps are set by the oscillator's accuracy, not by
    stability (an explicit method would need ~lambda * 4 pi / 3 steps); the quadrature
    int s cos t dt is A pi + (1 - A) B (1 - e^(-2 pi lambda)) in the first period."""
    lam = 1e6
    A, B = lam**2 / (lam**2 + 1), lam / (lam**2 + 1)
    y = np.array([1.0, 0.0, 1.0, 0.0])
    n_periods = 2
    stats = np.zeros(4, dtype=np.int64)
    quad = np.zeros((n_periods, 1))
    status, t, h = loop(
        "radau", y, 0.0, 1e-9, 2 * math.pi, n_periods, system(RELAX, [lam]), n_state=4,
        rtol=rtol, atol=np.full(3, rtol * 1e-3), max_steps=10**6, quad=quad, mon=np.zeros(1),
        mon_out=np.zeros((n_periods, 1)), hist_index=-np.ones(n_periods, dtype=np.int64),
        hist=np.zeros((1, 1, 1)), stats=stats, work=work_array(4, 1), stiff=stiff_work(4, 3))
    assert status == OK
    tol = 10 * rtol                 # (measured: 3e-8 and 5e-12)
    assert abs(y[0] - 1.0) < tol and abs(y[2] - A) < tol        # t = 4 pi
    assert abs(quad[0, 0] - (A * math.pi + (1 - A) * B)) < tol
    assert abs(quad[1, 0] - A * math.pi) < tol
    assert stats[1] < 1000      # steps (measured 122 and 650; DOP853 at 1e-6: 2e6)


def _run_sqrt_wall(rtol, n_periods=6):
    """k = 50, wall at x = -0.5, eta = 5: (status, state, event times, stats)."""
    status, y, quad, mon, events, hist, stats = run_osc(0.5, 50.0, n_periods, rtol,
                                                        kind=SQRT_WALL, extra=(5.0,))
    return status, y, events, stats


def test_non_smooth_contact_onset_converges_with_few_rejections():
    """A force growing like sqrt(t) from the contact onset makes the error estimate
    shrink like h^2.5, not h^8: after the second rejected trial the step follows the
    observed order (a dozen rejections per onset with the 1/8 power alone: 33 per
    contact in all on this system, 22 with the observed order), and the result still
    converges with the tolerance."""
    finals = {}
    for rtol in (1e-7, 1e-9, 1e-11, 1e-13):
        status, y, events, stats = _run_sqrt_wall(rtol)
        # the wall stiffens the oscillator: seven bounces (in and out) in six periods
        assert status == OK and events.size == 14
        finals[rtol] = y[:2].copy()
        if rtol == 1e-9:
            rejected_per_contact = stats[2] / (events.size / 2)
            assert rejected_per_contact < 28, rejected_per_contact
    errs = [np.abs(finals[r] - finals[1e-13]).max() for r in (1e-7, 1e-9, 1e-11)]
    assert errs[0] > errs[1] > errs[2] and errs[2] < 1e-8, errs


@pytest.mark.parametrize("order", [1.5, 2.5, 4.0])
def test_step_from_the_observed_order_meets_the_tolerance(order):
    """Two rejected trials of an error that scales like h^order: the next step is the one
    whose error is the controller's target (SAFETY) on that scaling, never larger than the
    standard controller's proposal; an error that shrinks at least as fast as assumed
    keeps the standard proposal."""
    from vedapy.numerics.integrate import SAFETY, _observed_order_step

    def err(h):
        return 3e4 * h ** order

    h1, h2 = 0.3, 0.1
    standard = h2 * max(0.2, SAFETY * err(h2) ** (-1 / 8))
    h3 = _observed_order_step(h2, err(h2), h1, err(h1), standard)
    assert h3 <= standard
    assert err(h3) == pytest.approx(SAFETY, rel=1e-9)
    # an error ~ h^9 (steeper than DOP853's assumed 8): the standard proposal stands
    steep = lambda h: 3e4 * h ** 9          # noqa: E731
    assert _observed_order_step(h2, steep(h2), h1, steep(h1), standard) == standard


@nb.njit
def _clock_switch(t, ys, sys, g):
    """g[0] = T - t (a switch on time alone, like a Z program's reversal); counts calls."""
    sys[1][0] += 1
    g[0] = sys[0][0] - t


@pytest.mark.parametrize("t0, h", [(0.3, 0.7), (1e6, 1e-3)])
def test_event_on_time_alone_is_located_to_rounding(t0, h):
    """Illinois on g = T - t. At t = 1e6 the computed g is a staircase of rounding steps
    (ulp(1e6) = 1.2e-10 in t, 1.2e-7 of the step) and exactly zero over a stretch: the
    search must still close its bracket on the far side of that stretch (it once crept
    from the first exact zero in half-tolerance steps and gave up 1e-6 of a step late)."""
    from vedapy.numerics.event_location import illinois as _illinois
    T = t0 + 0.37 * h
    sys = (np.array([T]), np.zeros(1, dtype=np.int64))
    F = np.zeros((7, 1))
    y = np.zeros(1)
    ys = np.zeros(1)
    g = np.zeros(1)
    b = _illinois(_clock_switch, F, y, t0, h, sys, 0, 1, ys, g, 0.25, T - (t0 + 0.25 * h), 0.5,
                  T - (t0 + 0.5 * h), 1e-15)
    assert T - (t0 + b * h) <= 0.0                          # on the new branch's side
    assert (t0 + b * h) - T <= 1e-15 * h + 2 * np.spacing(T)   # and no further than tol
    assert sys[1][0] <= 60, sys[1][0]                       # a secant step and a bisection at most


@nb.njit
def _smooth_switch(t, ys, sys, g):
    """g = (r - th)(1 + k th) + q (r - th)^3 on the step fraction th = ys[0] (the dense
    output below interpolates y = th exactly); counts calls."""
    sys[1][0] += 1
    r, k, q = sys[0][0], sys[0][1], sys[0][2]
    d = r - ys[0]
    g[0] = d * (1.0 + k * ys[0]) + q * d * d * d


def test_illinois_closes_its_bracket_in_few_evaluations():
    """Smooth zeros are located to 1e-15 of a step in about 7 evaluations, 10 at most
    (21.5 on average on these roots before the search closed its bracket once the zero
    was found: the last ulps took bisection steps)."""
    from vedapy.numerics.event_location import illinois as _illinois
    rng = np.random.default_rng(3)
    F = np.zeros((7, 1))
    F[0, 0] = 1.0          # dense output y(th) = th
    counts = []
    for _ in range(500):
        r = rng.uniform(0.3, 0.7)
        sys = (np.array([r, rng.uniform(-0.5, 2.0), rng.uniform(-2.0, 2.0)]), np.zeros(1, dtype=np.int64))
        a, b = r - rng.uniform(0.01, 0.25), r + rng.uniform(0.01, 0.25)
        g = np.zeros(1)
        ga = _g_at_value(_smooth_switch, F, a, sys, g)
        gb = _g_at_value(_smooth_switch, F, b, sys, g)
        sys[1][0] = 0
        th = _illinois(_smooth_switch, F, np.zeros(1), 0.0, 1.0, sys, 0, 1, np.zeros(1), g, a, ga, b, gb, 1e-15)
        assert 0.0 <= th - r <= 1e-15 + 2 * np.spacing(r), (th, r)
        counts.append(sys[1][0])
    assert np.mean(counts) < 8 and max(counts) <= 10, (np.mean(counts), max(counts))


def _g_at_value(switches, F, th, sys, g):
    from vedapy.numerics.event_location import _g_at
    return _g_at(switches, F, np.zeros(1), th, 0.0, 1.0, sys, 0, 1, np.zeros(1), g)


@pytest.mark.parametrize("method", ["dop853", "radau"])
def test_step_memory_cuts_rejections_at_equal_accuracy(method):
    """With the step memory, each period's step sizes cap the next period's proposals at
    the same phase: on a tapping oscillator in steady state the rejected trials (set by
    the corners at entry and exit) fall to a fraction, the evaluations drop, and the
    result is as accurate as without it (the error control is the same)."""
    n = 80
    runs = {}
    for mem in (False, True):
        for rtol in (1e-9, 1e-13):
            status, _, quad, mon_out, _, _, stats = run_osc(
                0.5, 50.0, n, rtol, y0=(0.0, 0.0), method=method, kind=DRIVEN_HERTZ, extra=(0.1, 0.1),
                step_memory=mem)
            assert status == OK
            assert mon_out[-1, 1] == 2            # one tap per period: in and out
            runs[mem, rtol] = (quad[-20:, 0].copy(), stats.copy())
    ref = runs[False, 1e-13][0]
    err_plain = np.abs(runs[False, 1e-9][0] - ref).max()
    err_memory = np.abs(runs[True, 1e-9][0] - ref).max()
    assert np.abs(runs[True, 1e-13][0] - ref).max() < 1e-11
    assert err_memory < max(2.0 * err_plain, 1e-9), (err_memory, err_plain)
    # measured: DOP853 851 -> 591 rejected trials, 46,293 -> 43,587 evaluations; Radau
    # (whose Newton iterations dominate its cost) 858 -> 679 and 312,376 -> 311,014
    rejected, evaluations = {"dop853": (0.8, 0.97), "radau": (0.85, 1.0)}[method]
    plain, memory = runs[False, 1e-9][1], runs[True, 1e-9][1]
    assert memory[2] < rejected * plain[2], (memory[2], plain[2])
    assert memory[0] <= evaluations * plain[0], (memory[0], plain[0])


def test_step_memory_costs_little_on_an_irregular_orbit():
    """Driven hard (force 0.5, Q = 50) against a wall at the rest position, the oscillator
    taps two to four times per period, never the same way twice: the previous period
    predicts nothing, and the memory switches itself off within a period at its first
    wrong prediction (MEMORY_MISS). Without that check it cost 1.8x the evaluations here;
    measured with it: 178,539 -> 187,609 (+5 %)."""
    counts = {}
    for mem in (False, True):
        status, _, _, mon_out, _, _, stats = run_osc(
            0.0, 200.0, 200, 1e-9, y0=(0.0, 0.0), kind=DRIVEN_HERTZ, extra=(0.5, 0.02), step_memory=mem)
        assert status == OK
        assert len(set(mon_out[-20:, 1])) > 1      # the number of events varies per period
        counts[mem] = stats[0]
    assert counts[True] < 1.12 * counts[False], counts


def test_step_memory_carries_over_between_calls():
    """The memory lives in the Integrator's work array: a tapping cantilever (DMT sample,
    Z = 25 nm, A0 = 30 nm) integrated for 30 drive periods in one call and in three calls
    of 10 takes the same steps and gives bit-identical cycle integrals; without the
    memory the same motion is integrated with more rejected trials."""
    from vedapy.cantilever import modal_forcing, modal_properties
    from vedapy.config.sample import build_sample
    from vedapy.engine.build import ZProgram, build_engine
    from vedapy.engine.run import Integrator

    def integrator(repeating):
        modes = modal_properties(1, 40.0, 350e3, 100.0)
        forcing = modal_forcing("acoustic", modes, 350e3, 30e-9)
        sample = build_sample({"model": "dmt", "tip_radius": "10 nm", "youngs_modulus": "1 GPa"})
        setup = build_engine(modes, forcing, sample, ZProgram(25e-9), time_scale=2 * math.pi * 350e3,
                             length_scale=30e-9, harmonic_frequencies=[350e3])
        return Integrator(setup, 2 * math.pi, repeating=repeating)

    whole = integrator(True)
    q_whole = whole.advance(30).quad
    parts = integrator(True)
    q_parts = np.vstack([parts.advance(10).quad for _ in range(3)])
    np.testing.assert_array_equal(q_parts, q_whole)
    for key in ("steps", "rejected_steps", "events"):    # (each call evaluates f at its start)
        assert parts.counters()[key] == whole.counters()[key]
    assert whole.counters()["events"] >= 58          # it taps (in and out) every period
    plain = integrator(False)
    plain.advance(30)
    assert whole.counters()["rejected_steps"] < plain.counters()["rejected_steps"]


@pytest.mark.parametrize("method", ["dop853", "radau"])
@pytest.mark.parametrize("step_memory", [False, True])
def test_paused_calls_reproduce_one_call_exactly(method, step_memory):
    """A loop that pauses every 7 trial steps (Ctrl-C and progress between calls) and is
    called again goes on exactly where it stopped: the same steps, events, quadratures,
    monitors and time histories, bit for bit, as one uninterrupted call."""
    whole = run_osc(0.5, 50.0, 6, 1e-9, method=method, step_memory=step_memory)
    calls = []
    paused = run_osc(0.5, 50.0, 6, 1e-9, method=method, step_memory=step_memory, budget=7,
                     calls=calls)
    n_trials = whole[6][1] + whole[6][2]
    assert calls[0] >= n_trials // 7          # it did pause, about once per 7 trials
    assert paused[0] == whole[0] == OK
    for a, b in zip(whole[1:], paused[1:]):
        assert np.array_equal(a, b)


def _run_acting(action, n_periods, on_stop=None):
    """The free oscillator (x = cos t) against a zero-stiffness wall at x = -0.5, whose
    events return `action`; on EVENT_STOP, on_stop(fp, t) is called and the loop resumed."""
    from vedapy.numerics.integrate import ACT_CONTINUE  # noqa: F401  (documents the codes)
    from vedapy.numerics.status import EVENT_STOP
    y = np.array([1.0, 0.0, 0.0, 0.0])
    sys = system(ACTING, [0.0, 0.5, float(action)])
    fp, log = sys[0], sys[2]
    quad = np.zeros((n_periods, 2))
    mon_out = np.zeros((n_periods, 2))
    stats = np.zeros(4, dtype=np.int64)
    work = work_array(4, 1)
    stops = []
    status = PAUSED
    while status in (PAUSED, EVENT_STOP):
        status, t, h = loop(
            "dop853", y, 0.0, 0.1, 2 * math.pi, n_periods, sys, n_state=4, rtol=1e-10,
            atol=np.full(2, 1e-13), quad=quad, mon=np.zeros(2), mon_out=mon_out,
            hist_index=-np.ones(n_periods, dtype=np.int64), hist=np.zeros((1, 8, 2)),
            stats=stats, work=work, stiff=np.zeros(1))
        if status == EVENT_STOP:
            stops.append(t)
            on_stop(fp, t)
    return status, y, quad, log[1:int(log[0]) + 1], stops


def test_an_event_can_end_the_period():
    """ACT_END_PERIOD: each period ends at the wall's first event, the next starts there and
    lasts a full period unless an event ends it earlier: the periods' quadratures of the
    time spent on the wall side (x < -c) are then exact functions of the event times."""
    from vedapy.numerics.integrate import ACT_END_PERIOD
    status, y, quad, events, _ = _run_acting(ACT_END_PERIOD, 3)
    assert status == OK
    t1 = math.acos(-0.5)                 # x = cos t reaches -0.5 (entering the wall branch)
    # period 0 ends at t1 (no time in branch 1), period 1 at the exit 2 pi - t1 (all of it
    # in branch 1), period 2 at the next entry 2 pi + t1
    assert np.allclose(events, [t1, 2 * math.pi - t1, 2 * math.pi + t1], atol=1e-10)
    assert np.allclose(quad[:, 1], [0.0, 2 * math.pi - 2 * t1, 0.0], atol=1e-9)
    # the x cos t quadrature of each period: int cos^2 over its span
    spans = [(0.0, t1), (t1, 2 * math.pi - t1), (2 * math.pi - t1, 2 * math.pi + t1)]
    exact = [0.5 * (b - a) + 0.25 * (math.sin(2 * b) - math.sin(2 * a)) for a, b in spans]
    assert np.allclose(quad[:, 0], exact, atol=1e-9)


def test_a_stopped_event_lets_the_caller_change_the_system():
    """ACT_STOP: the loop returns EVENT_STOP at the event; the caller stiffens the wall
    (fp[0]) and calls again: the run goes on from the event, with the new wall."""
    from vedapy.numerics.integrate import ACT_CONTINUE, ACT_STOP

    def stiffen(fp, t):
        fp[0] = 50.0
        fp[2] = ACT_CONTINUE     # (only the first event stops)
    status, y, quad, events, stops = _run_acting(ACT_STOP, 2, on_stop=stiffen)
    assert status == OK
    assert stops == pytest.approx([math.acos(-0.5)], abs=1e-10)
    # the same as a run whose wall is stiff from the start (the first entry is the same)
    ref = run_osc(0.5, 50.0, 2, 1e-10)
    assert np.allclose(quad, ref[2], atol=1e-8)
    assert np.allclose(events, ref[4], atol=1e-9)
