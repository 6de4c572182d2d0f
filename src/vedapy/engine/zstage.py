"""The Z stage block: Z(tau) as a program of segments between knots, plus a trigger.

Z is the rest separation of the tip from the undeformed sample (nondimensional, / Lambda;
time tau = Omega t). The program is a table of at most MAX_SEGMENTS segments, each from
its start knot tau_k to the next one's (the last one lasts for ever):

    polynomial:  Z = a + s (b + c s),     dZ/dtau = b + 2 c s        (s = tau - tau_k)
    sine:        Z = a + b sin(c s),      dZ/dtau = b c cos(c s)

which covers holds, ramps, the parabolic turnaround of a rounded triangle (the speed
goes linearly from v to -v) and sinusoidal curves; a controller adds its output
(Z_OFFSET, set at its sample events) on top. The knots are switching functions of the
engine (tau_(k+1) - tau), so no integration step spans one, and the event moves to the
next segment.

The trigger (force-distance's triggered curves) is a switching function on the
observed deflection u: armed, it fires when u reaches Z_TRIGGER; the event disarms it
and hands the moment to the tool (the integrate loop's ACT_STOP), which rewrites the
program from there (:func:`reverse_at`): the protocol lives in the tool, the engine
only locates the moment exactly.

Everything the block keeps is in fp, from Z_FP on (a tool may rewrite the table between
calls of the loop: the compiled code reads it at every evaluation).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..numerics.jit import kernel

__all__ = ["ZProgram", "pack_program", "reverse_at", "arm_trigger", "segment", "current_segment",
           "last_segment", "z_position", "Z_FP", "Z_END", "MAX_SEGMENTS", "SEG_POLY", "SEG_SINE"]

SEG_POLY, SEG_SINE = 0, 1
MAX_SEGMENTS = 8
SEG_WIDTH = 5                      # tau_k, kind, a, b, c
# the block's part of fp
Z_FP = 2                           # (after FP_LAMBDA, FP_OMEGA)
Z_TRIGGER = Z_FP                   # trigger level of the observed deflection (nondim)
Z_ARMED = Z_FP + 1                 # 1.0: the trigger is armed
Z_OFFSET = Z_FP + 2                # a controller's output, added to the program (nondim)
Z_CUR = Z_FP + 3                   # the current segment
Z_COUNT = Z_FP + 4                 # segments in the table
Z_SEGS = Z_FP + 5                  # the table: MAX_SEGMENTS x SEG_WIDTH
Z_END = Z_SEGS + MAX_SEGMENTS * SEG_WIDTH
NO_KNOT = 1e300


@kernel(inline=True)
def z_position(t, fp):
    """Z(tau) and dZ/dtau (nondim) of the program, plus the controller's offset."""
    b = Z_SEGS + SEG_WIDTH * int(fp[Z_CUR])
    s = t - fp[b]
    if fp[b + 1] == SEG_SINE:
        w = fp[b + 4]
        return fp[b + 2] + fp[b + 3] * math.sin(w * s) + fp[Z_OFFSET], fp[b + 3] * w * math.cos(w * s)
    return fp[b + 2] + s * (fp[b + 3] + fp[b + 4] * s) + fp[Z_OFFSET], fp[b + 3] + 2.0 * fp[b + 4] * s


@kernel(inline=True)
def z_switch(t, u, fp):
    """>= 0 until the program's next knot and, when armed, until u reaches the trigger."""
    k = int(fp[Z_CUR]) + 1
    g = fp[Z_SEGS + SEG_WIDTH * k] - t if k < fp[Z_COUNT] else 1.0
    if fp[Z_ARMED] == 1.0:
        g = min(g, fp[Z_TRIGGER] - u)
    return g


@kernel(inline=True)
def z_on_event(t, u, fp) -> bool:
    """At a zero of z_switch: the next segment, or the trigger (disarmed; returns True,
    for the tool to act on)."""
    k = int(fp[Z_CUR]) + 1
    to_knot = fp[Z_SEGS + SEG_WIDTH * k] - t if k < fp[Z_COUNT] else NO_KNOT
    if fp[Z_ARMED] == 1.0 and fp[Z_TRIGGER] - u <= to_knot:
        fp[Z_ARMED] = 0.0
        return True
    fp[Z_CUR] = k
    return False


