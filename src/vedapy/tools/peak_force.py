"""Peak force tapping (manual III L): the Z piezo oscillates well below the cantilever's
resonance, so each cycle is a force curve; the largest tip-sample force of each curve is fed
back on the mean Z (a PI controller, eq. 116-117, updated once per Z cycle) so that the
peak force stays at its setpoint while the sample moves under the tip.

The Z oscillation (VEDA's, its source read for the facts; docs/veda-algorithms.md 3.16):
the cantilever's base moves by y = A cos(2 pi f_z t) (``peak_force.amplitude``,
``peak_force.frequency``), an acoustic drive at f_z with that base amplitude given directly
(cantilever.modal_forcing_from_drive: the base motion enters the gap, and the moving base
loads each mode with its inertial and damping forces, eqs. 109-111). The gap is
Z + sum q_i + y - h (Z the controller's mean position, h the sample height). One loop
period of the engine is one Z cycle, from the top (y = +A, the tip farthest from the
sample) to the next top; the contact is in the middle of the cycle.

Controller (manual III L: "the feedback control is directly on the simulated tip-sample
force", i.e. the force is assumed perfectly reconstructed from the deflection): at the end
of every Z cycle the sample clock (engine.clock, input ``peak_force``, sampling at the
loop's period ends) reads that cycle's largest force F_peak (the engine's force_max monitor,
located exactly at the turning points) and sets Z by eq. 117 with VEDA's gains: error
e = F_sp - F_peak [nN], integral sum e T with T = 1 per cycle (VEDA's delt pad with its
sampling "frequency" omega_d in rad/s: 2 pi pad / numincycle, within 0.5 % of 1), and
dZ = -KP e - KI S in nm. Z is then held for the whole next cycle.

Protocol:

1. The base starts at Z = A + a0 (+ the start's height): the lowest point of the first
   cycle just reaches the sample; the controller is on from the start (VEDA's).
2. Engage: the controller lowers Z until |F_peak - F_sp| / F_sp stays below 2 % for
   100 Q_1 / omega_1 (VEDA's 50 (2 Q_1 / omega_1), about 4.5 Z cycles at 2 kHz for
   Q = 10, 70 kHz); a controller that does not get there within 9000 / omega_z (VEDA's
   fixed timeout: 1432 Z cycles) stops the run with hints. Z is then the reference of
   the topography and the controller's integral restarts from 0.
3. One trace line: x = size * lines_per_second * (t - t_engaged), ceil(f_z /
   lines_per_second) Z cycles (VEDA's numofcycle); the sample height and material under
   the tip are taken at each cycle's middle (its contact) and held for the cycle (the
   clock's sample at the cycle's start).
4. One point per Z cycle (VEDA outputs once per controller update), at the x of the
   cycle's middle: the Z held in it (topography), the peak force (``peak_force_repulsive``)
   and its error, the most attractive force and the adhesion, the largest indentation, the
   dissipated energy, the mean force and deflection, the contact time and the smallest gap,
   each the exact integral or extremum over the cycle.

tools.raster strings passes into an image (``scan.lines``), like the AM and contact scans.
Time histories (``[output] time_histories = { x = [...], cycles = 5 }``): the force curves
at chosen positions, each from the first Z cycle at or after x, ``cycles`` Z cycles at
``simulation.points_per_cycle`` samples each, labelled with their x and their peak force.

Differences from VEDA (docs/veda-algorithms.md 3.16): VEDA updates Z at the step just after
the top, its peak force is max(0, F) (its running maximum restarts from 0), its
topography is the mean of the held Z over the current and the previous output point (its
anti-aliasing filter) and its points are labelled with the x at the update (the cycle's
end); the feature height it subtracts is the one at the update, the material switches at
every step.
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..cantilever import modal_forcing_from_drive, modal_properties
from ..config.errors import ConfigError
from ..config.fields import Quantity, Strict, quantity
from ..config.sections import CantileverConfig, ScanOutputConfig, SimulationConfig
from ..engine import clock as C
from ..engine.build import ZProgram, build_engine
from ..engine.run import Integrator
from ..instruments.pi import pi_params
from ..numerics.status import CONTROLLER_NOT_SETTLED
from ..observables import window_rows, windows_observables
from ..results.dataset import scan_history_dataset, variable
from ..topography import FeatureConfig, HeightMapConfig
from ..units import format_quantity
from .base import TOOLS, ParsedConfig, Progress, Tool, unused_setting
from .common import PERIOD_RECORD_FLOATS, history_bytes, internal_values, whole_cycles
from .histories import SampleGrid, ScanHistories, advance_window, check_scan_histories
from .raster import (check_raster, raster_plan, raster_scan, sample_name, scan_surface, second_material,
                     settle_controller)
from .scan import EngageFailure, ScanConfig
from .size import RunSize

__all__ = ["PeakForceConfig", "PeakForceControllerConfig", "PeakForceScanner", "run_peak_force",
           "estimate_peak_force"]

TOLERANCE = 0.02          # engaged: |F_peak - F_sp| / F_sp below this (VEDA's MAX_FORCE tolerance)
DWELL_Q = 100.0           # ... for 100 Q_1 / omega_1 (VEDA's 50 (2 Q / omega_1))
TIMEOUT = 9000.0          # give up after 9000 / omega_z (VEDA's peak-force timeout, nondim)
ENGAGE_CHUNK = 1          # Z cycles per engage check
MAX_RATIO = 0.1           # f_z at most this fraction of f_1: each cycle a quasi-static force curve
MIN_CYCLES = 2            # Z cycles in a line, at least
# The cost of a Z cycle in drive cycles of the approach tools (size.SECONDS_PER_CYCLE_PER_MODE):
# the cantilever's motion over the f_1 / f_z natural periods of a cycle, about half as dear
# as a driven cycle (peak-force/1: 1000 Z cycles, 35 natural periods each)
CYCLES_PER_NATURAL_PERIOD = 0.5


class PeakForceConfig(Strict):
    """The Z oscillation of peak force tapping (manual III L; VIII: Z base frequency, Peak
    Force Amplitude)."""

    frequency: Quantity("kHz", gt=0) = quantity(
        "2 kHz", "frequency f_z of the Z oscillation, well below the cantilever's resonance "
        "(at most f_1 / 10): each Z cycle is one force curve")
    amplitude: Quantity("nm", gt=0) = quantity(
        "12 nm", "amplitude A of the Z oscillation: the cantilever's base moves by A cos(2 pi f_z t) "
        "(peak to peak 2 A)")


class PeakForceControllerConfig(Strict):
    """The peak-force Z controller (manual III L, eq. 116-117 once per Z cycle). Defaults:
    VEDA's peak force example (setpoint 2 nN, KP = 0, KI = 0.1)."""

    setpoint: Quantity("nN") = quantity(
        "2 nN", "peak (largest, repulsive) tip-sample force of each Z cycle that the controller "
        "holds; > 0")
    proportional_gain: Quantity("", ge=0) = quantity(
        0.0, "KP of eq. 117 [nm per nN] (0: pure integral control)")
    integral_gain: Quantity("", gt=0) = quantity(
        0.1, "KI of eq. 117 [nm per nN per Z cycle], VEDA's convention: the integral adds the "
        "error once per Z cycle")


