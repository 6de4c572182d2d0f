"""AM scanning (manual III B): a PI controller keeps the lock-in amplitude at its setpoint
while the sample moves under the tip; the Z it needs is the measured topography.

Protocol (VEDA's, its source read for the facts; docs/veda-algorithms.md 3.12-3.13):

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
4. Output windows of whole drive cycles (VEDA's ceil(cycles / points)); each point is the
   exact integral or extremum over its window (amplitude, phase, forces, indentation,
   contact time, dissipation, virial), the mean Z of the window (the topography), the
   lock-in at the window's end, and the true sample height at the window's middle.
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..config.errors import ConfigError
from ..config.fields import Quantity, Strict, quantity
from ..config.instruments import ControllerConfig, LockinConfig, NoiseConfig
from ..config.sections import CantileverConfig, ExcitationConfig, SimulationConfig
from ..engine import clock as C
from ..engine.build import ZProgram, build_engine
from ..engine.run import Integrator
from ..instruments.noise import NOISE_GAUSSIAN, NOISE_UNIFORM, noise_half_width
from ..instruments.noise_response import noise_response
from ..instruments.pi import am_pi_params
from ..numerics.status import CONTROLLER_NOT_SETTLED, SimulationError
from ..observables import window_observables
from ..results.dataset import point_variables, variable
from ..topography import FeatureConfig, check_within, feature_surface, material_at
from ..topography import height as feature_height
from ..units import format_quantity
from .base import TOOLS, ParsedConfig, Progress, Tool, unused_setting
from .common import cantilever_and_drive, require_one_mode_one_drive, whole_cycles
from .size import RunSize

__all__ = ["ScanConfig", "run_am_scan", "EngageFailure"]

LOCKIN_SETTLE = 20.0      # lock-in time constants before the controller is switched on
TOLERANCE, TOLERANCE_LOW = 0.015, 0.005   # engaged: |A/A0 - Asp| / Asp below this
ENGAGE_CHUNK = 10         # drive cycles per engage check


class ScanConfig(Strict):
    """The scan line (manual III B, VIII: Scan size, Scan lines per second)."""

    size: Quantity("nm", gt=0) = quantity("150 nm", "scan size: x runs from 0 to size")
    lines_per_second: Quantity("", gt=0) = quantity(13.33, "scan lines per second [1/s]: the "
                                                    "tip crosses the scan in 1/lines_per_second")


class EngageFailure(SimulationError):
    """The controller did not bring the amplitude to its setpoint in time."""


def _check(cfg: ParsedConfig) -> None:
    require_one_mode_one_drive(cfg, "am-scan-advanced")       # (manual III B)
    check_within(cfg.feature, cfg.scan.size)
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
        raise ConfigError(f"scan.lines_per_second = {cfg.scan.lines_per_second:g}: the line lasts "
                          f"{cycles:.0f} drive cycles, fewer than simulation.points = "
                          f"{cfg.simulation.points} (at least one cycle per point); lower the scan "
                          "speed or the points")


def _tolerance(cfg: ParsedConfig) -> float:
    """VEDA's engage tolerance: 0.5 % where the feature is low (<= A0/2, holes included:
    VEDA compares the signed height), 1.5 % otherwise or without a feature."""
    h, a0 = cfg.feature.height, cfg.excitation.free_amplitude[0]
    return TOLERANCE if (h / a0 > 0.5 or h == 0.0) else TOLERANCE_LOW


def _engage_hints(cfg: ParsedConfig, seconds: float) -> str:
    order = cfg.lockin.order
    return (f"the controller could not bring A/A0 to controller.setpoint = {cfg.controller.setpoint:g} "
            f"within {format_quantity(seconds, 'ms')}. Check the approach curve (am-approach-basic with these "
            "inputs) that the setpoint is not in a bistable region; if A/A0 oscillates rapidly, "
            "decrease controller.proportional_gain and integral_gain; if it stays stuck, increase "
            "them; check that lockin.time_constant is not too small (a bandwidth below a tenth of "
            "the resonance)" + ("; a 2nd or 4th order lock-in may help" if order == 1 else ""))


def _noise_response(cfg: ParsedConfig, a0: float, t0: float, tau: float, sample_times, edges):
    """The measurement noise's part of the lock-in at the sample times and of the Fourier
    integrals per window (instruments.noise_response), nondim; None without noise."""
    n = cfg.noise
    if n.signal_to_noise is None:
        return None
    dist = NOISE_GAUSSIAN if n.distribution == "gaussian" else NOISE_UNIFORM
    return noise_response(seed=n.seed, half_width=noise_half_width(n.signal_to_noise, a0) / a0,
                          distribution=dist, samples_per_cycle=n.samples_per_cycle, t0=t0,
                          order=cfg.lockin.order, rc=tau, sample_times=sample_times,
                          window_edges=edges)


def run_am_scan(cfg: ParsedConfig, progress: Progress | None = None) -> xr.Dataset:
    """Run an AM scan line; returns the result Dataset on x (SI)."""
    progress = progress or Progress()
    sim = cfg.simulation
    modes, forcing = cantilever_and_drive(cfg.cantilever, cfg.excitation)
    fd = cfg.excitation.frequency[0]
    a0 = cfg.excitation.free_amplitude[0]
    omega = 2.0 * math.pi * fd
    period = 2.0 * math.pi
    fs = cfg.controller.sampling_frequency
    size, speed = cfg.scan.size, cfg.scan.size * cfg.scan.lines_per_second
    tc = cfg.lockin.seconds(fd)
    q1, w1 = modes.quality_factor[0], modes.natural_frequency[0] / fd   # omega_1 / omega_d
    n_cycles = whole_cycles(fd / cfg.scan.lines_per_second)
    per_point = max(1, whole_cycles(n_cycles / sim.points))
    n_points = n_cycles // per_point
    n_samples = int(math.ceil(n_points * per_point / fd * fs)) + 2     # controller samples of the scan
    clock = C.SampleClock(fs, a0, pi=am_pi_params(cfg.controller, free_amplitude=a0, drive_frequency=fd),
                          table=np.zeros((n_samples, C.TABLE_WIDTH)), first_sample=1.0 / fs)
    z00 = a0 + cfg.sample.contact_gap()
    setup = build_engine(modes, forcing, cfg.sample, ZProgram(z00), time_scale=omega, length_scale=a0,
                         harmonic_frequencies=[fd], lockin_time_constant=tc,
                         lockin_order=cfg.lockin.order, clock=clock, feature=cfg.feature.material())
    tau = setup.lockin_rc                  # (VEDA's LockInTC_nd)
    C.start_table(setup.fp, 10**15)        # (a flat substrate, no noise, until the scan starts)
    integ = Integrator(setup, period, rtol=sim.rtol, atol=sim.atol, max_steps=sim.max_steps,
                       method=sim.method, repeating=True, progress=progress)

    # 1-2: the lock-in settles, then the controller engages
    settle = whole_cycles(LOCKIN_SETTLE * tau / period)
    dwell = max(50.0 * tau, 4.0 * q1 / w1) / period              # cycles
    timeout = max(9000.0, 500.0 * tau, 40.0 * q1 / w1) / period    # cycles
    progress.start(settle + int(dwell) + n_points * per_point, "am-scan-basic")
    integ.advance(settle)
    C.engage(setup.fp)
    tol = _tolerance(cfg) * cfg.controller.setpoint
    done, held = settle, 0.0
    while held < dwell:
        if done > settle + timeout:
            raise EngageFailure(CONTROLLER_NOT_SETTLED, _engage_hints(cfg, done / fd))
        rec = integ.advance(ENGAGE_CHUNK)
        done += ENGAGE_CHUNK
        for err in setup.layout.get("monitor", rec.mon, "controller_error"):
            held = held + 1.0 if err < tol else 0.0
    C.recenter(setup.fp)
    z_engaged = integ.z_now()           # the reference of the topography

    # 3: the scan, its samples' heights and noise from the next sample on
    t_scan = integ.t
    first = C.samples_taken(setup.fp)
    tau_samples = C.next_sample_time(setup.fp) + C.sample_period(setup.fp) * np.arange(n_samples)
    x_samples = np.clip(speed * (tau_samples - t_scan) / omega, 0.0, size)
    table = np.zeros((n_samples, C.TABLE_WIDTH))
    table[:, 0] = feature_surface(cfg.feature, x_samples, size, cfg.sample.tip_radius()).height
    # the feature's own material where the tip's centre is over it (VEDA's rule)
    table[:, 3] = material_at(cfg.feature, x_samples, size) if cfg.feature.sample is not None else 0.0
    edges = t_scan + period * per_point * np.arange(n_points + 1)
    noise = _noise_response(cfg, a0, t_scan, tau, np.concatenate([tau_samples, edges[1:]]), edges)
    if noise is not None:
        table[:, 1] = noise.x_at[:n_samples] * a0
        table[:, 2] = noise.y_at[:n_samples] * a0
    C.write_table(setup, table, first)

    # 4: the output windows
    lay = setup.layout
    cos0 = lay.index("quad", "fourier_cos")[0]
    sin0 = lay.index("quad", "fourier_sin")[0]
    duration = per_point * period
    rows = []
    for p in range(n_points):
        rec = integ.advance(per_point)
        quad = rec.quad
        lockin_noise = ()
        if noise is not None:         # the measurement noise's part of the Fourier integrals
            quad = quad.copy()
            quad[0, cos0] += noise.cos_sums[p]
            quad[0, sin0] += noise.sin_sums[p]
            lockin_noise = [(noise.x_at[n_samples + p], noise.y_at[n_samples + p])]
        obs = window_observables(setup, quad, rec.mon, period)
        obs["lockin"] = setup.lockin(integ.y, lockin_noise)
        obs["topography"] = float(lay.get("quad", rec.quad.sum(axis=0), "z")) / duration * a0 - z_engaged
        obs["x"] = speed * (integ.t - 0.5 * duration - t_scan) / omega
        rows.append(obs)
    progress.close()
    ds = point_variables(rows, setup, fourier=[fd], n_drives=1, free_amplitudes=[a0], drive_frequency=fd,
                         harmonics=[], coord="x")
    x = ds["x"].values
    true_height = feature_height(cfg.feature, x, size)       # (the true one, not convolved)
    topo = np.array([r["topography"] for r in rows])
    ds["topography"] = variable("topography", "x", topo)
    ds["sample_height"] = variable("sample_height", "x", true_height)
    ds["measurement_error"] = variable("measurement_error", "x", topo - true_height)
    ds["amplitude_error"] = variable("amplitude_error", "x",
                                     ds["amplitude"].values - cfg.controller.setpoint * a0)
    ds.attrs.update({
        "tool": cfg.tool, "title": f"AM scan: {cfg.sample.model}, {cfg.feature.shape}",
        "drive_cycles": n_points * per_point, "cycles_per_point": per_point,
        "engage_cycles": done, "z_engaged_m": z_engaged, "scan_speed_m_per_s": speed,
        "controller_samples": C.samples_taken(setup.fp),
        **{f"integrator_{k}": v for k, v in integ.counters().items()},
    })
    return ds


def estimate_am_scan(cfg: ParsedConfig) -> RunSize:
    """The size of a scan (tools.size): its cycles (the engage's added), the records of a
    window and the clock's per-sample table and noise arrays (about 8 floats per sample)."""
    fd = cfg.excitation.frequency[0]
    cycles = fd / cfg.scan.lines_per_second
    samples = cycles / fd * cfg.controller.sampling_frequency
    memory = 64.0 * 8 * cycles / cfg.simulation.points + 8.0 * (C.TABLE_WIDTH + 4) * samples
    return RunSize(cycles * 1.2, 1, cfg.simulation.points, 0, memory)


def _figure(ds):
    from ..results.figures import scan_figure
    return scan_figure(ds)


TOOLS.add("am-scan-basic", Tool(
    "am-scan-basic", "AM scan line: PI controller on the lock-in amplitude over a feature (manual III B)",
    {"cantilever": CantileverConfig, "excitation": ExcitationConfig, "scan": ScanConfig,
     "controller": ControllerConfig, "lockin": LockinConfig, "noise": NoiseConfig,
     "feature": FeatureConfig, "simulation": SimulationConfig},
    run_am_scan, _figure, reference="manual III B", checks=(_check,), estimate=estimate_am_scan,
    unused={"simulation": {"points_per_cycle": "no time histories yet",
                           "transient_cycles": "the engage transient ends when the controller "
                                               "has settled (VEDA's rule)"}},
    plot_variables=("topography", "measurement_error", "amplitude", "phase"), plot_x="x"))
