"""AM scanning (manual III B basic, III D advanced): a PI controller keeps the lock-in
amplitude of the first drive at its setpoint while the sample moves under the tip; the Z it
needs is the measured topography.

One protocol serves both tools: am-scan-basic is am-scan-advanced restricted to one
eigenmode and one drive. With several eigenmodes and a second drive frequency (bimodal,
manual III D 1) the controller still reads the first drive's lock-in only (VEDA's); the
second drive runs open loop and is measured by its own lock-in (same time constant and
order, the same noisy signal) and by its Fourier integrals: amplitude_2, phase_2,
lockin_amplitude_2, lockin_phase_2.

Protocol (VEDA's, its source read for the facts; docs/veda-algorithms.md 3.12, 3.14):

1. The base starts at Z = A0 + a0 (the free orbit just reaches the sample); the lock-in
   settles for 20 of its time constants with the controller off.
2. Engage: the controller (eq. 116-117, sampled at f_s by the engine's clock) moves Z until
   |A/A0 - Asp| / Asp stays below 1.5 % (0.5 % for low features and holes) for
   max(50 tau, 4 Q/omega_1); a controller that does not get there within
   max(9000, 500 tau, 40 Q/omega_1) (nondimensional time) stops the run with VEDA's hints.
   Z is then taken as the reference and the controller's integral restarts from 0.
3. One trace line: x = size * lines_per_second * (t - t_engaged), 0 to size; the sample
   height under the tip (geometrically convolved if asked) is held between controller
   samples, like Z; the noise of the deflection signal is on from here.
4. Output windows of whole drive cycles (VEDA's ceil(cycles / points)), with a second drive
   lengthened to hold a whole number of its periods as well (common.window_cycles; VEDA's
   windows are the same length and do not look at the second drive); each point is the
   exact integral or extremum over its window (amplitude, phase, forces, indentation,
   contact time, dissipation, virial), the mean Z of the window (the topography), the
   lock-in at the window's end, and the true sample height at the window's middle.

Steps 3-4 are one pass of ``AMScanner.scan_pass``; tools.raster strings passes into an
image (``scan.lines``: trace, the way back, the next line ...), VEDA's single line being
one trace pass. Time histories (``[output] time_histories = { x = [...] }``) are taken on
the trace of the chosen lines (tools.histories: each from the first drive cycle at or after
x, ``cycles`` cycles at ``simulation.points_per_cycle`` samples each, the deflection,
force, gap, gap rate, modal responses and the topography signal, labelled with their x and
the A/A0 of their own cycles); without them every window is integrated exactly as before. The tip engages over the sample at the scan's start (x = 0 on the first
line; a flat substrate at height 0 for VEDA's features), and the topography is measured
from there: Z - Z_engaged + h(start).
"""
from __future__ import annotations

import math
from typing import Optional

import numpy as np
import xarray as xr
from pydantic import Field

from ..config.errors import ConfigError
from ..config.fields import Quantity, Strict, quantity
from ..config.instruments import ControllerConfig, LockinConfig, NoiseConfig
from ..config.sections import CantileverConfig, ExcitationConfig, ScanOutputConfig, SimulationConfig
from ..engine import clock as C
from ..engine.build import ZProgram, build_engine
from ..engine.run import Integrator
from ..instruments.noise import NOISE_GAUSSIAN, NOISE_UNIFORM, noise_half_width
from ..instruments.noise_response import noise_response
from ..instruments.pi import am_pi_params
from ..numerics.status import CONTROLLER_NOT_SETTLED, SimulationError
from ..observables import window_observables, window_rows, windows_observables
from ..results.dataset import point_variables, scan_history_dataset, variable
from ..topography import FeatureConfig, HeightMapConfig
from ..units import format_quantity
from .base import TOOLS, ParsedConfig, Progress, Tool, unused_setting
from .common import (cantilever_and_drive, history_bytes, internal_values, repeats_every_cycle,
                     require_one_mode_one_drive, whole_cycles, window_attrs, window_cycles)
from .histories import SampleGrid, ScanHistories, advance_window, check_scan_histories
from .raster import (check_raster, raster_plan, raster_scan, sample_name, scan_surface, second_material,
                     pass_table, settle_controller)
