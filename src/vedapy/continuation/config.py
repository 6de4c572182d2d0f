"""The ``[continuation]`` section: what to continue, over which range, how finely.

Quantities are in the continued parameter's unit: nm for ``parameter = "z"``, kHz for
``"frequency"`` (strings with units, or bare numbers in that unit).
"""
from __future__ import annotations

from typing import Any, Literal, Union

from pydantic import Field, model_validator

from ..config.fields import Strict
from ..units import check_range, to_si

__all__ = ["ContinuationConfig", "PARAMETER_UNITS"]

PARAMETER_UNITS = {"z": "nm", "frequency": "kHz"}
_IN_PARAMETER_UNIT = ("start", "end", "step", "min_step", "max_step")


class ContinuationConfig(Strict):
    """Continuation of periodic orbits by shooting (vedapy continue)."""

    parameter: Literal["auto", "z", "frequency"] = Field(
        "auto", description="the continued parameter: z (amplitude vs Z) or frequency (the frequency "
        "response at a fixed Z); auto: frequency for a frequency-sweep config, z otherwise")
    start: Union[Literal["auto"], float] = Field(
        "auto", description="first parameter value (nm or kHz); auto: approach.z_start / "
        "frequency_sweep.start, or f_1 (1 - 3/Q) for a frequency continuation of an approach config")
    end: Union[Literal["auto"], float] = Field(
        "auto", description="last parameter value (nm or kHz); auto: approach.z_end / "
        "frequency_sweep.stop, or f_1 (1 + 3/Q)")
    z: Union[Literal["auto"], float] = Field(
        "auto", description="frequency continuation: the Z held [nm]; auto: frequency_sweep.z "
        "(a frequency-sweep config); needed for an approach config")
    step: Union[Literal["auto"], float] = Field(
        "auto", description="first arclength step, in the parameter's unit; auto: 1/200 of the range")
    max_step: Union[Literal["auto"], float] = Field(
        "auto", description="largest step (parameter's unit); auto: 1/40 of the range")
    min_step: Union[Literal["auto"], float] = Field(
        "auto", description="smallest step before the continuation stops (parameter's unit); "
        "auto: 1e-6 of the range")
    periods: int = Field(1, ge=1, le=16, description="drive periods of the orbits: 1, or k for "
                         "period-k orbits (after a period doubling: 2), started from the state the "
                         "transient cycles lead to at start")
    period_doubling_branches: bool = Field(True, description="follow the branch of twice the period "
                                           "from each period doubling (the first four) to the end of "
                                           "the range on its side")
    tolerance: float = Field(1e-9, gt=0, le=1e-3, description="Newton tolerance on |P(x) - x| (the "
                             "state after one period minus the start state, / A0)")
    rtol: float = Field(1e-11, ge=1e-14, le=1e-6, description="relative tolerance of the period map's "
                        "integrator (tight: the monodromy matrix is taken by finite differences)")
    max_points: int = Field(2000, ge=2, le=100000, description="most points on the branch")
    max_newton_iterations: int = Field(8, ge=2, le=50, description="Newton iterations of one "
                                       "corrector before the step is halved")

    @model_validator(mode="before")
    @classmethod
    def _quantities(cls, data: Any):
        """start, end and the steps in the parameter's unit, z in nm, all to SI."""
        if not isinstance(data, dict):
            return data
        data = dict(data)
        parameter = data.get("parameter", "auto")
        given = [k for k in _IN_PARAMETER_UNIT if data.get(k, "auto") != "auto"]
        if parameter == "auto" and given:
            # the unit of the first value given says which parameter: a length (z) or a
            # frequency; a bare number is ambiguous and refused (_unit_of)
            unit = _unit_of(data[given[0]], given[0])
            data["parameter"] = parameter = "z" if unit == "nm" else "frequency"
        unit = PARAMETER_UNITS.get(parameter, "nm")
        for key in _IN_PARAMETER_UNIT + ("z",):
            value = data.get(key, "auto")
            if value == "auto":
                continue
            u = "nm" if key == "z" else unit
            si = to_si(value, u, name=key)
            if key in ("step", "min_step", "max_step"):
                check_range(si, key, u, gt=0.0)
            elif key == "z" or unit == "nm":
                check_range(si, key, "nm", ge=0.0)
            else:
                check_range(si, key, u, gt=0.0)
            data[key] = si
        return data

    @model_validator(mode="after")
    def _steps(self):
        if isinstance(self.start, float) and isinstance(self.end, float) and self.start == self.end:
            raise ValueError(f"start = end = {self.start!r}: the range is empty")
        lo, hi = self.min_step, self.max_step
        if isinstance(lo, float) and isinstance(hi, float) and lo > hi:
            raise ValueError(f"min_step = {lo!r} > max_step = {hi!r} (SI): min_step must not exceed max_step")
        return self


def _unit_of(value, key: str) -> str:
    if isinstance(value, str):
        for unit in ("nm", "kHz"):
            try:
                to_si(value, unit, name=key)
                return unit
            except ValueError:
                pass
    raise ValueError(f"{key} = {value!r}: with parameter = 'auto' give {key} with its unit "
                     "(\"30 nm\" or \"350 kHz\"), or set parameter = 'z' or 'frequency'")
