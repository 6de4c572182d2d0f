"""Python driver of the compiled loop: chunks, progress, cancellation, status."""
from __future__ import annotations

import threading
import time
from dataclasses import dataclass

import numpy as np

from ..numerics.integrate import (METHOD_DOP853, METHOD_RADAU, R_EVENT, R_PERIOD, R_T, ST_EVENTS,
                                  ST_REJECTED, ST_RHS, ST_STEPS, LoopRecord, loop_options,
                                  set_step_budget, work_array)
from ..numerics.radau import stiff_work
from .loop import afm_integrate_explicit, afm_integrate_implicit
from ..numerics.status import EVENT_STOP, PAUSED, check
from .build import EngineSetup
from .system import time_switches
from .zstage import z_position

__all__ = ["Integrator", "PeriodRecord"]


@dataclass
class PeriodRecord:
    """Per-period integrals and monitors of a run of consecutive periods."""

    quad: np.ndarray      # (n_periods, n_quadratures)
    mon: np.ndarray       # (n_periods, n_monitors(n_modes))
    history: np.ndarray | None   # (n_recorded_periods, samples, width) or None


METHODS = {"dop853": METHOD_DOP853, "radau": METHOD_RADAU}

# Each call of the compiled loop returns after a step budget that the driver tunes to
# take about CALL_SECONDS, whatever the parameters cost per step: Ctrl-C (which Python
# acts on only between calls) and the progress bar are never further away than that.
CALL_SECONDS = 0.1
FIRST_BUDGET = 2000            # trial steps of the first call (a few ms on any machine)
BUDGET_RANGE = (100, 10**8)
NOTE_AFTER_SECONDS = 1.0       # a first call that takes longer is compiling: say so


