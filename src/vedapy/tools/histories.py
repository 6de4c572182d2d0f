"""Time histories: which integrated periods of each output window are sampled, and the
histories they make (manual III A 1; VEDA's scan tools' histories at X points).

One mechanism serves every tool. The engine integrates a window period by period (a
drive cycle; contact-scan: the whole output window) and samples the periods it is asked
to at ``per_unit`` equally spaced times each (engine.run.Integrator.advance). A history
is a range of that sample grid: ``HistorySampler`` holds the histories being recorded,
``advance_window`` integrates one output window sampling exactly the periods that hold
samples of them (in as few calls as the engine needs: it samples the leading periods of
a call) and hands each history its samples and its periods' integrals. What starts a
history is the tool's trigger:

* approach and retract (``HistoryRecorder``): a requested A/A0 is *crossed* between two
  consecutive output windows when A/A0 passes it in the direction of travel: from
  A/A0 >= r to A/A0 < r on an approach (the amplitude falls), from A/A0 <= r to
  A/A0 > r on a retract (it rises). Like VEDA, the history starts with the window after
  the one that crossed (the crossing is known only at its end) and takes ``cycles``
  drive cycles, over as many windows as it needs. A curve that starts beyond r (the
  first window already below r on an approach) has not crossed it: the history waits
  for a later crossing (the amplitude may come back and cross, e.g. across a bistable
  jump) or is not recorded. Each ratio is recorded once, at its first crossing.
* scans (``ScanHistories``): a requested x is reached on the trace line; its position
  is known before the run, so the history starts there (VEDA: at the first step past x;
  here at the next sample of the grid that a history may start on: the next drive cycle
  of an AM scan, the next sample of a contact scan) and takes ``cycles`` cycles.

Every approach history is labelled with the A/A0 its data satisfy: the first-harmonic
Fourier amplitude over the history's own cycles (observables.window_observables, the same
integral as a point of the curve) divided by A0; the requested ratio is kept beside it.
Ratios not recorded are listed, with the reason, in the result's attributes and in a
ResultWarning; so is a history that the end of the run cut short.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..config.errors import ConfigError
from ..engine.run import PeriodRecord
from ..notices import ResultWarning, warn
from ..observables import window_observables
from ..results.dataset import History
from ..units import format_length_nm as nm
from .common import whole_cycles

__all__ = ["HistorySampler", "advance_window", "HistoryRecorder", "SampleGrid", "ScanHistories",
           "check_scan_histories"]


@dataclass
class Recording:
    """A history being recorded: samples [start, start + n) of the grid of `per_unit`
    samples per integrated period, what it was asked for (`info`), and what it has got."""

    start: int
    n: int
    info: dict
    samples: list = field(default_factory=list)     # (k, width) blocks, in time order
    quad: list = field(default_factory=list)        # the integrals of the periods it spans
    mon: list = field(default_factory=list)
    taken: int = 0

    @property
    def end(self) -> int:
        return self.start + self.n

    def flat(self) -> np.ndarray:
        return np.concatenate(self.samples, axis=0)


class HistorySampler:
    """The histories being recorded on a grid of `per_unit` samples per integrated period."""

    def __init__(self, per_unit: int):
        self.per_unit = int(per_unit)
        self.active: list[Recording] = []
        self.done: list[Recording] = []

    def add(self, start: int, n: int, **info) -> Recording:
        rec = Recording(int(start), int(n), info)
        self.active.append(rec)
        return rec

    def sampled(self, first: int, n: int) -> np.ndarray:
        """Which of the periods first .. first + n - 1 hold samples of active histories."""
        mask = np.zeros(n, dtype=bool)
        pu = self.per_unit
        for h in self.active:
            lo = max(h.start // pu, first)
            hi = min((h.end - 1) // pu + 1, first + n)
            if lo < hi:
                mask[lo - first:hi - first] = True
        return mask

    def take(self, first: int, units, rows, quad, mon) -> None:
        """Give the active histories their samples of the sampled periods (`units`, with
        their sample rows), and the integrals of those periods."""
        pu = self.per_unit
        for u, block in zip(units, rows):
            g = first + u
            for h in list(self.active):
                lo, hi = max(h.start, g * pu) - g * pu, min(h.end, (g + 1) * pu) - g * pu
                if lo >= hi:
                    continue
                h.samples.append(block[lo:hi])
                h.quad.append(quad[u])
                h.mon.append(mon[u])
                h.taken += hi - lo
                if h.taken == h.n:
                    self.active.remove(h)
                    self.done.append(h)


def advance_window(integ, n: int, sampler: HistorySampler | None, first: int) -> PeriodRecord:
    """Integrate the n periods of an output window (periods first .. first + n - 1 of the
    sampler's grid), sampling those that hold samples of its active histories; the
    window's record (its integrals and monitors per period; history None). A window with
    nothing to sample is one plain call, exactly as without histories."""
    mask = sampler.sampled(first, n) if sampler is not None else np.zeros(n, dtype=bool)
    if not mask.any():
        return integ.advance(n)
    # one call per run of sampled periods (the engine samples a call's leading periods),
    # each running on to the next run; a first call before the first run if it starts later
    starts = [i for i in range(n) if mask[i] and (i == 0 or not mask[i - 1])]
    bounds = sorted({0, *starts, n})
    quads, mons, units, rows = [], [], [], []
    for a, b in zip(bounds[:-1], bounds[1:]):
        lead = 0
        while a + lead < b and mask[a + lead]:
            lead += 1
        if lead:
            rec = integ.advance(b - a, history_periods=lead, samples_per_period=sampler.per_unit)
            units += range(a, a + lead)
            rows += list(rec.history[:lead])
        else:
            rec = integ.advance(b - a)
        quads.append(rec.quad)
        mons.append(rec.mon)
    quad, mon = np.concatenate(quads), np.concatenate(mons)
    sampler.take(first, units, rows, quad, mon)
    return PeriodRecord(quad, mon, None)


class HistoryRecorder:
    """The approach's trigger: a history starts after the window in which A/A0 crossed a
    requested ratio in the direction of travel (module docstring).

    Per window: ``advance_window(integ, cycles, recorder.sampler, first_cycle)``, then
    ``observe(amplitude_ratio, z_next, next_cycle)`` with the window's A/A0, the Z and the
    cycle at which the next window starts. ``finish()`` returns the histories and the
    ratios not recorded.
    """

    def __init__(self, requested, cycles: int, falling: bool, setup, free_amplitude: float,
                 period: float, samples_per_cycle: int):
        self.waiting = sorted(set(requested), reverse=falling)   # in the order they are met
        self.cycles, self.falling = int(cycles), bool(falling)
        self.setup, self.a0, self.period = setup, float(free_amplitude), float(period)
        self.sampler = HistorySampler(samples_per_cycle)
        self.first = self.previous = None
        self.extreme = math.nan          # smallest (approach) or largest (retract) A/A0 met

    def observe(self, ratio: float, z_next: float, next_cycle: int) -> None:
        """The window's A/A0: start a history for every waiting ratio it crossed."""
        if self.first is None:
            self.first = ratio
        better = ratio < self.extreme if self.falling else ratio > self.extreme
        if math.isnan(self.extreme) or better:
            self.extreme = ratio
        if self.previous is not None:
            pu = self.sampler.per_unit
            for r in list(self.waiting):
                if self._crossed(self.previous, ratio, r):
                    self.waiting.remove(r)
                    self.sampler.add(next_cycle * pu, self.cycles * pu, requested=r, z=z_next)
        self.previous = ratio

    def _crossed(self, before: float, after: float, r: float) -> bool:
        return before >= r > after if self.falling else before <= r < after

    def _history(self, h: Recording) -> History:
        quad, mon = np.stack(h.quad), np.stack(h.mon)
        amp = window_observables(self.setup, quad, mon, self.period)["harmonics"][0][0]
        return History(amp / self.a0, h.info["requested"], h.info["z"], np.stack(h.samples))

    def finish(self) -> tuple[list[History], list[tuple[float, str]]]:
        """(histories in the order they started, [(requested ratio, why not recorded)]);
        a ResultWarning for each ratio not recorded and each history cut short."""
        histories = [self._history(h) for h in self.sampler.done]
        missing = []
        for h in self.sampler.active:
            if h.samples:
                hist = self._history(h)
                histories.append(hist)
                warn(f"the time history at A/A0 = {h.info['requested']:g} (recorded at A/A0 = "
                     f"{hist.ratio:.4g}) has {hist.samples.shape[0]} of {self.cycles} cycles: "
                     "the run ended first", ResultWarning)
            else:
                missing.append((h.info["requested"], f"A/A0 crossed it only in the last output window "
                                f"(Z = {nm(h.info['z'])}); no cycles were left to record"))
        histories.sort(key=lambda hist: (hist.z, hist.requested), reverse=self.falling)
        word, side = ("fell below", "below") if self.falling else ("rose above", "above")
        sense = "smallest" if self.falling else "largest"
        for r in self.waiting:
            if self.first is not None and self._crossed(r, self.first, r):
                why = (f"A/A0 was already {side} it at the first output point "
                       f"({self.first:.4g}) and did not cross it again in the direction of travel")
            else:
                why = f"A/A0 never {word} it ({sense} A/A0 {self.extreme:.4g})"
            missing.append((r, why))
        for r, why in missing:
            warn(f"time history at A/A0 = {r:g} not recorded: {why}", ResultWarning)
        return histories, missing


# ------------------------------------------------------------------ scans


@dataclass(frozen=True)
class SampleGrid:
    """The time-history sample grid of a scan's trace line.

    ``per_unit`` samples per integrated period (an AM scan: a drive cycle, contact-scan:
    an output window), ``dt`` [s] apart from the line's start, the tip moving at
    ``speed`` [m/s]; ``total`` samples in the trace; ``cycle`` [s] the unit of
    output.time_histories.cycles (a drive cycle; contact-scan: 1/f_1); ``aligned``: a
    history starts on a period's first sample (whole drive cycles, so that its A/A0 is
    the Fourier integral over them).
    """

    per_unit: int
    dt: float
    speed: float
    total: int
    cycle: float
    aligned: bool

    def start(self, x: float) -> int:
        """The first sample at or after the tip reaches x (to rounding)."""
        step = self.per_unit if self.aligned else 1
        return whole_cycles(x / (self.speed * self.dt * step)) * step

    def length(self, cycles: int) -> int:
        return max(1, int(round(cycles * self.cycle / self.dt)))

    def x_at(self, sample: int) -> float:
        return self.speed * self.dt * sample


def check_scan_histories(cfg, grid: SampleGrid, unit: str, lines: int) -> None:
    """ConfigErrors for histories that the trace line cannot hold (naming the key, the
    value, the allowed range and the unit); UnusedSettingWarnings for the history keys
    when none is asked for. `lines`: the scan's lines (1: VEDA's single line)."""
    from .base import unused_setting
    th = cfg.output.time_histories
    if not th.x:
        none = "output.time_histories.x is empty"
        for key in ("cycles", "lines"):
            unused_setting(cfg, f"output.time_histories.{key}", f"no time history is requested ({none})")
        unused_setting(cfg, "simulation.points_per_cycle", f"it samples the time histories, and none "
                       f"is requested ({none})")
        return
    n_lines = lines
    bad = [j for j in th.lines if j >= n_lines]
    if bad:
        allowed = (f"0 to {n_lines - 1} (the image has scan.lines = {n_lines} lines, numbered from 0)"
                   if cfg.scan.lines else "[0] (the scan is a single line: scan.lines is not set)")
        raise ConfigError(f"output.time_histories.lines = {list(th.lines)} is out of range: allowed {allowed}")
    end = grid.x_at(grid.total)
    n = grid.length(th.cycles)
    if n > grid.total:
        whole = grid.total * grid.dt / grid.cycle
        raise ConfigError(f"output.time_histories.cycles = {th.cycles} is out of range: allowed up to "
                          f"{math.floor(whole + 1e-9)} {unit} (the whole trace line, {whole:.4g} {unit}, "
                          "less what lies before x)")
    for x in th.x:
        s = grid.start(x)
        if s >= grid.total:
            raise ConfigError(f"output.time_histories.x = {nm(x)} is out of range: allowed 0 to "
                              f"{nm(end)} (the trace line, scan.size = {nm(cfg.scan.size)}; its last "
                              "output window ends there)")
        if s + n > grid.total:
            left = (grid.total - s) * grid.dt / grid.cycle
            room = max(0.0, grid.x_at(grid.total - n))
            raise ConfigError(f"output.time_histories.cycles = {th.cycles} is out of range at "
                              f"output.time_histories.x = {nm(x)}: the trace line has {left:.4g} {unit} "
                              f"left after it; allowed up to {math.floor(left + 1e-9)} {unit}, or x up "
                              f"to {nm(room)} for {th.cycles} {unit}")


class ScanHistories:
    """The histories of one trace line at the requested x: a sampler on `grid` with a
    history started at each x (in the order met), and their labels when the line is done."""

    def __init__(self, grid: SampleGrid, xs, cycles: int, y: float):
        self.grid = grid
        self.sampler = HistorySampler(grid.per_unit)
        n = grid.length(cycles)
        for x in sorted(set(xs)):
            s = grid.start(x)
            self.sampler.add(s, n, requested_x=float(x), x=grid.x_at(s), y=float(y))

    def finish(self, label) -> list:
        """The recorded histories (results.dataset.ScanHistory), `label(recording)` giving
        each its label (A/A0 or mean deflection); all are complete (check_scan_histories)."""
        from ..results.dataset import ScanHistory
        if self.sampler.active:       # (a bug, not input: the check keeps them within the line)
            raise RuntimeError("a scan's time history ran past the end of its line")
        return [ScanHistory(h.info["requested_x"], h.info["x"], h.info["y"], label(h),
                            h.n * self.grid.dt / self.grid.cycle, h.flat()) for h in self.sampler.done]
