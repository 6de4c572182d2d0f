"""Frequency sweeps (manual III F; VEDA's freqsweep and freqadv): the drive frequency runs
from a start to a stop frequency at a fixed Z, and every output window of whole drive
cycles gives a point against the frequency.

The drive is calibrated as VEDA's sweep calibrates it: ``excitation.free_amplitude`` is
the unconstrained amplitude at the first natural frequency (VEDA's "Unconstrained Amp. @
Nat. Freq."), not at the start frequency. An acoustic drive then keeps that base
amplitude while the frequency changes, and its modal forces follow the frequency
(the engine's frequency law, engine.system.drive_law_force: the base motion's inertia and
drag, eqs. 109-111, written through its derivatives, exact for a chirp); a magnetic
drive keeps its force.

Protocol:

1. Start from the linear steady state at the start frequency at Z = frequency_sweep.z;
   settle for the transient cycles (``simulation.transient_cycles``; 'auto': VEDA's 3 Q_i
   natural periods, or the lock-in's 2.5 TC sqrt(order) if longer) at the start frequency.
2. ``program = "ramp"`` (VEDA's linear ramp): from the end of the transient the frequency
   runs linearly from start to stop over ``duration``, the phase continuous (a linear
   chirp, engine.drive). The output windows end where the drive's phase reaches 2 pi k
   (engine.drive.end_periods_at_cycles), each window ``ceil(cycles / points)`` whole
   cycles of the swept drive (VEDA's rule for its windows; the last partial window is
   dropped). ``program = "stair"``: ``simulation.points`` levels from start to stop, both
   included, each held for duration / points (whole cycles at that level), the first
   ``frequency_sweep.settle`` fraction of each step let settle and the rest measured.
3. Each point: the Fourier amplitude and phase of the photodiode signal at the drive's
   phase over the window (exact integrals over its whole cycles, divided by the window's
   own length), the lock-in at the window's end, the forces, indentation, contact time,
   dissipation and virial over the window; its ``frequency`` is the window's mean drive
   frequency (its phase advance over its length: the frequency at its middle for a ramp).
   VEDA labels a window with the frequency at its end (half a window higher on a sweep
   up: 3.2 Hz on example 1) and, through a missing 1/(2 pi) in its cycle count, makes its
   windows about 6 times longer than ``ceil(cycles / points)`` (docs/veda-algorithms.md).
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
import xarray as xr
from pydantic import Field

from ..cantilever import modal_forcing, modal_forcing_from_drive, modal_properties
from ..config.errors import ConfigError
from ..config.fields import Quantity, Strict, quantity
from ..config.instruments import LockinConfig
from ..config.sections import CantileverConfig, ExcitationConfig, SimulationConfig
from ..engine import drive as D
from ..engine.build import ZProgram, build_engine
from ..engine.run import Integrator
from ..observables import window_rows, windows_observables
from ..results.dataset import point_variables
from ..units import format_quantity, from_si
from .base import TOOLS, ParsedConfig, Progress, Tool, unused_setting
from .common import PERIOD_RECORD_FLOATS, internal_values, transient_cycles, whole_cycles
from .size import RunSize

__all__ = ["FrequencySweepConfig", "run_frequency_sweep", "sweep_drive", "sweep_plan", "MIN_SWEEP_CYCLES"]

MIN_SWEEP_CYCLES = 10      # a sweep shorter than this many drive cycles measures nothing
NOMINAL_PERIOD = 1.5       # the loop's nominal period, in cycles of the lowest frequency
TRANSIENT_CHUNK = 2000     # cycles per call while settling
RAMP_CHUNK = 20000         # cycles per call of the ramp (whole windows; bounds the records)


class FrequencySweepConfig(Strict):
    """The sweep (manual III F, VIII: fdstart, fdstop, Sweep time, Excitation scheme,
    Z distance)."""

    start: Quantity("kHz", gt=0) = quantity("43.5 kHz", "drive frequency at the start of the sweep")
    stop: Quantity("kHz", gt=0) = quantity("44.5 kHz", "drive frequency at the end of the sweep "
                                           "(start > stop sweeps down)")
    duration: Quantity("s", gt=0) = quantity("0.1 s", "sweep time from start to stop [s]")
    program: Literal["ramp", "stair"] = Field(
        "ramp", description="ramp: the frequency changes linearly, the phase continuous (a linear "
        "chirp; VEDA's Linear Ramp); stair: simulation.points steady levels from start to stop, "
        "both included (VEDA's Stair Step)")
    z: Quantity("nm", ge=0) = quantity("90 nm", "Z separation held during the sweep (the rest "
                                       "position of the tip above the undeformed surface)")
    settle: Quantity("", ge=0, lt=1) = quantity(
        0.0, "stair: the fraction of each step let settle before its measurement (0: the whole step "
        "is measured, VEDA's)")


def sweep_drive(cfg: ParsedConfig, frequency: float):
    """(modes, forcing at `frequency` [Hz]) with the drive calibrated at the first natural
    frequency to excitation.free_amplitude (VEDA's sweep calibration)."""
    cant, exc = cfg.cantilever, cfg.excitation
    try:
        modes = modal_properties(cant.modes, list(cant.k), list(cant.f), list(cant.Q),
                                 cant.tip_mass_ratio, None if cant.chi is None else list(cant.chi))
        at_f1 = modal_forcing(exc.source, modes, float(modes.natural_frequency[0]),
                              [exc.free_amplitude[0]], cant.observed)
        forcing = modal_forcing_from_drive(exc.source, modes, frequency, at_f1.drive_amplitude,
                                           cant.observed)
    except ValueError as err:
        raise ConfigError(f"cantilever/excitation: {err}") from None
    return modes, forcing


class SweepPlan:
    """The cycles of a sweep: for a ramp, the whole cycles of the chirp and the windows;
    for a stair, the levels and the cycles of each step (settle, measure)."""

    def __init__(self, cfg: ParsedConfig):
        sw, points = cfg.frequency_sweep, cfg.simulation.points
        self.f0, self.f1, self.T = sw.start, sw.stop, sw.duration
        self.ramp = sw.program == "ramp"
        self.cycles = 0.5 * (self.f0 + self.f1) * self.T       # of the ramp (may be fractional)
        if self.ramp:
            whole = math.floor(self.cycles + 1e-9)
            self.per_point = max(1, whole_cycles(whole / points))
            self.n_points = whole // self.per_point
            self.levels = np.zeros(0)
        else:
            self.levels = np.linspace(self.f0, self.f1, points)
            step = self.T / points
            self.step_cycles = np.maximum(1, np.round(self.levels * step)).astype(int)
            self.settle_cycles = np.round(sw.settle * self.step_cycles).astype(int)
            self.settle_cycles = np.minimum(self.settle_cycles, self.step_cycles - 1)
            self.n_points = points
            self.per_point = int(self.step_cycles.max())

    @property
    def total_cycles(self) -> float:
        return self.cycles if self.ramp else float(self.step_cycles.sum())


def sweep_plan(cfg: ParsedConfig) -> SweepPlan:
    return SweepPlan(cfg)


def _about(value_si: float, unit: str) -> str:
    """A derived limit for a message, to 4 digits."""
    return f"{from_si(value_si, unit):.4g} {unit}"


def _check(cfg: ParsedConfig) -> None:
    sw = cfg.frequency_sweep
    if len(cfg.excitation.free_amplitude) != 1:
        raise ConfigError("excitation.free_amplitude: frequency-sweep drives one frequency; give one "
                          "amplitude (the unconstrained amplitude at the first natural frequency)")
    khz = lambda f: format_quantity(f, "kHz")        # noqa: E731
    if sw.start == sw.stop:
        raise ConfigError(f"frequency_sweep.start = frequency_sweep.stop = {khz(sw.start)}: the sweep "
                          "range is empty; give a stop frequency above the start (sweep up) or below "
                          "it (sweep down)")
    f_mean = 0.5 * (sw.start + sw.stop)
    if f_mean * sw.duration < MIN_SWEEP_CYCLES:
        raise ConfigError(f"frequency_sweep.duration = {format_quantity(sw.duration, 'us')} is out of "
                          f"range: allowed >= {_about(MIN_SWEEP_CYCLES / f_mean, 'us')} "
                          f"({MIN_SWEEP_CYCLES} cycles of the mean drive frequency {khz(f_mean)}); it "
                          f"lasts {f_mean * sw.duration:.3g} cycles")
    points = cfg.simulation.points
    if sw.program == "stair":
        per_step = min(sw.start, sw.stop) * sw.duration / points
        if per_step < 1.0:
            raise ConfigError(
                f"frequency_sweep.duration = {format_quantity(sw.duration, 'ms')} is out of range for "
                f"a stair of simulation.points = {points} steps: allowed >= "
                f"{_about(points / min(sw.start, sw.stop), 'ms')} (one drive cycle per "
                f"step at {khz(min(sw.start, sw.stop))}); it gives {per_step:.3g} cycles per step: "
                "lengthen the sweep or lower the points")
    elif "settle" in sw.model_fields_set:
        unused_setting(cfg, "frequency_sweep.settle", "a ramp has no steps to settle "
                       "(frequency_sweep.program = 'ramp')")
    unused_setting(cfg, "cantilever.z_drag", "Z does not move during a frequency sweep (the drag acts "
                   "on the Z motion; manual IV C: in the sweep tool Z is constant)")


def _lockin_tc(cfg: ParsedConfig) -> float:
    """The lock-in's TC [s]; 'auto' at the sweep's mean frequency (VEDA's)."""
    sw = cfg.frequency_sweep
    return cfg.lockin.seconds(0.5 * (sw.start + sw.stop))


def run_frequency_sweep(cfg: ParsedConfig, progress: Progress | None = None) -> xr.Dataset:
    """Run a frequency sweep; returns the result Dataset on ``frequency`` (SI, Hz)."""
    progress = progress or Progress()
    sim, sw = cfg.simulation, cfg.frequency_sweep
    plan = SweepPlan(cfg)
    f0, f1 = sw.start, sw.stop
    modes, forcing = sweep_drive(cfg, f0)
    a0 = cfg.excitation.free_amplitude[0]
    om = math.pi * (f0 + f1)          # time scale: the mean angular frequency (VEDA's)
    tc = _lockin_tc(cfg)
    n_trans = transient_cycles(sim.transient_cycles, modes, f0, tc, cfg.lockin.order)
    setup = build_engine(modes, forcing, cfg.sample, ZProgram(sw.z), time_scale=om, length_scale=a0,
                         harmonic_frequencies=[f0], lockin_time_constant=tc,
                         lockin_order=cfg.lockin.order, drive_quadratures=True,
                         drive_law=forcing.source == "acoustic")
    fp = setup.fp
    D.end_periods_at_cycles(fp, 0.0)
    w = lambda f: 2.0 * math.pi * f / om                      # noqa: E731  (nondim)
    period = NOMINAL_PERIOD * 2.0 * math.pi / w(min(f0, f1))  # longer than any cycle
    integ = Integrator(setup, period, rtol=sim.rtol, atol=sim.atol, max_steps=sim.max_steps,
                       method=sim.method, repeating=True, progress=progress)
    progress.start(n_trans + plan.total_cycles, cfg.tool)
    done = 0
    while done < n_trans:
        k = min(TRANSIENT_CHUNK, n_trans - done)
        integ.advance(k)
        done += k
    if plan.ramp:
        t0 = integ.t           # (a cycle's end: the chirp starts at phase 2 pi n_trans)
        D.set_program(fp, 0, t0, [(t0, w(f0), (w(f1) - w(f0)) / (sw.duration * om)),
                                  (t0 + sw.duration * om, w(f1), 0.0)])
        rows = _ramp_windows(integ, plan, period)
    else:
        rows = []
        for level, cycles, settle in zip(plan.levels, plan.step_cycles, plan.settle_cycles):
            D.set_program(fp, 0, integ.t, [(integ.t, w(level), 0.0)])
            if settle:
                integ.advance(int(settle))
            rows += _rows(integ, integ.advance(int(cycles - settle)), int(cycles - settle), period)
    progress.close()
    ds = point_variables(rows, setup, fourier=[f0], n_drives=1, free_amplitudes=[a0],
                         drive_frequency=0.5 * (f0 + f1), harmonics=[], coord="frequency")
    # the power at each point's own frequency (point_variables takes one drive frequency)
    ds["dissipated_power"] = ds["dissipated_power"].copy(
        data=ds["dissipated_energy"].values * ds["frequency"].values)
    ds.attrs.update({
        "tool": cfg.tool,
        "title": f"frequency sweep {format_quantity(f0, 'kHz')} to {format_quantity(f1, 'kHz')} in "
                 f"{format_quantity(sw.duration, 's')} ({sw.program}) at Z = "
                 f"{format_quantity(sw.z, 'nm')}: {cfg.sample.model}",
        "x_axis": "frequency",
        "program": sw.program,
        "sweep": "up" if f1 > f0 else "down",
        "drive_cycles": int(round(plan.total_cycles)),
        "cycles_per_point": plan.per_point,
        "transient_cycles": n_trans,
        "z_m": sw.z,
        "base_amplitude_m": float(forcing.drive_amplitude[0]) if forcing.source == "acoustic" else 0.0,
        **internal_values(modes, forcing, cfg.sample),
        "lockin_time_constant_s": tc,
        "drive_trig_correction": D.trig_correction(fp),
        **{f"integrator_{k}": v for k, v in integ.counters().items()},
    })
    return ds


def _ramp_windows(integ, plan: SweepPlan, period: float) -> list:
    """The ramp's windows, integrated in calls of whole windows (RAMP_CHUNK cycles at most)."""
    per = plan.per_point
    chunk = max(1, RAMP_CHUNK // per)
    rows = []
    for first in range(0, plan.n_points, chunk):
        n = min(chunk, plan.n_points - first)
        rows += _rows(integ, integ.advance(n * per), per, period)
    return rows


def _rows(integ, rec, per: int, period: float) -> list:
    """The points of the consecutive windows of `per` periods each in the record `rec`,
    each a dict of observables with its lock-in reading (at the window's last period
    end) and mean frequency."""
    setup = integ.setup
    lay = setup.layout
    n = rec.quad.shape[0] // per
    quad = rec.quad.reshape(n, per, -1)
    mon = rec.mon.reshape(n, per, -1)
    obs = windows_observables(setup, quad, mon, period)
    tot = quad.sum(axis=1)
    mean_w = lay.get("quad", tot, "drive_phase")[:, 0] / lay.get("quad", tot, "duration")
    amp, phase = setup.lockin_at_period_ends(mon[:, -1])
    return window_rows(obs, lockin=list(zip(amp.T, phase.T)),
                       frequency=mean_w * (setup.time_scale / (2.0 * math.pi)))


def estimate_frequency_sweep(cfg: ParsedConfig) -> RunSize:
    """The size of a sweep (tools.size): its cycles (the transient's added) and the
    records of a window."""
    plan = SweepPlan(cfg)
    modes, _ = sweep_drive(cfg, cfg.frequency_sweep.start)
    n_trans = transient_cycles(cfg.simulation.transient_cycles, modes, cfg.frequency_sweep.start,
                               _lockin_tc(cfg), cfg.lockin.order)
    memory = 8.0 * PERIOD_RECORD_FLOATS * (plan.per_point + min(n_trans, TRANSIENT_CHUNK) + plan.n_points)
    return RunSize(n_trans + plan.total_cycles, modes.n_modes, plan.n_points, 0, memory,
                   stiff=cfg.simulation.method == "radau")


def _figure(ds):
    from ..results.figures import SWEEP_PANELS, approach_figure
    return approach_figure(ds, "frequency", SWEEP_PANELS)


TOOLS.add("frequency-sweep", Tool(
    "frequency-sweep", "frequency sweep at a fixed Z: a linear ramp (chirp) or a stair of steady "
    "levels, up or down, one or several eigenmodes; amplitude, phase, lock-in, forces, "
    "energies against the drive frequency (manual III F)",
    {"cantilever": CantileverConfig, "excitation": ExcitationConfig,
     "frequency_sweep": FrequencySweepConfig, "lockin": LockinConfig, "simulation": SimulationConfig},
    run_frequency_sweep, _figure, reference="manual III F", checks=(_check,),
    estimate=estimate_frequency_sweep,
    unused={"excitation": {"frequency": "the drive frequency runs from frequency_sweep.start to "
                                        "frequency_sweep.stop (excitation.free_amplitude is the "
                                        "amplitude at the first natural frequency)"},
            "simulation": {"points_per_cycle": "a sweep records no time histories"}},
    plot_variables=("amplitude", "phase", "lockin_amplitude", "mean_force"), plot_x="frequency"))
