"""The cantilever-sample system integrated by the engine (compiled once).

State (nondimensional, tau = Omega t, lengths / Lambda; manual eq. 101):
    y[0:N]        modal coordinates q_i (tip-normalised, q > 0 away from the sample)
    y[N:2N]       modal velocities q_i' = dq_i/dtau
    y[2N:2N+2D]   cos, sin of each drive's phase phi_j (engine.drive; see drive_trig)
    y[AOFF:LOFF]  internal states of the force models (SI; e.g. a viscoelastic sample's
                  creep), their derivatives per second from the models' derivative entries
    y[LOFF:QS]    lock-in low-pass filter states (see lockin_rhs), if a lock-in is used
    y[QS:]        quadratures (see Q_* below), integrated exactly and reset per period

Equations of motion (manual eq. 101, drive eq. 103-111, Z drag eq. 113-114):
    q_i'' + (Omega_i/Q_i) q_i' + Omega_i^2 q_i
        = g_i [F_ts(d, d_dot) + sum_j F_ij cos(phi_j + phi_ij) + beta_i gamma_d Z_dot]
with g_i = Omega_i^2 / (k_i Lambda) [1/N] and phi_j' = Omega_dj(tau), the drive's
frequency (a constant, a program or a controller's: engine.drive). The gap, in metres, is
    d = Lambda (Z(tau) + sum_i q_i + sum_j y_j cos(phi_j))
where y_j is the base amplitude of an acoustic drive (base motion moves the tip;
zero for magnetic drives) and Z(tau) the Z stage's program (engine.zstage). The observed
signal is u = sum_i w_i q_i (w = chi for the photodiode, eq. 102, or 1 for the true
deflection).

Tip-sample force: the sum over components c of model_force(entry_c, branch_c, d, d_dot,
aux, p_c) (interactions.kernels: a call through the address of the component's compiled
kernel entry), each with its own branch held in ip; its parameters p_c follow the
engine's own in fp.
"""
from __future__ import annotations

import math


import numpy as np

from ..interactions.calls import model_force, model_initial_branch, model_next_branch, model_switch
from ..numerics.fnptr import call_aux_entry
from ..numerics.status import OK, TIP_THROUGH_SAMPLE
from ..numerics.integrate import ACT_CONTINUE, ACT_END_PERIOD, ACT_STOP
from ..numerics.jit import kernel
from .layout import Layout
from .clock import (CK_END, CK_HEIGHT, CK_ON, clock_contact_gap, clock_error, clock_material, clock_switch,
                    clock_tick)
from .zstage import Z_END, z_on_event, z_position, z_switch
from .clock import CK_AT_PERIOD_ENDS, CK_DRIVE_AMP, CK_DRIVE_FREQ, CK_NEXT, CK_PEAK
from .drive import DR_END, drive_omega, drive_on_event, drive_rate, drive_switch, drive_trig_reset, set_frequency

# ---- float parameters fp ---------------------------------------------------------
FP_LAMBDA = 0      # length scale [m]
FP_OMEGA = 1       # time scale [rad/s]
# fp[Z_FP:Z_END]: the Z stage's program and trigger (engine.zstage)
FP_MAX_INDENT = Z_END      # indentation [m] beyond which the tip counts as through the sample
FP_CONTACT_GAP = Z_END + 1  # gap [m] at which contact begins (contact model)
FP_LTAU = Z_END + 2        # lock-in low-pass RC time constant (nondim)
# fp[CK_FP:CK_END]: the sample clock, noise, height and controller (engine.clock)
# fp[DR_FP:DR_END]: the drives' frequencies, phases and programs (engine.drive)
FP_MODES = DR_END
MODE_STRIDE = 6    # per mode: Omega_i, damping Omega_i/Q_i, g_i, w_i, drag gain, k_i/(omega_i Q_i) [kg/s]
M_OMEGA, M_DAMP, M_GAIN, M_WEIGHT, M_DRAG, M_MEDIUM = 0, 1, 2, 3, 4, 5

# ---- integer parameters ip -------------------------------------------------------
IP_NMODES = 0
IP_NDRIVES = 1
IP_NCOMP = 2
IP_NHARM = 3
IP_QS = 4
IP_NLOCKIN = 5     # lock-in channels (one per drive frequency, 0 = none)
IP_LORDER = 6      # Butterworth order of the lock-in low-pass: 1, 2 or 4
IP_LOFF = 7        # first lock-in filter state
IP_HARM = 8        # per Fourier frequency: integer multiple of the first drive, or 0
IP_MAX_HARM = 24
IP_NAUX = IP_HARM + IP_MAX_HARM   # internal states of all models (after the drive phases)
IP_HTAB = IP_NAUX + 1      # the sample clock's table: its first position in fp (engine.clock)
IP_HTAB_N = IP_NAUX + 2    # its length (0: a flat sample, no noise)
# two materials (a scan's substrate and feature): components of group 0, then of group 1;
# only the active group's act, and each group's first component is its contact model
IP_GROUP = IP_NAUX + 3     # the active group (material)
IP_CONTACT = IP_NAUX + 4   # the active contact model (a component index)
IP_GROUP1 = IP_NAUX + 5    # the first component of group 1 (= the count: no group 1)
IP_DRIVE_Q = IP_NAUX + 6   # 1: the drive's quadratures (duration, drive_phase) are kept
IP_DRIVE_LAW = IP_NAUX + 7  # 1: the drive forces follow the drives' frequencies (drive_law_force)
IP_COMP = IP_NAUX + 8
COMP_STRIDE = 7    # per component: kernel entry address, parameter offset in fp, aux offset,
C_ENTRY, C_POFF, C_AOFF, C_NAUX, C_AUXENTRY, C_BRANCH, C_GROUP = 0, 1, 2, 3, 4, 5, 6
# n aux, derivative entry (0: none), the component's current branch and its group. The system is
# the tuple (fp, ip): two arrays, because numba passes every array argument as a
# 7-word struct on each call (the right-hand side is called 12 times per step).