from .size import RunSize

__all__ = ["ScanConfig", "AMScanner", "run_am_scan", "EngageFailure"]

LOCKIN_SETTLE = 20.0      # lock-in time constants before the controller is switched on
TOLERANCE, TOLERANCE_LOW = 0.015, 0.005   # engaged: |A/A0 - Asp| / Asp below this
ENGAGE_CHUNK = 10         # drive cycles per engage check
MAX_LINES = 4096          # scan lines of an image


class ScanConfig(Strict):
    """The scan line (manual III B, VIII: Scan size, Scan lines per second), and the lines
    of an image (beyond VEDA: tools.raster)."""

    size: Quantity("nm", gt=0) = quantity("150 nm", "scan size: x runs from 0 to size (with a "
                                          "height map: default the map's length along x)")
    lines_per_second: Quantity("", gt=0) = quantity(13.33, "scan lines per second [1/s]: the "
                                                    "tip crosses the scan in 1/lines_per_second")
    lines: Optional[int] = Field(None, ge=1, le=MAX_LINES, description="scan lines of an image "
                                 "(along y, at y = (j + 1/2) size_y / lines): the results are images "
                                 "on (y, x); none: VEDA's single line, results on x")
    size_y: Optional[Quantity("nm", gt=0)] = quantity(
        None, "scan size along y (an image: with scan.lines); default size, or with a height map "
        "the map's length along y")
    retrace: bool = Field(False, description="record the way back along each line (x from its end "
                          "to 0, at the same speed) as *_retrace variables on the trace's x; an "
                          "image scans the way back in any case (a real AFM's fast axis)")


class EngageFailure(SimulationError):
    """The controller did not bring the amplitude to its setpoint in time."""


def _check_basic(cfg: ParsedConfig) -> None:
    require_one_mode_one_drive(cfg, "am-scan-advanced")       # (manual III B)
    _check(cfg)


def line_windows(cfg) -> tuple[int, int]:
    """(drive cycles per output window, windows) of a pass along the line."""
    drives = list(cfg.excitation.frequency)
    n_cycles = whole_cycles(drives[0] / cfg.scan.lines_per_second)
    per_point = window_cycles(max(1, whole_cycles(n_cycles / cfg.simulation.points)), drives)
    return per_point, n_cycles // per_point


def history_grid(cfg, size: float) -> SampleGrid:
    """The time histories' sample grid of a trace of length `size` [m]: whole drive cycles
    of simulation.points_per_cycle samples."""
    fd, spp = cfg.excitation.frequency[0], cfg.simulation.points_per_cycle
    per_point, n_points = line_windows(cfg)
    return SampleGrid(spp, 1.0 / (fd * spp), size * cfg.scan.lines_per_second, n_points * per_point * spp,
                      1.0 / fd, aligned=True)


def _check(cfg: ParsedConfig) -> None:
    check_raster(cfg)
    unused_setting(cfg, "cantilever.z_drag", "Z moves in steps at the controller's samples; VEDA "
                   "neglects the drag of the Z motion while scanning (manual III B, assumption 5)")
    if cfg.noise.signal_to_noise is None:
        for key in ("seed", "distribution", "samples_per_cycle"):
            unused_setting(cfg, f"noise.{key}", "there is no noise (noise.signal_to_noise is not set)")
    fd = cfg.excitation.frequency[0]
    cycles_per_sample = fd / cfg.controller.sampling_frequency
    if cycles_per_sample > 1.0:
        raise ConfigError(f"controller.sampling_frequency = "
                          f"{format_quantity(cfg.controller.sampling_frequency, 'MHz')} is below the drive "
                          f"frequency {format_quantity(fd, 'kHz')}: allowed >= the drive frequency "
                          "(the controller reads the lock-in several times per cycle)")
    cycles = fd / cfg.scan.lines_per_second
    if cycles < cfg.simulation.points:
        points = cfg.simulation.points
        raise ConfigError(f"invalid configuration: scan.lines_per_second = {cfg.scan.lines_per_second:g} "
                          f"/s is out of range: allowed up to {fd / points:.4g} /s, at least one drive "
                          f"cycle per pixel (the line of simulation.points = {points} pixels would last "
                          f"{cycles:.0f} cycles of {format_quantity(fd, 'kHz')}); lower the scan speed or "
                          "the points")
    check_scan_histories(cfg, history_grid(cfg, raster_plan(cfg).size_x), "drive cycles",
                         cfg.scan.lines or 1)


