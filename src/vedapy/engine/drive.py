"""The drive block: each drive's phase phi_j(tau) and frequency omega_j(tau).

The drive force of mode i is F_ij cos(phi_j + phi_ij) and an acoustic drive's base
motion y_j cos(phi_j) (manual eq. 103-111), with the phase

    phi_j' = omega_j(tau)        (nondim: omega_j / Omega, tau = Omega t)

and omega_j from

* a constant (what the engine is built with);
* a program: segments from knots tau_k on, omega = omega_k + rate_k (tau - tau_k) (a
  hold, a linear chirp; several holds make a stair). The knots are switching functions
  of the engine (``drive_switch``), so no step spans a change of the frequency law;
* a sampled controller (FM's PLL): ``set_frequency`` at its sample, held until its
  next sample or the program's next knot (engine.clock's CK_DRIVE_FREQ is the slot a
  controller writes; the system applies it at the sample).

omega is therefore piecewise linear in tau, and the phase is kept in closed form: from
the *anchor* (tau_a, phi_a, omega_a, rate_a), the last moment the law changed,

    phi(tau) = phi_a + s (omega_a + rate_a s / 2),   omega(tau) = omega_a + rate_a s,

with s = tau - tau_a. Every change moves the anchor with phi continuous (its whole
cycles removed exactly: ~1e-16 rad a change): the phase is exact to rounding,
integrated by nothing and outside the step-size control by construction. A constant drive never moves its anchor, so its
phase is omega tau, as the drive's has always been. (A frequency that were a continuous
function of the ODE state, an analog PLL, would need phi as an ODE state; VEDA's PLL
is sampled.)

The right-hand side reads no phase: the engine carries cos phi_j, sin phi_j as ODE
states (engine.system ``drive_trig``: c' = -omega s, s' = omega c), reset to cos phi,
sin phi at every period end (the largest correction so far is kept in DR_TRIG_ERR).

Output windows at the drive's cycles: with ``end_periods_at_cycles``, the loop's
periods end where phi_0 = 2 pi k (a switching function, ACT_END_PERIOD), so that each
period is one cycle of a drive whose frequency changes. The loop's nominal period must
then exceed the longest cycle (the earlier of the two ends a period). Each period's
length and mean frequency: the quadratures ``duration`` and ``drive_phase``
(engine.build_engine(drive_quadratures=True)).

Everything the block keeps is in fp from DR_FP on (a tool may rewrite it between calls
of the loop).
"""
from __future__ import annotations

import math
from decimal import Decimal
from fractions import Fraction

import numpy as np

from ..numerics.jit import kernel
from .clock import CK_END

__all__ = ["DR_FP", "DR_END", "MAX_DRIVES", "MAX_SEGMENTS", "pack_drive", "set_program", "set_frequency",
           "ramp", "program_segments", "end_periods_at_cycles", "phase", "frequency", "trig_correction",
           "drive_phase", "drive_omega", "drive_rate"]

TWO_PI = 2.0 * math.pi
# 2 pi in two parts (Cody and Waite): m TWO_PI_HI is exact for m < 2^30 cycles, so a wrap
# by m cycles errs only by the rounding of m TWO_PI_LO; subtracting m fl(2 pi) would
# shift the phase by 2.4e-16 rad per cycle wrapped
TWO_PI_HI = math.ldexp(math.floor(math.ldexp(TWO_PI, 20)), -20)
TWO_PI_LO = float(Fraction(Decimal("6.283185307179586476925286766559005768394338798750"))
                  - Fraction(TWO_PI_HI))
SPLITTER = 134217729.0         # 2^27 + 1 (two_product)
MAX_DRIVES = 2
MAX_SEGMENTS = 8
SEG_WIDTH = 3                  # tau_k, omega_k, rate_k (nondim)
# per drive j, from DR_FP + j DR_STRIDE: the anchor, then the program
D_OMEGA = 0                    # omega at the anchor (the frequency, for a constant or a controller's)
D_RATE = 1                     # d omega / d tau from the anchor on
D_TAU = 2                      # tau of the anchor
D_PHI = 3                      # the phase at the anchor (rad)
D_CUR = 4                      # the program's current segment
D_COUNT = 5                    # segments in the program (0: none)
D_SEGS = 6                     # the program: MAX_SEGMENTS x SEG_WIDTH
DR_STRIDE = D_SEGS + MAX_SEGMENTS * SEG_WIDTH
DR_FP = CK_END                 # (after the sample clock's block)
DR_WINDOWS = DR_FP + MAX_DRIVES * DR_STRIDE   # 1.0: periods end at phi_0 = 2 pi k
DR_TARGET = DR_WINDOWS + 1     # the phase of drive 0 at which the current period ends
DR_TRIG_ERR = DR_WINDOWS + 2   # largest |cos, sin states - cos, sin phi| at a period end
DR_NEXT = DR_WINDOWS + 3       # the earliest pending knot of the drives' programs (NO_KNOT: none)
DR_END = DR_WINDOWS + 4
NO_KNOT = 1e300
WINDOW_SLACK = 1e-9            # (cycles: a phase this close below 2 pi k counts as on it)


