"""The sample clock block: what a digital controller does at each of its samples.

A real AFM controller samples its input at f_s (manual IV E: eq. 117 is a sum over the
samples t_n = n / f_s). The clock is a switching function of the engine
(``tau_next - tau``) of pure time, a *time event* of the integrate loop: its root is
known, so steps are cut to end exactly on the samples (nothing is located) and no
integration step spans one. At each sample:

* the sample height under the tip takes the next value of the tool's table (a scan's
  topography, geometrically convolved or not, tabulated per sample);
* the PI controller (instruments.pi, eq. 116-117), when engaged, reads its input and
  sets the Z stage's offset (held until the next sample: VEDA's Z is piecewise
  constant). The input is chosen by the tool (``SampleClock.input``, CK_INPUT): the
  lock-in amplitude of the first drive over A0 (AM), or the observed deflection in
  metres (contact mode: VEDA's error setpoint - u, its u the photodiode deflection at
  the sample). The lock-in it reads is the engine's, plus the response of the lock-in to
  the measurement noise at that sample, from the same table (instruments.noise_response:
  the noise enters only the measurements, linearly, so its part is computed apart,
  without events); a deflection input takes the table's first noise column;
* the per-period monitor of the controller's error is updated;
* a controller that sets the drive frequency (FM's PLL) writes it to CK_DRIVE_FREQ
  (nondim, omega / Omega; 0: none): the engine gives it to the first drive from this
  sample on, its phase continuous (engine.drive.set_frequency), held until a later one.

The gap jumps with the height and the offset at a sample; the tip-sample components'
branches are then re-decided from their switching functions (the engine's on_event).

Everything the block keeps is in fp from CK_FP on; the table is at the end of fp
(engine.system IP_HTAB, IP_HTAB_N): per sample, the height, and the noise's X and Y.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..instruments.fm import FM_DRIVE, FM_OMEGA, FM_OMEGA0, FM_PARAM_SIZE, FM_STATE_SIZE, fm_update
from ..instruments.pi import PI_PARAM_SIZE, PI_SCALE, PI_STATE_SIZE, pi_error, pi_update
from ..numerics.jit import kernel
from .zstage import SEG_WIDTH, Z_END, Z_OFFSET, Z_SEGS, current_segment

__all__ = ["CK_FP", "CK_END", "CK_PEAK", "CK_AT_PERIOD_ENDS", "IN_PEAK_FORCE", "IN_FM", "CK_DRIVE_FREQ", "TABLE_WIDTH", "INPUTS", "SampleClock", "pack_clock", "engage", "recenter",
           "start_table", "write_table", "samples_taken", "next_sample_time", "sample_period",
           "controller_offset", "CK_DRIVE_AMP", "CK_FM_PAR", "CK_FM_STATE", "fm_state", "fm_params_view"]

CK_FP = Z_END + 3          # (after engine.system's FP_MAX_INDENT, FP_CONTACT_GAP, FP_LTAU)
CK_ON = CK_FP              # 1.0: the clock runs
CK_PERIOD = CK_FP + 1      # sample period (nondim)
CK_NEXT = CK_FP + 2        # tau of the next sample
CK_INDEX = CK_FP + 3       # samples taken
CK_ENGAGED = CK_FP + 4     # 1.0: the controller sets Z
CK_INPUT = CK_FP + 5       # what the controller reads: one of INPUTS' codes
CK_DRIVE_FREQ = CK_FP + 6  # a sampled controller's drive frequency (nondim; 0: none)
CK_HEIGHT = CK_FP + 8      # the sample height under the tip held now (nondim)
CK_MEASURED = CK_FP + 9    # the controller's input at the last sample (A/A0, or m)
CK_INPUT_SCALE = CK_FP + 10  # nondim input -> the setpoint's unit (Lambda / A0, or Lambda)
CK_TAB0 = CK_FP + 11       # the sample whose height is the table's first entry
CK_MATERIAL = CK_FP + 12   # the material under the tip now (0 substrate, 1 feature)
CK_GAP0 = CK_FP + 13       # the contact gap [m] of material 0, then of material 1
CK_PI_PAR = CK_FP + 15     # the PI's parameters (instruments.pi), output in units of Lambda
CK_PI_STATE = CK_PI_PAR + PI_PARAM_SIZE
CK_PI_END = CK_PI_STATE + PI_STATE_SIZE
# (slots appended after the PI's: a new controller adds its own here)
CK_PEAK = CK_PI_END        # peak-force input: the largest tip-sample force [N] of the period just ended
CK_AT_PERIOD_ENDS = CK_PI_END + 1   # 1.0: the clock samples at the loop's period ends, not on f_s
# FM (input "fm"): the PLL and the amplitude controller (instruments.fm)
CK_DRIVE_AMP = CK_PI_END + 2   # a controller's drive factor (< 0: none)
CK_FM_PAR = CK_DRIVE_AMP + 1
CK_FM_STATE = CK_FM_PAR + FM_PARAM_SIZE
CK_END = CK_FM_STATE + FM_STATE_SIZE


@kernel(inline=True)
def clock_switch(t, fp):
    """The time to the next sample, T - t (+inf: none due). A time event of the loop
    (numerics.integrate, engine.system.time_switches): steps end on the samples, which
    are not located."""
    return fp[CK_NEXT] - t if fp[CK_ON] == 1.0 else math.inf


TABLE_WIDTH = 4            # per sample: height, noise X, noise Y (nondim), material (0 or 1)

# the controller's inputs: name -> code (CK_INPUT). A new sampled controller (FM: the
# frequency shift) adds its code here and its branch in clock_tick.
IN_AMPLITUDE, IN_DEFLECTION = 0.0, 1.0
IN_PEAK_FORCE = 2.0        # peak force tapping: the largest force of the last Z cycle [N]
IN_FM = 3.0                # FM: the PLL and amplitude controller act; the Z PI reads df / f_d0
INPUTS = {"lockin_amplitude": IN_AMPLITUDE, "deflection": IN_DEFLECTION, "peak_force": IN_PEAK_FORCE,
          "fm": IN_FM}


@kernel(inline=True)
def clock_tick(t, x, y, u, table, fp):
    """The sample at tau t: height, controller (see the module docstring). `x`, `y`: the
    engine's lock-in outputs, `u` its observed deflection (nondim); `table`: TABLE_WIDTH
    values per sample (nondim; empty: a flat sample without noise)."""
    n = int(fp[CK_INDEX])
    rows = table.shape[0] // TABLE_WIDTH
    if rows > 0:     # (before its first sample: its first row; after: its last)
        j = TABLE_WIDTH * max(0, min(n - int(fp[CK_TAB0]), rows - 1))
        fp[CK_HEIGHT] = table[j]
        x += table[j + 1]
        y += table[j + 2]
        u += table[j + 1]
        fp[CK_MATERIAL] = table[j + 3]
    if fp[CK_INPUT] == IN_DEFLECTION:
        measured = u * fp[CK_INPUT_SCALE]
    elif fp[CK_INPUT] == IN_PEAK_FORCE:
        measured = fp[CK_PEAK] * fp[CK_INPUT_SCALE]
    elif fp[CK_INPUT] == IN_FM:
        # the PLL's frequency and the amplitude controller's drive factor, for the engine
        # to hand to the first drive at this sample; the Z PI reads the normalised
        # frequency shift (omega - omega_0) / omega_0
        omega, drive = fm_update(fp[CK_FM_STATE:CK_END], x, y, fp[CK_FM_PAR:CK_FM_STATE])
        fp[CK_DRIVE_FREQ] = omega
        fp[CK_DRIVE_AMP] = drive
        w0 = fp[CK_FM_PAR + FM_OMEGA0]
        measured = (omega - w0) / w0
    else:
        measured = math.hypot(x, y) * fp[CK_INPUT_SCALE]
    fp[CK_MEASURED] = measured
    if fp[CK_ENGAGED] == 1.0:
        fp[Z_OFFSET] = pi_update(fp[CK_PI_STATE:CK_PI_END], measured, fp[CK_PI_PAR:CK_PI_STATE])
    fp[CK_INDEX] = n + 1
    fp[CK_NEXT] += fp[CK_PERIOD]       # (on the exact grid, not from the located time)


@kernel(inline=True)
def clock_material(fp):
    """The material under the tip at the last sample (0 substrate, 1 feature)."""
    return int(fp[CK_MATERIAL])


@kernel(inline=True)
def clock_contact_gap(fp, material):
    return fp[CK_GAP0 + material]


@kernel(inline=True)
def clock_error(fp):
    """The controller's error (eq. 116) for the last measured input."""
    return pi_error(fp[CK_MEASURED], fp[CK_PI_PAR:CK_PI_STATE])