def _tolerance(relief: float, a0: float) -> float:
    """VEDA's engage tolerance: 0.5 % where the feature is low (its signed height `relief`
    <= A0/2, holes included: VEDA compares the signed height), 1.5 % otherwise or without
    a feature (a height map: its peak-to-peak height)."""
    return TOLERANCE if (relief / a0 > 0.5 or relief == 0.0) else TOLERANCE_LOW


def _engage_hints(cfg: ParsedConfig, seconds: float) -> str:
    order = cfg.lockin.order
    return (f"the controller could not bring A/A0 to controller.setpoint = {cfg.controller.setpoint:g} "
            f"within {format_quantity(seconds, 'ms')}. Check the approach curve (am-approach-basic with these "
            "inputs) that the setpoint is not in a bistable region; if A/A0 oscillates rapidly, "
            "decrease controller.proportional_gain and integral_gain; if it stays stuck, increase "
            "them; check that lockin.time_constant is not too small (a bandwidth below a tenth of "
            "the resonance)" + ("; a 2nd or 4th order lock-in may help" if order == 1 else ""))


def _noise_response(cfg: ParsedConfig, a0: float, t0: float, tau: float, sample_times, edges):
    """Per drive, the measurement noise's part of its lock-in at the sample times and of
    its Fourier integrals per window (instruments.noise_response; one noise stream, seen
    at each drive's phase), nondim; None without noise."""
    n = cfg.noise
    if n.signal_to_noise is None:
        return None
    dist = NOISE_GAUSSIAN if n.distribution == "gaussian" else NOISE_UNIFORM
    drives = cfg.excitation.frequency
    return [noise_response(seed=n.seed, half_width=noise_half_width(n.signal_to_noise, a0) / a0,
                           distribution=dist, samples_per_cycle=n.samples_per_cycle, t0=t0,
                           order=cfg.lockin.order, rc=tau, sample_times=sample_times,
                           window_edges=edges, phase_rate=f / drives[0])
            for f in drives]


