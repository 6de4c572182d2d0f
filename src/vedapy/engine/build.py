"""Assemble the compiled system's parameter arrays from validated physical inputs."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..cantilever import ModalForcing, ModalProperties, acoustic_load, steady_state_initial_conditions
from ..config.sample import SampleSpec
from ..interactions.kernels import aux_entry_address, entry_address
from . import system as S
from .layout import Layout
from .clock import CK_GAP0, SampleClock, pack_clock
from .drive import pack_drive
from .zstage import ZProgram, pack_program

__all__ = ["ZProgram", "EngineSetup", "build_engine"]


@dataclass
class EngineSetup:
    """Everything the compiled loop needs, plus the scales to read its output."""

    fp: np.ndarray               # engine parameters, then every component's packed parameters
    ip: np.ndarray               # integer parameters, with each component's current branch
    y0: np.ndarray
    length_scale: float          # Lambda [m]
    time_scale: float            # Omega [rad/s]
    n_modes: int
    harmonic_frequencies: np.ndarray   # [Hz] of each Fourier quadrature pair
    component_names: list = field(default_factory=list)
    atol_scale: np.ndarray = None      # per controlled state: 1, or a model state's typical size [SI]
    layout: "Layout" = None            # where each named quantity is (engine.layout)
    has_contact: bool = True           # the contact model has a contact branch (SampleSpec.has_contact)

    @property
    def branches(self) -> np.ndarray:
        """The components' current branches (a view into ip)."""
        return self.ip[S.IP_COMP + S.C_BRANCH::S.COMP_STRIDE]

    @property
    def sys(self) -> tuple:
        """The system tuple the compiled functions take."""
        return (self.fp, self.ip)

    @property
    def quad_start(self) -> int:
        return int(self.ip[S.IP_QS])

    @property
    def n_state(self) -> int:
        return int(self.y0.shape[0])

    @property
    def n_switch_states(self) -> int:
        """Leading states the switching functions read: q, v, the drive phases and the
        models' internal states."""
        return 2 * self.n_modes + 2 * int(self.ip[S.IP_NDRIVES]) + int(self.ip[S.IP_NAUX])

    def lockin(self, y: np.ndarray, noise=()) -> list[tuple[float, float]]:
        """(amplitude [m], phase [deg]) of every lock-in channel for the state y; `noise`:
        per channel, the (X, Y) the measurement noise adds (nondim; instruments.noise_response)."""
        order = int(self.ip[S.IP_LORDER])
        filters = self.layout.get("state", y, "lockin")    # per drive: X's states, Y's states
        xy = np.array([[filters[2 * j * order], filters[(2 * j + 1) * order]]
                       for j in range(int(self.ip[S.IP_NLOCKIN]))]).reshape(-1, 2)
        for j, (dx, dy) in enumerate(noise[:xy.shape[0]]):
            xy[j] += (dx, dy)
        amp, phase = self.lockin_polar(xy)
        return [(float(a), float(p)) for a, p in zip(amp, phase)]

    def lockin_at_period_ends(self, mon: np.ndarray, noise: np.ndarray | None = None):
        """(amplitude [m], phase [deg]) of every lock-in channel at the ends of the periods
        whose monitor rows are `mon` (..., n_monitors): arrays (..., channel). `noise`:
        (..., channel, 2), the X and Y the measurement noise adds (nondim)."""
        xy = self.layout.get("monitor", mon, "lockin_end").reshape(*np.shape(mon)[:-1], -1, 2)
        return self.lockin_polar(xy if noise is None else xy + noise)

    def lockin_polar(self, xy: np.ndarray):
        """(amplitude [m], phase [deg]) of lock-in outputs X, Y (nondim; last axis)."""
        return (np.hypot(xy[..., 0], xy[..., 1]) * self.length_scale,
                np.degrees(np.arctan2(xy[..., 1], xy[..., 0])))

    @property
    def n_components(self) -> int:
        return int(self.ip[S.IP_NCOMP])

    @property
    def lockin_rc(self) -> float:
        """The lock-in low-pass's RC constant (nondim; VEDA's TC / 2 pi)."""
        return float(self.fp[S.FP_LTAU])

    @property
    def clock_table(self) -> np.ndarray:
        """The sample clock's table in fp (a view, nondim: rows of engine.clock.TABLE_WIDTH)."""
        a = int(self.ip[S.IP_HTAB])
        return self.fp[a:a + int(self.ip[S.IP_HTAB_N])]

    @property
    def n_switches(self) -> int:
        """Switching functions: the components', the Z stage's, the sample clock's and the
        drives'."""
        return self.n_components + 3

    def period(self, drive_frequency: float) -> float:
        """A drive period in nondimensional time."""
        return 2.0 * math.pi * self.time_scale / (2.0 * math.pi * drive_frequency)