# ---- quadratures (offsets from QS) -------------------------------------------------
Q_FORCE = 0        # int F dtau                        [N]
Q_ETS = 1          # int F d_dot dtau                  [W]
Q_VIRIAL = 2       # int F (Lambda sum q) dtau          [J]
Q_CONTACT = 3      # int [in contact] dtau
Q_EBS = 4          # int F y_dot dtau (base-sample)    [W]
Q_Z = 5            # int Z dtau (the Z stage, the controller's offset included; nondim)
Q_HEIGHT = 6       # int h dtau (the sample height under the tip; nondim)
Q_MODES = 7        # per mode: E_med, E_drive, E_prop integrands [W]
QM_MED, QM_DRIVE, QM_PROP = 0, 1, 2
# then per harmonic h: int u cos(w_h tau) dtau, int u sin(w_h tau) dtau; then, if asked
# for (IP_DRIVE_Q: a drive whose frequency changes, periods that end at its cycles), the
# drive's: int dtau (the period's length), and per drive int Omega_dj dtau (the phase
# it advanced) [rad]

# ---- per-period monitors mon -----------------------------------------------------
MON_FMAX = 0       # max F_ts [N]
MON_FMIN = 1       # min F_ts [N]
MON_GAPMIN = 2     # min gap [m]
MON_INDENT = 3     # max indentation while in contact [m]
MON_IMPACTS = 4    # entries into contact
MON_GAPMAX = 5     # max gap [m]
# Poincare sections: the stroboscopic one samples the state at the start of each period;
# the impact one records the first entry into contact of each period (NaN if none)
MON_STROBE_GAP = 6     # gap [m] at the period start
MON_STROBE_RATE = 7    # gap rate [m/s] at the period start
MON_IMPACT_T = 8       # tau of the first impact in the period
MON_IMPACT_RATE = 9    # gap rate [m/s] at that impact
MON_CTRL_ERROR = 10    # largest |controller error| (eq. 116) at the period's samples
MON_STROBE_MODES = 11  # then q_i [m], q_i' [m/s] of every mode at the period start, then the
#                        lock-in's X, Y (nondim) of every channel at the period's end
N_MON = MON_STROBE_MODES   # per-mode entries follow; see n_monitors


def n_monitors(n_modes: int, n_lockin: int) -> int:
    """Length of the per-period monitor record."""
    return MON_STROBE_MODES + 2 * n_modes + 2 * n_lockin