class _Plan:
    """The time scale and the points of a pass (SI): f_z [Hz], the Z cycles of a line
    (cycles), the cycle [s], the scan speed [m/s], the engage's dwell and timeout [Z cycles],
    the histories' sample grid."""

    def __init__(self, cfg: ParsedConfig, modes, size: float):
        pf = cfg.peak_force
        self.fz = pf.frequency
        self.cycles = whole_cycles(self.fz / cfg.scan.lines_per_second)
        self.cycle = 1.0 / self.fz
        self.speed = size * cfg.scan.lines_per_second
        w1 = float(modes.natural_frequency[0]) / self.fz      # omega_1 / omega_z
        self.dwell = DWELL_Q * float(modes.quality_factor[0]) / w1 / (2.0 * math.pi)
        self.timeout = TIMEOUT / (2.0 * math.pi)
        spp = cfg.simulation.points_per_cycle
        self.grid = SampleGrid(spp, self.cycle / spp, self.speed, self.cycles * spp, self.cycle,
                               aligned=True)


def _modes(cfg: ParsedConfig):
    cant = cfg.cantilever
    try:
        return modal_properties(cant.modes, list(cant.k), list(cant.f), list(cant.Q), cant.tip_mass_ratio,
                                None if cant.chi is None else list(cant.chi))
    except ValueError as exc:
        raise ConfigError(f"cantilever: {exc}") from None


def _nn(force: float) -> str:
    return format_quantity(force, "nN")


