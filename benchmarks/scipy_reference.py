"""A plain scipy.integrate.solve_ivp reference for am-approach-basic/1's physics.

What is integrated is exactly what vedapy integrates (vedapy.engine.system), written
out by hand for one mode, an acoustic drive and the DMT force, in vedapy's
nondimensional units (tau = Omega t with Omega = 2 pi f_d, lengths / Lambda = A0):

    q'' + (Omega_1/Q) q' + Omega_1^2 q = g [F_ts(d) + F cos(tau + phi)],
    g = Omega_1^2 / (k Lambda),  Omega_1 = omega_1 / Omega,
    d = Lambda (Z(tau) + q + y_b cos(tau)),  Z(tau) = Z_start + v_Z (tau - tau_start),
    u = chi q                                   (photodiode signal, eq. 102)

with F, phi (modal drive force amplitude and phase) and y_b (base amplitude) taken
from vedapy.cantilever.modal_forcing, so the calibration is identical. The DMT force
(manual eq. 8) has two branches, and the branch is held fixed between events:

    branch 0 (no contact):  F_ts = -H R / (6 d^2)                       (d > a0)
    branch 1 (contact):     F_ts = -H R / (6 a0^2) + 4/3 E* sqrt(R) (a0 - d)^1.5

A terminal event at d = a0 (direction -1 in branch 0, +1 in branch 1) stops
solve_ivp; the integration restarts from the event in the other branch. As in
vedapy, each branch's formula is evaluated slightly beyond its boundary when a step
overshoots (van der Waals held below a0/2, the Hertz term clamped at zero
indentation), and the event is located on the dense output (scipy's brentq).

Per-cycle first-harmonic amplitude and phase come from two extra quadrature states,
int u cos(tau) dtau and int u sin(tau) dtau, reset at every cycle end (each cycle is
its own solve_ivp call, so integration lands exactly on cycle ends). They are kept out
of error control by giving them an absolute tolerance of 1e30 (vedapy likewise keeps
its quadratures out of error control). A = 2 sqrt(a^2 + b^2) / (2 pi) Lambda and
phi = atan2(b, a) (vedapy.observables.fourier_amplitude_phase; 90 deg at free
resonance).

Tolerances: DOP853, rtol 1e-9, atol 1e-12 on q and q' (nondimensional), vedapy's
defaults.

Usage::

    python benchmarks/scipy_reference.py --z 20 --cycles 20
"""
from __future__ import annotations

import argparse
import math
import time
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

import vedapy
from vedapy.api import parse
from vedapy.cantilever import modal_forcing, modal_properties, steady_state_initial_conditions

__all__ = ["Problem", "problem_from_example", "run_scipy_slice"]

EXAMPLE = "am-approach-basic/1"


@dataclass(frozen=True)
class Problem:
    """Nondimensional parameters of the one-mode acoustic-drive DMT problem."""

    lam: float          # length scale Lambda = A0 [m]
    omega: float        # time scale Omega = 2 pi f_d [rad/s]
    om1: float          # Omega_1 = omega_1 / Omega
    damp: float         # Omega_1 / Q
    gain: float         # Omega_1^2 / (k Lambda) [1/N]
    chi: float          # photodiode weight of mode 1
    f_drive: float      # modal drive force amplitude F [N]
    phi_drive: float    # modal drive force phase phi [rad]
    y_base: float       # base amplitude y_b / Lambda
    drag: float         # gain * beta * gamma_d * Lambda * Omega (Z drag, per unit dZ/dtau)
    vz: float           # dZ/dtau (nondimensional; negative approaches)
    a0: float           # intermolecular distance [m]
    hr6: float          # H R / 6 [N m]
    k_hertz: float      # 4/3 E* sqrt(R) [N/m^1.5]
    forcing: object     # the vedapy ModalForcing (for the linear steady state)


