"""The FM-AFM loop's sampled controllers: the phase-locked loop (PLL) and the amplitude
controller (manual IV F, Fig. 92), and their automatic gains.

At each controller sample (f_s) both read the lock-in of the first drive, X = A cos(theta),
Y = A sin(theta) (theta the phase lag of the deflection behind the drive, 90 deg at the
free resonance; engine.system.lockin_rhs) and act (nondimensional time tau = Omega t,
Omega = 2 pi f_d0 the initial drive frequency, so that the free drive is omega = 1):

* the PLL holds the phase at its setpoint theta_0 (the free cantilever's phase at f_d0,
  90 deg for one mode at resonance) by moving the drive frequency (manual IV F: "the PLL
  changes the drive frequency to follow the resonant frequency")::

      e_phi  = theta_0 - theta                  (direct control: amplitude/phase)
             = (A/A0) sin(theta_0 - theta)      (X/Y control: the phase channel, manual IV F)
      S_phi += e_phi T
      omega  = omega_0 + Kp e_phi + Ki S_phi    (nondim; omega_0 = 1)

  A lag above theta_0 means a drive above the resonance (the attractive regime lowers
  it), so the error is negative and the frequency falls: positive gains lock.

* the amplitude controller holds the lock-in amplitude at A0 by scaling the drive (the
  magnetic force, or an acoustic drive's base amplitude; engine.system.set_drive_amplitude)::

      e_A    = 1 - A/A0                         (direct)
             = 1 - (A/A0) cos(theta_0 - theta)  (X/Y control)
      S_A   += (e_A + e_A,prev) / 2 T           (trapezoidal)
      drive  = 1 + Kp e_A + Ki S_A,  clamped at >= 0

  so ``drive`` is the drive amplitude over the one that gives A0 in free air, the "drive
  amplitude" or "apparent dissipation" channel (manual III I 1).

T = Omega / f_s is the sample period in nondimensional time. These are the laws of VEDA's
FreqMod module (its gains are in the same units: the Misc internal values of its FM runs).

Gains (``fm_gains``): the Ziegler-Nichols ultimate-gain rule (Ziegler and Nichols,
Trans. ASME 64, 759 (1942)) applied to the slow-time (envelope) model of the loop of
Kilpatrick et al., Rev. Sci. Instrum. 80, 023701 (2009): the amplitude of a driven
resonance answers a change of the drive by the first-order lag (omega_1/2Q)/(s +
omega_1/2Q), the lock-in's Butterworth filter follows it, and the phase answers a change
of the frequency through the same envelope with the slope d theta / d omega = 2Q/omega_1.
The ultimate gain K_u is 1/|G| where the open loop G turns by -180 deg (at omega_180);
Ziegler-Nichols' PI rule gives Kp = K_u / 2.2, Ki = 1.2 Kp / T_u with T_u = 2 pi /
omega_180; the PLL's K_u is the amplitude loop's divided by 2Q/omega_1. VEDA uses the
same method (its CalculateFMGains); it finds omega_180 by bisection to 1e-3 (nondim), so
its gains differ from these by up to ~0.3% (docs/veda-algorithms.md).

Arrays (float64):
    params [FM_PLL_KP, FM_PLL_KI, FM_AMP_KP, FM_AMP_KI, FM_PERIOD, FM_PHASE_SP,
            FM_OMEGA0, FM_A0, FM_DIRECT, FM_PLL_ON, FM_AMP_ON]
    state  [FM_PHASE_INT, FM_AMP_INT, FM_AMP_PREV, FM_PHASE_ERR, FM_AMP_ERR, FM_OMEGA,
            FM_DRIVE, FM_SAMPLES, FM_SUM_N, FM_SUM_DRIVE, FM_SUM_PHASE, FM_SUM_AMP]

References
----------
Manual IV F (Fig. 92), III I 1; section VIII (Direct Amp/Phase control, PLL and amplitude
gains, Sampling frequency). Kilpatrick, Gannon, Kelly, Martin, Rev. Sci. Instrum. 80,
023701 (2009). Ziegler and Nichols, Trans. ASME 64, 759 (1942).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..numerics.jit import kernel

__all__ = ["fm_window_means", "FM_PARAM_SIZE", "FM_STATE_SIZE", "fm_update", "fm_params", "fm_gains", "FMGains",
           "lockin_transfer", "FM_PHASE_ERR", "FM_AMP_ERR", "FM_OMEGA", "FM_DRIVE", "FM_SAMPLES",
           "FM_PLL_ON", "FM_AMP_ON", "FM_PHASE_SP", "FM_OMEGA0"]

# ---- parameters --------------------------------------------------------------------
FM_PLL_KP = 0      # PLL proportional gain [nondim frequency / rad]
FM_PLL_KI = 1      # PLL integral gain [per nondim time per rad]
FM_AMP_KP = 2      # amplitude proportional gain [1]
FM_AMP_KI = 3      # amplitude integral gain [per nondim time]
FM_PERIOD = 4      # T = Omega / f_s (nondim)
FM_PHASE_SP = 5    # theta_0 [rad], the lag the PLL holds
FM_OMEGA0 = 6      # omega_0 (nondim), the PLL's centre frequency
FM_A0 = 7          # A0 / Lambda
FM_DIRECT = 8      # 1: amplitude/phase errors; 0: X/Y errors
FM_PLL_ON = 9      # 1: the PLL sets the frequency
FM_AMP_ON = 10     # 1: the amplitude controller sets the drive
FM_PARAM_SIZE = 11

# ---- state -------------------------------------------------------------------------
FM_PHASE_INT = 0   # S_phi
FM_AMP_INT = 1     # S_A
FM_AMP_PREV = 2    # e_A at the previous sample
FM_PHASE_ERR = 3   # e_phi at the last sample [rad] (direct) or [1] (X/Y)
FM_AMP_ERR = 4     # e_A at the last sample
FM_OMEGA = 5       # the drive frequency set (nondim)
FM_DRIVE = 6       # the drive factor set
FM_SAMPLES = 7     # samples taken
FM_SUM_N = 8       # samples since the tool last cleared the sums (fm_clear_sums)
FM_SUM_DRIVE = 9   # sum of the drive factor over them
FM_SUM_PHASE = 10  # sum of e_phi
FM_SUM_AMP = 11    # sum of e_A
FM_STATE_SIZE = 12


@kernel(inline=True)
def _wrap(a):
    """a in (-pi, pi]."""
    return a - 2.0 * math.pi * math.floor((a + math.pi) / (2.0 * math.pi))


@kernel
def fm_update(state, x, y, params):
    """One controller sample from the lock-in's X, Y (nondim): updates `state`, returns
    (omega, drive), the drive frequency (nondim) and the drive factor to hold until the
    next sample (see the module docstring)."""
    r = math.hypot(x, y) / params[FM_A0]
    d = _wrap(params[FM_PHASE_SP] - math.atan2(y, x))
    if params[FM_DIRECT] == 1.0:
        e_phi = d
        e_a = 1.0 - r
    else:
        e_phi = r * math.sin(d)
        e_a = 1.0 - r * math.cos(d)
    T = params[FM_PERIOD]
    if state[FM_SAMPLES] == 0.0:
        state[FM_AMP_PREV] = e_a
    if params[FM_PLL_ON] == 1.0:
        state[FM_PHASE_INT] += e_phi * T
        state[FM_OMEGA] = params[FM_OMEGA0] + params[FM_PLL_KP] * e_phi + params[FM_PLL_KI] * state[FM_PHASE_INT]
    if params[FM_AMP_ON] == 1.0:
        state[FM_AMP_INT] += 0.5 * (e_a + state[FM_AMP_PREV]) * T
        state[FM_DRIVE] = max(0.0, 1.0 + params[FM_AMP_KP] * e_a + params[FM_AMP_KI] * state[FM_AMP_INT])
    state[FM_AMP_PREV] = e_a
    state[FM_PHASE_ERR] = e_phi
    state[FM_AMP_ERR] = e_a
    state[FM_SAMPLES] += 1.0
    # sums for the means over a tool's output window: the sampled errors and drive carry
    # the lock-in's 2 f_d ripple, so one sample is not the window's value
    state[FM_SUM_N] += 1.0
    state[FM_SUM_DRIVE] += state[FM_DRIVE]
    state[FM_SUM_PHASE] += e_phi
    state[FM_SUM_AMP] += e_a
    return state[FM_OMEGA], state[FM_DRIVE]


def fm_window_means(state) -> tuple[float, float, float]:
    """(drive factor, e_phi, e_A): means over the samples since the last call, which
    clears the sums (NaN if no sample)."""
    n = float(state[FM_SUM_N])
    out = tuple(float(state[k]) / n if n else math.nan for k in (FM_SUM_DRIVE, FM_SUM_PHASE, FM_SUM_AMP))
    state[FM_SUM_N:FM_SUM_AMP + 1] = 0.0
    return out


# ---- gains (Python) -----------------------------------------------------------------

BUTTER4 = (1.8477590650225735, 0.7653668647301796)


def lockin_transfer(w, order: int, rc: float):
    """The lock-in low-pass's transfer function at angular frequency w (nondim) for the RC
    constant rc (nondim): Butterworth of order 1, 2 or 4 (engine.system.lowpass_rhs)."""
    s = 1j * np.asarray(w, dtype=float) * rc
    if order == 1:
        return 1.0 / (s + 1.0)
    if order == 2:
        return 1.0 / (s * s + math.sqrt(2.0) * s + 1.0)
    return 1.0 / ((s * s + BUTTER4[0] * s + 1.0) * (s * s + BUTTER4[1] * s + 1.0))


@dataclass(frozen=True)
class FMGains:
    """The loop's gains (VEDA's units, see the module docstring) and how they were found."""

    pll_proportional: float
    pll_integral: float
    amplitude_proportional: float
    amplitude_integral: float
    ultimate_gain: float = math.nan        # K_u of the amplitude loop
    ultimate_period: float = math.nan      # T_u (nondim)


def fm_gains(quality_factor: float, natural_frequency: float, lockin_order: int, lockin_rc: float) -> FMGains:
    """Ziegler-Nichols PI gains of the PLL and the amplitude controller (module docstring).

    Parameters
    ----------
    quality_factor
        Q of the first eigenmode.
    natural_frequency
        omega_1 / Omega (nondim).
    lockin_order, lockin_rc
        The lock-in's Butterworth order (2 or 4) and RC constant (nondim).

    Raises
    ------
    ValueError
        For a first-order lock-in: its open loop never turns by -180 deg, so the rule
        has no ultimate gain (VEDA refuses it too).
    """
    if lockin_order == 1:
        raise ValueError("fm: the automatic (Ziegler-Nichols) gains need a lock-in whose open loop turns by "
                         "-180 deg; a 1st-order lock-in never does: set lockin.order = 2 or 4, or give all four gains "
                         "(fm.pll_proportional_gain, fm.pll_integral_gain, fm.amplitude_proportional_gain, fm.amplitude_integral_gain)")
    pole = natural_frequency / (2.0 * quality_factor)

    def phase(w):       # the open loop's phase (continuous: envelope lag + filter's)
        lag = math.atan2(w, pole)
        s = 1j * w * lockin_rc
        if lockin_order == 2:
            sections = [s * s + math.sqrt(2.0) * s + 1.0]
        else:
            sections = [s * s + BUTTER4[0] * s + 1.0, s * s + BUTTER4[1] * s + 1.0]
        # each 2nd-order section turns from 0 to -pi continuously: angle in (0, pi)
        return -lag - sum(math.atan2(c.imag, c.real) for c in sections)

    lo, hi = 0.0, 1.0 / lockin_rc
    while phase(hi) > -math.pi:
        hi *= 2.0
    for _ in range(200):           # bisection to rounding
        mid = 0.5 * (lo + hi)
        if phase(mid) > -math.pi:
            lo = mid
        else:
            hi = mid
    w180 = 0.5 * (lo + hi)
    g = abs(lockin_transfer(w180, lockin_order, lockin_rc) * pole / complex(pole, w180))
    k_u = 1.0 / g
    t_u = 2.0 * math.pi / w180
    kp = k_u / 2.2
    k_pll = k_u / (2.0 * quality_factor / natural_frequency)
    kp_pll = k_pll / 2.2
    return FMGains(float(kp_pll), float(1.2 * kp_pll / t_u), float(kp), float(1.2 * kp / t_u),
                   float(k_u), float(t_u))


def fm_params(gains: FMGains, *, sample_period: float, phase_setpoint: float, free_amplitude: float,
              omega0: float = 1.0, direct: bool = True, pll_on: bool = True, amplitude_on: bool = True) -> np.ndarray:
    """The parameter array of `fm_update` (all nondim; phase_setpoint [rad])."""
    p = np.zeros(FM_PARAM_SIZE)
    p[FM_PLL_KP], p[FM_PLL_KI] = gains.pll_proportional, gains.pll_integral
    p[FM_AMP_KP], p[FM_AMP_KI] = gains.amplitude_proportional, gains.amplitude_integral
    p[FM_PERIOD] = sample_period
    p[FM_PHASE_SP] = phase_setpoint
    p[FM_OMEGA0] = omega0
    p[FM_A0] = free_amplitude
    p[FM_DIRECT] = 1.0 if direct else 0.0
    p[FM_PLL_ON] = 1.0 if pll_on else 0.0
    p[FM_AMP_ON] = 1.0 if amplitude_on else 0.0
    return p