def system_layout(n_modes: int, n_drives: int, aux_sizes: list, n_lockin: int, lockin_order: int,
                  n_harmonics: int, drive_quadratures: bool = False) -> Layout:
    """The names of every position this system writes (engine.layout), in the one place
    that also holds the positions the kernels below use. ``aux_sizes``: the number of
    internal states of each force component, the contact model first;
    ``drive_quadratures``: the drive's quadratures are kept (IP_DRIVE_Q)."""
    n = n_modes
    n_aux = sum(aux_sizes)
    lay = Layout()
    st = lay.add
    st("state", "q", n, doc="modal coordinates q_i / Lambda")
    st("state", "v", n, doc="modal velocities dq_i/dtau / Lambda")
    st("state", "drive_trig", 2 * n_drives, doc="cos, sin of each drive phase")
    aoff = 2 * n + 2 * n_drives
    st("state", "aux", n_aux, doc="the force models' internal states (SI)")
    for c, size in enumerate(aux_sizes):
        first = aoff + sum(aux_sizes[:c])
        st("state", "aux.contact" if c == 0 else f"aux.{c}", at=np.arange(first, first + size),
           doc="internal states of the contact model" if c == 0 else f"of force component {c}")
    st("state", "lockin", 2 * lockin_order * n_lockin,
       doc="lock-in filter states: per drive, the X channel's then the Y channel's")
    qs = 2 * n + 2 * n_drives + n_aux + 2 * lockin_order * n_lockin
    nd_q = n_drives if drive_quadratures else 0
    st("state", "quadratures", n_quadratures(n, n_harmonics, nd_q), doc="the quadratures below")
    modes = np.arange(n)
    q = lay.add
    q("quad", "force", at=Q_FORCE, units="N", doc="int F dtau")
    q("quad", "force_rate", at=Q_ETS, units="W", doc="int F d_dot dtau (minus the tip-sample work)")
    q("quad", "force_deflection", at=Q_VIRIAL, units="J", doc="int F Lambda sum q dtau (virial)")
    q("quad", "contact", at=Q_CONTACT, doc="int [in contact] dtau")
    q("quad", "force_base_rate", at=Q_EBS, units="W", doc="int F y_dot dtau (base-sample work)")
    q("quad", "z", at=Q_Z, doc="int Z dtau / Lambda (the controller's offset included)")
    q("quad", "height", at=Q_HEIGHT, doc="int h dtau / Lambda (the sample height under the tip)")
    q("quad", "energy_medium", at=Q_MODES + 3 * modes + QM_MED, units="W",
      doc="per mode, int of the medium's damping power")
    q("quad", "energy_drive", at=Q_MODES + 3 * modes + QM_DRIVE, units="W",
      doc="per mode, int of the drive's power")
    q("quad", "energy_propagated", at=Q_MODES + 3 * modes + QM_PROP, units="W",
      doc="per mode, int of the tip-sample force's power")
    harm = Q_MODES + 3 * n + 2 * np.arange(n_harmonics)
    q("quad", "fourier_cos", at=harm, doc="per Fourier frequency, int u cos(w tau) dtau")
    q("quad", "fourier_sin", at=harm + 1, doc="per Fourier frequency, int u sin(w tau) dtau")
    if drive_quadratures:
        dq = drive_quadrature_offset(n, n_harmonics)
        q("quad", "duration", at=dq, doc="int dtau (the period's length)")
        q("quad", "drive_phase", at=dq + 1 + np.arange(n_drives), doc="per drive, the phase it advanced [rad]")
    m = lay.add
    m("monitor", "force_max", at=MON_FMAX, units="N", doc="largest tip-sample force")
    m("monitor", "force_min", at=MON_FMIN, units="N", doc="smallest tip-sample force")
    m("monitor", "gap_min", at=MON_GAPMIN, units="m", doc="smallest gap")
    m("monitor", "indentation_max", at=MON_INDENT, units="m", doc="largest indentation in contact")
    m("monitor", "impacts", at=MON_IMPACTS, doc="entries into contact")
    m("monitor", "gap_max", at=MON_GAPMAX, units="m", doc="largest gap")
    m("monitor", "strobe_gap", at=MON_STROBE_GAP, units="m", doc="gap at the period start")
    m("monitor", "strobe_gap_rate", at=MON_STROBE_RATE, units="m/s", doc="gap rate at the period start")
    m("monitor", "impact_time", at=MON_IMPACT_T, doc="tau of the period's first impact (NaN: none)")
    m("monitor", "impact_rate", at=MON_IMPACT_RATE, units="m/s", doc="gap rate at that impact")
    m("monitor", "controller_error", at=MON_CTRL_ERROR, doc="largest |e| (eq. 116) at the samples")
    m("monitor", "strobe_q", at=MON_STROBE_MODES + 2 * modes, units="m", doc="q_i at the period start")
    m("monitor", "strobe_v", at=MON_STROBE_MODES + 2 * modes + 1, units="m/s",
      doc="dq_i/dt at the period start")
    m("monitor", "lockin_end", at=MON_STROBE_MODES + 2 * n + np.arange(2 * n_lockin),
      doc="per lock-in channel, X then Y (the filters' outputs, nondim) at the period's end")
    h = lay.add
    h("history", "time", at=H_TIME, doc="tau")
    h("history", "gap", at=H_GAP, units="m")
    h("history", "gap_rate", at=H_RATE, units="m/s")
    h("history", "force", at=H_FORCE, units="N", doc="tip-sample force")
    h("history", "signal", at=H_SIGNAL, units="m", doc="observed deflection (photodiode or true)")
    h("history", "branch", at=H_BRANCH, doc="the contact model's branch")
    h("history", "z", at=H_Z, units="m", doc="Z position")
    h("history", "q", at=H_MODES + modes, units="m", doc="modal coordinates")
    assert lay.index("state", "quadratures")[0] == qs
    return lay


@kernel(inline=True)
def drive_offset(n_modes: int) -> int:
    """Start of the drive forces in fp: per drive y_j, then (F cos phi, F sin phi) per mode,
    then the frequency law's (R, T) per mode (drive_law_force; the drive's frequency and
    phase: engine.drive)."""
    return FP_MODES + MODE_STRIDE * n_modes


@kernel(inline=True)
def drive_block(n_modes: int) -> int:
    """Slots of one drive's forces: y_j, (F cos, F sin) and (R, T) per mode."""
    return 1 + 4 * n_modes


@kernel(inline=True)
def drive_stride(n_modes: int) -> int:
    """One drive's forces, then their built (nominal) values, which a controller's drive
    factor scales (set_drive_amplitude)."""
    return 2 * drive_block(n_modes)