class AMScanner:
    """The AM scan of manual III B as a scanner for tools.raster: engage once (steps 1-2),
    then pass after pass along a line (steps 3-4), each pass a Dataset on x.

    A pass runs at the scan speed for the line's time (1 / lines_per_second), from x = 0
    to the line's end (forward: a trace) or back (a retrace); `seen(x)` gives what the tip
    meets along it (topography.ScanSurface.seen at the line's y), `true_height(x)` the true
    height. The passes follow each other without a pause, so the noise (one stream over
    the whole scan, instruments.noise_response) and the controller run on across them.
    """

    def __init__(self, cfg: ParsedConfig, progress: Progress | None, *, size: float,
                 start: tuple[float, float], relief: float, passes: int = 1):
        self.cfg, self.progress, self.passes = cfg, progress or Progress(), passes
        sim = cfg.simulation
        modes, forcing = cantilever_and_drive(cfg.cantilever, cfg.excitation)
        self.internal = internal_values(modes, forcing, cfg.sample)
        self.drives = drives = list(cfg.excitation.frequency)
        self.fd = fd = drives[0]
        self.a0 = a0 = cfg.excitation.free_amplitude[0]
        self.omega = 2.0 * math.pi * fd
        self.period = 2.0 * math.pi
        self.fs = fs = cfg.controller.sampling_frequency
        self.size, self.speed = size, size * cfg.scan.lines_per_second
        tc = cfg.lockin.seconds(fd)
        self.q1, self.w1 = modes.quality_factor[0], modes.natural_frequency[0] / fd   # omega_1 / omega_d
        self.per_point, self.n_points = per_point, n_points = line_windows(cfg)
        self.n_samples = int(math.ceil(n_points * per_point / fd * fs)) + 2     # controller samples of a pass
        self.duration = per_point * self.period                 # of a window (nondim)
        self.x_end = self.speed * n_points * self.duration / self.omega   # where a trace ends [m]
        # the sample where the tip engages (x = 0 of the first line): its height, material
        self.h0, material0 = float(start[0]), float(start[1])
        self.relief = relief
        table = np.zeros((self.n_samples, C.TABLE_WIDTH))
        table[0, 0], table[0, 3] = self.h0, material0
        clock = C.SampleClock(fs, a0, pi=am_pi_params(cfg.controller, free_amplitude=a0, drive_frequency=fd),
                              table=table, first_sample=1.0 / fs)
        z00 = a0 + cfg.sample.contact_gap() + self.h0
        self.setup = build_engine(modes, forcing, cfg.sample, ZProgram(z00), time_scale=self.omega,
                                  length_scale=a0, harmonic_frequencies=drives, lockin_time_constant=tc,
                                  lockin_order=cfg.lockin.order, clock=clock, feature=second_material(cfg))
        self.tau = self.setup.lockin_rc        # (VEDA's LockInTC_nd)
        C.start_table(self.setup.fp, 10**15)   # (the start's surface, no noise, until the scan starts)
        self.integ = Integrator(self.setup, self.period, rtol=sim.rtol, atol=sim.atol, max_steps=sim.max_steps,
                                method=sim.method, repeating=repeats_every_cycle(cfg.excitation),
                                progress=self.progress)
        self.done = 0               # passes scanned
        self.noise = None
        self.grid = history_grid(cfg, size)
        self.recorded = []           # the time histories (results.dataset.ScanHistory)

    # 1-2: the lock-in settles, then the controller engages
    def engage(self) -> None:
        cfg, setup, integ, period = self.cfg, self.setup, self.integ, self.period
        settle = whole_cycles(LOCKIN_SETTLE * self.tau / period)
        dwell = max(50.0 * self.tau, 4.0 * self.q1 / self.w1) / period              # cycles
        timeout = max(9000.0, 500.0 * self.tau, 40.0 * self.q1 / self.w1) / period    # cycles
        self.progress.start(settle + int(dwell) + self.passes * self.n_points * self.per_point, cfg.tool)
        integ.advance(settle)
        C.engage(setup.fp)
        tol = _tolerance(self.relief, self.a0) * cfg.controller.setpoint
        done = settle + settle_controller(
            integ, tol, dwell, timeout, ENGAGE_CHUNK,
            lambda n: EngageFailure(CONTROLLER_NOT_SETTLED, _engage_hints(cfg, (settle + n) / self.fd)))
        C.recenter(setup.fp)
        self.engage_cycles = done
        self.z_engaged = integ.z_now()           # the reference of the topography

    def _start_noise(self) -> None:
        """The noise of every pass, one stream from the scan's start: at the controller's
        samples (they lie on a fixed grid) and per output window."""
        fp = self.setup.fp
        self.t_scan = self.integ.t
        self.first = C.samples_taken(fp)
        n_all = int(math.ceil(self.passes * self.n_points * self.per_point / self.fd * self.fs)) + 2
        tau_all = C.next_sample_time(fp) + C.sample_period(fp) * np.arange(n_all)
        edges = self.t_scan + self.period * self.per_point * np.arange(self.passes * self.n_points + 1)
        self.n_all = n_all
        self.noise = _noise_response(self.cfg, self.a0, self.t_scan, self.tau,
                                     np.concatenate([tau_all, edges[1:]]), edges)

    # 3-4: a pass along the line
    def scan_pass(self, seen, true_height, forward: bool = True, line: int = 0,
                  y: float = math.nan) -> xr.Dataset:
        """One pass (a trace if `forward`, else a retrace) as a Dataset on x, in the order
        scanned; the trace of a line (numbered from 0, at `y`) that output.time_histories
        names records its histories."""
        if self.done >= self.passes:
            raise RuntimeError(f"the scanner was built for {self.passes} passes")
        if self.done == 0:
            self._start_noise()
        setup, integ, a0 = self.setup, self.integ, self.a0
        speed, omega, size, duration = self.speed, self.omega, self.size, self.duration
        t_pass = integ.t
        first, table = pass_table(setup, self.n_samples, seen, t_pass=t_pass, speed=speed, omega=omega,
                                  x_end=self.x_end, size=size, forward=forward)
        noise = self.noise
        if noise is not None:         # (the controller reads drive 1's lock-in)
            at = np.minimum(first - self.first + np.arange(self.n_samples), self.n_all - 1)
            table[:, 1] = noise[0].x_at[at] * a0
            table[:, 2] = noise[0].y_at[at] * a0
        C.write_table(setup, table, first)

        lay = setup.layout
        cos_at = lay.index("quad", "fourier_cos")          # (one per drive)
        sin_at = lay.index("quad", "fourier_sin")
        th = self.cfg.output.time_histories
        hist = ScanHistories(self.grid, th.x, th.cycles, y) if forward and th.x and line in th.lines else None
        # the whole pass in one call of the engine (windows are consecutive runs of periods;
        # the lock-in is read at each window's last period end, from the monitors)
        n, pp = self.n_points, self.per_point
        rec = advance_window(integ, n * pp, hist.sampler if hist else None, 0)
        quad = rec.quad.reshape(n, pp, -1)
        mon = rec.mon.reshape(n, pp, -1)
        z = lay.get("quad", quad.sum(axis=1), "z")
        points = np.arange(self.done * n, (self.done + 1) * n)
        lockin_noise = None
        if noise is not None:         # the measurement noise's part of the Fourier integrals
            quad = quad.copy()
            for j, nj in enumerate(noise):
                quad[:, 0, cos_at[j]] += nj.cos_sums[points]
                quad[:, 0, sin_at[j]] += nj.sin_sums[points]
            lockin_noise = np.stack([np.stack([nj.x_at[self.n_all + points], nj.y_at[self.n_all + points]],
                                              axis=-1) for nj in noise], axis=1)
        obs = windows_observables(setup, quad, mon, self.period)
        amp, phase = setup.lockin_at_period_ends(mon[:, -1], lockin_noise)
        topography = z / duration * a0 - self.z_engaged + self.h0
        run = speed * (np.arange(n) + 0.5) * duration / omega      # (at each window's middle)
        rows = window_rows(obs, lockin=list(zip(amp.T, phase.T)), topography=topography,
                           x=run if forward else self.x_end - run)
        self.done += 1
        if self.done == self.passes:
            self.progress.close()
        if hist is not None:
            self.recorded += hist.finish(self._amplitude_ratio)
        return self._line(rows, true_height)

    def _amplitude_ratio(self, recording) -> float:
        """A/A0 of a history: the first-harmonic Fourier amplitude over its own cycles
        (the measurement noise is not in it: the noise enters the measured integrals
        only)."""
        obs = window_observables(self.setup, np.stack(recording.quad), np.stack(recording.mon), self.period)
        return obs["harmonics"][0][0] / self.a0

    def histories(self, taken, image: bool) -> xr.Dataset | None:
        """The recorded time histories (a Dataset on history, time), or None; `taken`: the
        result's per-point names (a history's variable of such a name gets "_history")."""
        if not self.recorded:
            return None
        return scan_history_dataset(self.recorded, self.setup, self.grid.dt, label="amplitude_ratio",
                                    z_reference=self.z_engaged - self.h0, taken=taken, image=image)

    def _line(self, rows, true_height) -> xr.Dataset:
        cfg, a0, fd = self.cfg, self.a0, self.fd
        ds = point_variables(rows, self.setup, fourier=self.drives, n_drives=len(self.drives),
                             free_amplitudes=list(cfg.excitation.free_amplitude), drive_frequency=fd,
                             harmonics=[], coord="x")
        x = ds["x"].values
        height = true_height(x)       # (the true one, not convolved)
        topo = np.array([r["topography"] for r in rows])
        ds["topography"] = variable("topography", "x", topo)
        ds["sample_height"] = variable("sample_height", "x", height)
        ds["measurement_error"] = variable("measurement_error", "x", topo - height)
        ds["amplitude_error"] = variable("amplitude_error", "x",
                                         ds["amplitude"].values - cfg.controller.setpoint * a0)
        return ds

    def attrs(self) -> dict:
        """The run's attributes (after its passes)."""
        cfg = self.cfg
        return {
            "tool": cfg.tool, "title": f"AM scan: {cfg.sample.model}, {sample_name(cfg)}",
            **self.internal,
            "drive_cycles": self.done * self.n_points * self.per_point, "cycles_per_point": self.per_point,
            **window_attrs(self.per_point, self.drives),
            "engage_cycles": self.engage_cycles, "z_engaged_m": self.z_engaged,
            "scan_speed_m_per_s": self.speed, "controller_samples": C.samples_taken(self.setup.fp),
            **{f"integrator_{k}": v for k, v in self.integ.counters().items()},
        }