@kernel(inline=True)
def drive_omega(t, fp, j):
    """omega_j at tau t (nondim)."""
    b = DR_FP + j * DR_STRIDE
    return fp[b + D_OMEGA] + fp[b + D_RATE] * (t - fp[b + D_TAU])


@kernel(inline=True)
def drive_rate(fp, j):
    """d omega_j / d tau (nondim) of the law in force (constant between its changes)."""
    return fp[DR_FP + j * DR_STRIDE + D_RATE]


@kernel(inline=True)
def drive_phase(t, fp, j):
    """phi_j at tau t (rad): exact between the anchor and the next change of the law."""
    b = DR_FP + j * DR_STRIDE
    s = t - fp[b + D_TAU]
    return fp[b + D_PHI] + s * (fp[b + D_OMEGA] + 0.5 * fp[b + D_RATE] * s)


@kernel(inline=True)
def two_product(a, b):
    """p + e = a b exactly (Dekker's splitting)."""
    p = a * b
    c = SPLITTER * a
    ah = c - (c - a)
    al = a - ah
    c = SPLITTER * b
    bh = c - (c - b)
    bl = b - bh
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


@kernel
def move_anchor(fp, j, t, omega, rate):
    """From tau t on, omega_j = omega + rate (tau - t), the phase continuous at t.

    The phase advanced since the last anchor, s omega_a (+ rate_a s^2 / 2), may be
    thousands of radians: its product is taken exactly and m whole cycles are removed
    before it is added, so that a change costs ~1e-16 rad, however long since the last
    (a held frequency's phase is then exact to rounding after any number of changes)."""
    b = DR_FP + j * DR_STRIDE
    s = t - fp[b + D_TAU]
    p, e = two_product(s, fp[b + D_OMEGA])
    e += 0.5 * fp[b + D_RATE] * s * s
    m = math.floor((fp[b + D_PHI] + p + e) / TWO_PI)
    fp[b + D_PHI] = ((p - m * TWO_PI_HI) + fp[b + D_PHI] + e) - m * TWO_PI_LO
    if j == 0:                        # (the window's end, in the same frame)
        fp[DR_TARGET] = (fp[DR_TARGET] - m * TWO_PI_HI) - m * TWO_PI_LO
    fp[b + D_TAU] = t
    fp[b + D_OMEGA] = omega
    fp[b + D_RATE] = rate


@kernel
def set_frequency(fp, j, t, omega):
    """A controller's frequency omega (nondim) for drive j from tau t on, held until the
    next change; the phase continuous. An unchanged constant frequency leaves the anchor."""
    b = DR_FP + j * DR_STRIDE
    if fp[b + D_RATE] == 0.0 and fp[b + D_OMEGA] == omega:
        return
    move_anchor(fp, j, t, omega, 0.0)


@kernel(inline=True)
def drive_switch(t, fp):
    """>= 0 until the programs' next knot (far away if none) and, with windows at
    cycles, until phi_0 reaches the current window's end."""
    g = fp[DR_NEXT] - t
    if fp[DR_WINDOWS] == 1.0:
        g = min(g, fp[DR_TARGET] - drive_phase(t, fp, 0))
    return g


@kernel
def next_knot(fp):
    """The earliest pending knot of the drives' programs (NO_KNOT: none)."""
    tk = NO_KNOT
    for j in range(MAX_DRIVES):
        b = DR_FP + j * DR_STRIDE
        k = int(fp[b + D_CUR]) + 1
        if k < fp[b + D_COUNT]:
            tk = min(tk, fp[b + D_SEGS + SEG_WIDTH * k])
    return tk


@kernel
def drive_on_event(t, fp) -> bool:
    """At a zero of drive_switch: the end of a window (returns True: the period ends
    here), or a program's knot (the next segment, from the knot's own time)."""
    if fp[DR_WINDOWS] == 1.0 and fp[DR_TARGET] - drive_phase(t, fp, 0) <= fp[DR_NEXT] - t:
        fp[DR_TARGET] += TWO_PI
        return True
    for j in range(MAX_DRIVES):      # (every drive with a knot there)
        b = DR_FP + j * DR_STRIDE
        k = int(fp[b + D_CUR]) + 1
        seg = b + D_SEGS + SEG_WIDTH * k
        if k < fp[b + D_COUNT] and fp[seg] == fp[DR_NEXT]:
            move_anchor(fp, j, fp[seg], fp[seg + 1], fp[seg + 2])
            fp[b + D_CUR] = k
    fp[DR_NEXT] = next_knot(fp)
    return False


@kernel
def drive_trig_reset(t, y, k, fp, n_drives):
    """cos phi_j, sin phi_j into the drive's states y[k + 2j], y[k + 2j + 1]; keeps the
    largest correction in DR_TRIG_ERR."""
    err = fp[DR_TRIG_ERR]
    for j in range(n_drives):
        phi = drive_phase(t, fp, j)
        c = math.cos(phi)
        s = math.sin(phi)
        err = max(err, abs(y[k + 2 * j] - c), abs(y[k + 2 * j + 1] - s))
        y[k + 2 * j] = c
        y[k + 2 * j + 1] = s
    fp[DR_TRIG_ERR] = err


