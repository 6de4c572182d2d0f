"""Result numbers for people: display units chosen from the data, short axis labels, and
the view of a quantity that is zero (or constant) within numerical noise.

Everything in a result is SI; the unit a quantity is shown in comes from its magnitude
(``units.display_unit``: nm, pm, um/s, eV, ...), so an axis reads 48 um/s, never
48,000 nm/s. A quantity whose largest value is a tiny fraction of the largest quantity
of the same unit in the result (a conservative sample's dissipated energy beside the
drive's energy input) is numerical noise: autoscaling would magnify it into a curve,
so it is shown on fixed limits around 0 with a note saying so.
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass

import numpy as np

from ..units import display_unit

__all__ = ["Scale", "scale_for", "axis_label", "format_value", "NoiseView", "noise_view",
           "noise_tolerance", "unit_reference"]

# Short axis labels (the long_name attribute is the full description); a variable not
# listed is labelled by its name with spaces.
AXIS_LABELS = {
    "z": "Z distance",
    "amplitude": "amplitude A",
    "phase": "phase",
    "amplitude_ratio": "A/A0",
    "amplitude_2": "amplitude at drive 2",
    "phase_2": "phase at drive 2",
    "harmonic_amplitude": "harmonic amplitude",
    "harmonic_phase": "harmonic phase",
    "mean_force": "mean force",
    "peak_force_repulsive": "peak repulsive force",
    "peak_force_attractive": "peak attractive force",
    "indentation": "indentation",
    "contact_time": "contact time per cycle",
    "dissipated_energy": "dissipated energy",
    "dissipated_power": "dissipated power",
    "virial": "virial",
    "impacts": "impacts per cycle",
    "deflection": "deflection",
    "force": "tip-sample force",
    "gap": "tip-sample gap",
    "gap_rate": "gap rate",
    "interaction_stiffness": "k_int = -dF/dd",
    "mode_displacement": "modal response q",
    "history_amplitude_ratio": "A/A0",
    "history_z": "Z",
    "history_x": "x",
    "history_y": "y",
    "history_deflection": "mean deflection",
    "topography_history": "topography",
    "deflection_history": "deflection",
    "surface_displacement": "surface u(0)",
    "surface_profile": "surface u(r)",
    "radius": "radial position",
}

# A quantity at most NOISE_PER_RTOL x rtol (the integrator's relative tolerance) of the
# reference is zero, and one varying by at most that fraction of its size is constant,
# within numerical noise. Measured noise, as a fraction of the reference, per rtol: the
# dissipated energy of a conservative (DMT, Hertz) sample 75 (am-approach-basic/1) and 230
# (am-approach-advanced/4) x rtol of the drive's energy input, the 7th harmonic of a free
# oscillation 1000 (rtol 1e-8) and 300 (rtol 1e-10) x rtol of the amplitude; 10 times the
# largest of these. A viscoelastic sample's dissipated energy is 1.6e-2 of the drive's.
NOISE_PER_RTOL = 1e4
DEFAULT_RTOL = 1e-8        # tools without an integrator (force viewer: exact quadrature)
ZERO_VIEW = 1e-3           # half-height of the view of a zero quantity, x the reference


@dataclass(frozen=True)
class Scale:
    """How SI values are shown: value * factor, in `unit` ('' for dimensionless)."""

    unit: str
    factor: float

    def label(self, text: str) -> str:
        return f"{text} [{self.unit}]" if self.unit else text


def _magnitude(arrays) -> float:
    m = 0.0
    for a in arrays:
        a = np.abs(np.asarray(a, dtype=float))
        a = a[np.isfinite(a)]
        if a.size:
            m = max(m, float(a.max()))
    return m


def scale_for(units: str, arrays) -> Scale:
    """The display scale of SI `arrays` (one unit for all of them) of unit `units`."""
    return Scale(*display_unit(units, _magnitude(arrays)))


def axis_label(name: str) -> str:
    return AXIS_LABELS.get(name, name.replace("_", " "))


def format_value(value: float, units: str, digits: int = 4) -> str:
    """``'27.39 nm'``, ``'9.964 eV'``: an SI value in its display unit."""
    s = Scale(*display_unit(units, abs(value)))
    v = value * s.factor
    if v == 0 or not math.isfinite(v) or not 1e-3 <= abs(v) < 1e6:   # beyond the unit table
        return f"{v:.{digits}g} {s.unit}".strip()
    # `digits` significant digits, all integer digits kept: 586 ueV, not 5.9e+02 ueV
    decimals = max(digits - 1 - math.floor(math.log10(abs(v))), 0)
    return f"{v:.{decimals}f} {s.unit}".strip()


def noise_tolerance(ds) -> float:
    """Fraction of the reference below which a quantity of `ds` is numerical noise."""
    rtol = DEFAULT_RTOL
    try:
        rtol = float(tomllib.loads(ds.attrs.get("config", "")).get("simulation", {}).get("rtol", rtol))
    except (tomllib.TOMLDecodeError, TypeError, ValueError):
        pass
    return NOISE_PER_RTOL * rtol


def unit_reference(ds, name: str, exclude=()) -> tuple[float, str]:
    """(largest |value|, its name) among the other data variables of `ds` with the unit of
    `name` (`exclude` left out): the scale against which `name` is noise or not; (0, '')
    for phases and dimensionless numbers, which are not comparable with one another."""
    units = ds[name].attrs.get("units", "")
    best, who = 0.0, ""
    if units in ("", "1", "deg"):
        return best, who
    for other, var in ds.data_vars.items():
        same = var.attrs.get("units") == units and var.dtype.kind in "fiu"
        if other == name or other in exclude or not same:
            continue
        m = _magnitude([var.values])
        if m > best:
            best, who = m, other
    return best, who


@dataclass(frozen=True)
class NoiseView:
    """Fixed y limits (SI) and a note for a quantity that is zero or constant within noise."""

    lo: float
    hi: float
    note: str


def noise_view(arrays, units: str, reference: float = 0.0, reference_name: str = "",
               tolerance: float = NOISE_PER_RTOL * DEFAULT_RTOL) -> NoiseView | None:
    """The view of SI `arrays` if they are zero or constant within numerical noise, else None.

    Zero: the largest |value| is at most `tolerance` x `reference` (the largest quantity of
    the same unit), or every value is exactly 0; shown on +-ZERO_VIEW x reference.
    Constant: the values vary by at most `tolerance` x their size; shown on +-ZERO_VIEW x
    the value around it.
    """
    values = np.concatenate([np.asarray(a, dtype=float).ravel() for a in arrays])
    values = values[np.isfinite(values)]
    if not values.size:
        return None
    size = float(np.abs(values).max())
    if size == 0.0 or size <= tolerance * reference:
        half = ZERO_VIEW * reference if reference > 0 else 0.0
        if size == 0.0:
            note = "0 throughout"
        else:
            note = (f"0 within numerical noise: max |value| {format_value(size, units, 2)}"
                    f" = {size / reference:.1g} x max |{reference_name}|")
        if half == 0.0:     # nothing to compare with: one unit of the usual display unit
            half = 1.0 / display_unit(units, 0.0)[1]
        return NoiseView(-half, half, note)
    spread = float(values.max() - values.min())
    if spread <= tolerance * size:
        centre = float(values.mean())
        half = ZERO_VIEW * abs(centre)
        what = "constant" if spread == 0.0 else "constant within numerical noise"
        return NoiseView(centre - half, centre + half, f"{what}: {format_value(centre, units, 6)}")
    return None
