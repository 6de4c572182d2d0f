"""Config sections of am-approach-steady-state (manual III E): the setpoints, the drive
at the natural frequencies with the rounding of the second one, the sampling."""
from __future__ import annotations

from typing import Optional, Union

from pydantic import Field, field_validator, model_validator

from ...config.errors import show_value
from ...config.fields import QuantityList, Strict, quantity

__all__ = ["SetpointRange", "SteadyStateApproachConfig", "SteadyStateExcitationConfig",
           "SteadyStateSimulationConfig"]


class SetpointRange(Strict):
    """Evenly spaced amplitude setpoints A/A0 from ``start`` down to ``end`` (VEDA's
    Asp_i, Asp_f, Asp_n)."""

    start: float = Field(0.99, gt=0, le=1, description="first (largest) setpoint A/A0")
    end: float = Field(0.5, gt=0, le=1, description="last (smallest) setpoint A/A0")
    points: int = Field(50, ge=1, le=100000, description="number of setpoints")

    @model_validator(mode="after")
    def _order(self):
        if self.points > 1 and not self.end < self.start:
            raise ValueError(f"setpoints: end = {self.end:g} must be below start = {self.start:g} "
                             "(the amplitude reduction is monotonic: approach curves only)")
        return self

    def values(self) -> tuple[float, ...]:
        if self.points == 1:
            return (self.start,)
        step = (self.start - self.end) / (self.points - 1)
        return tuple(self.start - step * i for i in range(self.points))


class SteadyStateApproachConfig(Strict):
    """The amplitude setpoints at which the steady state is solved for Z (manual III E)."""

    setpoints: Union[SetpointRange, tuple[float, ...]] = Field(
        default_factory=SetpointRange,
        description="A/A0 values, strictly decreasing in (0, 1]: a list, or "
                    "{ start = 0.99, end = 0.5, points = 50 } (evenly spaced)")

    @field_validator("setpoints", mode="before")
    @classmethod
    def _setpoints(cls, v):
        if isinstance(v, dict) or isinstance(v, SetpointRange):
            return v
        items = list(v) if isinstance(v, (list, tuple)) else [v]
        if not items:
            raise ValueError("setpoints = []: give at least one A/A0 value in (0, 1]")
        for r in items:
            if isinstance(r, bool) or not isinstance(r, (int, float)):
                raise ValueError(f"setpoint {show_value(r)} is not a number: allowed 0 < A/A0 <= 1")
            if not 0 < r <= 1:
                raise ValueError(f"setpoint {r!r} is out of range: allowed 0 < A/A0 <= 1")
        for a, b in zip(items, items[1:]):
            if not b < a:
                raise ValueError(f"setpoints must decrease strictly (the amplitude reduction is "
                                 f"monotonic: approach curves only): {a!r} is followed by {b!r}")
        return tuple(float(r) for r in items)

    def values(self) -> tuple[float, ...]:
        s = self.setpoints
        return s.values() if isinstance(s, SetpointRange) else s


class SteadyStateExcitationConfig(Strict):
    """Drive at the natural frequency of each driven mode (manual III E): one free
    amplitude, or two (bimodal: the second drive at f_2, rounded so that the drive repeats
    after a few cycles, the winding number)."""

    free_amplitude: QuantityList("nm", gt=0, max_len=2) = quantity(
        "30 nm", "unconstrained amplitude A0 at f_1, or [A0_1, A0_2] (bimodal)")
    frequency_ratio: Optional[float] = Field(
        None, ge=1, le=100, description="bimodal: f_2 / f_1 before rounding (VEDA's 'ratio of "
        "omega2 / omega1'); default the cantilever's f_2 / f_1")
    ratio_decimals: int = Field(1, ge=1, le=3, description="bimodal: round f_2 / f_1 to this many "
                                "decimals (1: 6.24 -> 6.2 = 31/5, winding number 5)")
    ratio_max_denominator: Optional[int] = Field(
        None, ge=1, le=100000, description="bimodal: instead, the closest p/q with q at most "
        "this (6.24 -> 25/4 for 10: winding number 4); q is the winding number")


class SteadyStateSimulationConfig(Strict):
    """Sampling and solver settings of the steady-state method."""

    points_per_cycle: int = Field(1000, ge=16, le=200000, description="samples of the tip "
                                  "trajectory per cycle of drive 1 (VEDA's deflection points per "
                                  "cycle): the force is integrated over them (trapezoid rule on "
                                  "each smooth piece, force events located between them)")
    rtol: float = Field(1e-6, gt=0, le=1e-2, description="relative tolerance of the adaptive "
                        "integration of the sample's internal states along the motion (Attard's "
                        "surface, relaxing samples): 1e-6 keeps am-approach-steady-state/3's cycle "
                        "integrals within 1e-4 of a 1e-9 run")
    setpoint_tolerance: float = Field(1e-3, gt=0, le=0.1, description="the solution's residual: "
                                      "|A/A0 from the virial and dissipation - setpoint| "
                                      "(VEDA's iteration tolerance)")