@dataclass(frozen=True)
class SampleClock:
    """What a tool asks of the sample clock (SI).

    sampling_frequency [Hz]; ``free_amplitude`` [m]: the A0 that a lock-in amplitude
    input is divided by (its setpoint is A/A0); ``pi``: the PI's parameter array
    (instruments.pi, its output in metres) or None for no controller; ``table``: per
    sample, the sample height under the tip [m], the noise's part of the lock-in's X and
    Y (or of a deflection input) [m] and the material there (0 substrate, 1 feature)
    (shape (samples, TABLE_WIDTH); empty: flat, no noise, one material);
    ``first_sample`` [s]: the time of sample 0; ``input``: what the controller reads, a
    key of INPUTS: "lockin_amplitude" (A/A0), "deflection" (the observed deflection
    [m], its setpoint a deflection in metres), "peak_force" (the largest tip-sample force
    of the loop period that the sample ends [N], its setpoint a force in newtons; with
    ``at_period_ends``) or "fm" (the PLL and amplitude controller of ``fm``,
    instruments.fm's parameter array (nondim), act at every sample; the Z PI, if any,
    reads the normalised frequency shift df / f_d0); ``at_period_ends``: the clock samples
    at the end of every period of the integrate loop (engine.system.afm_on_period_end:
    peak force tapping's once per Z cycle, reading that cycle's monitors) instead of on the
    grid of f_s (``sampling_frequency`` is then only the nominal rate: 1 / period).
    """

    sampling_frequency: float
    free_amplitude: float | None = None
    pi: np.ndarray | None = None
    table: np.ndarray = field(default_factory=lambda: np.zeros((0, TABLE_WIDTH)))
    first_sample: float = 0.0
    input: str = "lockin_amplitude"
    at_period_ends: bool = False
    fm: np.ndarray | None = None


