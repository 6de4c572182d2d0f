"""Contact-mode scanning (manual III K): a PI controller keeps the cantilever's static
deflection at its setpoint while the sample moves under the tip; the Z it needs is the
measured topography.

There is no drive: the cantilever (N eigenmodes) deflects only under the tip-sample
force, and the controller (manual IV E, eq. 116-117, sampled at f_s by the engine's
clock; instruments.pi.contact_pi_params) reads the observed deflection u at each sample
(VEDA's error setpoint - u). Its steady state on a flat sample is a force k u_sp (the
quasi-static cantilever, eq. 101 with q'' = q' = 0). The geometry convolution (manual IV
H) is the feature's (``feature.convolution``) or the height map's (``height_map.convolution``,
the sphere resting on the map in 2-D; topography.ScanSurface).

Protocol (VEDA's, its source read for the facts; docs/veda-algorithms.md 3.13):

1. The time scale is omega_1 (VEDA's omega_scale without a drive), lengths in nm (its
   A_scale: the GUI-disabled unconstrained amplitude, 1 nm). The base starts at rest with
   the tip 1 nm above the substrate's contact point (Z = 1 nm + a0) and the controller
   on from the start.
2. Engage: the controller moves Z until |u - u_sp| / |u_sp| stays below 1 % for 4 Q_1
   (in omega_1 t; VEDA's max(50 tau_LI, 4 Q / omega_1) without a lock-in); a controller
   that does not get there within max(9000, 40 Q_1) stops the run with VEDA's hints.
   Z is then taken as the reference and the controller's integral restarts from 0.
3. One trace line: x = size * lines_per_second * (t - t_engaged), 0 to size; the sample
   height under the tip (geometrically convolved if asked) is held between controller
   samples, like Z.
4. Output windows of a whole number of controller samples (ceil(samples / points); the
   samples sit in the middle of their intervals, none on a window's edge); each point is
   the exact integral or extremum over its window: the mean Z (the topography), the mean
   observed deflection (a Fourier integral at 0 Hz), the mean and peak forces, the
   largest indentation, the smallest gap; the true sample height at the window's middle.

Steps 3-4 are one pass of ``ContactScanner.scan_pass``; tools.raster strings passes into
an image (``scan.lines``: trace, the way back, the next line ...; ``scan.retrace`` records
the way back as *_retrace), VEDA's single line being one trace pass, exactly as before.
The tip engages over the sample at the scan's start (x = 0 on the first line; VEDA's
features: the flat substrate at height 0), and the topography is measured from there:
Z - Z_engaged + h(start).

Time histories (``[output] time_histories = { x = [...], cycles = 5 }``, VEDA's contact
scan's histories at X points; on the trace of the lines in
``output.time_histories.lines`` of an image): the output windows that hold them are sampled at about
``simulation.points_per_cycle`` samples per period of f_1 (a whole number per window),
each history from the first sample at or after x for ``cycles`` periods of f_1 (VEDA's
time unit here), labelled with its x and its mean observed deflection (tools.histories).

VEDA reports its topography as the mean of the held Z over two output windows (its
anti-aliasing filter), the deflection error and the sample height at the window's end
and its indentation as the last in-contact value of the window; vedapy's point is one
window, centred at its x (test_contact_scan compares them with that shift). VEDA's
signal-to-noise input is disabled in this tool and its noise reaches only the lock-ins,
which contact mode does not use: the deflection the controller reads is noise-free, so
the tool has no [noise] section.
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..config.errors import ConfigError
from ..config.instruments import ContactControllerConfig
from ..config.sections import CantileverConfig, ScanOutputConfig, SimulationConfig
from ..engine import clock as C
from ..engine.build import ZProgram, build_engine
from ..engine.run import Integrator
from ..instruments.pi import contact_pi_params
from ..numerics.status import CONTROLLER_NOT_SETTLED
from ..observables import window_rows, windows_observables
from ..results.dataset import scan_history_dataset, variable
from ..topography import FeatureConfig, HeightMapConfig
from ..units import format_quantity, from_si
from .base import TOOLS, ParsedConfig, Progress, Tool, unused_setting
from .common import PERIOD_RECORD_FLOATS, history_bytes, internal_values, undriven_cantilever, whole_cycles
from .histories import SampleGrid, ScanHistories, advance_window, check_scan_histories
from .raster import (check_raster, raster_plan, raster_scan, sample_name, scan_surface, second_material,
                     pass_table, settle_controller)
from .scan import EngageFailure, ScanConfig
from .size import RunSize

__all__ = ["run_contact_scan", "estimate_contact_scan", "ScanPlan", "ContactScanner"]

LENGTH_SCALE = 1e-9       # Lambda [m]: VEDA's A_scale of the contact tool (1 nm)
START_GAP = 1e-9          # VEDA's Z0 = 1 nm (+ a0): the tip starts this far above contact
TOLERANCE = 0.01          # engaged: |u - u_sp| / |u_sp| below this (VEDA's DEFLECTION_Z)
DWELL_Q = 4.0             # ... for 4 Q_1 (nondim time omega_1 t)
TIMEOUT, TIMEOUT_Q = 9000.0, 40.0   # give up after max(9000, 40 Q_1) (omega_1 t)
LOW_SAMPLES = 5           # VEDA: fewer controller samples per ring-down (3 Q_i periods) is "very low"
ENGAGE_CHUNK = 10         # output windows per engage check
# The cost of a scan in drive cycles of the approach tools (size.SECONDS_PER_CYCLE_PER_MODE):
# one per period of f_1 (the steps the cantilever's motion needs) and this many per
# controller sample (each an event that ends a step: contact-scan/1, 1.1e5 samples and
# 1.1e3 periods, took 1.4-2 s warm, as long as 45,000 cycles of am-approach-basic/1 on the
# same machine)
CYCLES_PER_SAMPLE = 0.4


class ScanPlan:
    """The time scale and output windows of a pass of a contact scan along a line `size`
    [m] long, from the config (SI).

    Attributes: f1 [Hz] (omega_1 / 2 pi, the time scale), duration [s] (the trace line),
    samples [float] (controller samples in the line), per_point (samples per output
    window), points (output windows), window [s], speed [m/s], dwell and timeout [s] of
    the engage.
    """

    def __init__(self, cfg: ParsedConfig, modes, size: float):
        fs = cfg.controller.sampling_frequency
        self.f1 = float(modes.natural_frequency[0])
        q1 = float(modes.quality_factor[0])
        self.speed = size * cfg.scan.lines_per_second
        self.duration = 1.0 / cfg.scan.lines_per_second
        self.samples = self.duration * fs
        self.per_point = max(1, whole_cycles(self.samples / cfg.simulation.points))
        self.points = int(math.floor(self.samples / self.per_point * (1.0 + 1e-12)))
        self.window = self.per_point / fs
        omega1 = 2.0 * math.pi * self.f1
        self.dwell = DWELL_Q * q1 / omega1
        self.timeout = max(TIMEOUT, TIMEOUT_Q * q1) / omega1
        # time histories: a whole number of samples per window, about points_per_cycle per
        # period of f_1
        spw = max(1, int(round(cfg.simulation.points_per_cycle * self.f1 * self.window)))
        self.grid = SampleGrid(spw, self.window / spw, self.speed, self.points * spw, 1.0 / self.f1,
                               aligned=False)


def _check(cfg: ParsedConfig) -> None:
    check_raster(cfg)
    unused_setting(cfg, "cantilever.z_drag", "Z moves in steps at the controller's samples; VEDA "
                   "neglects the drag of the Z motion while scanning (manual III B, assumption 5)")
    modes, _ = undriven_cantilever(cfg.cantilever)
    fs = cfg.controller.sampling_frequency
    ringdown = float(np.max(3.0 * np.asarray(modes.quality_factor) / np.asarray(modes.natural_frequency)))
    if ringdown * fs < LOW_SAMPLES:
        raise ConfigError(f"controller.sampling_frequency = {format_quantity(fs, 'MHz')} is very low: "
                          f"{ringdown * fs:.2g} samples while the cantilever rings down (3 Q natural "
                          f"periods, {from_si(ringdown, 'ms'):.3g} ms); allowed >= "
                          f"{from_si(LOW_SAMPLES / ringdown, 'MHz'):.3g} MHz (VEDA's limit: the "
                          "controller could not follow the cantilever)")
    samples = fs / cfg.scan.lines_per_second
    if samples < cfg.simulation.points:
        raise ConfigError(f"scan.lines_per_second = {cfg.scan.lines_per_second:g}: the line lasts "
                          f"{samples:.0f} controller samples, fewer than simulation.points = "
                          f"{cfg.simulation.points} (at least one sample per point); lower the scan "
                          "speed or the points, or raise controller.sampling_frequency")
    check_scan_histories(cfg, ScanPlan(cfg, modes, raster_plan(cfg).size_x).grid, "periods of f_1",
                         cfg.scan.lines or 1)


def _engage_hints(cfg: ParsedConfig, seconds: float) -> str:
    return (f"the controller could not bring the deflection to controller.setpoint = "
            f"{format_quantity(cfg.controller.setpoint, 'nm')} within {format_quantity(seconds, 'ms')} "
            "(VEDA's limit). If the deflection oscillates rapidly, decrease "
            "controller.proportional_gain and integral_gain; if it stays stuck, increase them "
            "(the contact-scan examples show working values); a setpoint the sample cannot "
            "hold (a negative one beyond the adhesion) is never reached")


class ContactScanner:
    """The contact scan of manual III K as a scanner for tools.raster: engage once (steps
    1-2), then pass after pass along a line (steps 3-4), each pass a Dataset on x.

    A pass runs at the scan speed for the line's time (1 / lines_per_second), from x = 0
    to the line's end (forward: a trace) or back (a retrace); `seen(x)` gives what the tip
    meets along it (topography.ScanSurface.seen at the line's y: its height, convolved if
    asked, and material), `true_height(x)` the true height. The passes follow each other
    without a pause: the controller runs on across them. `start`: the surface's (height,
    material) where the tip engages (x = 0 of the first line); the topography is measured
    from there (Z - Z_engaged + h(start); 0 for VEDA's features on their substrate).
    """

    def __init__(self, cfg: ParsedConfig, progress: Progress | None, *, size: float,
                 start: tuple[float, float] = (0.0, 0.0), passes: int = 1):
        self.cfg, self.progress, self.passes = cfg, progress or Progress(), passes
        sim = cfg.simulation
        modes, forcing = undriven_cantilever(cfg.cantilever)
        self.internal = internal_values(modes, forcing, cfg.sample)
        self.plan = plan = ScanPlan(cfg, modes, size)
        self.size = size
        self.omega = omega = 2.0 * math.pi * plan.f1
        fs = cfg.controller.sampling_frequency
        self.n_samples = plan.points * plan.per_point + 2          # controller samples of a pass
        self.h0, material0 = float(start[0]), float(start[1])
        # before the scan the tip sits on the start's surface (a flat substrate for VEDA's features)
        table = np.zeros((self.n_samples, C.TABLE_WIDTH))
        table[0, 0], table[0, 3] = self.h0, material0
        # samples in the middle of their intervals: a window of per_point intervals holds
        # per_point samples, none on its edges
        clock = C.SampleClock(fs, pi=contact_pi_params(cfg.controller, natural_frequency=plan.f1),
                              table=table, first_sample=0.5 / fs, input="deflection")
        z00 = START_GAP + cfg.sample.contact_gap() + self.h0
        # (a Fourier integral at 0 Hz is the integral of the deflection: its mean per window)
        self.setup = build_engine(modes, forcing, cfg.sample, ZProgram(z00), time_scale=omega,
                                  length_scale=LENGTH_SCALE, harmonic_frequencies=[0.0], clock=clock,
                                  feature=second_material(cfg))
        C.start_table(self.setup.fp, 10**15)        # (the start's surface until the scan starts)
        self.period = plan.window * omega           # one output window (nondim)
        self.integ = Integrator(self.setup, self.period, rtol=sim.rtol, atol=sim.atol,
                                max_steps=sim.max_steps, method=sim.method, repeating=False,
                                progress=self.progress, period_name="output windows")
        self.x_end = plan.speed * plan.points * plan.window       # where a trace ends [m]
        self.done = 0                # passes scanned
        self.recorded = []           # the time histories (results.dataset.ScanHistory)

    # 1-2: the controller engages from the start
    def engage(self) -> None:
        cfg, plan, setup, integ = self.cfg, self.plan, self.setup, self.integ
        dwell = plan.dwell / plan.window                 # windows
        timeout = plan.timeout / plan.window
        self.progress.start(int(dwell) + ENGAGE_CHUNK + self.passes * plan.points, cfg.tool)
        C.engage(setup.fp)
        tol = TOLERANCE * abs(cfg.controller.setpoint)
        done = settle_controller(
            integ, tol, dwell, timeout, ENGAGE_CHUNK,
            lambda n: EngageFailure(CONTROLLER_NOT_SETTLED, _engage_hints(cfg, n * plan.window)))
        C.recenter(setup.fp)
        self.engage_windows = done
        self.z_engaged = integ.z_now()           # the reference of the topography

    # 3-4: a pass along the line
    def scan_pass(self, seen, true_height, forward: bool = True, line: int = 0,
                  y: float = math.nan) -> xr.Dataset:
        """One pass (a trace if `forward`, else a retrace) as a Dataset on x, in the order
        scanned; the trace of a line (numbered from 0, at `y`) that output.time_histories
        names records its histories."""
        if self.done >= self.passes:
            raise RuntimeError(f"the scanner was built for {self.passes} passes")
        setup, integ, plan, omega = self.setup, self.integ, self.plan, self.omega
        t_pass = integ.t
        first, table = pass_table(setup, self.n_samples, seen, t_pass=t_pass, speed=plan.speed,
                                  omega=omega, x_end=self.x_end, size=self.size, forward=forward)
        C.write_table(setup, table, first)

        lay, period = setup.layout, self.period
        th = self.cfg.output.time_histories
        hist = (ScanHistories(plan.grid, th.x, th.cycles, y)
                if forward and th.x and line in th.lines else None)
        # the whole pass in one call of the engine (a window is one period here)
        n = plan.points
        rec = advance_window(integ, n, hist.sampler if hist else None, 0)
        obs = windows_observables(setup, rec.quad[:, np.newaxis], rec.mon[:, np.newaxis], period)
        topography = lay.get("quad", rec.quad, "z") / period * LENGTH_SCALE - self.z_engaged + self.h0
        deflection = lay.get("quad", rec.quad, "fourier_cos")[:, 0] / period * LENGTH_SCALE
        run = plan.speed * (np.arange(n) + 0.5) * period / omega      # (at each window's middle)
        rows = window_rows(obs, topography=topography, deflection=deflection,
                           x=run if forward else self.x_end - run)
        self.done += 1
        if self.done == self.passes:
            self.progress.close()
        if hist is not None:
            self.recorded += hist.finish(self._mean_deflection)
        return _line(self.cfg, rows, true_height)

    def _mean_deflection(self, recording) -> float:
        return float(np.mean(self.setup.layout.get("history", recording.flat(), "signal")))

    def histories(self, taken, image: bool) -> xr.Dataset | None:
        """The recorded time histories (a Dataset on history, time), or None; `taken`: the
        result's per-point names (a history's variable of such a name gets "_history")."""
        if not self.recorded:
            return None
        return scan_history_dataset(self.recorded, self.setup, self.plan.grid.dt, label="deflection",
                                    z_reference=self.z_engaged - self.h0, taken=taken, image=image)

    def attrs(self) -> dict:
        """The run's attributes (after its passes)."""
        cfg, plan = self.cfg, self.plan
        return {
            "tool": cfg.tool, "title": f"contact scan: {cfg.sample.model}, {sample_name(cfg)}",
            **self.internal,
            "setpoint_deflection_m": cfg.controller.setpoint,
            "setpoint_force_n": float(cfg.cantilever.k[0]) * cfg.controller.setpoint,
            "samples_per_point": plan.per_point, "window_s": plan.window,
            "scan_speed_m_per_s": plan.speed, "natural_frequency_hz": plan.f1,
            "engage_s": self.engage_windows * plan.window, "z_engaged_m": self.z_engaged,
            "controller_samples": C.samples_taken(self.setup.fp),
            **{f"integrator_{k}": v for k, v in self.integ.counters().items()}}