def _check(cfg: ParsedConfig) -> None:
    check_raster(cfg)
    unused_setting(cfg, "cantilever.z_drag", "the drag of the Z oscillation is not modelled in "
                   "peak-force (the drag acts on the Z program's motion only)")
    unused_setting(cfg, "simulation.points", "peak-force records one point per Z cycle (VEDA's)")
    sp = cfg.controller.setpoint
    if not sp > 0:
        raise ConfigError(f"controller.setpoint = {_nn(sp)} is out of range: allowed > 0 nN (the "
                          "largest force of each force curve is repulsive where the tip indents "
                          "the sample; a setpoint at or below zero is never reached)")
    modes = _modes(cfg)
    f1 = float(modes.natural_frequency[0])
    fz = cfg.peak_force.frequency
    if fz > MAX_RATIO * f1:
        raise ConfigError(f"peak_force.frequency = {format_quantity(fz, 'kHz')} is out of range: "
                          f"allowed up to {format_quantity(MAX_RATIO * f1, 'kHz')} (a tenth of the first "
                          f"natural frequency f_1 = {format_quantity(f1, 'kHz')}: well below the "
                          "resonance each Z cycle is a quasi-static force curve and the peak force is "
                          "the force the deflection shows)")
    cycles = fz / cfg.scan.lines_per_second
    if cycles < MIN_CYCLES:
        raise ConfigError(f"scan.lines_per_second = {cfg.scan.lines_per_second:g} /s is out of range: "
                          f"allowed up to {fz / MIN_CYCLES:.4g} /s (at least {MIN_CYCLES} Z cycles of "
                          f"{format_quantity(fz, 'kHz')} per line: one point per force curve)")
    check_scan_histories(cfg, _Plan(cfg, modes, raster_plan(cfg).size_x).grid, "Z cycles",
                         cfg.scan.lines or 1)


def _engage_hints(cfg: ParsedConfig, seconds: float) -> str:
    return (f"the controller could not bring the peak force to controller.setpoint = "
            f"{_nn(cfg.controller.setpoint)} within {format_quantity(seconds, 'ms')} (VEDA's limit, "
            "9000 / omega_z). If the peak force oscillates from cycle to cycle, decrease "
            "controller.integral_gain and proportional_gain; if it creeps, increase them (the "
            "peak-force examples show working values); check that peak_force.amplitude is large "
            "enough for the tip to leave the sample in each cycle")


