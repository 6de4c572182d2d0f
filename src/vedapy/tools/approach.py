"""AM approach curves (manual III A basic, III C advanced).

Protocol: start from the linear steady state at Z0, settle for the transient cycles
with Z held, then move Z at constant speed to Zf while the engine integrates; the run
is split into output windows of a whole number of drive cycles (VEDA's rule:
ceil(n_cycles / points) cycles each) and every observable is the exact integral or
extremum over its window. Z of a point is the middle of its window (VEDA reports the
end; the difference is half a window, 0.035 nm in am-approach-basic/1). Time histories
start after the first window whose A/A0 has passed the requested ratio, like VEDA.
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
from .base import TOOLS, ParsedConfig, Progress, Tool
from .common import (cantilever_and_drive, fourier_frequencies, repeats_every_cycle, transient_cycles,
                     whole_cycles)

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


def _check_basic(cfg: ParsedConfig) -> None:
    if cfg.cantilever.modes != 1:
        raise ConfigError(f"cantilever.modes = {cfg.cantilever.modes}: am-approach-basic is single-mode; "
                          "use am-approach-advanced for several eigenmodes")
    if len(cfg.excitation.frequency) != 1:
        raise ConfigError("excitation.frequency: am-approach-basic drives one frequency; "
                          "use am-approach-advanced for bimodal excitation")
    z_range(cfg)


def _check_advanced(cfg: ParsedConfig) -> None:
    z_range(cfg)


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
    per_point = max(1, whole_cycles(n_cycles / sim.points))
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
                       method=sim.method, repeating=repeats_every_cycle(cfg.excitation))

    progress.start(n_trans + n_points * per_point, cfg.tool)
    chunk = max(1, min(n_trans, 2000))
    done = 0
    while done < n_trans:
        k = min(chunk, n_trans - done)
        integ.advance(k)
        done += k
        progress.update(k)

    ratios = sorted(out.time_histories.amplitude_ratios, reverse=velocity < 0)
    hist_cycles = out.time_histories.cycles
    spp = sim.points_per_cycle
    histories = []           # (ratio, z_start, array)
    pending = None           # [ratio, z, remaining cycles, collected arrays]
    rows = []
    strobe = []              # per-cycle monitor records for the Poincare sections
    for p in range(n_points):
        want = 0
        if pending is not None:
            want = min(pending[2], per_point)
        rec = integ.advance(per_point, history_periods=want, samples_per_period=spp)
        if pending is not None and want:
            pending[3].append(rec.history[:want])
            pending[2] -= want
            if pending[2] == 0:
                histories.append((pending[0], pending[1], np.concatenate(pending[3], axis=0)))
                pending = None
        if out.poincare:
            strobe.append(rec.mon)
        obs = window_observables(setup, rec.quad, rec.mon, period)
        obs["lockin"] = setup.lockin(integ.y)     # filter outputs at the end of the window
        t_mid = (n_trans + (p + 0.5) * per_point) / fd
        obs["z"] = z0 + velocity * (t_mid - n_trans / fd)
        rows.append(obs)
        amp_ratio = obs["harmonics"][0][0] / a0
        if pending is None and ratios:
            # like VEDA, start after the first window that has passed the ratio (VEDA skips
            # a ratio jumped past by more than 0.01; vedapy records it at the jump)
            passed = amp_ratio < ratios[0] if velocity < 0 else amp_ratio > ratios[0]
            if passed:
                z_next = z0 + velocity * (p + 1) * per_point / fd
                pending = [ratios.pop(0), z_next, hist_cycles, []]
        progress.update(per_point)
    progress.close()
    if pending is not None and pending[3]:
        histories.append((pending[0], pending[1], np.concatenate(pending[3], axis=0)))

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
        "transient_cycles": n_trans,
        "base_amplitude_m": float(forcing.drive_amplitude[0]) if forcing.source == "acoustic" else 0.0,
        "z_start_m": z0,
        "z_end_m": zf,
        **{f"integrator_{k}": v for k, v in integ.counters().items() if not isinstance(v, list)},
    })
    return ds


def _figure(ds):
    from ..results.figures import approach_figure
    return approach_figure(ds, ds.attrs.get("x_axis"))


_SECTIONS = {"cantilever": CantileverConfig, "excitation": ExcitationConfig,
             "approach": ApproachConfig, "simulation": SimulationConfig, "output": OutputConfig}

TOOLS.add("am-approach-basic", Tool(
    "am-approach-basic", "AM approach/retract curves, one eigenmode (manual III A)",
    _SECTIONS, run_approach, _figure, reference="manual III A", checks=(_check_basic,),
    plot_variables=("amplitude", "phase"), plot_x="z"))
TOOLS.add("am-approach-advanced", Tool(
    "am-approach-advanced", "AM approach curves: several eigenmodes, bimodal drive, harmonics, "
    "energies (manual III C)", _SECTIONS, run_approach, _figure, reference="manual III C",
    checks=(_check_advanced,),
    plot_variables=("amplitude", "phase", "amplitude_2", "phase_2", "harmonic_amplitude"), plot_x="z"))
