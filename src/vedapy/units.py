"""The one place where units are parsed and converted.

Inside vedapy every number is SI. Units exist only at the boundary: config files,
the command line, the GUI and plot labels. A quantity in a config is either a string
with a unit (``"30 nm"``, ``"350 kHz"``) or a bare number in the unit VEDA's GUI uses
for that field (manual section VIII), e.g. nm, kHz, N/m, GPa, nN, nm/s, us, Pa s.
"""
from __future__ import annotations

import functools
import math
from typing import Any

__all__ = ["to_si", "from_si", "format_quantity", "format_length_nm", "si_unit_of", "check_range", "ureg",
           "DISPLAY_CHOICES", "display_unit"]


@functools.lru_cache(maxsize=1)
def ureg():
    """The shared pint UnitRegistry (created lazily: it costs ~0.3 s)."""
    import pint

    reg = pint.UnitRegistry()
    reg.define("@alias micrometer = um")
    return reg


@functools.lru_cache(maxsize=256)
def _factor_to_si(unit: str) -> tuple[float, str]:
    """Factor that converts one `unit` to SI base units, and the SI unit string."""
    if unit in ("", "1", "dimensionless"):
        return 1.0, ""
    q = ureg().Quantity(1.0, unit).to_base_units()
    return float(q.magnitude), f"{q.units:~}"


def si_unit_of(unit: str) -> str:
    """SI base-unit string of `unit` (e.g. ``"nm/s" -> "m / s"``)."""
    return _factor_to_si(unit)[1]


def to_si(value: Any, default_unit: str, *, name: str = "value") -> float:
    """Convert a config quantity to a float in SI units.

    Parameters
    ----------
    value : str | float | int
        ``"30 nm"`` or a bare number meaning `default_unit`.
    default_unit : str
        The GUI unit of the field (pint syntax), ``""`` for dimensionless.
    name : str
        Parameter name used in error messages.

    Raises
    ------
    ValueError
        If the value cannot be parsed or has incompatible dimensions; the message
        names the parameter, the value and the expected unit.
    """
    if isinstance(value, bool):
        raise ValueError(f"{name}: expected a quantity in {default_unit or 'no unit'}, got {value!r}")
    if isinstance(value, (int, float)):
        return _clean(float(value) * _factor_to_si(default_unit)[0])
    if not isinstance(value, str):
        raise ValueError(f"{name}: expected a number or a string with a unit, got {value!r}")
    text = value.strip()
    try:
        return _clean(float(text) * _factor_to_si(default_unit)[0])
    except ValueError:
        pass
    import pint

    reg = ureg()
    try:
        q = reg.Quantity(text)
    except (pint.errors.UndefinedUnitError, pint.errors.DefinitionSyntaxError, ValueError,
            AttributeError, TypeError) as exc:
        raise ValueError(f"{name}: cannot read {value!r} as a quantity ({exc})") from None
    target = reg.Quantity(1.0, default_unit or "dimensionless")
    if q.dimensionality != target.dimensionality:
        raise ValueError(
            f"{name}: {value!r} has units of {q.dimensionality}, expected a quantity in "
            f"{default_unit or 'no unit'} ({target.dimensionality})")
    return _clean(float(q.to_base_units().magnitude))


def _clean(x: float) -> float:
    """Drop the last-bit noise of a decimal scale factor (30 * 1e-9 -> 3e-08)."""
    return float(f"{x:.15g}") if math.isfinite(x) else x


def from_si(value: float, unit: str) -> float:
    """Convert an SI float to `unit`."""
    return value / _factor_to_si(unit)[0]


def format_quantity(value_si: float, unit: str) -> str:
    """A config string such as ``"30 nm"`` for an SI value, in `unit`."""
    v = from_si(value_si, unit)
    text = f"{v:.12g}"
    return f"{text} {unit}".strip() if unit else text


def format_length_nm(value_si: float) -> str:
    """A length [m] as ``"12.5 nm"`` for messages."""
    return f"{from_si(value_si, 'nm'):.6g} nm"


def check_range(value: float, name: str, unit: str, *, gt=None, ge=None, lt=None, le=None) -> float:
    """Check an SI value against bounds (given in SI) and raise a clear error.

    The message names the parameter, its value and the allowed range in `unit`.
    """
    if not math.isfinite(value):
        raise ValueError(f"{name} = {value!r} is not a finite number")
    def show(v):
        return format_quantity(v, unit)
    bad = ((gt is not None and not value > gt) or (ge is not None and not value >= ge)
           or (lt is not None and not value < lt) or (le is not None and not value <= le))
    if bad:
        parts = []
        if gt is not None:
            parts.append(f"> {show(gt)}")
        if ge is not None:
            parts.append(f">= {show(ge)}")
        if lt is not None:
            parts.append(f"< {show(lt)}")
        if le is not None:
            parts.append(f"<= {show(le)}")
        raise ValueError(f"{name} = {show(value)} is out of range: allowed {' and '.join(parts)}")
    return value


# Units a result quantity (SI unit as in its ``units`` attribute) may be shown in, smallest
# first, and the usual AFM unit of each first: plots and messages keep the usual unit while
# the largest value shown is between 0.1 and 1000 in it, and otherwise take the unit in
# which it is between 1 and 1000 (48 um/s, not 48,000 nm/s or 0.048 mm/s).
DISPLAY_CHOICES = {
    "m": ("nm", ("pm", "nm", "um", "mm", "m")),
    "m/s": ("nm/s", ("nm/s", "um/s", "mm/s", "m/s")),
    "N": ("nN", ("fN", "pN", "nN", "uN", "mN", "N")),
    "s": ("us", ("ps", "ns", "us", "ms", "s")),
    "J": ("eV", ("ueV", "meV", "eV", "keV", "MeV")),
    "W": ("pW", ("aW", "fW", "pW", "nW", "uW", "mW", "W")),
    "Hz": ("kHz", ("Hz", "kHz", "MHz", "GHz")),
    "N/m": ("N/m", ("mN/m", "N/m", "kN/m")),
    "Pa": ("GPa", ("kPa", "MPa", "GPa")),
}


def display_unit(si_unit: str, magnitude: float) -> tuple[str, float]:
    """(unit, factor) to show SI values of unit `si_unit` whose largest absolute value is
    `magnitude`: shown value = SI value * factor (see DISPLAY_CHOICES for the rule).
    Units without choices (deg, dimensionless, unknown) are shown as they are."""
    if si_unit not in DISPLAY_CHOICES:
        return ("" if si_unit in ("1", "dimensionless") else si_unit), 1.0
    usual, choices = DISPLAY_CHOICES[si_unit]
    unit = usual
    if math.isfinite(magnitude) and magnitude > 0:
        def shown(u):       # 9 digits: 1 um is 1000 nm, not 999.9999999 nm
            return float(f"{from_si(magnitude, u):.9g}")
        if not 0.1 <= shown(usual) < 1000:
            fitting = [u for u in choices if 1 <= shown(u) < 1000]
            # beyond the table: the largest unit for huge values, the smallest for tiny ones
            unit = fitting[0] if fitting else (choices[-1] if shown(choices[-1]) >= 1000 else choices[0])
    return unit, from_si(1.0, unit)