def build_engine(modes: ModalProperties, forcing: ModalForcing, sample: SampleSpec | None,
                 z: ZProgram, *, time_scale: float, length_scale: float,
                 harmonic_frequencies=(), z_drag: float = 0.0,
                 max_indentation: float | None = None,
                 lockin_time_constant: float | None = None, lockin_order: int = 2,
                 clock: SampleClock | None = None, feature: SampleSpec | None = None,
                 drive_quadratures: bool = False, drive_law: bool = False) -> EngineSetup:
    """Pack modal, drive, Z-program and sample data into fp/ip/pp arrays.

    Parameters
    ----------
    modes, forcing
        From :mod:`vedapy.cantilever` (SI).
    sample
        Validated sample, or None for no tip-sample force.
    z
        The Z program (SI).
    time_scale, length_scale
        Omega [rad/s] and Lambda [m] of the nondimensionalisation (eq. 101).
    harmonic_frequencies
        Frequencies [Hz] at which Fourier integrals of the observed signal are kept.
    z_drag
        Hydrodynamic drag coefficient gamma_d [N s/m] of the Z motion (eq. 113-114).
    max_indentation
        Indentation [m] beyond which the run stops (tip through the sample).
    lockin_time_constant, lockin_order
        Lock-in amplifier (manual IV D) on every drive frequency: VEDA's time constant
        TC [s] (about 1/cutoff: the RC constant is TC / 2 pi) and the Butterworth order
        1, 2 or 4; None for no lock-in.
    clock
        The sample clock (engine.clock: noise, sample height, PI controller), or None.
    feature
        A second material (a scan's feature): its components form group 1, active where
        the clock's table says the tip is on the feature; None for one material.
    drive_quadratures
        Keep per period the quadratures ``duration`` and ``drive_phase`` (per drive), for
        a drive whose frequency changes (engine.drive): each period's length and mean
        frequency. Off, the state has no such components (they cost every step).
    drive_law
        The drive forces follow the drives' frequencies (engine.system.drive_law_force): an
        acoustic drive's modal forces are written through its base motion, so that they
        are right at every frequency a program or a controller sets (eqs. 109-111); off,
        they are the forces at the built frequency (a drive whose frequency never
        changes: the existing tools, bit for bit).
    """
    n = modes.n_modes
    om, lam = float(time_scale), float(length_scale)
    comps = sample.components() if sample is not None else []
    n_substrate = len(comps)
    if feature is not None:
        comps = comps + feature.components()
    n_drives = forcing.n_drives
    harm = np.asarray(harmonic_frequencies, dtype=float)
    fp = np.zeros(S.harmonic_offset(n, n_drives) + harm.size)
    fp[S.FP_LAMBDA] = lam
    fp[S.FP_OMEGA] = om
    pack_program(fp, z.segments(lam, om), None if z.trigger is None else z.trigger / lam)
    contact_gap = sample.contact_gap() if sample is not None else 0.0
    fp[S.FP_CONTACT_GAP] = contact_gap
    if max_indentation is None:
        # "through the sample": far deeper than any oscillation could push a tip that the
        # sample still holds (a start far inside the free amplitude may indent by ~A0)
        r = (sample.tip_radius() if sample is not None else None) or 0.0
        max_indentation = 10.0 * max(r, lam)
        for material in (sample, feature):
            model_limit = material.max_indentation() if material is not None else None
            if model_limit is not None:
                max_indentation = min(max_indentation, model_limit)
    fp[S.FP_MAX_INDENT] = max_indentation
    w = modes.angular_frequency
    k = modes.stiffness
    Q = modes.quality_factor
    weights = modes.chi if forcing.observed == "photodiode" else np.ones(n)
    for i in range(n):
        m = S.FP_MODES + i * S.MODE_STRIDE
        Om = w[i] / om
        fp[m + S.M_OMEGA] = Om
        fp[m + S.M_DAMP] = Om / Q[i]
        fp[m + S.M_GAIN] = Om**2 / (k[i] * lam)
        fp[m + S.M_WEIGHT] = weights[i]
        # Z drag: modal force beta_i gamma_d v_Z (eq. 113) with v_Z = (lam om) dZ/dtau
        fp[m + S.M_DRAG] = fp[m + S.M_GAIN] * modes.beta[i] * z_drag * lam * om
        fp[m + S.M_MEDIUM] = k[i] / (w[i] * Q[i])
    d0 = S.drive_offset(n)
    ds = S.drive_stride(n)
    acoustic_law = drive_law and forcing.source == "acoustic"
    inertia, drag = acoustic_load(modes)
    for j in range(n_drives):
        pack_drive(fp, j, 2.0 * math.pi * forcing.drive_frequency[j] / om)
        b = d0 + j * ds
        if forcing.source == "acoustic":
            fp[b] = forcing.drive_amplitude[j] / lam
        for i in range(n):
            if acoustic_law:      # F = R w^2 cos phi - (T w - R w') sin phi (system.drive_law_force)
                om_i = w[i] / om
                load = k[i] * forcing.drive_amplitude[j]
                fp[b + 1 + 2 * n + 2 * i] = load * inertia[i] / om_i**2
                fp[b + 2 + 2 * n + 2 * i] = -load * drag[i] / om_i
                continue
            a = forcing.amplitude[i, j]
            ph = forcing.phase[i, j]
            fp[b + 1 + 2 * i] = a * math.cos(ph)
            fp[b + 2 + 2 * i] = a * math.sin(ph)
        size = S.drive_block(n)          # the built values, which a drive factor scales
        fp[b + size:b + 2 * size] = fp[b:b + size]
    h0 = S.harmonic_offset(n, n_drives)
    fp[h0:h0 + harm.size] = 2.0 * math.pi * harm / om

    nq = S.n_quadratures(n, harm.size, n_drives if drive_quadratures else 0)
    n_lockin = n_drives if lockin_time_constant is not None else 0
    if lockin_order not in (1, 2, 4):
        raise ValueError(f"lockin_order = {lockin_order}: allowed 1, 2 or 4")
    aoff = 2 * n + 2 * n_drives        # q, v, cos/sin of each drive phase, models' states,
    n_aux = sum(len(c.aux_initial) for c in comps)
    loff = aoff + n_aux                # then lock-in states
    qs = loff + 2 * lockin_order * n_lockin
    ip = np.zeros(S.IP_COMP + S.COMP_STRIDE * len(comps), dtype=np.int64)
    ip[S.IP_NMODES] = n
    ip[S.IP_NDRIVES] = n_drives
    ip[S.IP_NCOMP] = len(comps)
    ip[S.IP_NHARM] = harm.size
    ip[S.IP_QS] = qs
    ip[S.IP_NLOCKIN] = n_lockin
    ip[S.IP_LORDER] = lockin_order
    ip[S.IP_LOFF] = loff
    ip[S.IP_NAUX] = n_aux
    ip[S.IP_DRIVE_Q] = 1 if drive_quadratures else 0
    ip[S.IP_DRIVE_LAW] = 1 if drive_law else 0
    if n_lockin:
        fp[S.FP_LTAU] = lockin_time_constant / (2.0 * math.pi) * om
    if harm.size > S.IP_MAX_HARM:
        raise ValueError(f"at most {S.IP_MAX_HARM} Fourier frequencies, got {harm.size}")
    fd1 = forcing.drive_frequency[0]
    for h, fh in enumerate(harm):
        mult = fh / fd1
        ip[S.IP_HARM + h] = int(round(mult)) if abs(mult - round(mult)) < 1e-12 and mult >= 1 else 0
    offset = fp.size                    # components' parameters follow the engine's in fp
    a = aoff
    for c, comp in enumerate(comps):
        b = S.IP_COMP + c * S.COMP_STRIDE
        ip[b + S.C_ENTRY] = entry_address(comp.kernel_id)
        ip[b + S.C_AUXENTRY] = aux_entry_address(comp.kernel_id) if comp.aux_initial else 0
        ip[b + S.C_POFF] = offset
        ip[b + S.C_AOFF] = a
        ip[b + S.C_NAUX] = len(comp.aux_initial)
        ip[b + S.C_GROUP] = 0 if c < n_substrate else 1
        offset += comp.params.size
        a += len(comp.aux_initial)
    ip[S.IP_GROUP1] = n_substrate
    table = pack_clock(fp, clock, lam, om) if clock is not None else np.zeros(0)
    fp[CK_GAP0] = contact_gap
    fp[CK_GAP0 + 1] = feature.contact_gap() if feature is not None else contact_gap
    ip[S.IP_HTAB] = offset
    ip[S.IP_HTAB_N] = table.size
    fp = np.ascontiguousarray(np.concatenate([fp] + [c.params for c in comps] + [table]),
                              dtype=np.float64)

    q0, v0 = steady_state_initial_conditions(forcing, 0.0)
    y0 = np.zeros(qs + nq)
    y0[:n] = np.asarray(q0) / lam
    y0[n:2 * n] = np.asarray(v0) / (lam * om)
    y0[2 * n:aoff:2] = 1.0              # cos(0), sin(0) of each drive phase
    atol_scale = np.ones(qs)
    for c, comp in enumerate(comps):
        b = S.IP_COMP + c * S.COMP_STRIDE
        k = int(ip[b + S.C_AOFF])
        y0[k:k + len(comp.aux_initial)] = comp.aux_initial
        atol_scale[k:k + len(comp.aux_scales)] = comp.aux_scales
    if n_lockin:
        # filters start at the lock-in outputs of the linear steady state (X = Re, Y = Im
        # of the observed complex amplitude; derivatives zero)
        from ..cantilever import linear_response
        resp = np.atleast_1d(linear_response(forcing))
        for j in range(n_lockin):
            y0[loff + 2 * j * lockin_order] = resp[j].real / lam
            y0[loff + (2 * j + 1) * lockin_order] = -resp[j].imag / lam
            if lockin_order == 4:
                y0[loff + 2 * j * lockin_order + 2] = resp[j].real / lam
                y0[loff + (2 * j + 1) * lockin_order + 2] = -resp[j].imag / lam
    layout = S.system_layout(n, n_drives, [len(c.aux_initial) for c in comps], n_lockin, lockin_order,
                             harm.size, drive_quadratures)
    setup = EngineSetup(fp, ip, y0, lam, om, n, harm, [c.name for c in comps], atol_scale,
                        layout=layout,
                        has_contact=sample.has_contact() if sample is not None else True)
    setup.branches[:] = initial_branches(setup, 0.0, y0)
    return setup


def initial_branches(setup: EngineSetup, t: float, y: np.ndarray) -> np.ndarray:
    """Branch of every component for the state (t, y)."""
    from ..interactions.kernels import model_initial_branch
    gap, rate, _ = S.gap_and_rate(t, y, setup.fp, setup.ip)
    out = np.zeros_like(setup.branches)
    for c in range(setup.n_components):
        b = S.IP_COMP + c * S.COMP_STRIDE
        ao, na = int(setup.ip[b + S.C_AOFF]), int(setup.ip[b + S.C_NAUX])
        out[c] = model_initial_branch(int(setup.ip[b + S.C_ENTRY]), gap, rate,
                                      np.ascontiguousarray(y[ao:ao + na]),
                                       setup.fp[int(setup.ip[b + S.C_POFF]):])
    return out
