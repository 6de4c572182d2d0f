"""am-approach-steady-state: AM approach curves from the single-harmonic steady state
(manual III E; VEDA's amplitude-reduction tool).

Instead of integrating the cantilever in time, each mode driven at its natural frequency
is assumed to move as q_i = A_i cos(w_i t); at every amplitude setpoint A_1/A0_1 the rest
separation Z is solved for so that the virial and the dissipation of the tip-sample force
along that motion give back the setpoint (kernel.py has the equations). The amplitude is
therefore monotonic in Z by construction: a jump between regimes (attractive to repulsive)
shows as the solution moving to the other branch at the same amplitude, and the part of
the time-integrated curve after a jump where the amplitude grows again is not found
(manual III E, example 1). The method is valid for high Q (air, vacuum) only.
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ...cantilever import modal_properties
from ...config.errors import ConfigError
from ...config.sections import CantileverConfig, OutputConfig
from ...numerics.status import SimulationError
from ...results.dataset import surface_variables, variable
from ..base import TOOLS, ParsedConfig, Progress, Tool, unused_setting
from . import layout as K
from .kernel import cycle
from .solve import solve_setpoints
from .stability import is_stable, jacobian
from .trajectory import trajectory_table
from .config import SteadyStateApproachConfig, SteadyStateExcitationConfig, SteadyStateSimulationConfig
from .winding import rounded_ratio

__all__ = ["run_steady_state", "Drive", "drive_of"]

RELAXATION_LIMIT = 3.0     # the sample relaxes between taps: 3 tau < 1 / w_1 (VEDA's check)


class SteadyStateError(SimulationError):
    """A setpoint whose steady state cannot be found; the message says which and why."""

    def __init__(self, detail: str):
        self.code = -1
        RuntimeError.__init__(self, detail)


class Drive:
    """The driven modes: natural (= drive) frequencies as used (the second rounded),
    stiffnesses, Q, chi, actual free amplitudes, the winding numbers (q cycles of drive 1
    = p of drive 2)."""

    def __init__(self, modes, free_observed, chi, f_used, p, q, ratio_requested):
        self.modes = modes
        self.n = len(free_observed)
        self.free_observed = np.asarray(free_observed, float)
        self.chi = np.asarray(chi, float)[:self.n]
        self.free_actual = self.free_observed / self.chi
        self.frequency = np.asarray(f_used, float)
        self.stiffness = np.asarray(modes.stiffness[:self.n], float)
        self.quality = np.asarray(modes.quality_factor[:self.n], float)
        self.p, self.q = p, q
        self.ratio_requested = ratio_requested


def drive_of(cfg: ParsedConfig) -> Drive:
    """Modal properties and the drive frequencies (manual III E: at the natural frequency;
    bimodal: f_2 = f_1 p/q, the rounded ratio)."""
    cant, exc = cfg.cantilever, cfg.excitation
    drives = len(exc.free_amplitude)
    try:
        modes = modal_properties(cant.modes, list(cant.k), list(cant.f), list(cant.Q),
                                 cant.tip_mass_ratio, None if cant.chi is None else list(cant.chi))
    except ValueError as e:
        raise ConfigError(f"cantilever: {e}") from None
    chi = modes.chi if cant.observed == "photodiode" else np.ones(modes.n_modes)
    f1 = float(modes.natural_frequency[0])
    if drives == 1:
        return Drive(modes, exc.free_amplitude, chi, [f1], 0, 1, None)
    ratio = exc.frequency_ratio if exc.frequency_ratio is not None else float(
        modes.natural_frequency[1] / f1)
    p, q = rounded_ratio(ratio, exc.ratio_decimals, exc.ratio_max_denominator)
    return Drive(modes, exc.free_amplitude, chi, [f1, f1 * p / q], p, q, ratio)


def _check(cfg: ParsedConfig) -> None:
    cant, exc = cfg.cantilever, cfg.excitation
    drives = len(exc.free_amplitude)
    if cant.modes != drives:
        raise ConfigError(
            f"cantilever.modes = {cant.modes} with {drives} free amplitude(s): the steady-state "
            "method follows the driven modes only; set cantilever.modes = 1 with one "
            "excitation.free_amplitude, or 2 with two (bimodal)")
    if drives == 1:
        for key in ("frequency_ratio", "ratio_decimals", "ratio_max_denominator"):
            unused_setting(cfg, f"excitation.{key}", "one drive frequency (a second free "
                           "amplitude makes the drive bimodal)")
    elif exc.ratio_max_denominator is not None:
        unused_setting(cfg, "excitation.ratio_decimals", "excitation.ratio_max_denominator "
                       "rounds the ratio instead")
    unused_setting(cfg, "output.time_histories.cycles", "a time history of this tool is the "
                   "common period of the drives (q cycles of drive 1)")
    p = cfg.sample.params
    if hasattr(p, "moduli"):        # Attard's creep: the surface must relax between taps
        e0, einf, tau_c = p.moduli()
        tau = tau_c * einf / e0
        f1 = float(drive_of(cfg).frequency[0])
        if math.isfinite(tau) and RELAXATION_LIMIT * tau > 1.0 / (2.0 * math.pi * f1):
            raise ConfigError(
                f"sample.viscoelastic: relaxation time {tau:.3g} s is too long for the drive "
                f"period {1 / f1:.3g} s: the steady-state method assumes the surface relaxes "
                f"completely between taps ({RELAXATION_LIMIT:g} tau < 1/(2 pi f_1)); lower the "
                "viscosity or use am-approach-advanced")


class _System:
    """The compiled system's arrays for one run (kernel.py's argument list)."""

    def __init__(self, cfg: ParsedConfig, drive: Drive):
        sim = cfg.simulation
        comps = cfg.sample.components()
        from ...interactions.kernels import aux_entry_address, entry_address
        ct, p0, x0 = [], [], []
        for c in comps:
            ct.append([entry_address(c.kernel_id), aux_entry_address(c.kernel_id) if c.aux_initial else 0,
                       sum(len(v) for v in p0), len(c.params), sum(len(v) for v in x0),
                       len(c.aux_initial)])
            p0.append(np.asarray(c.params, float))
            x0.append(np.asarray(c.aux_initial, float))
        self.comps = comps
        self.ct = np.array(ct, dtype=np.int64)
        self.p0 = np.ascontiguousarray(np.concatenate(p0))
        self.x0 = np.ascontiguousarray(np.concatenate(x0)) if any(len(v) for v in x0) else np.zeros(0)
        self.p = self.p0.copy()
        self.x = self.x0.copy()
        self.work = np.zeros((K.W_ROWS, self.x0.size))
        if self.x0.size:           # tolerances of the internal states (their typical sizes)
            scales = np.concatenate([np.asarray(c.aux_scales, float) for c in comps])
            self.work[K.W_ATOL] = sim.rtol * scales
            self.work[K.W_RTOL] = sim.rtol
        self.branch = np.zeros(len(comps), dtype=np.int64)
        self.out = np.zeros(K.S_SIZE)
        f1 = drive.frequency[0]
        self.n = sim.points_per_cycle * drive.q
        self.dt = 1.0 / (f1 * sim.points_per_cycle)
        w = 2.0 * math.pi * drive.frequency
        self.tr = trajectory_table(w[0], w[1] if drive.n > 1 else 0.0, self.dt, self.n)
        d = np.zeros(K.D_SIZE)
        d[K.D_A01] = drive.free_actual[0]
        d[K.D_INVQ1], d[K.D_K1] = 1.0 / drive.quality[0], drive.stiffness[0]
        if drive.n > 1:
            d[K.D_A02] = drive.free_actual[1]
            d[K.D_INVQ2], d[K.D_K2] = 1.0 / drive.quality[1], drive.stiffness[1]
        d[K.D_DT], d[K.D_CYC1], d[K.D_CYC2] = self.dt, drive.q, max(drive.p, 1)
        d[K.D_TOL], d[K.D_A2GUESS] = sim.setpoint_tolerance, 1.0
        d[K.D_W1], d[K.D_W2] = w[0], (w[1] if drive.n > 1 else 0.0)
        self.d = d
        self.empty_rec, self.empty_x = np.zeros((4, 0)), np.zeros((0, max(self.x0.size, 1)))

    def args(self):
        return (self.n, self.d, self.tr, self.ct, self.p0, self.p, self.x0, self.x, self.work,
                self.branch)

    def record(self, z, a1, a2):
        """The samples of the cycle at (z, a1, a2): (rec (4, n), internal states (n, n_aux))."""
        rec, rec_x = np.zeros((4, self.n)), np.zeros((self.n, max(self.x0.size, 1)))
        cycle(z, a1, a2, *self.args(), rec, rec_x, self.out)
        return rec, rec_x[:, :self.x0.size]


_FAILURES = {
    K.NO_UPPER: "no Z above the previous setpoint's gives this amplitude (the amplitude "
                "cannot reach the setpoint from above)",
    K.NO_LOWER: "no Z gives an amplitude this low (the amplitude cannot go that low, even with "
                "the tip permanently in contact); raise the last setpoint",
    K.NO_CONVERGENCE: "the root finder did not converge (a bistability or a non-monotonic "
                      "amplitude vs Z: use am-approach-advanced)",
    K.NOT_FINITE: "the force or the sample's internal states became non-finite along the "
                  "prescribed motion (or the second amplitude did not settle); raise "
                  "simulation.points_per_cycle or check the sample parameters",
}


def run_steady_state(cfg: ParsedConfig, progress: Progress | None = None) -> xr.Dataset:
    """Solve the steady state at every setpoint; returns the result Dataset (SI)."""
    progress = progress or Progress()
    drive = drive_of(cfg)
    system = _System(cfg, drive)
    setpoints = np.asarray(cfg.approach.values(), float)
    rows = np.full((setpoints.size, K.R_SIZE), np.nan)
    evals = np.zeros(1, dtype=np.int64)
    best = np.zeros(K.B_SIZE)
    progress.start(setpoints.size, cfg.tool)
    solve_setpoints(setpoints, *system.args(), system.empty_rec, system.empty_x, system.out, rows, evals, best)
    progress.update(setpoints.size)
    progress.close()
    status = rows[:, K.R_STATUS]
    bad = np.flatnonzero(np.isin(status, K.FATAL))
    if bad.size:
        i = int(bad[0])
        raise SteadyStateError(f"am-approach-steady-state: setpoint A/A0 = {setpoints[i]:g} (point {i + 1} "
                               f"of {setpoints.size}): {_FAILURES[int(status[i])]}")
    return _dataset(cfg, drive, system, setpoints, rows)


def _dataset(cfg, drive: Drive, system: _System, setpoints, rows) -> xr.Dataset:
    dim = "amplitude_ratio"
    sample = cfg.sample
    contact = sample.has_contact()
    a0 = sample.contact_gap()
    q = drive.q
    f1 = drive.frequency[0]
    r = {k: rows[:, getattr(K, "R_" + k)] for k in
         ("Z", "S1", "S2", "V1", "D1", "V2", "D2", "FMEAN", "FMAX", "FMIN", "GMIN", "CONTACT", "RES", "EVALS")}
    A1 = r["S1"] * drive.free_actual[0]
    k1, invq1 = drive.stiffness[0], 1.0 / drive.quality[0]
    phase = np.degrees(np.arctan2(invq1 + r["D1"] / (np.pi * k1 * A1**2), 2.0 * r["V1"] / (k1 * A1**2)))
    data = {
        "amplitude": variable("amplitude", dim, A1 * drive.chi[0]),
        "phase": variable("phase", dim, phase),
        "mean_force": variable("mean_force", dim, r["FMEAN"]),
        "peak_force_repulsive": variable("peak_force_repulsive", dim, r["FMAX"]),
        "peak_force_attractive": variable("peak_force_attractive", dim, r["FMIN"]),
        "indentation": variable("indentation", dim, np.maximum(a0 - r["GMIN"], 0.0) if contact
                                else np.full(setpoints.size, np.nan)),
        "contact_time": variable("contact_time", dim, r["CONTACT"] / q if contact
                                 else np.full(setpoints.size, np.nan)),
        "min_gap": variable("min_gap", dim, r["GMIN"]),
        "setpoint_residual": xr.Variable(dim, r["RES"], {
            "units": "1", "long_name": "A/A0 from the steady-state equations at the solution - "
                                       "setpoint (within simulation.setpoint_tolerance)"}),
        "iterations": xr.Variable(dim, r["EVALS"], {
            "units": "1", "long_name": "force cycles evaluated to solve the setpoint"}),
    }
    if drive.n == 1:
        stable = [is_stable(jacobian(system, z, a, k1, drive.quality[0], drive.free_actual[0],
                                     math.radians(ph), v, dd))
                  for z, a, ph, v, dd in zip(r["Z"], A1, phase, r["V1"], r["D1"])]
        data["stable"] = xr.Variable(dim, np.array(stable), {
            "units": "1", "long_name": "steady state stable in the averaged equations (slow flow)"})
    dis = r["D1"].copy()
    vir = r["V1"].copy()
    if drive.n > 1:
        A2 = r["S2"] * drive.free_actual[1]
        k2, invq2 = drive.stiffness[1], 1.0 / drive.quality[1]
        data["amplitude_2"] = variable("amplitude_2", dim, A2 * drive.chi[1])
        data["phase_2"] = variable("phase_2", dim, np.degrees(np.arctan2(
            invq2 + r["D2"] / (np.pi * k2 * A2**2), 2.0 * r["V2"] / (k2 * A2**2))))
        data["amplitude_ratio_2"] = xr.Variable(dim, r["S2"], {
            "units": "1", "long_name": "A_2 / A0_2 at the second drive frequency"})
        per_cycle_2 = r["D2"] * drive.frequency[1] / f1      # per drive-1 cycle
        dis = dis + per_cycle_2
        vir = vir + r["V2"]
        data["virial_mode"] = xr.Variable((dim, "mode"), np.stack([r["V1"], r["V2"]], 1), {
            "units": "J", "long_name": "tip-sample virial -(1/T) int F q_i dt of each driven mode"})
        data["dissipated_energy_mode"] = xr.Variable((dim, "mode"), np.stack([r["D1"], per_cycle_2], 1), {
            "units": "J", "long_name": "energy each driven mode loses to the sample per drive-1 cycle"})
    data["dissipated_energy"] = variable("dissipated_energy", dim, dis)
    data["virial"] = variable("virial", dim, vir)
    coords = {dim: variable("amplitude_ratio", dim, setpoints), "z": variable("z", dim, r["Z"])}
    if drive.n > 1:
        coords["mode"] = xr.Variable("mode", [1, 2], {"units": "1", "long_name": "eigenmode number"})
    ds = xr.Dataset(data, coords=coords)
    hist = _histories(cfg, drive, system, setpoints, rows)
    if hist is not None:
        ds = ds.merge(hist)
        ds.attrs.update(hist.attrs)          # (the tip radius of Attard's movie)
    folds = np.flatnonzero(rows[:, K.R_STATUS] == K.FOLD)
    ds.attrs.update({
        "tool": cfg.tool,
        "x_axis": cfg.output.x_axis,
        "method": "single-harmonic steady state (manual III E)",
        "drive_frequencies_hz": [float(f) for f in drive.frequency],
        "winding_number": int(q),
        "drive_2_cycles_per_period": int(drive.p) if drive.n > 1 else 0,
        "samples_per_period": int(system.n),
        **({"frequency_ratio_requested": float(drive.ratio_requested),
            "frequency_ratio_used": drive.p / drive.q} if drive.n > 1 else {}),
        **({"setpoints_at_a_fold": [float(setpoints[i]) for i in folds]} if folds.size else {}),
        **_internal_values(drive, sample),
    })
    return ds


def _internal_values(drive: Drive, sample) -> dict:
    """VEDA's "Misc internal values" for this tool: the frequencies used (the second
    rounded: its "Omega_i (natural freq)" line), stiffnesses, Q, chi, eigenmode constants,
    the contact gap and E*; no drive forces (the method needs none: VEDA reports 0)."""
    m = drive.modes
    n = drive.n
    out = {
        "scaling_frequency_hz": float(drive.frequency[0]),
        "natural_frequencies_hz": [float(f) for f in drive.frequency],
        "stiffnesses_n_per_m": [float(v) for v in drive.stiffness],
        "quality_factors": [float(v) for v in drive.quality],
        "chi": [float(v) for v in drive.chi],
        "eigenmode_alpha": [float(v) for v in m.modes.alpha[:n]],
        "eigenmode_mu": [float(v) for v in m.mu[:n]],
        "eigenmode_beta": [float(v) for v in m.beta[:n]],
        "free_amplitudes_m": [float(v) for v in drive.free_observed],
        "contact_gap_m": float(sample.contact_gap()),
    }
    p = sample.params
    if hasattr(p, "e_star"):
        rigid = getattr(p, "viscoelastic", None) is not None and hasattr(p, "e_star_rigid_tip")
        out["effective_modulus_pa"] = float(p.e_star_rigid_tip() if rigid else p.e_star())
    return out


def _histories(cfg, drive: Drive, system: _System, setpoints, rows):
    """The cycle (the common period) at the first setpoint at or below each requested
    A/A0 (output.time_histories), as VEDA: time, deflection, force, gap, gap rate and,
    for Attard's model, the surface profile."""
    wanted = sorted(cfg.output.time_histories.amplitude_ratios, reverse=True)
    if not wanted:
        return None
    picks = []
    for w in wanted:
        idx = np.flatnonzero(setpoints <= w + 1e-12)
        if idx.size and idx[0] not in [i for _, i in picks]:
            picks.append((w, int(idx[0])))
    if not picks:
        return None
    comp = system.comps[0]
    params = cfg.sample.params
    n = system.n
    t = np.arange(n) * system.dt
    recs = []
    for w, i in picks:
        z, s1, s2 = rows[i, K.R_Z], rows[i, K.R_S1], rows[i, K.R_S2]
        a1 = s1 * drive.free_actual[0]
        a2 = s2 * drive.free_actual[1] if drive.n > 1 else 0.0
        rec, rec_x = system.record(z, a1, a2)
        q1 = system.tr[0, ::2] * a1
        q2 = system.tr[2, ::2] * a2
        defl = drive.chi[0] * q1 + (drive.chi[1] * q2 if drive.n > 1 else 0.0)
        recs.append((w, setpoints[i], z, rec, defl, rec_x[:, :len(comp.aux_initial)]))
    hd = ("history", "time")
    data = {
        "deflection": variable("deflection", hd, [r[4] for r in recs]),
        "force": variable("force", hd, [r[3][2] for r in recs]),
        "gap": variable("gap", hd, [r[3][0] for r in recs]),
        "gap_rate": variable("gap_rate", hd, [r[3][1] for r in recs]),
    }
    coords = {
        "time": variable("time", "time", t),
        "history_amplitude_ratio": xr.Variable("history", [r[1] for r in recs], {
            "units": "1", "long_name": "A/A0 of the setpoint recorded"}),
        "history_requested_ratio": xr.Variable("history", [r[0] for r in recs], {
            "units": "1", "long_name": "A/A0 requested in output.time_histories"}),
        "history_z": xr.Variable("history", [r[2] for r in recs], {
            "units": "m", "long_name": "Z of the recorded steady state"}),
        "history_cycles": xr.Variable("history", [drive.q] * len(recs), {
            "units": "1", "long_name": "drive cycles recorded in the history"}),
    }
    attrs = {}
    if len(comp.aux_initial) and hasattr(params, "surface_profile"):
        prof = [surface_variables(params, r[5], "time") for r in recs]
        coords.update(prof[0][0])
        data["surface_profile"] = xr.Variable(("history", "time", "radius"),
                                              np.stack([p[1]["surface_profile"].values for p in prof]),
                                              prof[0][1]["surface_profile"].attrs)
        data["surface_displacement"] = xr.Variable(hd, np.stack([p[1]["surface_displacement"].values
                                                                 for p in prof]),
                                                   prof[0][1]["surface_displacement"].attrs)
        attrs.update(prof[0][2])
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update(attrs)
    return ds