class PeakForceScanner:
    """Peak force tapping as a scanner for tools.raster: engage once (steps 1-2), then
    pass after pass along a line (steps 3-4), each pass a Dataset on x (one point per Z
    cycle). `start`: the surface's (height, material) where the tip engages."""

    def __init__(self, cfg: ParsedConfig, progress: Progress | None, *, size: float,
                 start: tuple[float, float] = (0.0, 0.0), passes: int = 1):
        self.cfg, self.progress, self.passes = cfg, progress or Progress(), passes
        sim, pf, ctl = cfg.simulation, cfg.peak_force, cfg.controller
        modes = _modes(cfg)
        self.plan = plan = _Plan(cfg, modes, size)
        self.size = size
        self.amplitude = a = pf.amplitude
        # the Z oscillation: the base of an acoustic drive at f_z, its amplitude given
        forcing = modal_forcing_from_drive("acoustic", modes, plan.fz, a, cfg.cantilever.observed)
        self.internal = internal_values(modes, forcing, cfg.sample)
        self.omega = 2.0 * math.pi * plan.fz        # (VEDA's omega_scale: the Z frequency)
        self.period = 2.0 * math.pi                  # one Z cycle (nondim)
        self.h0, material0 = float(start[0]), float(start[1])
        table = np.zeros((plan.cycles + 1, C.TABLE_WIDTH))
        table[0, 0], table[0, 3] = self.h0, material0
        # eq. 117 once per cycle: e = F_sp - F_peak [nN], T = 1, dZ = -KP e - KI S [nm], i.e.
        # in SI the gains are m/N: the error in N and scale 1
        pi = pi_params(proportional_gain=ctl.proportional_gain, integral_gain=ctl.integral_gain,
                       sample_period=1.0, setpoint=ctl.setpoint, direction=-1.0, scale=1.0)
        clock = C.SampleClock(plan.fz, pi=pi, table=table, input="peak_force", at_period_ends=True)
        z00 = a + cfg.sample.contact_gap() + self.h0
        self.setup = build_engine(modes, forcing, cfg.sample, ZProgram(z00), time_scale=self.omega,
                                  length_scale=a, harmonic_frequencies=[0.0], clock=clock,
                                  feature=second_material(cfg))
        C.start_table(self.setup.fp, 10**15)        # (the start's surface until the scan starts)
        self.integ = Integrator(self.setup, self.period, rtol=sim.rtol, atol=sim.atol,
                                max_steps=sim.max_steps, method=sim.method, repeating=True,
                                progress=self.progress)
        self.x_end = plan.speed * plan.cycles * plan.cycle      # where a trace ends [m]
        self.done = 0
        self.recorded = []

    # 1-2: the controller engages from the start
    def engage(self) -> None:
        cfg, plan, setup = self.cfg, self.plan, self.setup
        self.progress.start(int(plan.dwell) + 10 + self.passes * plan.cycles, cfg.tool)
        C.engage(setup.fp)
        tol = TOLERANCE * cfg.controller.setpoint
        done = settle_controller(self.integ, tol, plan.dwell, plan.timeout, ENGAGE_CHUNK,
                                 lambda n: EngageFailure(CONTROLLER_NOT_SETTLED,
                                                         _engage_hints(cfg, n * plan.cycle)))
        C.recenter(setup.fp)
        self.engage_cycles = done
        self.z_engaged = self.integ.z_now()

    # 3-4: a pass along the line
    def scan_pass(self, seen, true_height, forward: bool = True, line: int = 0,
                  y: float = math.nan) -> xr.Dataset:
        """One pass (a trace if `forward`, else a retrace) as a Dataset on x, in the order
        scanned, one point per Z cycle."""
        if self.done >= self.passes:
            raise RuntimeError(f"the scanner was built for {self.passes} passes")
        setup, plan, integ = self.setup, self.plan, self.integ
        n = plan.cycles
        # sample first + j ends the pass's cycle j and sets what cycle j + 1 meets, at its middle
        first = C.samples_taken(setup.fp)
        mid = plan.speed * (np.arange(n + 1) + 0.5) * plan.cycle
        x_meet = np.clip(mid[1:] if forward else self.x_end - mid[1:], 0.0, self.size)
        surface = seen(x_meet)
        table = np.zeros((n, C.TABLE_WIDTH))
        table[:, 0] = surface.height
        table[:, 3] = surface.material
        C.write_table(setup, table, first)

        th = self.cfg.output.time_histories
        hist = (ScanHistories(plan.grid, th.x, th.cycles, y)
                if forward and th.x and line in th.lines else None)
        rec = advance_window(integ, n, hist.sampler if hist else None, 0)     # the pass in one call
        lay, lam, period = setup.layout, setup.length_scale, self.period
        obs = windows_observables(setup, rec.quad[:, np.newaxis], rec.mon[:, np.newaxis], period)
        topography = lay.get("quad", rec.quad, "z") / period * lam - self.z_engaged + self.h0
        deflection = lay.get("quad", rec.quad, "fourier_cos")[:, 0] / period * lam
        x = mid[:-1] if forward else self.x_end - mid[:-1]
        rows = window_rows(obs, topography=topography, deflection=deflection, x=x)
        self.done += 1
        if self.done == self.passes:
            self.progress.close()
        if hist is not None:
            self.recorded += hist.finish(self._peak)
        return _line(self.cfg, rows, true_height)

    def _peak(self, recording) -> float:
        return float(np.max(self.setup.layout.get("monitor", np.stack(recording.mon), "force_max")))

    def histories(self, taken, image: bool) -> xr.Dataset | None:
        """The recorded force curves in time (a Dataset on history, time), or None."""
        if not self.recorded:
            return None
        return scan_history_dataset(self.recorded, self.setup, self.plan.grid.dt, label="peak_force",
                                    z_reference=self.z_engaged - self.h0, taken=taken, image=image)

    def attrs(self) -> dict:
        cfg, plan = self.cfg, self.plan
        return {
            "tool": cfg.tool, "title": f"peak force tapping: {cfg.sample.model}, {sample_name(cfg)}",
            **self.internal,
            "setpoint_force_n": cfg.controller.setpoint, "z_frequency_hz": plan.fz,
            "z_amplitude_m": self.amplitude, "z_cycles_per_line": plan.cycles,
            "drive_cycles": self.done * plan.cycles,
            "scan_speed_m_per_s": plan.speed, "engage_cycles": self.engage_cycles,
            "z_engaged_m": self.z_engaged, "controller_samples": C.samples_taken(self.setup.fp),
            **{f"integrator_{k}": v for k, v in self.integ.counters().items()}}