def _line(cfg: ParsedConfig, rows: list, true_height) -> xr.Dataset:
    """A pass's points as a Dataset on x (in the order scanned)."""
    dim = "x"
    x = np.array([r["x"] for r in rows])

    def col(name):
        return np.array([r[name] for r in rows])
    topo, defl = col("topography"), col("deflection")
    height = true_height(x)      # (the true one, not convolved)
    data = {
        "topography": variable("topography", dim, topo),
        "sample_height": variable("sample_height", dim, height),
        "measurement_error": variable("measurement_error", dim, topo - height),
        "deflection": variable("deflection", dim, defl, long_name="observed deflection, mean over "
                               "the point (photodiode or true deflection)"),
        "deflection_error": variable("deflection_error", dim, defl - cfg.controller.setpoint),
        **{name: variable(name, dim, col(name)) for name in
           ("mean_force", "peak_force_repulsive", "peak_force_attractive", "indentation", "min_gap")},
    }
    return xr.Dataset(data, coords={dim: variable("x", dim, x)})


def run_contact_scan(cfg: ParsedConfig, progress: Progress | None = None) -> xr.Dataset:
    """Run a contact scan: VEDA's single trace line (a Dataset on x), or, with
    ``scan.lines``, an image on (y, x) (tools.raster), trace and, with ``scan.retrace``,
    retrace (SI)."""
    plan = raster_plan(cfg)
    surface = scan_surface(cfg, plan)
    start = surface.seen(np.zeros(1), plan.ys[0])
    scanner = ContactScanner(cfg, progress, size=plan.size_x, start=(start.height[0], start.material[0]),
                             passes=plan.passes)
    return raster_scan(scanner, surface, plan)


