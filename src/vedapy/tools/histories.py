"""Time histories at requested amplitude ratios along an approach or retract (manual III A 1).

A requested ratio r is *crossed* between two consecutive output windows when A/A0 passes
it in the direction of travel: from A/A0 >= r to A/A0 < r on an approach (the amplitude
falls), from A/A0 <= r to A/A0 > r on a retract (it rises). Like VEDA, the history starts
with the window after the one that crossed (the crossing is known only at its end) and
takes ``cycles`` drive cycles, over as many windows as it needs. A curve that starts
beyond r (the first window already below r on an approach) has not crossed it: the
history waits for a later crossing (the amplitude may come back and cross, e.g. across a
bistable jump) or is not recorded. Each ratio is recorded once, at its first crossing.

Every history is labelled with the A/A0 its data satisfy: the first-harmonic Fourier
amplitude over the history's own cycles (observables.window_observables, the same
integral as a point of the curve) divided by A0; the requested ratio is kept beside it.
Ratios not recorded are listed, with the reason, in the result's attributes and in a
ResultWarning; so is a history that the end of the run cut short.
"""
from __future__ import annotations

import math

import numpy as np

from ..notices import ResultWarning, warn
from ..observables import window_observables
from ..results.dataset import History
from ..units import format_length_nm as nm

__all__ = ["HistoryRecorder"]


class _Active:
    """A history being recorded: its request, its start and the cycles taken so far."""

    def __init__(self, requested: float, z: float, cycles: int):
        self.requested, self.z, self.remaining = requested, z, cycles
        self.samples, self.quad, self.mon = [], [], []


class HistoryRecorder:
    """Decides which cycles of each output window are sampled as time histories.

    Per window: ``cycles_wanted()`` before advancing the integrator (the leading cycles
    of the window to sample), ``take(record)`` with the window's PeriodRecord, then
    ``observe(amplitude_ratio, z_next)`` with the window's A/A0 and the Z at which the
    next window starts. ``finish()`` returns the histories and the ratios not recorded.
    """

    def __init__(self, requested, cycles: int, falling: bool, setup, free_amplitude: float,
                 period: float):
        self.waiting = sorted(set(requested), reverse=falling)   # in the order they are met
        self.cycles, self.falling = int(cycles), bool(falling)
        self.setup, self.a0, self.period = setup, float(free_amplitude), float(period)
        self.active: list[_Active] = []
        self.done: list[History] = []
        self.first = self.previous = None
        self.extreme = math.nan          # smallest (approach) or largest (retract) A/A0 met

    def cycles_wanted(self) -> int:
        return max((h.remaining for h in self.active), default=0)

    def take(self, record) -> None:
        """Give the active histories their leading cycles of the window just integrated."""
        for h in list(self.active):
            k = min(h.remaining, record.quad.shape[0])
            h.samples.append(record.history[:k])
            h.quad.append(record.quad[:k])
            h.mon.append(record.mon[:k])
            h.remaining -= k
            if h.remaining == 0:
                self.active.remove(h)
                self.done.append(self._history(h))

    def observe(self, ratio: float, z_next: float) -> None:
        """The window's A/A0: start a history for every waiting ratio it crossed."""
        if self.first is None:
            self.first = ratio
        better = ratio < self.extreme if self.falling else ratio > self.extreme
        if math.isnan(self.extreme) or better:
            self.extreme = ratio
        if self.previous is not None:
            for r in list(self.waiting):
                if self._crossed(self.previous, ratio, r):
                    self.waiting.remove(r)
                    self.active.append(_Active(r, z_next, self.cycles))
        self.previous = ratio

    def _crossed(self, before: float, after: float, r: float) -> bool:
        return before >= r > after if self.falling else before <= r < after

    def _history(self, h: _Active) -> History:
        quad, mon = np.concatenate(h.quad), np.concatenate(h.mon)
        amp = window_observables(self.setup, quad, mon, self.period)["harmonics"][0][0]
        return History(amp / self.a0, h.requested, h.z, np.concatenate(h.samples, axis=0))

    def finish(self) -> tuple[list[History], list[tuple[float, str]]]:
        """(histories in the order they started, [(requested ratio, why not recorded)]);
        a ResultWarning for each ratio not recorded and each history cut short."""
        histories = list(self.done)
        missing = []
        for h in self.active:
            if h.samples:
                hist = self._history(h)
                histories.append(hist)
                warn(f"the time history at A/A0 = {h.requested:g} (recorded at A/A0 = "
                     f"{hist.ratio:.4g}) has {hist.samples.shape[0]} of {self.cycles} cycles: "
                     "the run ended first", ResultWarning)
            else:
                missing.append((h.requested, f"A/A0 crossed it only in the last output window "
                                f"(Z = {nm(h.z)}); no cycles were left to record"))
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
