"""Single point (manual III N): one Z, all cycle outputs and time histories.

The cantilever starts from the linear steady state at the given Z, settles for the
transient cycles, then `cycles` drive cycles are recorded: every observable is averaged
over them exactly like one point of an approach curve, and the last `history_cycles`
are kept as time histories. The lock-in outputs (output.lockin_time_constant) are the
filters' at the end of the recorded cycles; output.poincare adds the Poincare sections
of the recorded cycles. With a bimodal drive the attributes say how much of a period of
the second drive the `cycles` cut (drive_2_leakage_periods; 0 when f2/f1 = p/q and
`cycles` is a multiple of q).
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr
from pydantic import Field

from ..config.errors import ConfigError
from ..config.fields import Quantity, Strict, quantity
from ..config.sections import CantileverConfig, ExcitationConfig, OutputConfig, SimulationConfig
from ..engine.build import ZProgram, build_engine
from ..engine.run import Integrator
from ..observables import anczykowski_dissipation, window_observables
from ..results.dataset import History, history_dataset, poincare_dataset, point_variables
from .base import TOOLS, ParsedConfig, Progress, Tool, unused_setting
from .common import (PERIOD_RECORD_FLOATS, cantilever_and_drive, fourier_frequencies, history_bytes,
                     internal_values, repeats_every_cycle, transient_cycles, window_attrs)
from .size import RunSize

__all__ = ["PointConfig", "run_single_point"]


class PointConfig(Strict):
    """The operating point of the single-point tool."""

    z: Quantity("nm", ge=0) = quantity("20 nm", "Z separation (rest tip position above the surface)")
    cycles: int = Field(100, ge=1, le=10**7, description="drive cycles recorded and averaged")
    history_cycles: int = Field(5, ge=0, le=10**5, description="last cycles kept as time histories "
                                "(0 to point.cycles)")


def _check(cfg: ParsedConfig) -> None:
    pt = cfg.point
    if "history_cycles" in pt.model_fields_set and pt.history_cycles > pt.cycles:
        raise ConfigError(f"point.history_cycles = {pt.history_cycles} exceeds point.cycles = "
                          f"{pt.cycles}: the histories are the last of the recorded cycles; "
                          "allowed 0 to point.cycles")
    unused_setting(cfg, "cantilever.z_drag", "Z does not move at a single point (the drag acts on "
                   "the Z motion)")
    if min(pt.history_cycles, pt.cycles) == 0:
        unused_setting(cfg, "simulation.points_per_cycle", "it samples the time histories, and "
                       "point.history_cycles = 0 records none")
    if cfg.output.lockin_time_constant is None:
        unused_setting(cfg, "output.lockin_order", "there is no lock-in without "
                       "output.lockin_time_constant")


def run_single_point(cfg: ParsedConfig, progress: Progress | None = None) -> xr.Dataset:
    progress = progress or Progress()
    sim, pt, out = cfg.simulation, cfg.point, cfg.output
    modes, forcing = cantilever_and_drive(cfg.cantilever, cfg.excitation)
    fd = cfg.excitation.frequency[0]
    a0 = cfg.excitation.free_amplitude[0]
    fourier = fourier_frequencies(cfg)
    period = 2 * math.pi
    setup = build_engine(modes, forcing, cfg.sample, ZProgram(pt.z), time_scale=2 * math.pi * fd,
                         length_scale=a0, harmonic_frequencies=fourier, z_drag=cfg.cantilever.z_drag,
                         lockin_time_constant=out.lockin_time_constant, lockin_order=out.lockin_order)
    integ = Integrator(setup, period, rtol=sim.rtol, atol=sim.atol, max_steps=sim.max_steps,
                       method=sim.method, repeating=repeats_every_cycle(cfg.excitation),
                       progress=progress)
    n_trans = transient_cycles(sim.transient_cycles, modes, fd, out.lockin_time_constant,
                               out.lockin_order)
    progress.start(n_trans + pt.cycles, cfg.tool)
    if n_trans:
        integ.advance(n_trans)
    n_hist = min(pt.history_cycles, pt.cycles)
    head = pt.cycles - n_hist
    recs = []
    if head:
        recs.append(integ.advance(head))
    tail = integ.advance(n_hist, history_periods=n_hist, samples_per_period=sim.points_per_cycle) \
        if n_hist else None
    progress.close()
    if tail is not None:
        recs.append(tail)
    quad = np.concatenate([r.quad for r in recs])
    mon = np.concatenate([r.mon for r in recs])
    obs = window_observables(setup, quad, mon, period)
    obs["lockin"] = setup.lockin(integ.y)     # filter outputs at the end of the recorded cycles
    obs["z"] = pt.z
    amp, ph = obs["harmonics"][0]
    obs["anczykowski"] = anczykowski_dissipation(modes.stiffness[0], modes.quality_factor[0],
                                                 modes.natural_frequency[0], fd, a0, amp, ph)
    drives = list(cfg.excitation.frequency)
    ds = point_variables([obs], setup, fourier=fourier, n_drives=len(drives),
                         free_amplitudes=list(cfg.excitation.free_amplitude), drive_frequency=fd,
                         harmonics=list(out.harmonics), coord="z").isel(z=0)
    if tail is not None and tail.history is not None:
        ratio = window_observables(setup, tail.quad, tail.mon, period)["harmonics"][0][0] / a0
        ds = ds.merge(history_dataset([History(ratio, math.nan, pt.z, tail.history)],
                                      setup, fd, sim.points_per_cycle).isel(history=0))
    if out.poincare:
        k = np.arange(mon.shape[0])
        ds = ds.merge(poincare_dataset(mon, setup, (n_trans + k) * period, np.full(k.size, pt.z), period))
    ds.attrs.update({"tool": cfg.tool, "transient_cycles": n_trans, "cycles": pt.cycles,
                     **window_attrs(pt.cycles, drives),   # the recorded cycles are the window
                     **internal_values(modes, forcing, cfg.sample),
                     **{f"integrator_{k}": v for k, v in integ.counters().items()}})
    return ds


def estimate_single_point(cfg: ParsedConfig) -> RunSize:
    """The size of a single-point run (tools.size): every recorded cycle keeps its record."""
    sim, pt = cfg.simulation, cfg.point
    modes, _ = cantilever_and_drive(cfg.cantilever, cfg.excitation)
    n_trans = transient_cycles(sim.transient_cycles, modes, cfg.excitation.frequency[0])
    samples = min(pt.history_cycles, pt.cycles) * sim.points_per_cycle
    memory = history_bytes(modes.n_modes, samples) + 8.0 * PERIOD_RECORD_FLOATS * max(n_trans, pt.cycles)
    return RunSize(n_trans + pt.cycles, modes.n_modes, 1, samples, memory, stiff=sim.method == "radau")


def _figure(ds):
    from ..results.figures import single_point_figure
    return single_point_figure(ds)


TOOLS.add("single-point", Tool(
    "single-point", "one Z: cycle outputs and time histories (manual III N)",
    {"cantilever": CantileverConfig, "excitation": ExcitationConfig, "point": PointConfig,
     "simulation": SimulationConfig, "output": OutputConfig},
    run_single_point, _figure, reference="manual III N", checks=(_check,),
    estimate=estimate_single_point,
    unused={"simulation": {"points": "one point is recorded, over point.cycles drive cycles"},
            "output": {"x_axis": "there is no curve; the figure shows the time histories",
                       "time_histories": "the histories are the last point.history_cycles cycles "
                                         "at point.z"}},
    plot_variables=("deflection", "force"), plot_x="time"))