@kernel
def set_drive_amplitude(fp, ip, j, factor):
    """Drive j's amplitude `factor` times the built one from now on: its base amplitude,
    modal forces and frequency-law coefficients (R, T) all scale (an acoustic drive's
    base amplitude, a magnetic drive's force: VEDA's Drive_signal, manual IV F). The
    built values are kept beside them, so any sequence of factors (0 included) is exact."""
    n = ip[IP_NMODES]
    b = drive_offset(n) + j * drive_stride(n)
    size = drive_block(n)
    for k in range(size):
        fp[b + k] = factor * fp[b + size + k]


@kernel(inline=True)
def drive_law_force(fp, b, i, n, w, rate, c, s):
    """The part of drive j's force on mode i [N] (its block at fp[b]) that follows the
    drive's frequency w and rate w' (nondim), with c, s = cos, sin of its phase.

    With the frequency law (IP_DRIVE_LAW 1) the constant slots (F cos phi, F sin phi)
    gain R w^2 and T w - R w' (R, T per mode after the constants): an acoustic drive's
    modal force written through its base motion y = y_j cos phi,
    -k [a y''/Omega_i^2 + b y'/Omega_i] with y'' = -y_j (w^2 cos phi + w' sin phi)
    (cantilever.acoustic_load; eqs. 109-111), R = k y_j a / Omega_i^2, T = -k y_j b / Omega_i,
    exact for any drive program (a sweep's chirp, a stair, a controller's frequency); a
    magnetic drive's force does not depend on the frequency (R = T = 0)."""
    r = fp[b + 1 + 2 * n + 2 * i]
    return r * w * w * c - (fp[b + 2 + 2 * n + 2 * i] * w - r * rate) * s


@kernel(inline=True)
def harmonic_offset(n_modes: int, n_drives: int) -> int:
    """Start of the harmonic frequencies (nondim) in fp."""
    return drive_offset(n_modes) + drive_stride(n_modes) * n_drives


def n_quadratures(n_modes: int, n_harmonics: int, n_drive_quadratures: int = 0) -> int:
    """Quadratures: the fixed ones, per mode, per Fourier frequency, and the drive's
    (`n_drive_quadratures` drives, 0: none)."""
    return drive_quadrature_offset(n_modes, n_harmonics) + (1 + n_drive_quadratures if n_drive_quadratures else 0)


@kernel(inline=True)
def drive_quadrature_offset(n_modes, n_harmonics):
    """Offset (from QS) of the drive's quadratures, after the Fourier pairs."""
    return Q_MODES + 3 * n_modes + 2 * n_harmonics


@kernel(inline=True)
def observed_signal(ys, fp, ip):
    """Observed deflection u = sum w_i q_i (nondim; eq. 102 for the photodiode)."""
    u = 0.0
    for i in range(ip[IP_NMODES]):
        u += fp[FP_MODES + i * MODE_STRIDE + M_WEIGHT] * ys[i]
    return u


@kernel(inline=True)
def drive_trig(t, ys, fp, ip):
    """cos and sin of the (at most two) drive phases phi_j.

    They are carried as ODE states (y[2N:2N+2*n_drives], c' = -Omega_dj s,
    s' = Omega_dj c), reset to the exact values (engine.drive's closed-form phase) at
    every period end: no trig call per evaluation."""
    k = 2 * ip[IP_NMODES]
    c2 = 0.0
    s2 = 0.0
    if ip[IP_NDRIVES] > 1:
        c2 = ys[k + 2]
        s2 = ys[k + 3]
    return ys[k], ys[k + 1], c2, s2


@kernel(inline=True)
def trig_offset(ip):
    """Index of the first drive-phase state."""
    return 2 * ip[IP_NMODES]


@kernel(inline=True)
def drive_frequencies(t, fp, ip):
    """The drives' frequencies now (nondim; 0 for an absent second drive)."""
    w2 = drive_omega(t, fp, 1) if ip[IP_NDRIVES] > 1 else 0.0
    return drive_omega(t, fp, 0), w2


@kernel(inline=True)
def gap_and_rate_trig(t, ys, fp, ip, c1, s1, c2, s2, w1, w2, z, vz):
    """Gap [m], gap rate [m/s] and base displacement rate (nondim), given drive_trig, the
    drives' frequencies and Z, dZ/dtau (z_position)."""
    n = ip[IP_NMODES]
    d = z - fp[CK_HEIGHT]          # (the sample's height under the tip: engine.clock)
    dd = vz
    for i in range(n):
        d += ys[i]
        dd += ys[n + i]
    d0 = drive_offset(n)
    yb = fp[d0]
    d += yb * c1
    yb_rate = -yb * w1 * s1
    if ip[IP_NDRIVES] > 1:
        ds = drive_stride(n)
        yb2 = fp[d0 + ds]
        d += yb2 * c2
        yb_rate -= yb2 * w2 * s2
    dd += yb_rate
    lam = fp[FP_LAMBDA]
    return lam * d, lam * fp[FP_OMEGA] * dd, yb_rate


