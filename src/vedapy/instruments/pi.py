"""The sampled PI controller of the Z feedback (manual IV E, eq. 116-117).

At each sample t_n = t_0 + n / f_s (n = 1, 2, ...) the controller reads the measured
signal m(t_n) (AM: the lock-in amplitude ratio A1/A0), forms the error and sets the Z
correction, which then holds until the next sample (the Z piezo follows instantly and
is constant between samples, as in VEDA)::

    e_n  = direction (m(t_n) - setpoint)                              (eq. 116)
    S_n  = S_(n-1) + e_n T                     (the sum of eq. 117, times T)
    dZ_n = scale (-KP e_n - KI S_n)                                    (eq. 117)

With T = 1/f_s and scale = 1 this is eq. 117 as printed, dZ = -KP e - (KI/f_s) sum e.
VEDA's code (Controller module) integrates over its nondimensional time
tau = omega_scale t and measures Z in units of the unconstrained amplitude A0, so with
the gains of its GUI and of the manual's examples::

    AM:       T = 2 pi f_d / f_s,  scale = A0 [m],  direction = +1
    contact:  T = 2 pi f_1 / f_s,  scale = 1 (error in m),  direction = -1
    FM Z:     T = 2 pi f_d0 / f_s, scale = A0, error m = df / f_d0, direction = +1
              on the attractive (noncontact) branch, -1 on the repulsive one

(f_d the drive, f_1 the first natural frequency, which VEDA's contact mode uses as
omega_scale; f_d0 the initial drive frequency). `direction` is the sign of
d(measured)/dZ: the amplitude grows as the base retracts (+1), the contact deflection
shrinks (-1: VEDA's error there is setpoint - deflection). In every mode a measured
value beyond the setpoint in the direction of "too far from the sample" moves Z down
(dZ < 0), and KP, KI > 0 are stabilising. dZ is the Z (base) position relative to the
engaged position: VEDA reports it as the measured topography ("Ztrack").

Arrays (float64, so one compiled signature serves every mode):
    state  [PI_INTEGRAL, PI_ERROR, PI_INDEX, PI_OUTPUT]: S_n, e_n, n (samples taken), dZ_n
    params [PI_KP, PI_KI, PI_PERIOD, PI_SETPOINT, PI_DIRECTION, PI_SCALE]

References
----------
Manual IV E, eq. 116-117 and Fig. 91; section VIII (Proportional gain, Integral gain,
Sampling frequency, Set point ratio).
"""
from __future__ import annotations

import math

import numpy as np

from ..numerics.jit import kernel

__all__ = ["PI_INTEGRAL", "PI_ERROR", "PI_INDEX", "PI_OUTPUT", "PI_STATE_SIZE",
           "PI_KP", "PI_KI", "PI_PERIOD", "PI_SETPOINT", "PI_DIRECTION", "PI_SCALE",
           "PI_PARAM_SIZE", "pi_error", "pi_update", "pi_reset", "pi_state", "pi_params",
           "am_pi_params", "contact_pi_params"]

# ---- state (float64) ---------------------------------------------------------------
PI_INTEGRAL = 0    # S_n = sum_(i<=n) e_i T
PI_ERROR = 1       # e_n, the error at the last sample
PI_INDEX = 2       # n, samples taken since the last reset
PI_OUTPUT = 3      # dZ_n, held until the next sample [m]
PI_STATE_SIZE = 4

# ---- parameters (float64) ----------------------------------------------------------
PI_KP = 0          # proportional gain KP [1]
PI_KI = 1          # integral gain KI [1 / unit of T]
PI_PERIOD = 2      # T: time per sample in the integral's time unit (1/f_s, or omega_scale/f_s)
PI_SETPOINT = 3    # setpoint, in the unit of the measured signal
PI_DIRECTION = 4   # +1 or -1: the sign of d(measured)/dZ
PI_SCALE = 5       # Z per unit of controller output [m]
PI_PARAM_SIZE = 6


@kernel(inline=True)
def pi_error(measured, params):
    """e = direction (measured - setpoint) (eq. 116 for AM: A1/A0 - Asp)."""
    return params[PI_DIRECTION] * (measured - params[PI_SETPOINT])


@kernel
def pi_update(state, measured, params):
    """One sample of the PI controller (eq. 117): updates `state`, returns dZ_n [m].

    Call it at each sample time with the measured signal of that instant; hold the
    returned Z correction until the next call.
    """
    e = pi_error(measured, params)
    s = state[PI_INTEGRAL] + e * params[PI_PERIOD]
    dz = params[PI_SCALE] * (-params[PI_KP] * e - params[PI_KI] * s)
    state[PI_INTEGRAL] = s
    state[PI_ERROR] = e
    state[PI_INDEX] += 1.0
    state[PI_OUTPUT] = dz
    return dz