def run_am_scan(cfg: ParsedConfig, progress: Progress | None = None) -> xr.Dataset:
    """Run an AM scan: VEDA's single trace line (a Dataset on x), or, with ``scan.lines``,
    an image on (y, x) (tools.raster), trace and, with ``scan.retrace``, retrace (SI)."""
    plan = raster_plan(cfg)
    surface = scan_surface(cfg, plan)
    start = surface.seen(np.zeros(1), plan.ys[0])
    scanner = AMScanner(cfg, progress, size=plan.size_x, start=(start.height[0], start.material[0]),
                        relief=surface.relief(), passes=plan.passes)
    return raster_scan(scanner, surface, plan)


def estimate_am_scan(cfg: ParsedConfig) -> RunSize:
    """The size of a scan (tools.size): its cycles (the engage's added), the records of a
    window, the clock's per-sample table of a pass and the noise of every pass (about 8
    floats per sample, 2 more per further drive: its lock-in's noise), and the result
    (about 60 floats per point)."""
    fd = cfg.excitation.frequency[0]
    passes = raster_plan(cfg).passes
    cycles = fd / cfg.scan.lines_per_second
    samples = cycles / fd * cfg.controller.sampling_frequency
    points = cfg.simulation.points
    width = C.TABLE_WIDTH + 4 + 2 * (len(cfg.excitation.frequency) - 1)
    th = cfg.output.time_histories
    traced = sum(1 for j in th.lines if j < len(raster_plan(cfg).ys))
    hist = len(th.x) * traced * th.cycles * cfg.simulation.points_per_cycle
    memory = (64.0 * 8 * cycles / points + 8.0 * width * samples
              + 8.0 * (width + 4) * samples * (passes - 1) + 8.0 * 60 * points * passes
              + history_bytes(cfg.cantilever.modes, hist))
    return RunSize(cycles * (passes + 0.2), cfg.cantilever.modes, points * passes, hist, memory)