def _line(cfg: ParsedConfig, rows: list, true_height) -> xr.Dataset:
    """A pass's points (one per Z cycle) as a Dataset on x (in the order scanned)."""
    dim = "x"
    x = np.array([r["x"] for r in rows])

    def col(name):
        return np.array([r[name] for r in rows])
    topo = col("topography")
    height = true_height(x)
    peak, low = col("peak_force_repulsive"), col("peak_force_attractive")
    data = {
        "topography": variable("topography", dim, topo),
        "sample_height": variable("sample_height", dim, height),
        "measurement_error": variable("measurement_error", dim, topo - height),
        "peak_force_repulsive": variable("peak_force_repulsive", dim, peak,
                                         long_name="peak force: largest tip-sample force of the Z cycle"),
        "peak_force_error": variable("peak_force_error", dim, peak - cfg.controller.setpoint),
        "peak_force_attractive": variable("peak_force_attractive", dim, low),
        "adhesion": variable("adhesion", dim, np.maximum(0.0, -low)),
        "deflection": variable("deflection", dim, col("deflection"),
                               long_name="observed deflection, mean over the Z cycle"),
        **{name: variable(name, dim, col(name), long_name=lname) for name, lname in (
            ("mean_force", "mean tip-sample force over the Z cycle"),
            ("indentation", "largest indentation in the Z cycle"),
            ("dissipated_energy", "tip-sample dissipated energy per Z cycle"),
            ("contact_time", "contact time per Z cycle"),
            ("min_gap", "smallest tip-sample gap in the Z cycle"))},
    }
    return xr.Dataset(data, coords={dim: variable("x", dim, x)})


def run_peak_force(cfg: ParsedConfig, progress: Progress | None = None) -> xr.Dataset:
    """Run peak force tapping: VEDA's single trace line (a Dataset on x, one point per Z
    cycle), or, with ``scan.lines``, an image on (y, x) (tools.raster) (SI)."""
    plan = raster_plan(cfg)
    surface = scan_surface(cfg, plan)
    start = surface.seen(np.zeros(1), plan.ys[0])
    scanner = PeakForceScanner(cfg, progress, size=plan.size_x,
                               start=(start.height[0], start.material[0]), passes=plan.passes)
    return raster_scan(scanner, surface, plan)


def estimate_peak_force(cfg: ParsedConfig) -> RunSize:
    """The size of a run (tools.size): its Z cycles (the engage's dwell added) as
    equivalent cycles (CYCLES_PER_NATURAL_PERIOD per natural period of f_1 in them), the
    records and the table of a pass, the result (about 20 floats per point)."""
    modes = _modes(cfg)
    raster = raster_plan(cfg)
    plan = _Plan(cfg, modes, raster.size_x)
    z_cycles = raster.passes * plan.cycles + plan.dwell + 20
    natural = float(modes.natural_frequency[0]) / plan.fz
    th = cfg.output.time_histories
    traced = sum(1 for j in th.lines if j < len(raster.ys))
    hist = len(th.x) * traced * plan.grid.length(th.cycles)
    points = plan.cycles * raster.passes
    memory = (8.0 * (PERIOD_RECORD_FLOATS + C.TABLE_WIDTH) * plan.cycles + 8.0 * 20 * points
              + history_bytes(modes.n_modes, hist))
    return RunSize(z_cycles * natural * CYCLES_PER_NATURAL_PERIOD, modes.n_modes, points, hist, memory,
                   stiff=cfg.simulation.method == "radau")


def _figure(ds):
    from ..results.figures import scan_figure
    from ..results.images import image_figure, is_image
    return image_figure(ds) if is_image(ds) else scan_figure(ds, "peak force tapping")


TOOLS.add("peak-force", Tool(
    "peak-force", "peak force tapping: the Z piezo oscillated well below resonance, each cycle a "
    "force curve, its peak force held at the setpoint by a PI controller on the mean Z; a line or "
    "an image (manual III L)",
    {"cantilever": CantileverConfig, "peak_force": PeakForceConfig, "scan": ScanConfig,
     "controller": PeakForceControllerConfig, "feature": FeatureConfig, "height_map": HeightMapConfig,
     "simulation": SimulationConfig, "output": ScanOutputConfig},
    run_peak_force, _figure, reference="manual III L", checks=(_check,), estimate=estimate_peak_force,
    unused={"simulation": {"transient_cycles": "the engage transient ends when the controller has "
                                               "settled (VEDA's rule)"}},
    plot_variables=("topography", "measurement_error", "peak_force_repulsive", "adhesion"), plot_x="x"))
