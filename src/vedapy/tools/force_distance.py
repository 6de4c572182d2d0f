"""Force-distance (F-Z) curves (manual III G): the unexcited cantilever approached to and
retracted from the sample.

The cantilever (N eigenmodes, Q per mode, Z drag ``cantilever.z_drag``, eq. 113-114) is
not driven; it deflects only under the tip-sample force. It starts at rest at Z =
``z_start``, settles for the transient with Z held (``simulation.transient_cycles``
natural periods of mode 1; 'auto' = 3 Q_i natural periods of the slowest-decaying mode,
VEDA's rule: it lets the static deflection of the long-range force settle), then Z
follows the ``[curve]`` program:

* ``approach``: a ramp from z_start to z_end (VEDA's "untriggered, approach only");
* ``triangle``: z_start -> z_end -> z_start at constant speed, reversing instantly, or
  through a parabolic turnaround when ``rounding`` > 0 (the Z speed goes linearly from
  +v to -v over ``rounding`` % of the curve length, so the apex overshoots the reversal
  point by v T / 4);
* ``sine``: Z = z_start + (z_end - z_start) sin(pi f_c t), one curve in 1 / f_c;
* ``triangle`` with ``triggered = true``: the approach at ``velocity`` reverses when the
  observed deflection (photodiode signal, eq. 102, or the true deflection) exceeds
  ``trigger_deflection``; the retract ends at z_start. ``z_end`` is then only a limit:
  if Z passes it before the trigger fires, the run stops with a ConfigError naming both
  keys (the curve would otherwise go on indenting until the tip is through the sample).

Speed (VEDA's rules, docs/veda-algorithms.md 5.1): untriggered curves take their speed
from ``curve_rate`` f_c (curves per second; default 2 /s) and ignore ``velocity``, as
VEDA ignores its "Z approach velocity" for them: a triangle or sine lasts 1 / f_c
(triangle speed 2 |z_end - z_start| f_c), an approach-only ramp 1 / (2 f_c) (the same
speed). Triggered curves use ``velocity`` (default 200 nm/s) and ignore ``curve_rate``;
their length is unknown in advance, so the output interval is set from VEDA's estimate
of the curve, 2 (z_start - max(z_end, -trigger_deflection)) / velocity (a hard sample
reverses at Z = -trigger). The speed used is the attribute ``speed_m_per_s``. Both keys
are accepted whatever ``triggered`` is, like VEDA's inputs, but the one a curve does not
use (and ``trigger_deflection`` on an untriggered curve) draws an UnusedSettingWarning
when the config sets it.

Sampling: the curve (transient excluded, rounding included) is cut into
``simulation.points`` output intervals (VEDA's rule: plotpnts intervals; a triggered
curve gets as many intervals of the estimated length as it needs), and the state is
sampled at both ends of every interval: points + 1 *instantaneous* values, the first at
Z = z_start. VEDA instead reports u, F_ts and d as a 2-block moving average (the mean of
all its fixed-step samples over the current and the previous output interval, so a
value that is linear in time is reported one interval late: 0.03 nm of Z in
force-distance/1), and Z, the gap rate, q_i and the indentation instantaneously. vedapy
samples everything instantaneously; the jumps at snap-in and pull-off are therefore
sharp, and ringing after snap-in is not smoothed.

Extrema are not taken from the samples: ``pull_off_force`` is the minimum of the
tip-sample force over the retract part of the curve, from the engine's per-interval
monitors (evaluated at every accepted step and at both sides of every contact event,
so the force at the DMT contact boundary, -F_ad, is exact). ``snap_in_z`` is the Z at
the located contact event (the engine's impact time) of the first approach interval in
which the tip enters contact (the contact model's first branch switch into contact)
while being pulled in (the observed deflection lower at the end of that interval than
at its start); NaN when the tip never jumps into
contact (no attraction, or it starts in contact). ``pull_off_z`` is the Z in the middle
of the last retract interval in which the tip is in contact at its start and out of
contact at its end (resolved to half an output interval of Z; the engine reports no
time of the exit).

References
----------
Manual III G (F-Z curves, examples 1 DMT and 2 JKR), eq. 101-102 (modal equations,
photodiode signal), eq. 113-114 (Z drag); VEDA's FZ tool as described in
docs/veda-algorithms.md section 5.1.
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
import xarray as xr
from pydantic import Field

from ..config.errors import ConfigError
from ..config.fields import Quantity, Strict, quantity
from ..config.sections import CantileverConfig, SimulationConfig
from ..engine import system as S
from ..engine import zstage
from ..engine.build import ZProgram, build_engine
from ..engine.run import Integrator
from ..results.dataset import surface_variables, variable
from ..units import format_length_nm as nm
from .base import TOOLS, ParsedConfig, Progress, Tool, unused_setting
from .common import PERIOD_RECORD_FLOATS, history_bytes, internal_values, transient_cycles, undriven_cantilever
from .size import RunSize

__all__ = ["CurveConfig", "CurvePlan", "plan_curve", "run_force_distance"]

LENGTH_SCALE = 1e-9          # Lambda [m]: VEDA's A_scale of the FZ tool (1 nm)


class CurveConfig(Strict):
    """The Z program of a force-distance curve (manual III G; VEDA's operating conditions).

    ``z_start``/``z_end`` are VEDA's initial and final Z separation (Z0, Zf); for a
    triggered curve ``z_end`` is only the limit of the approach. ``curve_rate`` is VEDA's
    "Curve Rate" (untriggered curves), ``velocity`` its "Z approach velocity" (triggered
    curves), ``trigger_deflection`` its "Trigger level" and ``rounding`` its "Piezo
    reversal time (% curve length)" of the rounded triangle.
    """

    program: Literal["approach", "triangle", "sine"] = Field(
        "triangle", description="Z program: approach (ramp only), triangle (approach and "
        "retract at constant speed), sine (approach and retract, sinusoidal)")
    triggered: bool = Field(False, description="reverse at the trigger deflection instead of at "
                            "z_end (triangle only; VEDA's 'Triggered, triangle')")
    z_start: Quantity("nm") = quantity("10 nm", "initial Z separation Z0 (rest tip to undeformed surface)")
    z_end: Quantity("nm") = quantity("-5 nm", "final Z separation Zf (turning point); for a "
                                     "triggered curve the lowest Z allowed")
    trigger_deflection: Quantity("nm", gt=0) = quantity(
        "10 nm", "triggered curves: observed deflection at which Z reverses")
    velocity: Quantity("nm/s", gt=0) = quantity(
        "200 nm/s", "Z speed of triggered curves (untriggered curves ignore it, like VEDA)")
    curve_rate: Quantity("Hz", gt=0) = quantity(
        2.0, "untriggered curves: curves per second, which set their speed (triggered curves "
        "ignore it)")
    rounding: Quantity("percent", ge=0, lt=50) = quantity(
        0.0, "triangle: duration of the parabolic turnaround, % of the curve length (0: instant)")


class CurvePlan:
    """The Z program and output sampling of a curve, from the config (SI).

    Attributes: z0, zf [m], speed [m/s] (mean speed for the sine), rate [curves/s]
    (untriggered; None when triggered), duration [s] (of the Z program; the estimate for
    triggered curves), rounding_time [s], interval [s] (output interval), n_intervals
    (untriggered; None for triggered curves, which run until Z is back at z0).
    """

    def __init__(self, cfg: ParsedConfig):
        c = cfg.curve
        self.program, self.triggered = c.program, c.triggered
        self.z0, self.zf = c.z_start, c.z_end
        span = self.z0 - self.zf
        self.trigger = c.trigger_deflection if c.triggered else None
        if c.triggered:
            self.speed = c.velocity
            self.rate = None
            approach = self.z0 - max(self.zf, -c.trigger_deflection)
            base = 2.0 * approach / self.speed              # VEDA's loop-length estimate
        else:
            self.rate = c.curve_rate
            self.speed = 2.0 * span * self.rate
            base = 1.0 / self.rate if self.program != "approach" else 0.5 / self.rate
        self.rounding_time = c.rounding * base if self.program == "triangle" else 0.0
        self.duration = base + self.rounding_time
        self.interval = self.duration / cfg.simulation.points
        self.n_intervals = None if c.triggered else cfg.simulation.points

    def z_approach(self, s: float) -> float:
        """Z [m] at time s [s] after the start of the program, before the reversal."""
        if self.program == "sine":
            return self.z0 + (self.zf - self.z0) * math.sin(math.pi * self.rate * s)
        return self.z0 - self.speed * s

    def zprogram(self, t_start: float) -> ZProgram:
        if self.program == "approach":
            return ZProgram(self.z0, -self.speed, t_start, kind="ramp")
        if self.program == "sine":
            return ZProgram(self.z0, 0.0, t_start, kind="sine", amplitude=self.zf - self.z0,
                            rate=self.rate)
        if self.triggered:
            return ZProgram(self.z0, -self.speed, t_start, kind="triangle", trigger=self.trigger,
                            rounding=self.rounding_time)
        half = (self.z0 - self.zf) / self.speed
        return ZProgram(self.z0, -self.speed, t_start, kind="triangle", reverse_at=t_start + half,
                        rounding=self.rounding_time)


def plan_curve(cfg: ParsedConfig) -> CurvePlan:
    """Validate the [curve] section against itself and return the curve's plan."""
    c = cfg.curve
    if c.z_end >= c.z_start:
        raise ConfigError(f"curve.z_end = {nm(c.z_end)} is not below curve.z_start = "
                          f"{nm(c.z_start)}: a force-distance curve approaches the sample "
                          "first (decreasing Z); swap the two values")
    if c.triggered and c.program != "triangle":
        raise ConfigError(f"curve.triggered = true needs curve.program = \"triangle\" (got "
                          f"{c.program!r}): only the triangle reverses at a trigger")
    if c.rounding > 0 and c.program != "triangle":
        raise ConfigError(f"curve.rounding = {c.rounding * 100:g} % applies to the triangle only "
                          f"(program = {c.program!r}); set it to 0")
    return CurvePlan(cfg)


def _check(cfg: ParsedConfig) -> None:
    plan_curve(cfg)
    if cfg.curve.triggered:
        unused_setting(cfg, "curve.curve_rate", "a triggered curve moves at curve.velocity (VEDA's rule)")
    else:
        unused_setting(cfg, "curve.velocity", "an untriggered curve's speed comes from "
                       "curve.curve_rate (VEDA's rule); curve.velocity is for triggered curves")
        unused_setting(cfg, "curve.trigger_deflection", "the curve is not triggered "
                       "(curve.triggered = false)")


def _sample(integ: Integrator, row: np.ndarray) -> np.ndarray:
    """The instantaneous state at the integrator's current time as a history row."""
    S.afm_sample(integ.t, integ.y, integ.sys, row)
    return row.copy()


def run_force_distance(cfg: ParsedConfig, progress: Progress | None = None) -> xr.Dataset:
    """Run a force-distance curve; returns the result Dataset (SI)."""
    progress = progress or Progress()
    sim = cfg.simulation
    plan = plan_curve(cfg)
    modes, forcing = undriven_cantilever(cfg.cantilever)
    f1 = float(modes.natural_frequency[0])
    omega = 2.0 * math.pi * f1
    n_trans = transient_cycles(sim.transient_cycles, modes, f1)
    t_z = n_trans / f1
    setup = build_engine(modes, forcing, cfg.sample, plan.zprogram(t_z), time_scale=omega,
                         length_scale=LENGTH_SCALE, z_drag=cfg.cantilever.z_drag)
    period = plan.interval * omega
    # (a "period" here is an output interval, not a repeating motion)
    reversal = {}          # tau and Z (nondim) of the reversal, once there is one

    def reverse_at_trigger(integ, tau, component):
        """The trigger fired (the engine located the moment): reverse Z from there."""
        reversal["tau"], reversal["z"] = zstage.reverse_at(setup.fp, tau, plan.rounding_time * omega)

    integ = Integrator(setup, period, rtol=sim.rtol, atol=sim.atol, max_steps=sim.max_steps,
                       method=sim.method, repeating=False, progress=progress,
                       on_stop=reverse_at_trigger, period_name="output intervals")
    total = plan.n_intervals if plan.n_intervals is not None else sim.points
    progress.start(total + 1, cfg.tool)
    # (the trigger is armed after the transient: fired while Z is held, Z would reverse
    # before the ramp starts)
    if n_trans:
        integ.period = 2.0 * math.pi * n_trans          # the transient as one long period
        integ.advance(1)
        integ.period = period
    lay = setup.layout
    row = np.zeros(lay.size("history"))
    rows = [_sample(integ, row)]
    # the contact model's internal states at every sample (a resolved surface: Attard)
    surface = lay.index("state", "aux.contact")
    na = surface.size
    aux = [integ.y[surface].copy()]
    if plan.triggered:
        zstage.arm_trigger(setup.fp)
        u0 = lay.get("history", rows[0], "signal")
        if u0 >= plan.trigger:
            raise ConfigError(
                f"the observed deflection at curve.z_start = {nm(plan.z0)} is already "
                f"{nm(u0)}, above curve.trigger_deflection = "
                f"{nm(plan.trigger)}: raise the trigger or start farther from the sample")
    mon = []
    # a triggered curve runs until Z is back at z0; bound its length generously
    limit = plan.n_intervals if plan.n_intervals is not None else \
        int(math.ceil(4.0 * (plan.z0 - plan.zf) / plan.speed / plan.interval)) + 2 * sim.points + 10
    lam = setup.length_scale
    for p in range(limit):
        rec = integ.advance(1)
        mon.append(rec.mon[0].copy())
        rows.append(_sample(integ, row))
        aux.append(integ.y[surface].copy())
        if plan.triggered:
            z = integ.z_now()
            if not reversal and z <= plan.zf:
                umax = max(lay.get("history", r, "signal") for r in rows)
                raise ConfigError(
                    f"curve.trigger_deflection = {nm(plan.trigger)} was not reached before Z "
                    f"passed curve.z_end = {nm(plan.zf)} (largest observed deflection "
                    f"{nm(umax)}): lower curve.z_end or curve.trigger_deflection")
            retracting = reversal and zstage.current_segment(setup.fp) == zstage.last_segment(setup.fp)
            if retracting and z >= plan.z0 - 1e-6 * lam:
                break
    else:
        if plan.triggered:
            raise ConfigError("the triggered curve did not return to curve.z_start (internal limit "
                              f"of {limit} output intervals); check curve.velocity and the sample")
    progress.close()
    hist = np.array(rows)
    mon = np.array(mon)
    ds = _dataset(plan, setup, hist, mon, t_z)
    coords, data, attrs = surface_variables(cfg.sample.params, np.array(aux) if na else None, "time")
    ds = ds.assign_coords(coords).assign(data)
    ds.attrs.update(attrs)
    if plan.program == "triangle" and not plan.triggered:
        reversal["tau"], _, reversal["z"], _, _ = zstage.segment(setup.fp, 2)   # hold, ramp, reversal
    reversal_attrs = {}
    if reversal:
        reversal_attrs = {"reversal_time_s": reversal["tau"] / omega - t_z,
                          "reversal_z_m": reversal["z"] * lam}
    ds.attrs.update({
        "tool": cfg.tool,
        **internal_values(modes, forcing, cfg.sample),
        "title": f"force-distance: {cfg.sample.model}, {plan.program}"
                 + (" (triggered)" if plan.triggered else ""),
        "program": plan.program,
        "triggered": int(plan.triggered),
        "z_start_m": plan.z0,
        "z_end_m": plan.zf,
        "speed_m_per_s": plan.speed,
        "curve_rate_per_s": plan.rate if plan.rate is not None else 0.0,
        "trigger_deflection_m": plan.trigger if plan.trigger is not None else 0.0,
        "rounding_time_s": plan.rounding_time,
        "output_interval_s": plan.interval,
        "transient_cycles": n_trans,
        "natural_frequency_hz": f1,
        **reversal_attrs,
        **{f"integrator_{k}": v for k, v in integ.counters().items()},
    })
    return ds


def _dataset(plan: CurvePlan, setup, hist: np.ndarray, mon: np.ndarray, t_z: float) -> xr.Dataset:
    """Samples (rows of engine.system's history layout) and per-interval monitors -> Dataset."""
    n = setup.n_modes
    lay = setup.layout

    def h(name):
        return lay.get("history", hist, name)

    def m(name):
        return lay.get("monitor", mon, name)
    z = h("z")
    u = h("signal")
    gap = h("gap")
    branch = h("branch")
    contact = branch >= 1
    contact_gap = float(setup.fp[S.FP_CONTACT_GAP])
    # undefined (NaN) for a model without a contact branch (Attard's)
    indentation = np.where(contact, contact_gap - gap, 0.0) if setup.has_contact else np.full_like(gap, np.nan)
    apex = int(np.argmin(z))
    retract = np.arange(z.size) > apex
    if plan.program == "approach":
        retract[:] = False
    direction = np.where(retract, "retract", "approach")

    # intervals k (between samples k and k+1) after the apex belong to the retract
    k = np.arange(mon.shape[0])
    ret_int = (k >= apex) & (plan.program != "approach")
    pull_off = float(m("force_min")[ret_int].min()) if ret_int.any() else math.nan
    mid = 0.5 * (z[:-1] + z[1:])
    snap = math.nan
    entries = np.nonzero((k < apex) & (m("impacts") > 0))[0]
    if entries.size and not contact[0]:
        j = int(entries[0])
        if u[j + 1] < u[j]:
            # Z at the located contact event (the engine's time of the first impact)
            t_hit = float(m("impact_time")[j]) / setup.time_scale - t_z
            snap = plan.z_approach(t_hit) if math.isfinite(t_hit) else float(mid[j])
    pull_z = math.nan
    leaves = np.nonzero(ret_int & contact[:-1] & ~contact[1:])[0]
    if leaves.size:
        pull_z = float(mid[int(leaves[-1])])

    dim = "time"
    coords = {
        "time": variable("time", dim, h("time") / setup.time_scale - h("time")[0] / setup.time_scale,
                         long_name="time since the start of the Z program"),
        "z": variable("z", dim, z),
        "direction": xr.Variable(dim, direction.astype(str), {
            "units": "1", "long_name": "part of the curve: approach (up to the lowest Z) or retract"}),
        "mode": variable("mode", "mode", np.arange(1, n + 1)),
    }
    data = {
        "deflection": variable("deflection", dim, u),
        "force": variable("force", dim, h("force")),
        "gap": variable("gap", dim, gap),
        "gap_rate": variable("gap_rate", dim, h("gap_rate")),
        "indentation": variable("indentation", dim, indentation,
                                long_name="indentation: contact gap - gap in contact, else 0 "
                                          "(negative on a stretched JKR neck; NaN for a model "
                                          "without contact, e.g. attard)"),
        "mode_displacement": variable("mode_displacement", ("mode", dim), h("q").T),
        "pull_off_force": variable("pull_off_force", (), pull_off),
        "snap_in_z": variable("snap_in_z", (), snap),
        "pull_off_z": variable("pull_off_z", (), pull_z),
    }
    return xr.Dataset(data, coords=coords)


def estimate_force_distance(cfg: ParsedConfig) -> RunSize:
    """The size of a force-distance run (tools.size): its length in periods of mode 1."""
    plan = plan_curve(cfg)
    modes, _ = undriven_cantilever(cfg.cantilever)
    f1 = float(modes.natural_frequency[0])
    cycles = transient_cycles(cfg.simulation.transient_cycles, modes, f1) + plan.duration * f1
    points = cfg.simulation.points
    memory = (history_bytes(modes.n_modes, points) + 8.0 * PERIOD_RECORD_FLOATS * points) * (
        4 if plan.triggered else 1)
    return RunSize(cycles, modes.n_modes, points, 0, memory, stiff=cfg.simulation.method == "radau")


def _figure(ds):
    from ..results.figures import force_distance_figure
    return force_distance_figure(ds)


TOOLS.add("force-distance", Tool(
    "force-distance", "force-distance (F-Z) curves of the unexcited cantilever: approach and "
    "retract, untriggered or triggered (manual III G)",
    {"cantilever": CantileverConfig, "curve": CurveConfig, "simulation": SimulationConfig},
    run_force_distance, _figure, reference="manual III G", checks=(_check,),
    estimate=estimate_force_distance, movie=True,
    unused={"simulation": {"points_per_cycle": "every output point is one instantaneous sample; "
                                               "use simulation.points"}},
    plot_variables=("deflection", "force"), plot_x="z"))
