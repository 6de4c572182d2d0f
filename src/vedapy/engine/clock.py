"""The sample clock block: what a digital controller does at each of its samples.

A real AFM controller samples its input at f_s (manual IV E: eq. 117 is a sum over the
samples t_n = n / f_s). The clock is a switching function of the engine
(``tau_next - tau``), so every sample is located exactly and no integration step
spans one. At each sample:

* the noise of the deflection signal takes its next value (instruments.noise; held
  until the next sample, and added to the observed signal before the lock-in and the
  Fourier integrals, as VEDA adds it: manual IV D);
* the sample height under the tip takes the next value of its table (a scan's
  topography, geometrically convolved or not, tabulated per sample by the tool);
* the PI controller (instruments.pi, eq. 116-117), when engaged, reads the lock-in
  amplitude of the first drive and sets the Z stage's offset (held until the next
  sample: VEDA's Z is piecewise constant);
* the per-period monitor of the controller's error is updated.

The gap jumps with the height and the offset at a sample; the tip-sample components'
branches are then re-decided from their switching functions (the engine's on_event).

Everything the block keeps is in fp from CK_FP on; the noise seed is in ip (IP_SEED of
engine.system) and the height table at the end of fp (IP_HTAB, IP_HTAB_N).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..instruments.noise import noise_value
from ..instruments.pi import PI_PARAM_SIZE, PI_SCALE, PI_STATE_SIZE, pi_error, pi_update
from ..numerics.jit import kernel
from .zstage import Z_END, Z_OFFSET

__all__ = ["CK_FP", "CK_END", "SampleClock", "pack_clock", "engage", "controller_offset"]

CK_FP = Z_END + 3          # (after engine.system's FP_MAX_INDENT, FP_CONTACT_GAP, FP_LTAU)
CK_ON = CK_FP              # 1.0: the clock runs
CK_PERIOD = CK_FP + 1      # sample period (nondim)
CK_NEXT = CK_FP + 2        # tau of the next sample
CK_INDEX = CK_FP + 3       # samples taken
CK_ENGAGED = CK_FP + 4     # 1.0: the controller sets Z
CK_NOISE_HALF = CK_FP + 5  # noise half width (nondim; 0: no noise)
CK_NOISE_DIST = CK_FP + 6  # instruments.noise NOISE_UNIFORM | NOISE_GAUSSIAN
CK_NOISE = CK_FP + 7       # the noise value held now (nondim)
CK_HEIGHT = CK_FP + 8      # the sample height under the tip held now (nondim)
CK_MEASURED = CK_FP + 9    # the controller's input at the last sample (A/A0)
CK_INV_A0 = CK_FP + 10     # Lambda / A0: the lock-in amplitude (nondim) -> A/A0
CK_PI_PAR = CK_FP + 11     # the PI's parameters (instruments.pi), output in units of Lambda
CK_PI_STATE = CK_PI_PAR + PI_PARAM_SIZE
CK_END = CK_PI_STATE + PI_STATE_SIZE


@kernel(inline=True)
def clock_switch(t, fp):
    """>= 0 until the next sample."""
    return fp[CK_NEXT] - t if fp[CK_ON] == 1.0 else 1.0


@kernel(inline=True)
def clock_tick(t, amplitude, seed, table, fp):
    """The sample at tau t: noise, height, controller (see the module docstring).
    `amplitude` is the lock-in amplitude (nondim), `table` the
    sample heights per sample (nondim; empty: a flat sample)."""
    n = int(fp[CK_INDEX])
    if fp[CK_NOISE_HALF] > 0.0:
        fp[CK_NOISE] = noise_value(seed, n, fp[CK_NOISE_HALF], int(fp[CK_NOISE_DIST]))
    if table.shape[0] > 0:
        fp[CK_HEIGHT] = table[min(n, table.shape[0] - 1)]
    ratio = amplitude * fp[CK_INV_A0]
    fp[CK_MEASURED] = ratio
    if fp[CK_ENGAGED] == 1.0:
        fp[Z_OFFSET] = pi_update(fp[CK_PI_STATE:CK_END], ratio, fp[CK_PI_PAR:CK_PI_STATE])
    fp[CK_INDEX] = n + 1
    fp[CK_NEXT] += fp[CK_PERIOD]       # (on the exact grid, not from the located time)


@kernel(inline=True)
def clock_error(fp):
    """The controller's error (eq. 116) for the last measured input."""
    return pi_error(fp[CK_MEASURED], fp[CK_PI_PAR:CK_PI_STATE])



@dataclass(frozen=True)
class SampleClock:
    """What a tool asks of the sample clock (SI).

    sampling_frequency [Hz]; ``pi``: the PI's parameter array (instruments.pi, its output
    in metres) or None for no controller; ``free_amplitude`` [m]: the A0 that the
    controller's input is divided by; ``noise_half_width`` [m] (0: no noise) and
    ``noise_distribution``, ``seed`` (instruments.noise); ``heights`` [m]: the sample
    height under the tip at each sample (empty: flat); ``first_sample`` [s]: the time of
    sample 0.
    """

    sampling_frequency: float
    free_amplitude: float
    pi: np.ndarray | None = None
    noise_half_width: float = 0.0
    noise_distribution: int = 0
    seed: int = 0
    heights: np.ndarray = field(default_factory=lambda: np.zeros(0))
    first_sample: float = 0.0


def pack_clock(fp: np.ndarray, clock: SampleClock, length_scale: float, time_scale: float) -> np.ndarray:
    """Write the clock's part of fp (nondim); returns its height table (nondim), which the
    engine appends to fp."""
    lam, om = length_scale, time_scale
    fp[CK_FP:CK_END] = 0.0
    fp[CK_ON] = 1.0
    fp[CK_PERIOD] = om / clock.sampling_frequency
    fp[CK_NEXT] = clock.first_sample * om
    fp[CK_NOISE_HALF] = clock.noise_half_width / lam
    fp[CK_NOISE_DIST] = clock.noise_distribution
    fp[CK_INV_A0] = lam / clock.free_amplitude
    if clock.pi is not None:
        par = np.array(clock.pi, dtype=float)
        par[PI_SCALE] /= lam                     # (Z in units of Lambda)
        fp[CK_PI_PAR:CK_PI_STATE] = par
    heights = np.asarray(clock.heights, dtype=float) / lam
    if heights.size:
        fp[CK_HEIGHT] = heights[0]
    return heights


def engage(fp: np.ndarray, on: bool = True) -> None:
    """Let the controller set Z from the next sample on (or stop it; Z keeps its offset)."""
    fp[CK_ENGAGED] = 1.0 if on else 0.0


def controller_offset(fp: np.ndarray, length_scale: float) -> float:
    """The controller's Z offset now [m]."""
    return float(fp[Z_OFFSET]) * length_scale