def pack_clock(fp: np.ndarray, clock: SampleClock, length_scale: float, time_scale: float) -> np.ndarray:
    """Write the clock's part of fp (nondim); returns its height table (nondim), which the
    engine appends to fp."""
    lam, om = length_scale, time_scale
    fp[CK_FP:CK_END] = 0.0
    fp[CK_ON] = 1.0
    fp[CK_PERIOD] = om / clock.sampling_frequency
    fp[CK_NEXT] = clock.first_sample * om
    if clock.input not in INPUTS:
        raise ValueError(f"clock input {clock.input!r}: allowed {', '.join(INPUTS)}")
    fp[CK_INPUT] = INPUTS[clock.input]
    if clock.input == "lockin_amplitude":
        fp[CK_INPUT_SCALE] = lam / clock.free_amplitude
    elif clock.input == "peak_force":        # a force, in newtons (the monitors' unit)
        fp[CK_INPUT_SCALE] = 1.0
    else:                                   # a deflection, in metres (fm: unused)
        fp[CK_INPUT_SCALE] = lam
    if clock.at_period_ends:                # (no time event: CK_NEXT never comes)
        fp[CK_AT_PERIOD_ENDS] = 1.0
        fp[CK_NEXT] = math.inf
    fp[CK_DRIVE_AMP] = -1.0
    if clock.input == "fm":
        if clock.fm is None:
            raise ValueError("clock input 'fm' needs the FM loop's parameters (SampleClock.fm)")
        fp[CK_FM_PAR:CK_FM_STATE] = clock.fm
        fp[CK_FM_STATE + FM_OMEGA] = clock.fm[FM_OMEGA0]    # (before the first sample: the free drive)
        fp[CK_FM_STATE + FM_DRIVE] = 1.0
    if clock.pi is not None:
        par = np.array(clock.pi, dtype=float)
        par[PI_SCALE] /= lam                     # (Z in units of Lambda)
        fp[CK_PI_PAR:CK_PI_STATE] = par
    table = _nondim_table(clock.table, lam)
    if table.size:
        fp[CK_HEIGHT] = table[0, 0]
    return table.ravel()


def _nondim_table(table, lam: float) -> np.ndarray:
    """The table with its lengths (height, noise X, Y) in units of Lambda."""
    out = np.array(table, dtype=float).reshape(-1, TABLE_WIDTH)
    out[:, :3] /= lam
    return out


def write_table(setup, table: np.ndarray, first_sample: int) -> None:
    """Fill the clock's table (allocated at build time, engine.build_engine) with `table`
    [m] (rows: height, noise X, noise Y; at most as many as were allocated), its first row
    being clock sample `first_sample`."""
    view = setup.clock_table
    flat = _nondim_table(table, setup.length_scale).ravel()
    if flat.size > view.size:
        raise ValueError(f"the clock's table holds {view.size // TABLE_WIDTH} samples, got "
                         f"{flat.size // TABLE_WIDTH}")
    view[:flat.size] = flat
    setup.fp[CK_TAB0] = first_sample


def next_sample_time(fp: np.ndarray) -> float:
    """tau of the clock's next sample."""
    return float(fp[CK_NEXT])


def sample_period(fp: np.ndarray) -> float:
    return float(fp[CK_PERIOD])


def start_table(fp: np.ndarray, sample: int) -> None:
    """Let the height table's first entry be the height at clock sample `sample`."""
    fp[CK_TAB0] = sample


def samples_taken(fp: np.ndarray) -> int:
    return int(fp[CK_INDEX])


def recenter(fp: np.ndarray) -> None:
    """VEDA's end of the engage transient: the Z the controller reached becomes the Z
    program's hold value, the controller's offset and its integral start again from 0
    (the topography is then measured from there)."""
    b = Z_SEGS + SEG_WIDTH * current_segment(fp)
    fp[b + 2] += fp[Z_OFFSET]
    fp[Z_OFFSET] = 0.0
    fp[CK_PI_STATE:CK_PI_END] = 0.0


def engage(fp: np.ndarray, on: bool = True) -> None:
    """Let the controller set Z from the next sample on (or stop it; Z keeps its offset)."""
    fp[CK_ENGAGED] = 1.0 if on else 0.0


def controller_offset(fp: np.ndarray, length_scale: float) -> float:
    """The controller's Z offset now [m]."""
    return float(fp[Z_OFFSET]) * length_scale


def fm_state(fp: np.ndarray) -> np.ndarray:
    """The FM loop's state (instruments.fm's FM_* entries; a view)."""
    return fp[CK_FM_STATE:CK_END]


def fm_params_view(fp: np.ndarray) -> np.ndarray:
    """The FM loop's parameters (instruments.fm; a view a tool may rewrite between calls)."""
    return fp[CK_FM_PAR:CK_FM_STATE]