@kernel(inline=True)
def gap_and_rate(t, ys, fp, ip):
    """Gap [m] and gap rate [m/s], and the base displacement rate (nondim)."""
    c1, s1, c2, s2 = drive_trig(t, ys, fp, ip)
    w1, w2 = drive_frequencies(t, fp, ip)
    z, vz = z_position(t, fp)
    return gap_and_rate_trig(t, ys, fp, ip, c1, s1, c2, s2, w1, w2, z, vz)


@kernel(inline=True)
def in_contact(ip):
    """Whether the active contact model is in a contact branch (branch >= 1)."""
    return ip[IP_NCOMP] > 0 and ip[IP_COMP + ip[IP_CONTACT] * COMP_STRIDE + C_BRANCH] >= 1


@kernel(inline=True)
def tip_sample_force(gap, rate, y, fp, ip):
    """Sum of the components' forces [N] in their current branches."""
    f = 0.0
    for c in range(ip[IP_NCOMP]):
        b = IP_COMP + c * COMP_STRIDE
        if ip[b + C_GROUP] != ip[IP_GROUP]:
            continue
        po = ip[b + C_POFF]
        ao = ip[b + C_AOFF]
        f += model_force(ip[b + C_ENTRY], ip[b + C_BRANCH], gap, rate, y[ao:ao + ip[b + C_NAUX]], fp[po:])
    return f


@kernel
def gap_rate_called(t, ys, fp, ip):
    """gap_and_rate as a function of its own, for the per-event and per-sample callbacks:
    each caller that inlines the gap (drive, Z program) and the models' force dispatch
    makes numba type and compile all of it again; the right-hand side, called 12 times
    per step, keeps the inlined form."""
    gap, rate, _ = gap_and_rate(t, ys, fp, ip)
    return gap, rate


@kernel
def gap_rate_force_called(t, ys, fp, ip):
    """Gap [m], gap rate [m/s] and tip-sample force [N], compiled once for the callbacks
    (see gap_rate_called)."""
    gap, rate, _ = gap_and_rate(t, ys, fp, ip)
    return gap, rate, tip_sample_force(gap, rate, ys, fp, ip)


@kernel
def models_aux_rhs(gap, rate, y, dydt, fp, ip):
    """Derivatives of the models' internal states (their entries give them per second;
    tau = Omega t)."""
    per_tau = 1.0 / fp[FP_OMEGA]
    for c in range(ip[IP_NCOMP]):
        b = IP_COMP + c * COMP_STRIDE
        na = ip[b + C_NAUX]
        if na == 0:
            continue
        ao = ip[b + C_AOFF]
        if ip[b + C_GROUP] != ip[IP_GROUP]:     # (another material's states rest)
            for i in range(ao, ao + na):
                dydt[i] = 0.0
            continue
        call_aux_entry(ip[b + C_AUXENTRY], ip[b + C_BRANCH], gap, rate, y[ao:ao + na], fp[ip[b + C_POFF]:],
                       dydt[ao:ao + na])
        for i in range(ao, ao + na):
            dydt[i] *= per_tau


@kernel(inline=True)
def harmonic_trig(h, t, fp, ip, c1, s1):
    """cos, sin of the h-th Fourier frequency: integer multiples of the first drive by
    the Chebyshev recurrence (no trig call), anything else directly."""
    n = ip[IP_HARM + h]
    if n >= 1:
        c, s = c1, s1
        for _ in range(n - 1):
            c, s = c * c1 - s * s1, s * c1 + c * s1
        return c, s
    w = fp[harmonic_offset(ip[IP_NMODES], ip[IP_NDRIVES]) + h]
    return math.cos(w * t), math.sin(w * t)


# 4th-order Butterworth as two 2nd-order sections s^2 + b s + 1 (input section first)
BUTTER4_IN = 1.8477590650225735
BUTTER4_OUT = 0.7653668647301796
SQRT2 = 1.4142135623730951


@kernel(inline=True)
def lowpass_rhs(y, dydt, k, x, order, tau):
    """Butterworth low-pass of the input x with RC constant tau, states y[k:k+order]
    (order 1: X' = (x - X)/tau; order 2: X'' + sqrt2 X'/tau + X/tau^2 = x/tau^2; order 4:
    two such sections with damping 1.8478 then 0.7654). The output is y[k]."""
    if order == 1:
        dydt[k] = (x - y[k]) / tau
    elif order == 2:
        dydt[k] = y[k + 1]
        dydt[k + 1] = (x - y[k] - SQRT2 * tau * y[k + 1]) / (tau * tau)
    else:
        # y[k], y[k+1]: output section; y[k+2], y[k+3]: input section
        dydt[k + 2] = y[k + 3]
        dydt[k + 3] = (x - y[k + 2] - BUTTER4_IN * tau * y[k + 3]) / (tau * tau)
        dydt[k] = y[k + 1]
        dydt[k + 1] = (y[k + 2] - y[k] - BUTTER4_OUT * tau * y[k + 1]) / (tau * tau)


