"""`vedapy continue`: the whole branch of periodic orbits of a config, stable and unstable.

Takes the config of an approach tool (am-approach-basic, am-approach-advanced with one
drive) or of the frequency sweep, plus an optional ``[continuation]`` section
(continuation.config), and returns one Dataset along ``point``: the parameter (``z`` or
``frequency``), the per-orbit observables with the tools' names and formulas
(observables.window_observables over the orbit's one period), the Floquet multipliers,
and the flags ``stable``, ``fold``, ``period_doubling``, ``torus``, ``grazing``. The
attribute ``continuation_status`` says whether the branch reached the end of the range,
or where it stopped and why (the branch computed so far is kept). The period-2 branches
that start at the branch's period doublings follow it along ``point`` (variables
``branch`` and ``orbit_periods``).
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr
from pydantic import ValidationError

from ..config.errors import ConfigError, from_validation_error
from ..config.load import apply_overrides, dumps_toml, load_raw
from ..engine.build import ZProgram, build_engine
from ..numerics.status import SimulationError
from ..observables import window_observables
from ..results.dataset import variable
from ..units import format_quantity, from_si
from .arclength import Branch, ContinuationSettings, continue_branch, parameter_text, period_doubled_start
from .config import PARAMETER_UNITS, ContinuationConfig
from .period_map import PeriodMap
from .shooting import newton_fixed_point
from .stability import grazings, is_stable

__all__ = ["run_continuation", "parse_continuation", "SOURCE_TOOLS", "ContinuationSetup"]

SOURCE_TOOLS = ("am-approach-basic", "am-approach-advanced", "frequency-sweep")
AUTO_STEP, AUTO_MAX_STEP, AUTO_MIN_STEP = 1 / 200, 1 / 40, 1e-6   # of the range
AUTO_FREQUENCY_HALF_WIDTH = 3.0       # auto frequency range: f_1 (1 -+ 3/Q)
MAX_DOUBLED_BRANCHES = 4              # period-doubled branches followed (the first ones)
MAX_RESTARTS = 10                     # pieces after the first, past discontinuities of the map
RESTART_JUMPS = (1, 4, 16)            # how far past the stop a restart tries, in first steps


def parse_continuation(config, overrides=()):
    """(parsed source config, ContinuationConfig, raw config with its [continuation])."""
    from ..api import parse
    raw = apply_overrides(load_raw(config), overrides)
    table = raw.pop("continuation", {})
    if not isinstance(table, dict):
        raise ConfigError(f"continuation: expected a table, got {table!r}")
    tool = raw.get("tool")
    if tool not in SOURCE_TOOLS:
        raise ConfigError(f"vedapy continue: tool = {tool!r} is not continued; give the config of "
                          f"one of {', '.join(SOURCE_TOOLS)} (a [continuation] section may be added)")
    parsed = parse(raw)
    try:
        cc = ContinuationConfig(**table)
    except ValidationError as exc:
        raise from_validation_error(exc, "continuation", ContinuationConfig) from None
    return parsed, cc, {**raw, "continuation": table}


class ContinuationSetup:
    """The resolved problem: engine, period map, parameter range (SI and nondim)."""

    def __init__(self, parsed, cc: ContinuationConfig):
        from ..tools.common import cantilever_and_drive
        self.parsed, self.cc = parsed, cc
        tool = parsed.tool
        exc = parsed.excitation
        if len(exc.frequency) != 1:
            raise ConfigError(f"excitation.frequency = {list(exc.frequency)}: a continuation needs one "
                              "drive frequency (a bimodal drive's motion is not periodic in one drive period)")
        parameter = cc.parameter
        if parameter == "auto":
            parameter = "frequency" if tool == "frequency-sweep" else "z"
        self.parameter = parameter
        if tool == "frequency-sweep":
            from ..tools.frequency_sweep import sweep_drive
            sw = parsed.frequency_sweep
            modes, forcing = sweep_drive(parsed, sw.start)
        else:
            modes, forcing = cantilever_and_drive(parsed.cantilever, exc)
        self.modes, self.forcing = modes, forcing
        self.f_ref = float(forcing.drive_frequency[0])
        self.a0 = float(exc.free_amplitude[0])
        unit = PARAMETER_UNITS[parameter]
        start, end = self._range(parameter)
        if start == end:
            raise ConfigError(f"continuation.start = continuation.end = {format_quantity(start, unit)}: "
                              "the range is empty")
        self.start, self.end = start, end
        span = abs(end - start)
        step = span * AUTO_STEP if cc.step == "auto" else cc.step
        # an automatic bound gives way to the step given
        max_step = max(span * AUTO_MAX_STEP, step) if cc.max_step == "auto" else cc.max_step
        min_step = min(span * AUTO_MIN_STEP, step) if cc.min_step == "auto" else cc.min_step
        if not min_step <= step <= max_step:
            raise ConfigError(f"continuation.step = {format_quantity(step, unit)} must lie between "
                              f"continuation.min_step = {format_quantity(min_step, unit)} and "
                              f"continuation.max_step = {format_quantity(max_step, unit)}")
        if step > span:
            raise ConfigError(f"continuation.step = {format_quantity(step, unit)} exceeds the range "
                              f"{format_quantity(span, unit)}")
        self.steps_si = (step, min_step, max_step)
        self.settings = self.settings_for(span)
        self.z_fixed = None if parameter == "z" else self._z_held(tool)
        self.f_fixed = None if parameter == "frequency" else self.f_ref
        om = 2.0 * math.pi * self.f_ref
        z_nd = (start if parameter == "z" else self.z_fixed) / self.a0
        self.setup = build_engine(modes, forcing, parsed.sample, ZProgram(z_nd * self.a0),
                                  time_scale=om, length_scale=self.a0,
                                  harmonic_frequencies=[self.f_ref],
                                  drive_law=parameter == "frequency" and forcing.source == "acoustic")
        sim = parsed.simulation
        omega_nd = (start / self.f_ref) if parameter == "frequency" else 1.0
        self.pm = PeriodMap(self.setup, parameter, z=z_nd, omega=omega_nd, periods=cc.periods,
                            rtol=cc.rtol, method=sim.method)

    def settings_for(self, span: float) -> ContinuationSettings:
        """The step controls for a range of `span` (SI; the steps are in its scaled units)."""
        step, min_step, max_step = self.steps_si
        cc = self.cc
        return ContinuationSettings(step=min(step / span, 0.5), min_step=min_step / span,
                                    max_step=max(max_step / span, min(step / span, 0.5)), tol=cc.tolerance,
                                    max_points=cc.max_points, max_newton=cc.max_newton_iterations)

    def _range(self, parameter: str) -> tuple[float, float]:
        cc, parsed = self.cc, self.parsed
        if parameter == "z":
            if parsed.tool == "frequency-sweep":
                auto = None
            else:
                from ..tools.approach import z_range
                auto = z_range(parsed)
        else:
            if parsed.tool == "frequency-sweep":
                auto = (parsed.frequency_sweep.start, parsed.frequency_sweep.stop)
            else:
                f1, Q = float(self.modes.natural_frequency[0]), float(self.modes.quality_factor[0])
                w = AUTO_FREQUENCY_HALF_WIDTH / Q
                auto = (f1 * (1 - w), f1 * (1 + w))
        for key, value in (("start", cc.start), ("end", cc.end)):
            if value == "auto" and auto is None:
                raise ConfigError(f"continuation.{key} = 'auto': a {parsed.tool} config has no Z range; "
                                  f"give continuation.{key} (e.g. \"30 nm\")")
        return (auto[0] if cc.start == "auto" else cc.start, auto[1] if cc.end == "auto" else cc.end)

    def _z_held(self, tool: str) -> float:
        if self.cc.z != "auto":
            return self.cc.z
        if tool == "frequency-sweep":
            return self.parsed.frequency_sweep.z
        raise ConfigError("continuation.z = 'auto': a frequency continuation of an approach config needs "
                          "the Z it holds; give continuation.z (e.g. \"25 nm\")")

    def nondim(self, p_si: float) -> float:
        return p_si / self.a0 if self.parameter == "z" else p_si / self.f_ref

    def si(self, p_nd: float) -> float:
        return p_nd * self.a0 if self.parameter == "z" else p_nd * self.f_ref


def _first_state(cs: ContinuationSetup) -> np.ndarray:
    """A start state near the orbit at the range's start: the linear steady state, or, if
    the shooting does not converge from it, the state after the transient periods."""
    from ..tools.common import transient_cycles
    pm = cs.pm
    x = pm.start_state()
    try:
        # (a period-k orbit: from the state the transient leads to; Newton on P^k from
        # the linear state would find the period-1 orbit)
        if pm.periods == 1 and newton_fixed_point(pm, x, tol=cs.cc.tolerance).converged:
            return x
        n = transient_cycles(cs.parsed.simulation.transient_cycles, cs.modes, cs.f_ref, None, 2)
        for _ in range(math.ceil(n / pm.periods)):
            x = pm(x)
    except SimulationError:
        pass
    return x


def run_continuation(config, overrides=(), on_point=None) -> xr.Dataset:
    """Continue the periodic orbits of `config` (a path, dict or result file of an
    approach or frequency-sweep config, with an optional [continuation] section) and
    return the branch as a Dataset along ``point`` (SI units).

    ``overrides``: "section.key=value" strings, as for vedapy.run. ``on_point(n, p)`` is
    called after each orbit with the number of orbits so far and the parameter (SI: m
    or Hz), e.g. for progress."""
    parsed, cc, raw = parse_continuation(config, overrides)
    cs = ContinuationSetup(parsed, cc)
    x0 = _first_state(cs)
    count = [0]

    def report(point):
        count[0] += 1
        if on_point is not None:
            on_point(count[0], cs.si(point.p))
    p0, p1 = cs.nondim(cs.start), cs.nondim(cs.end)
    branch = continue_branch(cs.pm, x0, p0, p1, cs.settings, on_point=report)
    pieces = [branch]
    while (branch.points and not branch.reached_end and branch.stopped_at_min_step
           and len(pieces) <= MAX_RESTARTS):
        branch = _restart(cs, branch, p0, p1, report)
        if branch is None:
            break
        pieces.append(branch)
    others = pieces[1:]
    if cc.period_doubling_branches:
        pds = [p for b in pieces for p in b.points if p.bifurcation == "period_doubling"]
        for pd in pds[:MAX_DOUBLED_BRANCHES]:
            others.append(_doubled_branch(cs, pd, p0, p1, report))
    ds = branch_dataset(cs, pieces[0], others)
    if len(pieces) > 1:
        last = pieces[-1]
        unit = PARAMETER_UNITS[cs.parameter]
        ds.attrs.update({
            "restarts": ", ".join(f"{from_si(cs.si(b.points[0].p), unit):.6g} {unit}" for b in pieces[1:]),
            "reached_end": int(last.reached_end),
            "continuation_status": ("complete" if last.reached_end else last.status)
            + f" (in {len(pieces)} pieces: restarted past where the period map was discontinuous, "
              f"at {', '.join(parameter_text(cs.pm, b.points[-1].p) for b in pieces[:-1])})",
            "status": "complete" if last.reached_end else "partial"})
    ds.attrs.update({"config": dumps_toml(raw)})
    return ds


def _restart(cs: ContinuationSetup, stopped: Branch, p0: float, p1: float, report):
    """A new piece of the branch past where `stopped` could not go on (a period map that
    is discontinuous there: a force that jumps at contact, JKR's, grazing): one first step
    further towards the end, from the state the transient cycles lead to from its last
    orbit (what a slow time-integrated sweep would do), continued to the end; None if the
    shooting does not converge there either."""
    from ..tools.common import transient_cycles
    pm = cs.pm
    last = stopped.points[-1]
    n = transient_cycles(cs.parsed.simulation.transient_cycles, cs.modes, cs.f_ref, None, 2)
    for jump in RESTART_JUMPS:          # (in first steps: the nearer the gap, the harder)
        s_next = (last.p - p0) / (p1 - p0) + jump * cs.settings.step
        if s_next >= 1.0:
            return None
        p = p0 + s_next * (p1 - p0)
        x = last.x
        try:
            pm.set_p(p)
            for _ in range(math.ceil(n / pm.periods)):
                x = pm(x)
        except SimulationError:
            continue
        piece = continue_branch(pm, x, p, p1, cs.settings_for(abs(cs.si(p1) - cs.si(p))), on_point=report)
        if piece.points:
            return piece
    return None


def _doubled_branch(cs: ContinuationSetup, pd, p0: float, p1: float, report) -> Branch:
    """The branch of twice the period from the period doubling pd, continued away from it
    to the end of the range on its side."""
    pm = cs.pm
    k = pm.periods
    start = period_doubled_start(pm, p0, p1, pd, cs.settings)
    if start is None:
        return Branch(status=f"no orbit of period {2 * k} found next to the period doubling at "
                      f"{parameter_text(pm, pd.p)}", periods=2 * k)
    x, p = start
    target = p1 if (p - pd.p) * (p1 - p0) > 0 else p0
    pm.periods = 2 * k
    try:
        return continue_branch(pm, x, p, target, cs.settings_for(abs(cs.si(target) - cs.si(p))),
                               on_point=report)
    finally:
        pm.periods = k


def _crossings(p: np.ndarray, g: np.ndarray, flagged: np.ndarray) -> np.ndarray:
    """The parameter where g crosses 0 between each flagged point and the one before it
    (linear interpolation: as close as the points are), or their midpoint where g keeps
    its sign (a change in the impacts per period)."""
    i = np.flatnonzero(flagged)
    cross = np.sign(g[i]) != np.sign(g[i - 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        at = p[i - 1] + (0.0 - g[i - 1]) * (p[i] - p[i - 1]) / (g[i] - g[i - 1])
    return np.where(cross, at, 0.5 * (p[i] + p[i - 1]))


def _branch_variables(cs: ContinuationSetup, branch: Branch, number: int) -> tuple[xr.Dataset, np.ndarray]:
    """The per-orbit variables of one branch (no attributes), and where it grazes (SI)."""
    pts = branch.points
    setup, pm = cs.setup, cs.pm
    dim = "point"
    rows = []
    for p in pts:
        omega = p.p if cs.parameter == "frequency" else pm.omega
        rows.append(window_observables(setup, p.orbit.quad, p.orbit.mon, 2.0 * math.pi / omega))
    mu = np.array([p.multipliers for p in pts])
    order = np.argsort(-np.abs(mu), axis=1)            # largest modulus first
    mu = np.take_along_axis(mu, order, axis=1)
    kinds = [p.bifurcation for p in pts]
    min_gap = np.array([r["min_gap"] for r in rows])
    contact_gap = cs.parsed.sample.contact_gap() if cs.parsed.sample is not None else 0.0
    impacts = np.array([r["impacts"] for r in rows])
    graze = (grazings(min_gap, contact_gap, impacts) if setup.n_components
             else np.zeros(len(pts), dtype=bool))
    amp = np.array([r["harmonics"][0][0] for r in rows])
    data = {
        "amplitude": variable("amplitude", dim, amp),
        "phase": variable("phase", dim, [r["harmonics"][0][1] for r in rows]),
        "amplitude_ratio": variable("amplitude_ratio", dim, amp / cs.a0),
    }
    for name in ("mean_force", "peak_force_repulsive", "peak_force_attractive", "indentation",
                 "contact_time", "dissipated_energy", "virial", "impacts", "min_gap"):
        data[name] = variable(name, dim, [r[name] for r in rows])
    flags = {"stable": np.array([is_stable(m) for m in mu]),
             "fold": np.array([k == "fold" for k in kinds]),
             "period_doubling": np.array([k == "period_doubling" for k in kinds]),
             "torus": np.array([k == "torus" for k in kinds]),
             "branch_point": np.array([k == "branch_point" for k in kinds]), "grazing": graze}
    for name, values in flags.items():
        data[name] = variable(name, dim, values).astype(bool)
    data["branch"] = variable("branch", dim, np.full(len(pts), number)).astype(np.int64)
    data["orbit_periods"] = variable("orbit_periods", dim, np.full(len(pts), branch.periods)).astype(np.int64)
    n = setup.n_modes
    lam, om = setup.length_scale, setup.time_scale
    states = np.array([p.x for p in pts])
    data["strobe_mode_displacement"] = variable("strobe_mode_displacement", (dim, "mode"), states[:, :n] * lam)
    data["strobe_mode_velocity"] = variable("strobe_mode_velocity", (dim, "mode"), states[:, n:2 * n] * lam * om)
    data["floquet_multipliers"] = variable("floquet_multipliers", (dim, "multiplier", "complex"),
                                           np.stack([mu.real, mu.imag], axis=-1))
    data["floquet_modulus"] = variable("floquet_modulus", dim, np.abs(mu[:, 0]))
    pvals = np.array([cs.si(p.p) for p in pts])
    coords = {cs.parameter: variable(cs.parameter, dim, pvals),
              "mode": variable("mode", "mode", np.arange(1, n + 1)),
              "complex": ("complex", ["real", "imag"])}
    return xr.Dataset(data, coords=coords), _crossings(pvals, min_gap - contact_gap, graze)


def branch_dataset(cs: ContinuationSetup, branch: Branch, others=()) -> xr.Dataset:
    """The Dataset of a continued branch and of the branches that start on it (`others`:
    the period-2 branches of its period doublings), one after the other along ``point``,
    told apart by the variable ``branch`` (0: the first); see the module docstring."""
    from .. import __version__
    if not branch.points:
        raise SimulationError(f"continuation: no periodic orbit found: {branch.status}")
    parts, grazed = [], []
    for number, b in enumerate([branch, *[o for o in others if o.points]]):
        part, where = _branch_variables(cs, b, number)
        parts.append(part)
        grazed.extend(where)
    ds = xr.concat(parts, dim="point", data_vars="minimal", coords="minimal") if len(parts) > 1 else parts[0]
    ds = ds.assign_coords(point=np.arange(ds.sizes["point"]))
    pname = cs.parameter
    unit = PARAMETER_UNITS[pname]
    pvals = ds[pname].values

    def listed(values):
        return ", ".join(f"{from_si(v, unit):.6g} {unit}" for v in values) or "none"
    fold = ds["fold"].values
    fixed = ({"frequency_hz": cs.f_fixed} if pname == "z" else {"z_m": cs.z_fixed})
    ds.attrs.update({
        "tool": "continuation",
        "source_tool": cs.parsed.tool,
        "parameter": pname,
        "x_axis": pname,
        "title": f"continuation in {pname} ({cs.parsed.tool}): {cs.parsed.sample.model if cs.parsed.sample else 'no sample'}",
        **fixed,
        "start": cs.start, "end": cs.end, "start_units": "m" if pname == "z" else "Hz",
        "orbit_periods": branch.periods,
        "branches": len(parts),
        "reached_end": int(branch.reached_end),
        "continuation_status": "complete" if branch.reached_end else branch.status,
        "status": "complete" if branch.reached_end else "partial",
        "other_branches_status": "; ".join(f"branch {k + 1} (period {o.periods}): "
                                           f"{'complete' if o.reached_end else o.status}"
                                           for k, o in enumerate(others)) or "none",
        "folds": [float(v) for v in pvals[fold]] or "none",
        "folds_text": listed(pvals[fold]),
        "period_doublings": listed(pvals[ds["period_doubling"].values]),
        "tori": listed(pvals[ds["torus"].values]),
        "branch_points": listed(pvals[ds["branch_point"].values]),
        "grazings": listed(grazed),
        "periods_integrated": int(cs.pm.evaluations),
        "integrator_rtol": cs.cc.rtol,
        "newton_tolerance": cs.cc.tolerance,
        "vedapy_version": __version__,
    })
    return ds