def _figure(ds):
    from ..results.figures import scan_figure
    from ..results.images import image_figure, is_image
    return image_figure(ds) if is_image(ds) else scan_figure(ds)


_SECTIONS = {"cantilever": CantileverConfig, "excitation": ExcitationConfig, "scan": ScanConfig,
             "controller": ControllerConfig, "lockin": LockinConfig, "noise": NoiseConfig,
             "feature": FeatureConfig, "height_map": HeightMapConfig, "simulation": SimulationConfig,
             "output": ScanOutputConfig}
_UNUSED = {"simulation": {"transient_cycles": "the engage transient ends when the controller "
                                              "has settled (VEDA's rule)"}}

TOOLS.add("am-scan-basic", Tool(
    "am-scan-basic", "AM scan: PI controller on the lock-in amplitude over a feature or a height map, "
    "a line or an image (manual III B)",
    _SECTIONS, run_am_scan, _figure, reference="manual III B", checks=(_check_basic,),
    estimate=estimate_am_scan, unused=_UNUSED,
    plot_variables=("topography", "measurement_error", "amplitude", "phase"), plot_x="x"))
TOOLS.add("am-scan-advanced", Tool(
    "am-scan-advanced", "AM scan: several eigenmodes, bimodal drive (the second drive open loop, "
    "imaged in amplitude and phase), magnetic drives; a line or an image (manual III D)",
    _SECTIONS, run_am_scan, _figure, reference="manual III D", checks=(_check,),
    estimate=estimate_am_scan, unused=_UNUSED,
    plot_variables=("topography", "measurement_error", "amplitude", "phase", "amplitude_2", "phase_2"),
    plot_x="x"))
