"""Single point (manual III N): one Z, all cycle outputs and time histories.

The cantilever starts from the linear steady state at the given Z, settles for the
transient cycles, then `cycles` drive cycles are recorded: every observable is averaged
over them exactly like one point of an approach curve, and the last `history_cycles`
are kept as time histories.
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr
from pydantic import Field

from ..config.fields import Quantity, Strict, quantity
from ..config.sections import CantileverConfig, ExcitationConfig, OutputConfig, SimulationConfig
from ..engine.build import ZProgram, build_engine
from ..engine.run import Integrator
from ..observables import anczykowski_dissipation, window_observables
from ..results.dataset import history_dataset, point_variables
from .base import TOOLS, ParsedConfig, Progress, Tool
from .common import cantilever_and_drive, fourier_frequencies, repeats_every_cycle, transient_cycles

__all__ = ["PointConfig", "run_single_point"]


class PointConfig(Strict):
    """The operating point of the single-point tool."""

    z: Quantity("nm", ge=0) = quantity("20 nm", "Z separation (rest tip position above the surface)")
    cycles: int = Field(100, ge=1, le=10**7, description="drive cycles recorded and averaged")
    history_cycles: int = Field(5, ge=0, le=10**5, description="last cycles kept as time histories")


def run_single_point(cfg: ParsedConfig, progress: Progress | None = None) -> xr.Dataset:
    progress = progress or Progress()
    sim, pt = cfg.simulation, cfg.point
    modes, forcing = cantilever_and_drive(cfg.cantilever, cfg.excitation)
    fd = cfg.excitation.frequency[0]
    a0 = cfg.excitation.free_amplitude[0]
    fourier = fourier_frequencies(cfg)
    setup = build_engine(modes, forcing, cfg.sample, ZProgram(pt.z), time_scale=2 * math.pi * fd,
                         length_scale=a0, harmonic_frequencies=fourier, z_drag=cfg.cantilever.z_drag)
    integ = Integrator(setup, 2 * math.pi, rtol=sim.rtol, atol=sim.atol, max_steps=sim.max_steps,
                       method=sim.method, repeating=repeats_every_cycle(cfg.excitation))
    n_trans = transient_cycles(sim.transient_cycles, modes, fd)
    progress.start(n_trans + pt.cycles, cfg.tool)
    if n_trans:
        integ.advance(n_trans)
        progress.update(n_trans)
    n_hist = min(pt.history_cycles, pt.cycles)
    head = pt.cycles - n_hist
    recs = []
    if head:
        recs.append(integ.advance(head))
    tail = integ.advance(n_hist, history_periods=n_hist, samples_per_period=sim.points_per_cycle) \
        if n_hist else None
    progress.update(pt.cycles)
    progress.close()
    if tail is not None:
        recs.append(tail)
    quad = np.concatenate([r.quad for r in recs])
    mon = np.concatenate([r.mon for r in recs])
    obs = window_observables(setup, quad, mon, 2 * math.pi)
    obs["z"] = pt.z
    amp, ph = obs["harmonics"][0]
    obs["anczykowski"] = anczykowski_dissipation(modes.stiffness[0], modes.quality_factor[0],
                                                 modes.natural_frequency[0], fd, a0, amp, ph)
    ds = point_variables([obs], setup, fourier=fourier, n_drives=len(cfg.excitation.frequency),
                         free_amplitudes=list(cfg.excitation.free_amplitude), drive_frequency=fd,
                         harmonics=list(cfg.output.harmonics), coord="z").isel(z=0)
    if tail is not None and tail.history is not None:
        ds = ds.merge(history_dataset([(obs["harmonics"][0][0] / a0, pt.z, tail.history)],
                                      setup, fd, sim.points_per_cycle).isel(history=0))
    ds.attrs.update({"tool": cfg.tool, "transient_cycles": n_trans, "cycles": pt.cycles,
                     **{f"integrator_{k}": v for k, v in integ.counters().items()}})
    return ds


def _figure(ds):
    from ..results.figures import single_point_figure
    return single_point_figure(ds)


TOOLS.add("single-point", Tool(
    "single-point", "one Z: cycle outputs and time histories (manual III N)",
    {"cantilever": CantileverConfig, "excitation": ExcitationConfig, "point": PointConfig,
     "simulation": SimulationConfig, "output": OutputConfig},
    run_single_point, _figure, reference="manual III N",
    plot_variables=("deflection", "force"), plot_x="time"))