class Integrator:
    """Advances one engine setup period by period, keeping its state between calls.

    ``method``: "dop853" (explicit, 8th order; the default) or "radau" (implicit Radau
    IIA, 5th order, for stiff systems), both with the same event location and outputs.
    ``repeating``: the motion repeats from one period to the next (a driven cantilever),
    so each period's step sizes cap the next one's proposals (numerics.step_memory);
    False where a period is only an output interval or the drive is bimodal.
    """

    def __init__(self, setup: EngineSetup, period: float, *, rtol: float = 1e-8,
                 atol: float | None = None, max_steps: int = 10**9, t0: float = 0.0,
                 method: str = "dop853", repeating: bool = True, progress=None, on_stop=None,
                 period_name: str = "drive periods"):
        self.setup = setup
        self.period = float(period)
        self.rtol = float(rtol)
        self.atol = float(atol if atol is not None else rtol * 1e-3)
        # per-state absolute tolerances: nondimensional states share atol; a model's
        # internal variables (SI) scale it by their typical size
        self.atol_states = self.atol * setup.atol_scale
        self.max_steps = int(max_steps)
        self.t = float(t0)
        self.y = setup.y0.copy()
        self.h = self.period / 50.0
        self.stats = np.zeros(4, dtype=np.int64)
        self.mon = np.zeros(setup.layout.size("monitor"))
        self.work = work_array(setup.n_state, setup.n_switches, step_memory=repeating,
                               time_events=time_switches(setup.fp, setup.ip))
        self.method = METHODS[method]
        self.stiff = (stiff_work(setup.n_state, setup.quad_start) if self.method == METHOD_RADAU
                      else np.zeros(1))
        self.sys = setup.sys
        self.options = loop_options(
            n_ctrl=setup.quad_start, n_sw=setup.n_switch_states, n_comp=setup.n_switches,
            quad_start=setup.quad_start, rtol=self.rtol, atol=self.atol_states,
            max_steps=self.max_steps,
            ev_tol=1e-12 * 1e-9)     # ignore penetrations below 1e-12 nm
        self.periods_done = 0
        self.progress = progress     # receives update(periods), fractions included
        # on_stop(integrator, tau, component): the tool's part of an event that the system
        # hands back (ACT_STOP: a trigger); it may change the setup's parameters
        self.on_stop = on_stop
        self.period_name = period_name   # what a period is, for messages ("drive periods")
        self.budget = FIRST_BUDGET
        self._loop = afm_integrate_implicit if self.method == METHOD_RADAU else afm_integrate_explicit
        self._compile()

    def _compile(self) -> None:
        """Compile (or load from the cache) the loop now, with a call that integrates
        nothing, so that a progress bar started afterwards times the integration only."""
        s = self.setup
        # not yet compiled or loaded in this process: if that takes more than a second (a
        # compilation, not a load from the cache), say so while it runs, and when it is done
        note = getattr(self.progress, "note", None) if not self._loop.signatures else None
        timer = None
        if note is not None:
            timer = threading.Timer(NOTE_AFTER_SECONDS, note, args=(
                "vedapy: compiling the engine (the first run after installing; about a minute, "
                "cached for later runs) ...",))
            timer.daemon = True
            timer.start()
        start = time.perf_counter()
        try:
            nothing = LoopRecord(np.zeros((1, s.n_state - s.quad_start)), self.mon.copy(),
                                 np.zeros((1, self.mon.shape[0])), -np.ones(1, dtype=np.int64),
                                 np.zeros((1, 1, s.layout.size("history"))), self.stats.copy())
            self._loop(self.y.copy(), self.t, self.h, self.period, 0, self.sys, self.options,
                       nothing, self.work.copy(), self.stiff.copy())
        finally:
            if timer is not None:
                timer.cancel()
        seconds = time.perf_counter() - start
        if note is not None and seconds > NOTE_AFTER_SECONDS:
            note(f"vedapy: engine compiled in {seconds:.0f} s")

    def advance(self, n_periods: int, *, history_periods: int = 0,
                samples_per_period: int = 400) -> PeriodRecord:
        """Integrate n_periods; the first `history_periods` are sampled as time histories."""
        s = self.setup
        nq = s.n_state - s.quad_start
        quad = np.zeros((n_periods, nq))
        mon = np.zeros((n_periods, s.layout.size("monitor")))
        hist_index = -np.ones(n_periods, dtype=np.int64)
        nh = min(history_periods, n_periods)
        hist_index[:nh] = np.arange(nh)
        width = s.layout.size("history")
        hist = np.zeros((max(nh, 1), samples_per_period, width))
        rec = LoopRecord(quad, self.mon, mon, hist_index, hist, self.stats)
        reported = 0.0
        while True:      # calls of at most self.budget steps each, until the periods are done
            set_step_budget(self.work, self.budget)
            start = time.perf_counter()
            status, t, h = self._loop(self.y, self.t, self.h, self.period, n_periods, self.sys,
                                      self.options, rec, self.work, self.stiff)
            self._tune_budget(time.perf_counter() - start)
            if status == EVENT_STOP and self.on_stop is not None:
                # an event for the tool (a trigger): it acts, the loop goes on from there
                self.on_stop(self, t, int(self.work[-1, R_EVENT]))
                continue
            if status != PAUSED:
                break
            k = self.work[-1, R_PERIOD]
            done = k + (self.work[-1, R_T] - (self.t + k * self.period)) / self.period
            reported = self._report(done, reported)
        self.t, self.h, t_call = t, h, self.t
        check(status, f"at t = {t / s.time_scale:.6g} s, after "
                      f"{self.periods_done + int((t - t_call) / self.period)} {self.period_name}")
        self._report(n_periods, reported)
        self.periods_done += n_periods
        return PeriodRecord(quad, mon, hist if nh else None)

    def _tune_budget(self, seconds: float) -> None:
        """Scale the step budget so that the next call takes about CALL_SECONDS."""
        if seconds > 0.0:
            scaled = self.budget * min(4.0, max(0.25, CALL_SECONDS / seconds))
            self.budget = int(min(BUDGET_RANGE[1], max(BUDGET_RANGE[0], scaled)))

    def _report(self, done: float, reported: float) -> float:
        """Tell the progress sink of the periods completed since the last report."""
        if self.progress is not None and done > reported:
            self.progress.update(done - reported)
        return max(done, reported)

    def z_now(self) -> float:
        """Z [m] at the current time."""
        return float(z_position(self.t, self.setup.fp)[0]) * self.setup.length_scale

    def counters(self) -> dict:
        return {"rhs_evaluations": int(self.stats[ST_RHS]), "steps": int(self.stats[ST_STEPS]),
                "rejected_steps": int(self.stats[ST_REJECTED]), "events": int(self.stats[ST_EVENTS])}