def problem_from_example(name: str = EXAMPLE, overrides=()) -> Problem:
    """Build the Problem from a vedapy example config (only its physical inputs)."""
    cfg = parse(vedapy.examples.load(name), overrides)
    cant, exc, smp = cfg.cantilever, cfg.excitation, cfg.sample
    if cant.modes != 1 or len(exc.frequency) != 1 or exc.source != "acoustic":
        raise ValueError("the scipy reference handles one mode with one acoustic drive only")
    if smp.model != "dmt" or smp.additive:
        raise ValueError(f"the scipy reference handles the plain DMT model only, got {smp.model!r}")
    modes = modal_properties(cant.modes, list(cant.k), list(cant.f), list(cant.Q),
                             cant.tip_mass_ratio, None if cant.chi is None else list(cant.chi))
    forcing = modal_forcing(exc.source, modes, list(exc.frequency), list(exc.free_amplitude),
                            cant.observed)
    fd = float(exc.frequency[0])
    lam = float(exc.free_amplitude[0])
    omega = 2.0 * math.pi * fd
    om1 = float(modes.angular_frequency[0]) / omega
    k = float(modes.stiffness[0])
    gain = om1**2 / (k * lam)
    chi = float(modes.chi[0]) if cant.observed == "photodiode" else 1.0

    # DMT constants from the sample's inputs (manual eq. 5 and 8), computed here
    p = _dmt_inputs(smp)
    e_star = 1.0 / ((1 - p["poisson"]**2) / p["youngs_modulus"]
                    + (1 - p["tip_poisson"]**2) / p["tip_youngs_modulus"])
    radius = p["tip_radius"]
    hr6 = p["hamaker"] * radius / 6.0
    a0 = p["a0"]
    k_hertz = 4.0 / 3.0 * e_star * math.sqrt(radius)
    _check_against_vedapy(smp, a0, hr6, k_hertz)
    return Problem(
        lam=lam, omega=omega, om1=om1, damp=om1 / float(modes.quality_factor[0]), gain=gain,
        chi=chi, f_drive=float(forcing.amplitude[0, 0]), phi_drive=float(forcing.phase[0, 0]),
        y_base=float(forcing.drive_amplitude[0]) / lam,
        drag=gain * float(modes.beta[0]) * float(cant.z_drag) * lam * omega,
        vz=-float(cfg.approach.velocity) / (lam * omega),
        a0=a0, hr6=hr6, k_hertz=k_hertz, forcing=forcing)


def _check_against_vedapy(sample, a0, hr6, k_hertz) -> None:
    """Warn if vedapy's packed DMT parameters (a0, H R/6, K) differ from ours."""
    try:
        packed = np.asarray(sample.params.pack(), dtype=float)[:3]
    except Exception:           # layout changed: nothing to compare
        return
    ours = np.array([a0, hr6, k_hertz])
    if packed.shape == ours.shape and not np.allclose(packed, ours, rtol=1e-12, atol=0):
        warnings.warn(f"DMT constants differ from vedapy's packed ones: ours {ours}, "
                      f"vedapy {packed}", stacklevel=3)


def _dmt_inputs(sample) -> dict:
    """The DMT model's validated inputs (SI) from vedapy's SampleSpec."""
    params = sample.params
    if getattr(params, "viscoelastic", None) is not None:
        raise ValueError("the scipy reference handles the elastic DMT model only")
    return {"tip_radius": float(params.tip_radius), "hamaker": float(params.hamaker),
            "a0": float(params.a0()), "youngs_modulus": float(params.youngs_modulus),
            "poisson": float(params.poisson), "tip_youngs_modulus": float(params.tip_youngs_modulus),
            "tip_poisson": float(params.tip_poisson)}


def _make_rhs(pb: Problem, z_start: float, tau_start: float):
    """RHS and event functions of the problem (state: q, q', int u cos, int u sin)."""
    lam, om1sq, damp, gain, chi = pb.lam, pb.om1**2, pb.damp, pb.gain, pb.chi
    fdr, phi, yb, drag, vz = pb.f_drive, pb.phi_drive, pb.y_base, pb.drag, pb.vz
    a0, hr6, kh = pb.a0, pb.hr6, pb.k_hertz
    a0_half = 0.5 * a0
    vdw_contact = -hr6 / (a0 * a0)
    cos, sin, sqrt = math.cos, math.sin, math.sqrt
    cos_phi, sin_phi = math.cos(phi), math.sin(phi)

    def rhs(t, y, branch):
        q = y[0]
        v = y[1]
        c = cos(t)
        s = sin(t)
        d = lam * (z_start + vz * (t - tau_start) + q + yb * c)
        if branch == 0:
            dd = d if d > a0_half else a0_half
            f_ts = -hr6 / (dd * dd)
        else:
            delta = a0 - d
            f_ts = vdw_contact + (kh * delta * sqrt(delta) if delta > 0.0 else 0.0)
        f_drive = fdr * (c * cos_phi - s * sin_phi)        # F cos(tau + phi)
        u = chi * q
        return np.array([v, -damp * v - om1sq * q + gain * (f_ts + f_drive) + drag * vz,
                         u * c, u * s])

    def gap_minus_a0(t, y, branch):
        return lam * (z_start + vz * (t - tau_start) + y[0] + yb * cos(t)) - a0

    def enter(t, y, branch):
        return gap_minus_a0(t, y, branch)

    def leave(t, y, branch):
        return gap_minus_a0(t, y, branch)

    enter.terminal, enter.direction = True, -1.0
    leave.terminal, leave.direction = True, 1.0
    return rhs, gap_minus_a0, enter, leave