def estimate_contact_scan(cfg: ParsedConfig) -> RunSize:
    """The size of a contact scan (tools.size): the periods of f_1 and controller samples
    of its passes (the engage's dwell added) as equivalent cycles, the records of a window,
    the clock's per-sample table (TABLE_WIDTH floats and the sample times) and the result
    (about 20 floats per point)."""
    modes, _ = undriven_cantilever(cfg.cantilever)
    raster = raster_plan(cfg)
    plan = ScanPlan(cfg, modes, raster.size_x)
    seconds = raster.passes * plan.duration + plan.dwell + plan.window * ENGAGE_CHUNK
    cycles = seconds * (plan.f1 + CYCLES_PER_SAMPLE * cfg.controller.sampling_frequency)
    th = cfg.output.time_histories
    traced = sum(1 for j in th.lines if j < len(raster.ys))
    hist = len(th.x) * traced * plan.grid.length(th.cycles)
    points = plan.points * raster.passes
    memory = (8.0 * PERIOD_RECORD_FLOATS * plan.points + 8.0 * (C.TABLE_WIDTH + 4) * plan.samples
              + 8.0 * 20 * points + history_bytes(modes.n_modes, hist))
    return RunSize(cycles, modes.n_modes, points, hist, memory, stiff=cfg.simulation.method == "radau")


def _figure(ds):
    from ..results.figures import scan_figure
    from ..results.images import image_figure, is_image
    return image_figure(ds) if is_image(ds) else scan_figure(ds, "contact scan")


TOOLS.add("contact-scan", Tool(
    "contact-scan", "contact-mode scan: PI controller on the static deflection over a feature or a "
    "height map, with the tip's geometric convolution; a line or an image (manual III K)",
    {"cantilever": CantileverConfig, "scan": ScanConfig, "controller": ContactControllerConfig,
     "feature": FeatureConfig, "height_map": HeightMapConfig, "simulation": SimulationConfig,
     "output": ScanOutputConfig},
    run_contact_scan, _figure, reference="manual III K", checks=(_check,),
    estimate=estimate_contact_scan,
    unused={"simulation": {"transient_cycles": "the engage transient ends when the controller "
                                               "has settled (VEDA's rule)"}},
    plot_variables=("topography", "measurement_error", "deflection_error", "mean_force"), plot_x="x"))