# ---- the tool's side (Python) ------------------------------------------------------

def pack_drive(fp: np.ndarray, j: int, omega: float) -> None:
    """Drive j at the constant frequency omega (nondim), phase 0 at tau 0, no program."""
    if not 0 <= j < MAX_DRIVES:
        raise ValueError(f"drive {j}: the engine has drives 0 to {MAX_DRIVES - 1}")
    b = DR_FP + j * DR_STRIDE
    fp[b:b + DR_STRIDE] = 0.0
    fp[b + D_OMEGA] = omega
    fp[DR_NEXT] = next_knot(fp)


def set_program(fp: np.ndarray, j: int, t: float, segments) -> None:
    """Drive j follows the program `segments` from tau t on, the phase continuous at t.

    segments: (tau_k, omega_k, rate_k), nondim, knots in increasing order, the first at
    or before t: from tau_k on, omega = omega_k + rate_k (tau - tau_k) (see
    :func:`program_segments` for SI). The segment holding t is the current one."""
    segs = [tuple(float(v) for v in s) for s in segments]
    if not 1 <= len(segs) <= MAX_SEGMENTS:
        raise ValueError(f"a drive program has 1 to {MAX_SEGMENTS} segments, got {len(segs)}")
    if not all(math.isfinite(v) for seg in segs for v in seg):
        raise ValueError(f"a drive program's segments must be finite, got {segs}")
    knots = [s[0] for s in segs]
    if any(b <= a for a, b in zip(knots, knots[1:])):
        raise ValueError(f"a drive program's knots must increase, got {knots}")
    if knots[0] > t:
        raise ValueError(f"a drive program must start at or before now (tau {t}), its first knot is {knots[0]}")
    ends = knots[1:] + [math.inf]
    for (tk, wk, rk), te in zip(segs, ends):
        w_end = wk + rk * (te - tk) if math.isfinite(te) else (wk if rk >= 0.0 else -math.inf)
        if not (wk > 0.0 and w_end > 0.0):
            raise ValueError(f"a drive program's frequency must stay > 0: the segment from tau {tk} "
                             f"(omega {wk}, rate {rk}) reaches {w_end}")
    cur = max(k for k, tk in enumerate(knots) if tk <= t)
    tk, wk, rk = segs[cur]
    b = DR_FP + j * DR_STRIDE
    move_anchor(fp, j, float(t), wk + rk * (t - tk), rk)
    fp[b + D_SEGS:b + DR_STRIDE] = 0.0
    fp[b + D_SEGS:b + D_SEGS + SEG_WIDTH * len(segs)] = np.ravel(segs)
    fp[b + D_COUNT] = len(segs)
    fp[b + D_CUR] = cur
    fp[DR_NEXT] = next_knot(fp)


def program_segments(segments, time_scale: float) -> list[tuple]:
    """Nondimensional segments (tau_k, omega_k, rate_k) of an SI program: (t_k [s],
    f_k [Hz], rate_k [Hz/s]) each, from t_k on f = f_k + rate_k (t - t_k)."""
    om = float(time_scale)
    return [(tk * om, 2.0 * math.pi * fk / om, 2.0 * math.pi * rk / om**2) for tk, fk, rk in segments]


def ramp(f_start: float, f_stop: float, t_start: float, duration: float) -> list[tuple]:
    """An SI program (for :func:`program_segments`): f_start until t_start, then linearly
    to f_stop over `duration` [s] (a linear chirp, continuous in phase), then f_stop."""
    if not duration > 0.0:
        raise ValueError(f"a frequency ramp lasts > 0 s, got {duration} s")
    rate = (f_stop - f_start) / duration
    hold = [(0.0, f_start, 0.0)] if t_start > 0.0 else []
    return hold + [(t_start, f_start, rate), (t_start + duration, f_stop, 0.0)]


def end_periods_at_cycles(fp: np.ndarray, t: float, on: bool = True) -> None:
    """From tau t on, let the loop's periods end where drive 0's phase reaches 2 pi k
    (the first at the next whole cycle after t), or (on=False) at the nominal period."""
    fp[DR_WINDOWS] = 1.0 if on else 0.0
    cycles = math.floor(float(drive_phase(float(t), fp, 0)) / TWO_PI + WINDOW_SLACK)
    fp[DR_TARGET] = TWO_PI * (cycles + 1)


def phase(fp: np.ndarray, j: int, t: float) -> float:
    """Drive j's phase at tau t (rad; valid from its last change of law on, e.g. now)."""
    return float(drive_phase(float(t), fp, j))


def frequency(fp: np.ndarray, j: int, t: float) -> float:
    """Drive j's frequency omega_j at tau t (nondim)."""
    return float(drive_omega(float(t), fp, j))


def trig_correction(fp: np.ndarray) -> float:
    """The largest correction the period ends made to the cos/sin states so far."""
    return float(fp[DR_TRIG_ERR])