@kernel(inline=True)
def lockin_rhs(y, dydt, u, c1, s1, c2, s2, fp, ip):
    """Lock-in amplifier (manual IV D): the observed signal mixed with 2 cos and 2 sin of
    each drive phase, each low-pass filtered; X, Y of drive j are the outputs of
    channels 2j and 2j + 1."""
    order = ip[IP_LORDER]
    tau = fp[FP_LTAU]
    k = ip[IP_LOFF]
    lowpass_rhs(y, dydt, k, 2.0 * u * c1, order, tau)
    lowpass_rhs(y, dydt, k + order, 2.0 * u * s1, order, tau)
    if ip[IP_NLOCKIN] > 1:
        lowpass_rhs(y, dydt, k + 2 * order, 2.0 * u * c2, order, tau)
        lowpass_rhs(y, dydt, k + 3 * order, 2.0 * u * s2, order, tau)


@kernel
def afm_rhs(t, y, sys, dydt):
    """dy/dtau: the modes (eq. 101), the drive phases, the models' internal states, the
    lock-in filters and, if dydt holds them, the quadratures' integrands."""
    fp, ip = sys
    n = ip[IP_NMODES]
    c1, s1, c2, s2 = drive_trig(t, y, fp, ip)
    w1, w2 = drive_frequencies(t, fp, ip)
    z, vz = z_position(t, fp)          # (once: the stores to dydt below could alias fp)
    gap, rate, yb_rate = gap_and_rate_trig(t, y, fp, ip, c1, s1, c2, s2, w1, w2, z, vz)
    k = trig_offset(ip)
    dydt[k] = -w1 * s1
    dydt[k + 1] = w1 * c1
    if ip[IP_NDRIVES] > 1:
        dydt[k + 2] = -w2 * s2
        dydt[k + 3] = w2 * c2
    fts = tip_sample_force(gap, rate, y, fp, ip)
    if ip[IP_NAUX] > 0:
        models_aux_rhs(gap, rate, y, dydt, fp, ip)
    d0 = drive_offset(n)
    ds = drive_stride(n)
    two = ip[IP_NDRIVES] > 1
    qs = ip[IP_QS]
    quads = dydt.shape[0] > qs     # (a stage no quadrature needs passes the rest only)
    lam = fp[FP_LAMBDA]
    vscale = lam * fp[FP_OMEGA]
    u = 0.0
    sum_q = 0.0
    law = ip[IP_DRIVE_LAW] == 1         # (loop-invariant: the constant drive's path is as before)
    for i in range(n):
        m = FP_MODES + i * MODE_STRIDE
        fdrive = fp[d0 + 1 + 2 * i] * c1 - fp[d0 + 2 + 2 * i] * s1
        if two:
            fdrive += fp[d0 + ds + 1 + 2 * i] * c2 - fp[d0 + ds + 2 + 2 * i] * s2
        if law:
            fdrive += drive_law_force(fp, d0, i, n, w1, drive_rate(fp, 0), c1, s1)
            if two:
                fdrive += drive_law_force(fp, d0 + ds, i, n, w2, drive_rate(fp, 1), c2, s2)
        q = y[i]
        v = y[n + i]
        om_i = fp[m + M_OMEGA]
        dydt[i] = v
        dydt[n + i] = (-fp[m + M_DAMP] * v - om_i * om_i * q
                       + fp[m + M_GAIN] * (fts + fdrive) + fp[m + M_DRAG] * vz)
        u += fp[m + M_WEIGHT] * q
        sum_q += q
        if quads:
            v_si = vscale * v
            qm = qs + Q_MODES + 3 * i
            dydt[qm + QM_MED] = fp[m + M_MEDIUM] * v_si * v_si
            dydt[qm + QM_DRIVE] = fdrive * v_si
            dydt[qm + QM_PROP] = fts * v_si
    if ip[IP_NLOCKIN] > 0:
        lockin_rhs(y, dydt, u, c1, s1, c2, s2, fp, ip)
    if not quads:
        return
    dydt[qs + Q_FORCE] = fts
    dydt[qs + Q_ETS] = fts * rate
    dydt[qs + Q_VIRIAL] = fts * lam * sum_q
    dydt[qs + Q_CONTACT] = 1.0 if in_contact(ip) else 0.0
    dydt[qs + Q_EBS] = fts * vscale * yb_rate
    dydt[qs + Q_Z] = z
    dydt[qs + Q_HEIGHT] = fp[CK_HEIGHT]
    hq = qs + Q_MODES + 3 * n
    for h in range(ip[IP_NHARM]):
        c, s = harmonic_trig(h, t, fp, ip, c1, s1)
        dydt[hq + 2 * h] = u * c
        dydt[hq + 2 * h + 1] = u * s
    if ip[IP_DRIVE_Q] == 1:
        dq = qs + drive_quadrature_offset(n, ip[IP_NHARM])
        dydt[dq] = 1.0
        dydt[dq + 1] = w1
        if ip[IP_NDRIVES] > 1:
            dydt[dq + 2] = w2


