"""Config sections shared by the tools: cantilever, excitation, approach, simulation, output.

Keys are snake_case versions of the manual's parameter names (section VIII); bare
numbers are in VEDA's GUI units (nm, kHz, N/m, nm/s, us ...).
"""
from __future__ import annotations

from typing import Literal, Optional, Union

from pydantic import Field, field_validator, model_validator

from .errors import show_value
from .fields import Quantity, QuantityList, Strict, quantity

__all__ = ["CantileverConfig", "ExcitationConfig", "ApproachConfig", "SimulationConfig",
           "TimeHistoryConfig", "OutputConfig", "ScanHistoryConfig", "ScanOutputConfig", "MAX_SCAN_HISTORIES"]

MAX_SCAN_HISTORIES = 20       # positions per line (VEDA's scan tools: 9)


class CantileverConfig(Strict):
    """Cantilever eigenmodes (manual IV C)."""

    modes: int = Field(1, ge=1, le=9, description="number of eigenmodes N (1 to 9)")
    k: QuantityList("N/m", gt=0) = quantity("40 N/m", "equivalent stiffness k_1, or k_1..k_N "
                                            "(higher modes auto-calculated when one value is given)")
    Q: QuantityList("", gt=0) = quantity(400, "quality factor(s) Q_i (one value for all modes, or N values)")
    f: QuantityList("kHz", gt=0) = quantity("350 kHz", "natural frequency f_1, or f_1..f_N "
                                            "(higher modes from the dispersion relation when one value)")
    tip_mass_ratio: Quantity("", ge=0, le=1000) = quantity(0.0, "tip mass / cantilever mass (eq. 89)")
    chi: Optional[QuantityList("")] = quantity(None, "photodiode slope factors chi_1..chi_N (default: eq. 102)")
    observed: Literal["photodiode", "deflection"] = Field(
        "photodiode", description="observed signal: photodiode (sum chi_i q_i, eq. 102) or true deflection")
    z_drag: Quantity("N*s/m", ge=0) = quantity(0.0, "hydrodynamic drag coefficient gamma_d of the Z "
                                               "motion (eq. 113-114) [N s/m]")

    @model_validator(mode="after")
    def _lengths(self):
        n = self.modes
        one = {"k": "higher modes calculated", "f": "higher modes calculated", "Q": "for every mode"}
        for name in ("k", "f", "Q"):
            got = len(getattr(self, name))
            if got in (1, n):
                continue
            if n == 1:
                raise ValueError(f"{name}: {got} values given but modes = 1 takes one; give one value "
                                 f"or set modes = {got} (one value per mode)")
            raise ValueError(f"{name}: {got} values given for modes = {n}; give one value "
                             f"({one[name]}) or {n} (one per mode)")
        if self.chi is not None and len(self.chi) != n:
            raise ValueError(f"chi: {len(self.chi)} values given for modes = {n}; give "
                             f"{'one value' if n == 1 else f'{n} values (one per mode)'}")
        return self


class ExcitationConfig(Strict):
    """Drive: source, frequency (one, or two for bimodal), free amplitude(s) (manual IV C 7)."""

    source: Literal["acoustic", "magnetic-lorentz", "magnetic-torque"] = Field(
        "acoustic", description="excitation source")
    frequency: QuantityList("kHz", gt=0, max_len=2) = quantity(
        "350 kHz", "drive frequency f_d (a list of two for bimodal)")
    free_amplitude: QuantityList("nm", gt=0, max_len=2) = quantity(
        "30 nm", "unconstrained amplitude A0 at each drive frequency")

    @model_validator(mode="after")
    def _same_length(self):
        if len(self.frequency) != len(self.free_amplitude):
            raise ValueError(f"excitation.free_amplitude: give one amplitude per drive frequency "
                             f"({len(self.frequency)}), got {len(self.free_amplitude)}")
        return self


class ApproachConfig(Strict):
    """Z program of approach-type tools (manual III A: Z range and approach speed)."""

    z_start: Union[Literal["auto"], Quantity("nm")] = quantity(
        "auto", "initial Z separation; 'auto' = A0 + 5 nm")
    z_end: Quantity("nm") = quantity("0 nm", "final Z separation")
    velocity: Quantity("nm/s", gt=0) = quantity("200 nm/s", "Z approach (or retract) speed")