@kernel
def pi_reset(state):
    """Forget the history (integral, last error, sample count, output).

    VEDA does this when the engage transient ends ("anti-windup", Center_Z_Controller):
    the Z reached becomes the new reference, dZ counts from it.
    """
    for i in range(PI_STATE_SIZE):
        state[i] = 0.0


def pi_state() -> np.ndarray:
    """A fresh controller state (all zero: no sample taken, dZ = 0)."""
    return np.zeros(PI_STATE_SIZE)


def _finite(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} = {value!r} is not a finite number")
    return value


def pi_params(*, proportional_gain: float, integral_gain: float, sample_period: float,
              setpoint: float, direction: float = 1.0, scale: float = 1.0) -> np.ndarray:
    """The parameter array of `pi_update` (generic form; see the module docstring for
    the values of each mode).

    Parameters
    ----------
    proportional_gain, integral_gain
        KP >= 0 and KI >= 0 (KI [1 / unit of `sample_period`]).
    sample_period
        T > 0: the time one sample adds to the integral, in the integral's time unit.
    setpoint
        In the unit of the measured signal.
    direction
        +1 or -1, the sign of d(measured)/dZ.
    scale
        > 0: Z per unit of controller output [m].
    """
    kp = _finite("controller.proportional_gain", proportional_gain)
    ki = _finite("controller.integral_gain", integral_gain)
    period = _finite("controller sample period", sample_period)
    sp = _finite("controller.setpoint", setpoint)
    scale = _finite("controller scale", scale)
    if kp < 0:
        raise ValueError(f"controller.proportional_gain = {kp!r} is out of range: allowed >= 0")
    if ki < 0:
        raise ValueError(f"controller.integral_gain = {ki!r} is out of range: allowed >= 0")
    if not period > 0:
        raise ValueError(f"controller sample period = {period!r} is out of range: allowed > 0")
    if direction not in (1, -1):
        raise ValueError(f"controller direction = {direction!r}: allowed +1 or -1")
    if not scale > 0:
        raise ValueError(f"controller scale = {scale!r} is out of range: allowed > 0")
    p = np.zeros(PI_PARAM_SIZE)
    p[PI_KP], p[PI_KI], p[PI_PERIOD], p[PI_SETPOINT] = kp, ki, period, sp
    p[PI_DIRECTION], p[PI_SCALE] = float(direction), scale
    return p


def am_pi_params(controller, *, free_amplitude: float, drive_frequency: float) -> np.ndarray:
    """Parameters of the AM Z controller with VEDA's gains (manual eq. 116-117 as VEDA
    computes them): error A1/A0 - Asp, integral over tau = 2 pi f_d t, Z in units of A0.

    Parameters
    ----------
    controller : vedapy.config.instruments.ControllerConfig
    free_amplitude : float
        A0 [m].
    drive_frequency : float
        f_d [Hz].
    """
    if not free_amplitude > 0 or not drive_frequency > 0:
        raise ValueError(f"free amplitude ({free_amplitude!r} m) and drive frequency "
                         f"({drive_frequency!r} Hz) must be > 0")
    return pi_params(proportional_gain=controller.proportional_gain,
                     integral_gain=controller.integral_gain,
                     sample_period=2.0 * math.pi * drive_frequency / controller.sampling_frequency,
                     setpoint=controller.setpoint, direction=1.0, scale=free_amplitude)


def contact_pi_params(controller, *, natural_frequency: float) -> np.ndarray:
    """Parameters of the contact-mode Z controller with VEDA's gains: error
    setpoint - deflection [m], integral over tau = 2 pi f_1 t (VEDA's time scale without
    a drive), dZ = -KP e - KI S in metres.

    Parameters
    ----------
    controller : vedapy.config.instruments.ContactControllerConfig
    natural_frequency : float
        f_1 [Hz].
    """
    if not natural_frequency > 0:
        raise ValueError(f"natural frequency = {natural_frequency!r} Hz must be > 0")
    return pi_params(proportional_gain=controller.proportional_gain,
                     integral_gain=controller.integral_gain,
                     sample_period=2.0 * math.pi * natural_frequency / controller.sampling_frequency,
                     setpoint=controller.setpoint, direction=-1.0, scale=1.0)