@kernel
def afm_on_period_end(t, y, sys, mon):
    """Reset the drive-phase states to their exact values (no drift over long runs);
    keep the lock-in's X and Y at the period's end (a scan's windows read them there).
    A clock that samples at period ends (peak force tapping: a period is one Z cycle)
    samples here, its peak-force input the period's largest force (before the loop
    stores the monitors and the next period resets them)."""
    fp, ip = sys
    drive_trig_reset(t, y, trig_offset(ip), fp, ip[IP_NDRIVES])
    if fp[CK_ON] == 1.0 and fp[CK_AT_PERIOD_ENDS] == 1.0:
        fp[CK_PEAK] = mon[MON_FMAX]
        sample_clock(t, y, fp, ip, mon)
    k = ip[IP_LOFF]
    order = ip[IP_LORDER]
    at = MON_STROBE_MODES + 2 * ip[IP_NMODES]
    for j in range(ip[IP_NLOCKIN]):
        mon[at + 2 * j] = y[k + 2 * j * order]
        mon[at + 2 * j + 1] = y[k + (2 * j + 1) * order]


@kernel
def afm_switches(t, ys, sys, g):
    """Switching functions of the force components, then of the Z program (g[n_comp]),
    of the sample clock (g[n_comp + 1]) and of the drives (g[n_comp + 2]: programs'
    knots, windows at cycles), and the gap rate as the watch (g[n_comp + 3]): its zeros
    are the turning points (minimum gap, peak force)."""
    fp, ip = sys
    gap, rate = gap_rate_called(t, ys, fp, ip)
    nc = ip[IP_NCOMP]
    for c in range(nc):
        b = IP_COMP + c * COMP_STRIDE
        if ip[b + C_GROUP] != ip[IP_GROUP]:
            g[c] = 1.0
            continue
        ao = ip[b + C_AOFF]
        g[c] = model_switch(ip[b + C_ENTRY], ip[b + C_BRANCH], gap, rate, ys[ao:ao + ip[b + C_NAUX]],
                            fp[ip[b + C_POFF]:])
    g[nc] = z_switch(t, observed_signal(ys, fp, ip), fp)
    g[nc + 1] = clock_switch(t, fp)
    g[nc + 2] = drive_switch(t, fp)
    g[nc + 3] = rate


def time_switches(fp, ip) -> list:
    """The switching functions of afm_switches that are functions of time alone
    (g = T - t): the running sample clock's. The loop lands steps on them
    (numerics.integrate's time events) instead of locating them."""
    return [int(ip[IP_NCOMP]) + 1] if fp[CK_ON] == 1.0 else []


@kernel
def afm_on_event(t, y, sys, c, mon):
    fp, ip = sys
    if c == ip[IP_NCOMP]:
        # the Z program's next knot, or its trigger (the tool acts on it: ACT_STOP)
        return ACT_STOP if z_on_event(t, observed_signal(y, fp, ip), fp) else ACT_CONTINUE
    if c == ip[IP_NCOMP] + 1:
        sample_clock(t, y, fp, ip, mon)
        return ACT_CONTINUE
    if c == ip[IP_NCOMP] + 2:
        # a drive program's knot, or the end of a window at a cycle (the period ends)
        return ACT_END_PERIOD if drive_on_event(t, fp) else ACT_CONTINUE
    gap, rate = gap_rate_called(t, y, fp, ip)
    b = IP_COMP + c * COMP_STRIDE
    ao = ip[b + C_AOFF]
    old = ip[b + C_BRANCH]
    new = model_next_branch(ip[b + C_ENTRY], old, gap, rate, y[ao:ao + ip[b + C_NAUX]], fp[ip[b + C_POFF]:])
    ip[b + C_BRANCH] = new
    if c == ip[IP_CONTACT] and old < 1 and new >= 1:
        mon[MON_IMPACTS] += 1.0
        if mon[MON_IMPACT_T] != mon[MON_IMPACT_T]:   # NaN: first impact of this period
            mon[MON_IMPACT_T] = t
            mon[MON_IMPACT_RATE] = rate
    return ACT_CONTINUE