class SimulationConfig(Strict):
    """Numerical settings; none of them changes the physics."""

    points: int = Field(500, ge=2, le=100000, description="number of output points")
    points_per_cycle: int = Field(400, ge=16, le=100000,
                                  description="samples per drive cycle of recorded time histories")
    rtol: float = Field(1e-8, gt=0, le=1e-3, description="relative tolerance of the integrator "
                        "(1e-8: amplitude within 1e-5 nm and phase within 2e-4 deg of a 1e-11 run on "
                        "am-approach-basic/1)")
    atol: Optional[float] = Field(None, gt=0, description="absolute tolerance (nondimensional); "
                                  "default rtol/1000")
    method: Literal["dop853", "radau"] = Field(
        "dop853", description="integrator: dop853 (explicit Runge-Kutta, 8th order) or radau "
        "(implicit Radau IIA, 5th order, for stiff samples); both locate every force event")
    transient_cycles: Union[Literal["auto"], int] = Field(
        "auto", description="drive cycles simulated at the start before recording; "
        "'auto' = 3 Q_i natural periods (VEDA's rule)")
    max_steps: int = Field(10**9, gt=0, description="step budget of the integrator")
    allow_long_run: bool = Field(False, description="run even if the run is estimated to take more "
                                 "than 10 minutes or 2 GiB of memory (command line: vedapy run --yes)")

    @field_validator("transient_cycles")
    @classmethod
    def _nonneg(cls, v):
        if v != "auto" and v < 0:
            raise ValueError(f"transient_cycles = {v} must be >= 0 or 'auto'")
        return v


class TimeHistoryConfig(Strict):
    """Time histories recorded at chosen amplitude ratios (manual III A 1)."""

    amplitude_ratios: tuple[float, ...] = Field(
        (), description="A/A0 values in (0, 1] at which to record: each where the curve first "
        "crosses it in the direction of travel (below it on an approach, above it on a retract); "
        "labelled with the A/A0 of the recorded cycles, a ratio never crossed is reported")
    cycles: int = Field(5, ge=1, le=10000, description="drive cycles per time history")

    @field_validator("amplitude_ratios", mode="before")
    @classmethod
    def _ratios(cls, v):
        items = list(v) if isinstance(v, (list, tuple)) else [v]
        for r in items:
            if isinstance(r, bool) or not isinstance(r, (int, float)):
                raise ValueError(f"amplitude ratio {show_value(r)} is not a number: allowed 0 < A/A0 <= 1")
            if not 0 < r <= 1:
                raise ValueError(f"amplitude ratio {r!r} is out of range: allowed 0 < A/A0 <= 1")
        return tuple(float(r) for r in items)


class ScanHistoryConfig(Strict):
    """Time histories recorded at chosen positions along a scan line (VEDA's scan tools'
    time histories at X points; beyond VEDA: the lines of an image)."""

    x: QuantityList("nm", ge=0, min_len=0, max_len=MAX_SCAN_HISTORIES) = quantity(
        (), "positions along the trace at which to record: each history starts where the tip "
        "reaches x (at the next drive cycle; contact-scan: the next sample) and takes `cycles`; "
        "labelled with the x at its start and the A/A0 (contact-scan: the mean deflection) of "
        "its own samples")
    cycles: int = Field(5, ge=1, le=10000, description="drive cycles per time history (contact-scan: "
                        "periods of the first eigenmode, 1/f_1; VEDA's scan tools: 5)")
    lines: tuple[int, ...] = Field((0,), description="an image's lines (0 to scan.lines - 1, y = "
                                   "(j + 1/2) size_y / lines) whose trace is recorded at each x; "
                                   "default the first line only")

    @field_validator("lines", mode="before")
    @classmethod
    def _lines(cls, v):
        items = list(v) if isinstance(v, (list, tuple)) else [v]
        if not items:
            raise ValueError("lines = []: give at least one line number (0 is the first line)")
        for j in items:
            if isinstance(j, bool) or not isinstance(j, int):
                raise ValueError(f"line {show_value(j)} is not a line number: allowed integers from 0")
            if j < 0:
                raise ValueError(f"line {j} is out of range: allowed 0 to scan.lines - 1")
        return tuple(sorted(set(items)))


class ScanOutputConfig(Strict):
    """What a scanning tool records beside its lines and images."""

    time_histories: ScanHistoryConfig = Field(default_factory=ScanHistoryConfig)


class OutputConfig(Strict):
    """What to plot and record."""

    x_axis: Literal["z", "amplitude_ratio", "min_gap", "amplitude_ratio_2"] = Field(
        "z", description="x axis of the default figure: Z, A/A0, the smallest gap of each point or "
        "the second drive's A2/A0,2 (bimodal) (VEDA's 'Choose X-axis variable')")
    time_histories: TimeHistoryConfig = Field(default_factory=TimeHistoryConfig)
    harmonics: tuple[int, ...] = Field((), description="higher harmonics to report (e.g. [2, 7])")
    lockin_time_constant: Optional[Quantity("us", gt=0)] = quantity(
        None, "lock-in low-pass time constant (manual IV D); none = Fourier integrals only")
    lockin_order: Literal[1, 2, 4] = Field(2, description="Butterworth filter order of the lock-in")
    poincare: bool = Field(False, description="record the stroboscopic (once per drive cycle) and "
                           "impact (first contact of each cycle) Poincare sections")