@dataclass(frozen=True)
class ZProgram:
    """The Z (base) program [m, m/s, s].

    kind 'ramp': Z = z0 + velocity (t - t_start) after t_start.
    kind 'triangle': the ramp until the reversal, at ``reverse_at`` [s] or when the
    observed deflection exceeds ``trigger`` [m]; then back at -velocity, through a
    parabolic turnaround of ``rounding`` [s] (0: instant).
    kind 'sine': Z = z0 + amplitude sin(pi rate (t - t_start)), rate [curves/s].
    Before t_start, Z is held at z0.
    """

    z0: float
    velocity: float = 0.0
    t_start: float = 0.0
    kind: str = "ramp"
    reverse_at: float = math.inf
    trigger: float | None = None
    rounding: float = 0.0
    amplitude: float = 0.0
    rate: float = 0.0

    def segments(self, length_scale: float, time_scale: float) -> list[tuple]:
        """The program as segments (tau_k, kind, a, b, c), nondimensional."""
        lam, om = length_scale, time_scale
        z0, v, tz = self.z0 / lam, self.velocity / (lam * om), self.t_start * om
        hold = (0.0, SEG_POLY, z0, 0.0, 0.0)
        if self.kind == "sine":
            return [hold, (tz, SEG_SINE, z0, self.amplitude / lam, math.pi * self.rate / om)]
        segs = [hold, (tz, SEG_POLY, z0, v, 0.0)]
        if self.kind == "triangle" and math.isfinite(self.reverse_at):
            t_rev = self.reverse_at * om
            segs += turnaround(z0 + v * (t_rev - tz), v, t_rev, self.rounding * om)
        return segs


def turnaround(z_rev: float, v: float, t_rev: float, t_round: float) -> list[tuple]:
    """The segments of a reversal at tau t_rev, Z z_rev, speed v (nondim): the speed goes
    linearly to -v over t_round (a parabola), then the retract at -v."""
    if t_round <= 0.0:
        return [(t_rev, SEG_POLY, z_rev, -v, 0.0)]
    c = -v / t_round
    z_back = z_rev + t_round * (v + c * t_round)     # the parabola's end, as z_position has it
    return [(t_rev, SEG_POLY, z_rev, v, c), (t_rev + t_round, SEG_POLY, z_back, -v, 0.0)]


def pack_program(fp: np.ndarray, segments: list, trigger: float | None = None) -> None:
    """Write a program (segments as from ZProgram.segments) and its trigger level
    (nondim; None: no trigger) into fp, starting at the first segment (disarmed)."""
    if not 1 <= len(segments) <= MAX_SEGMENTS:
        raise ValueError(f"a Z program has 1 to {MAX_SEGMENTS} segments, got {len(segments)}")
    fp[Z_SEGS:Z_END] = 0.0
    for k, seg in enumerate(segments):
        fp[Z_SEGS + SEG_WIDTH * k:Z_SEGS + SEG_WIDTH * (k + 1)] = seg
    fp[Z_COUNT] = len(segments)
    fp[Z_CUR] = 0
    fp[Z_TRIGGER] = trigger if trigger is not None else 0.0
    fp[Z_ARMED] = 0.0


def arm_trigger(fp: np.ndarray, armed: bool = True) -> None:
    fp[Z_ARMED] = 1.0 if armed else 0.0


def current_segment(fp: np.ndarray) -> int:
    return int(fp[Z_CUR])


def last_segment(fp: np.ndarray) -> int:
    return int(fp[Z_COUNT]) - 1


def segment(fp: np.ndarray, k: int) -> tuple:
    """Segment k of the program: (tau_k, kind, a, b, c), nondim."""
    return tuple(float(v) for v in fp[Z_SEGS + SEG_WIDTH * k:Z_SEGS + SEG_WIDTH * (k + 1)])


def reverse_at(fp: np.ndarray, t: float, t_round: float) -> tuple[float, float]:
    """Rewrite the program after the current segment (a ramp) so that it reverses at tau
    t (the trigger's moment) through a turnaround of t_round; returns (tau, Z) of the
    reversal (nondim)."""
    k = current_segment(fp)
    b = Z_SEGS + SEG_WIDTH * k
    if fp[b + 1] != SEG_POLY:
        raise ValueError("a reversal needs a ramp (polynomial segment) to reverse")
    s = t - fp[b]
    z_rev = fp[b + 2] + s * (fp[b + 3] + fp[b + 4] * s)
    v = fp[b + 3] + 2.0 * fp[b + 4] * s
    segs = [segment(fp, j) for j in range(k + 1)]
    segs += turnaround(z_rev, v, t, t_round)
    cur = k
    pack_program(fp, segs, fp[Z_TRIGGER])
    fp[Z_CUR] = cur + 1            # the reversal starts now
    return t, z_rev