@kernel
def sample_clock(t, y, fp, ip, mon):
    """A sample of the clock (engine.clock): noise, height, controller (reading the lock-in
    or the observed deflection, as the tool chose); then the force
    components' branches for the gap the new height and Z make (it jumps at a sample)."""
    k = ip[IP_LOFF]
    order = ip[IP_LORDER]
    x, yq = (y[k], y[k + order]) if ip[IP_NLOCKIN] > 0 else (0.0, 0.0)
    h0 = ip[IP_HTAB]
    t_sample = fp[CK_NEXT]         # (the sample's time on the clock's exact grid)
    clock_tick(t, x, yq, observed_signal(y, fp, ip), fp[h0:h0 + ip[IP_HTAB_N]], fp)
    if fp[CK_DRIVE_FREQ] > 0.0:      # a controller's drive frequency, from this sample on
        set_frequency(fp, 0, t_sample, fp[CK_DRIVE_FREQ])
    if fp[CK_DRIVE_AMP] >= 0.0:      # a controller's drive amplitude (FM), from this sample on
        set_drive_amplitude(fp, ip, 0, fp[CK_DRIVE_AMP])
    err = abs(clock_error(fp))
    if err > mon[MON_CTRL_ERROR]:
        mon[MON_CTRL_ERROR] = err
    gap, rate = gap_rate_called(t, y, fp, ip)
    group = clock_material(fp) if ip[IP_GROUP1] < ip[IP_NCOMP] else 0
    if group != ip[IP_GROUP]:       # the tip moved onto the other material
        ip[IP_GROUP] = group
        ip[IP_CONTACT] = 0 if group == 0 else ip[IP_GROUP1]
        fp[FP_CONTACT_GAP] = clock_contact_gap(fp, group)
        for c in range(ip[IP_NCOMP]):
            b = IP_COMP + c * COMP_STRIDE
            if ip[b + C_GROUP] == group:
                ao = ip[b + C_AOFF]
                ip[b + C_BRANCH] = model_initial_branch(ip[b + C_ENTRY], gap, rate,
                                                        y[ao:ao + ip[b + C_NAUX]], fp[ip[b + C_POFF]:])
    for c in range(ip[IP_NCOMP]):
        b = IP_COMP + c * COMP_STRIDE
        if ip[b + C_GROUP] != ip[IP_GROUP]:
            continue
        ao = ip[b + C_AOFF]
        aux = y[ao:ao + ip[b + C_NAUX]]
        p = fp[ip[b + C_POFF]:]
        for _ in range(4):       # (a jump may cross more than one boundary)
            if model_switch(ip[b + C_ENTRY], ip[b + C_BRANCH], gap, rate, aux, p) >= 0.0:
                break
            ip[b + C_BRANCH] = model_next_branch(ip[b + C_ENTRY], ip[b + C_BRANCH], gap, rate, aux, p)


@kernel
def afm_on_period_start(t, ys, sys, mon):
    """Reset the monitors; record the stroboscopic Poincare section."""
    fp, ip = sys
    mon[MON_CTRL_ERROR] = 0.0
    mon[MON_FMAX] = -1e300
    mon[MON_FMIN] = 1e300
    mon[MON_GAPMIN] = 1e300
    mon[MON_INDENT] = 0.0
    mon[MON_IMPACTS] = 0.0
    mon[MON_GAPMAX] = -1e300
    gap0, rate0 = gap_rate_called(t, ys, fp, ip)
    mon[MON_STROBE_GAP] = gap0
    mon[MON_STROBE_RATE] = rate0
    mon[MON_IMPACT_T] = math.nan
    mon[MON_IMPACT_RATE] = math.nan
    n = ip[IP_NMODES]
    lam = fp[FP_LAMBDA]
    for i in range(n):
        mon[MON_STROBE_MODES + 2 * i] = lam * ys[i]
        mon[MON_STROBE_MODES + 2 * i + 1] = lam * fp[FP_OMEGA] * ys[n + i]


@kernel
def afm_monitor(t, ys, sys, mon):
    fp, ip = sys
    gap, rate, f = gap_rate_force_called(t, ys, fp, ip)
    if f > mon[MON_FMAX]:
        mon[MON_FMAX] = f
    if f < mon[MON_FMIN]:
        mon[MON_FMIN] = f
    if gap < mon[MON_GAPMIN]:
        mon[MON_GAPMIN] = gap
    if gap > mon[MON_GAPMAX]:
        mon[MON_GAPMAX] = gap
    if in_contact(ip):
        ind = fp[FP_CONTACT_GAP] - gap
        if ind > mon[MON_INDENT]:
            mon[MON_INDENT] = ind
    if fp[FP_CONTACT_GAP] - gap > fp[FP_MAX_INDENT]:
        return TIP_THROUGH_SAMPLE
    return OK


# history row layout
H_TIME, H_GAP, H_RATE, H_FORCE, H_SIGNAL, H_BRANCH, H_Z = 0, 1, 2, 3, 4, 5, 6
H_MODES = 7  # then q_i [m] per mode


def history_width(n_modes: int) -> int:
    return H_MODES + n_modes


@kernel
def afm_sample(t, y, sys, row):
    fp, ip = sys
    n = ip[IP_NMODES]
    gap, rate, f = gap_rate_force_called(t, y, fp, ip)
    row[H_TIME] = t
    row[H_GAP] = gap
    row[H_RATE] = rate
    row[H_FORCE] = f
    u = 0.0
    for i in range(n):
        u += fp[FP_MODES + i * MODE_STRIDE + M_WEIGHT] * y[i]
        row[H_MODES + i] = fp[FP_LAMBDA] * y[i]
    row[H_SIGNAL] = fp[FP_LAMBDA] * u
    row[H_BRANCH] = ip[IP_COMP + ip[IP_CONTACT] * COMP_STRIDE + C_BRANCH] if ip[IP_NCOMP] > 0 else 0
    row[H_Z] = fp[FP_LAMBDA] * z_position(t, fp)[0]
