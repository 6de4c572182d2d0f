"""AM approach curves (manual III A basic, III C advanced).

Protocol: start from the linear steady state at Z0, settle for the transient cycles
with Z held, then move Z at constant speed to Zf while the engine integrates; the run
is split into output windows of a whole number of drive cycles (VEDA's rule:
ceil(n_cycles / points) cycles each; with a bimodal drive, lengthened to hold a whole
number of periods of the second drive as well, or, where that would more than double
it, to the length that cuts it least, the leakage reported in the attributes:
common.window_cycles) and every observable is the exact integral or extremum over its
window. Z of a point is the middle of its window (VEDA reports the end; the difference
is half a window, 0.035 nm in am-approach-basic/1). Time histories start after the
window in which A/A0 crosses the requested ratio in the direction of travel, like
VEDA, and are labelled with the A/A0 of their own cycles (tools.histories).
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..config.errors import ConfigError
from ..config.sections import (ApproachConfig, CantileverConfig, ExcitationConfig, OutputConfig,
                               SimulationConfig)
from ..engine.build import ZProgram, build_engine
from ..engine.run import Integrator
from ..observables import anczykowski_dissipation, window_observables
from ..results.dataset import history_dataset, poincare_dataset, point_variables
from ..units import format_length_nm as nm
from .base import TOOLS, ParsedConfig, Progress, Tool, unused_setting
from .common import (PERIOD_RECORD_FLOATS, cantilever_and_drive, fourier_frequencies, history_bytes,
                     internal_values, repeats_every_cycle, require_one_mode_one_drive, transient_cycles, whole_cycles,
                     window_attrs, window_cycles)
from .histories import HistoryRecorder, advance_window
from .size import RunSize

__all__ = ["run_approach", "z_range"]

AUTO_Z_MARGIN = 5e-9   # auto Z range starts 5 nm above the free amplitude (manual III A 1)


def z_range(cfg: ParsedConfig) -> tuple[float, float]:
    """(Z0, Zf) [m] of the approach; 'auto' is A0 + 5 nm to 0."""
    appr = cfg.approach
    a0 = cfg.excitation.free_amplitude[0]
    z0 = a0 + AUTO_Z_MARGIN if appr.z_start == "auto" else appr.z_start
    zf = appr.z_end
    if z0 == zf:
        raise ConfigError(f"approach.z_start = approach.z_end = {nm(z0)}: the Z range is empty")
    for name, z in (("approach.z_start", z0), ("approach.z_end", zf)):
        if z < 0:
            raise ConfigError(f"{name} = {nm(z)} is inside the sample: Z is the rest "
                              f"separation of the tip from the undeformed surface and must be >= 0 nm")
    return z0, zf


def _check_outputs(cfg: ParsedConfig) -> None:
    """Output keys that have no effect with the other settings are warned about."""
    out = cfg.output
    if out.x_axis == "amplitude_ratio_2" and len(cfg.excitation.frequency) < 2:
        raise ConfigError("output.x_axis = 'amplitude_ratio_2' (A2/A0,2) needs a second drive "
                          "frequency: excitation.frequency has one")
    if not out.time_histories.amplitude_ratios:
        none = "output.time_histories.amplitude_ratios is empty"
        unused_setting(cfg, "output.time_histories.cycles", f"no time history is requested ({none})")
        unused_setting(cfg, "simulation.points_per_cycle", f"it samples the time histories, and none "
                       f"is requested ({none})")
    if out.lockin_time_constant is None:
        unused_setting(cfg, "output.lockin_order", "there is no lock-in without "
                       "output.lockin_time_constant")


def _check_basic(cfg: ParsedConfig) -> None:
    require_one_mode_one_drive(cfg, "am-approach-advanced")
    z_range(cfg)
    _check_outputs(cfg)


def _check_advanced(cfg: ParsedConfig) -> None:
    z_range(cfg)
    _check_outputs(cfg)


def _history_attrs(not_recorded) -> dict:
    """The requested time histories that were not recorded, and why (netCDF-safe)."""
    if not not_recorded:
        return {}
    return {"histories_not_recorded": [r for r, _ in not_recorded],
            "histories_not_recorded_reasons": "; ".join(f"A/A0 = {r:g}: {why}" for r, why in not_recorded)}


def run_approach(cfg: ParsedConfig, progress: Progress | None = None) -> xr.Dataset:
    """Run an AM approach (or retract) curve; returns the result Dataset (SI)."""
    progress = progress or Progress()
    sim, out = cfg.simulation, cfg.output
    modes, forcing = cantilever_and_drive(cfg.cantilever, cfg.excitation)
    fd = cfg.excitation.frequency[0]
    a0 = cfg.excitation.free_amplitude[0]
    z0, zf = z_range(cfg)
    speed = cfg.approach.velocity
    velocity = math.copysign(speed, zf - z0)
    n_cycles = whole_cycles(abs(zf - z0) / speed * fd)
    drives = list(cfg.excitation.frequency)
    per_point = window_cycles(max(1, whole_cycles(n_cycles / sim.points)), drives)
    n_points = max(1, n_cycles // per_point)
    n_trans = transient_cycles(sim.transient_cycles, modes, fd, out.lockin_time_constant,
                               out.lockin_order)
    omega = 2.0 * math.pi * fd
    setup = build_engine(modes, forcing, cfg.sample, ZProgram(z0, velocity, n_trans / fd),
                         time_scale=omega, length_scale=a0,
                         harmonic_frequencies=fourier_frequencies(cfg),
                         z_drag=cfg.cantilever.z_drag,
                         lockin_time_constant=out.lockin_time_constant,
                         lockin_order=out.lockin_order)
    period = 2.0 * math.pi
    integ = Integrator(setup, period, rtol=sim.rtol, atol=sim.atol, max_steps=sim.max_steps,
                       method=sim.method, repeating=repeats_every_cycle(cfg.excitation),
                       progress=progress)

    progress.start(n_trans + n_points * per_point, cfg.tool)
    chunk = max(1, min(n_trans, 2000))
    done = 0
    while done < n_trans:
        k = min(chunk, n_trans - done)
        integ.advance(k)
        done += k

    spp = sim.points_per_cycle
    recorder = HistoryRecorder(out.time_histories.amplitude_ratios, out.time_histories.cycles,
                               velocity < 0, setup, a0, period, spp)
    rows = []
    strobe = []              # per-cycle monitor records for the Poincare sections
    for p in range(n_points):
        rec = advance_window(integ, per_point, recorder.sampler, p * per_point)
        if out.poincare:
            strobe.append(rec.mon)
        obs = window_observables(setup, rec.quad, rec.mon, period)
        obs["lockin"] = setup.lockin(integ.y)     # filter outputs at the end of the window
        t_mid = (n_trans + (p + 0.5) * per_point) / fd
        obs["z"] = z0 + velocity * (t_mid - n_trans / fd)
        rows.append(obs)
        recorder.observe(obs["harmonics"][0][0] / a0, z0 + velocity * (p + 1) * per_point / fd,
                         (p + 1) * per_point)
    progress.close()
    histories, not_recorded = recorder.finish()

    k1, Q1, f1 = modes.stiffness[0], modes.quality_factor[0], modes.natural_frequency[0]
    for obs in rows:
        amp, ph = obs["harmonics"][0]
        obs["anczykowski"] = anczykowski_dissipation(k1, Q1, f1, fd, a0, amp, ph)
    ds = point_variables(rows, setup, fourier=fourier_frequencies(cfg), n_drives=len(cfg.excitation.frequency),
                         free_amplitudes=list(cfg.excitation.free_amplitude), drive_frequency=fd,
                         harmonics=list(out.harmonics), coord="z")
    if histories:
        ds = ds.merge(history_dataset(histories, setup, fd, spp))
    if strobe:
        mon = np.concatenate(strobe)
        k = np.arange(mon.shape[0])
        ds = ds.merge(poincare_dataset(mon, setup, (n_trans + k) * period, z0 + velocity * k / fd, period))
    ds.attrs.update({
        "tool": cfg.tool,
        "x_axis": out.x_axis,
        "drive_cycles": n_cycles,
        "cycles_per_point": per_point,
        **window_attrs(per_point, drives),
        **_history_attrs(not_recorded),
        "transient_cycles": n_trans,
        "base_amplitude_m": float(forcing.drive_amplitude[0]) if forcing.source == "acoustic" else 0.0,
        **internal_values(modes, forcing, cfg.sample),
        "z_start_m": z0,
        "z_end_m": zf,
        **{f"integrator_{k}": v for k, v in integ.counters().items() if not isinstance(v, list)},
    })
    return ds


def estimate_approach(cfg: ParsedConfig) -> RunSize:
    """The size of an approach run (tools.size), before any integration."""
    sim, out = cfg.simulation, cfg.output
    modes, _ = cantilever_and_drive(cfg.cantilever, cfg.excitation)
    fd = cfg.excitation.frequency[0]
    z0, zf = z_range(cfg)
    n_cycles = abs(zf - z0) / cfg.approach.velocity * fd
    n_trans = transient_cycles(sim.transient_cycles, modes, fd, out.lockin_time_constant,
                               out.lockin_order)
    per_point = max(1.0, n_cycles / sim.points)
    samples = (len(out.time_histories.amplitude_ratios) * out.time_histories.cycles
               * sim.points_per_cycle)
    n = modes.n_modes
    memory = (history_bytes(n, samples) + 8.0 * PERIOD_RECORD_FLOATS * (per_point + min(n_trans, 2000))
              + 8.0 * PERIOD_RECORD_FLOATS * sim.points
              + (8.0 * PERIOD_RECORD_FLOATS * n_cycles if out.poincare else 0.0))
    return RunSize(n_trans + n_cycles, n, min(sim.points, max(1, int(n_cycles))), samples, memory,
                   stiff=sim.method == "radau")


def _figure(ds):
    from ..results.figures import approach_figure
    return approach_figure(ds, ds.attrs.get("x_axis"))


_SECTIONS = {"cantilever": CantileverConfig, "excitation": ExcitationConfig,
             "approach": ApproachConfig, "simulation": SimulationConfig, "output": OutputConfig}

TOOLS.add("am-approach-basic", Tool(
    "am-approach-basic", "AM approach/retract curves, one eigenmode (manual III A)",
    _SECTIONS, run_approach, _figure, reference="manual III A", checks=(_check_basic,),
    estimate=estimate_approach, plot_variables=("amplitude", "phase"), plot_x="z"))
TOOLS.add("am-approach-advanced", Tool(
    "am-approach-advanced", "AM approach curves: several eigenmodes, bimodal drive, harmonics, "
    "energies (manual III C)", _SECTIONS, run_approach, _figure, reference="manual III C",
    checks=(_check_advanced,), estimate=estimate_approach,
    plot_variables=("amplitude", "phase", "amplitude_2", "phase_2", "harmonic_amplitude"), plot_x="z"))