def run_scipy_slice(z_start_nm: float, n_cycles: int, state=None, tau_start: float = 0.0, *,
                    problem: Problem | None = None, rtol: float = 1e-9, atol: float = 1e-12,
                    method: str = "DOP853") -> dict:
    """Integrate `n_cycles` drive cycles of am-approach-basic/1 with solve_ivp.

    Parameters
    ----------
    z_start_nm : float
        Z [nm] at the start of the slice; Z then moves at the example's approach
        velocity (200 nm/s towards the sample) from the first instant.
    n_cycles : int
        Number of drive cycles to integrate.
    state : (q, q') or None
        Initial modal displacement and velocity, nondimensional (q / Lambda and
        dq/dtau, vedapy's state y[0], y[1]). Default: the linear (free) steady state
        at `tau_start`.
    tau_start : float
        Nondimensional start time; the drive is cos(tau), so a whole number of
        periods (2 pi k) keeps the phase reference of vedapy's run.
    problem : Problem, optional
        Default: problem_from_example("am-approach-basic/1").
    rtol, atol, method
        solve_ivp settings (atol applies to q and q'; the two quadrature states are
        excluded from error control).

    Returns
    -------
    dict
        ``amplitude_nm``, ``phase_deg`` (arrays, one value per cycle), ``wall_s``,
        ``rhs_evaluations`` (solve_ivp's nfev summed over all calls), ``events``,
        ``solve_ivp_calls``, ``final_state`` ((q, q') nondimensional), ``tau_end``.
    """
    pb = problem or problem_from_example()
    n_cycles = int(n_cycles)
    z0 = z_start_nm * 1e-9 / pb.lam
    if state is None:
        q0, v0 = steady_state_initial_conditions(pb.forcing, tau_start / pb.omega)
        state = (float(q0[0]) / pb.lam, float(v0[0]) / (pb.lam * pb.omega))
    rhs, gap, enter, leave = _make_rhs(pb, z0, tau_start)
    atol_v = np.array([atol, atol, 1e30, 1e30])

    amp = np.empty(n_cycles)
    ph = np.empty(n_cycles)
    nfev = 0
    n_events = 0
    calls = 0
    y = np.array([state[0], state[1], 0.0, 0.0])
    tau = float(tau_start)
    branch = 0 if gap(tau, y, 0) > 0.0 else 1
    period = 2.0 * math.pi
    wall0 = time.perf_counter()
    for k in range(n_cycles):
        t_end = tau_start + (k + 1) * period
        y[2] = y[3] = 0.0
        zero_length = 0
        while True:
            ev = enter if branch == 0 else leave
            sol = solve_ivp(rhs, (tau, t_end), y, method=method, rtol=rtol, atol=atol_v,
                            events=ev, args=(branch,))
            calls += 1
            nfev += sol.nfev
            if sol.status < 0:
                raise RuntimeError(f"solve_ivp failed in cycle {k}: {sol.message}")
            t_new = float(sol.t[-1])
            y = sol.y[:, -1].copy()
            if sol.status == 1:                       # contact event: switch branch, restart
                zero_length = zero_length + 1 if t_new - tau <= 1e-14 * max(1.0, abs(tau)) else 0
                if zero_length > 20:
                    raise RuntimeError(f"repeated zero-length events at tau = {t_new}")
                tau = t_new
                branch = 1 - branch
                n_events += 1
                continue
            tau = t_end
            break
        a, b = y[2], y[3]
        amp[k] = 2.0 * math.hypot(a, b) / period * pb.lam * 1e9
        ph[k] = math.degrees(math.atan2(b, a))
    wall = time.perf_counter() - wall0
    return {"amplitude_nm": amp, "phase_deg": ph, "wall_s": wall, "rhs_evaluations": int(nfev),
            "events": n_events, "solve_ivp_calls": calls,
            "final_state": (float(y[0]), float(y[1])), "tau_end": tau}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--z", type=float, default=20.0, help="Z at the start of the slice [nm]")
    ap.add_argument("--cycles", type=int, default=20, help="drive cycles to integrate")
    args = ap.parse_args(argv)
    pb = problem_from_example()
    r = run_scipy_slice(args.z, args.cycles, problem=pb)
    print(f"scipy solve_ivp (DOP853, rtol 1e-9): {args.cycles} cycles from Z = {args.z} nm "
          f"(linear steady state start)")
    print(f"  wall {r['wall_s']:.3f} s ({r['wall_s'] / args.cycles * 1e3:.2f} ms/cycle), "
          f"{r['rhs_evaluations'] / args.cycles:.0f} RHS evaluations/cycle, "
          f"{r['events']} contact events")
    print("  cycle  amplitude [nm]  phase [deg]")
    for k in range(args.cycles):
        print(f"  {k:5d}  {r['amplitude_nm'][k]:14.6f}  {r['phase_deg'][k]:11.5f}")


if __name__ == "__main__":
    main()
