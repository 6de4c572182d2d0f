"""Config sections of the instruments: the Z controller, the lock-in, the noise.

``[controller]`` keys are the manual's controller inputs (section VIII: Set point ratio,
Proportional gain, Integral gain, Sampling frequency); the setpoint's meaning depends on
the imaging mode, so each mode has its class with the same keys: ``ControllerConfig``
(AM: the amplitude ratio A1/A0) and ``ContactControllerConfig`` (a deflection). The
gains are VEDA's (see vedapy.instruments.pi for how they enter eq. 117).
"""
from __future__ import annotations

from typing import Literal, Optional, Union

from pydantic import Field, field_validator

from .fields import Quantity, Strict, quantity

__all__ = ["FMConfig", "ControllerConfig", "ContactControllerConfig", "LockinConfig", "NoiseConfig",
           "AUTO_TIME_CONSTANT_CYCLES"]

# VEDA's automatic lock-in time constant: RC = 10 / omega_d, i.e. TC = 2 pi RC = 10 drive periods
AUTO_TIME_CONSTANT_CYCLES = 10


class _Feedback(Strict):
    """Gains and sampling of a sampled PI Z controller (manual eq. 117)."""

    proportional_gain: Quantity("", ge=0) = quantity(
        0.002, "KP of eq. 117 (0: pure integral control)")
    integral_gain: Quantity("", gt=0) = quantity(
        0.002, "KI of eq. 117, VEDA's convention: per unit of nondimensional time omega t "
        "(the integral action is what drives the error to zero, so KI > 0)")
    sampling_frequency: Quantity("MHz", gt=0) = quantity(
        "1 MHz", "f_s: the controller reads the lock-in and updates Z at t_n = n / f_s")


class ControllerConfig(_Feedback):
    """AM Z controller (manual IV E): keeps the lock-in amplitude at Asp A0."""

    setpoint: Quantity("", gt=0, lt=1) = quantity(
        0.9, "set point ratio Asp = A1/A0 the controller holds (0 < Asp < 1)")


class ContactControllerConfig(_Feedback):
    """Contact-mode Z controller (manual III K): keeps the deflection at the setpoint.
    Defaults: VEDA's contact-scan tool (setpoint 2 nm, gains 0.04, 1 MHz)."""

    setpoint: Quantity("nm") = quantity(
        "2 nm", "deflection the controller holds (positive: away from the sample, as the "
        "repulsion bends the cantilever; the force it holds is k times it)")
    proportional_gain: Quantity("", ge=0) = quantity(
        0.04, "KP of eq. 117 (0: pure integral control)")
    integral_gain: Quantity("", gt=0) = quantity(
        0.04, "KI of eq. 117, VEDA's convention: per unit of nondimensional time omega_1 t "
        "(omega_1 the first natural frequency; the integral action drives the error to zero)")
    sampling_frequency: Quantity("MHz", gt=0) = quantity(
        "1 MHz", "f_s: the controller reads the deflection and updates Z at t_n = n / f_s")

    @field_validator("setpoint")
    @classmethod
    def _nonzero(cls, v):
        if v == 0:
            raise ValueError("setpoint = 0 nm: give a deflection other than zero (the engage "
                             "tolerance is a fraction of the setpoint)")
        return v


class LockinConfig(Strict):
    """Lock-in amplifier (manual IV D): the observed signal times 2 cos and 2 sin of the
    drive phase, each through a Butterworth low-pass."""

    order: Literal[1, 2, 4] = Field(2, description="Butterworth filter order (1, 2 or 4)")
    time_constant: Union[Literal["auto"], Quantity("us", gt=0)] = quantity(
        "auto", "lock-in time constant TC: the filter's cutoff is 1/TC in Hz (RC = TC / 2 pi, "
        "VEDA's convention); 'auto' = 10 drive periods (VEDA's automatic value)")

    def seconds(self, drive_frequency: float) -> float:
        """TC [s] at this drive frequency [Hz] ('auto' resolved), what engine.build_engine
        takes as lockin_time_constant (it sets RC = TC / 2 pi)."""
        if self.time_constant == "auto":
            return AUTO_TIME_CONSTANT_CYCLES / drive_frequency
        return self.time_constant


class NoiseConfig(Strict):
    """Measurement noise added to the deflection signal (manual IV D)."""

    signal_to_noise: Optional[Quantity("", ge=0, le=300)] = quantity(
        None, "S/N [dB] = 20 log10(A0 / a): A0 the unconstrained amplitude, a the noise "
        "amplitude (half width of the uniform noise); none: no noise")
    seed: int = Field(0, ge=0, le=2**63 - 1, description="seed of the noise generator "
                      "(SplitMix64): the same seed gives the same noise, on every platform")
    distribution: Literal["uniform", "gaussian"] = Field(
        "uniform", description="uniform on [-a, a] (VEDA's), or Gaussian of the same RMS a/sqrt(3)")
    samples_per_cycle: int = Field(
        1000, ge=16, le=100000, description="noise values per drive cycle, each held for its "
        "interval (the noise's bandwidth; VEDA draws one per integration step: 750 to 1000 per "
        "cycle); the scatter of the lock-in's output depends on it")


Gain = Union[Literal["auto"], float]


class FMConfig(Strict):
    """The FM loop (manual IV F, III I 1; section VIII "Frequency Modulation"): a PLL on the
    drive frequency and an amplitude controller on the drive amplitude, sampled at
    ``sampling_frequency``. Gains in VEDA's units (instruments.fm): 'auto' computes each
    by the Ziegler-Nichols rule on the loop's envelope model (Kilpatrick et al. 2009),
    a number overrides it."""

    direct_control: bool = Field(
        True, description="true: the errors are the lock-in's amplitude and phase (VEDA's "
        "Direct Amp/Phase control); false: its X and Y channels (A sin, A cos of the phase error)")
    pll_proportional_gain: Gain = Field("auto", description="PLL Kp [nondim frequency per rad]; 'auto': Ziegler-Nichols")
    pll_integral_gain: Gain = Field("auto", description="PLL Ki [per rad per unit of omega_d0 t]; 'auto': Ziegler-Nichols")
    amplitude_proportional_gain: Gain = Field("auto", description="amplitude controller Kp [1]; 'auto': Ziegler-Nichols")
    amplitude_integral_gain: Gain = Field("auto", description="amplitude controller Ki [per unit of omega_d0 t]; "
                                          "'auto': Ziegler-Nichols")
    sampling_frequency: Quantity("MHz", gt=0) = quantity(
        "1 MHz", "f_s: the PLL and the amplitude controller read the lock-in at t_n = n / f_s")

    @field_validator("pll_proportional_gain", "pll_integral_gain", "amplitude_proportional_gain",
                     "amplitude_integral_gain")
    @classmethod
    def _gain(cls, v, info):
        if v != "auto" and not (isinstance(v, (int, float)) and not isinstance(v, bool) and 0 <= v < float("inf")):
            raise ValueError(f"{info.field_name} = {v!r} is out of range: allowed 'auto' or a finite number >= 0")
        return v