def _figure(ds):
    from ...results.figures import approach_figure
    return approach_figure(ds, ds.attrs.get("x_axis"))


def estimate_steady_state(cfg: ParsedConfig):
    """The size of a run (tools.size): the force samples per cycle evaluation."""
    from ..size import RunSize
    drive = drive_of(cfg)
    n = cfg.simulation.points_per_cycle * drive.q
    points = len(cfg.approach.values())
    samples = len(cfg.output.time_histories.amplitude_ratios) * n
    return RunSize(0, drive.n, points, samples, 8.0 * 6 * n + 8.0 * samples * 8, stiff=False)


_UNUSED_OUTPUT = {
    "harmonics": "the single-harmonic method has no higher harmonics",
    "lockin_time_constant": "the amplitudes are the steady-state solution (no lock-in)",
    "lockin_order": "the amplitudes are the steady-state solution (no lock-in)",
    "poincare": "the motion is prescribed (no Poincare sections)",
}
_UNUSED_CANTILEVER = {"z_drag": "Z does not move in time in the steady-state method"}

TOOLS.add("am-approach-steady-state", Tool(
    "am-approach-steady-state", "AM approach curves from the single-harmonic steady state at each "
    "amplitude setpoint: conservative, viscoelastic and Attard samples, bimodal (manual III E)",
    {"cantilever": CantileverConfig, "excitation": SteadyStateExcitationConfig,
     "approach": SteadyStateApproachConfig, "simulation": SteadyStateSimulationConfig,
     "output": OutputConfig},
    run_steady_state, _figure, reference="manual III E", checks=(_check,),
    estimate=estimate_steady_state, movie=True,
    unused={"output": _UNUSED_OUTPUT, "cantilever": _UNUSED_CANTILEVER},
    plot_variables=("amplitude", "phase", "amplitude_2", "phase_2"), plot_x="z"))
