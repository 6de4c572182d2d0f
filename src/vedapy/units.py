"""The one place where units are parsed and converted.

Inside vedapy every number is SI. Units exist only at the boundary: config files,
the command line, the GUI and plot labels. A quantity in a config is either a string
with a unit (``"30 nm"``, ``"350 kHz"``) or a bare number in the unit VEDA's GUI uses
for that field (manual section VIII), e.g. nm, kHz, N/m, GPa, nN, nm/s, us, Pa s.
"""
from __future__ import annotations

import functools
import math
import numbers
import re
from typing import Any

__all__ = ["to_si", "from_si", "format_quantity", "format_length_nm", "si_unit_of", "check_range", "ureg",
           "DISPLAY_CHOICES", "display_unit", "DIMENSIONS", "plausible_range", "plausibility_error"]


@functools.lru_cache(maxsize=1)
def ureg():
    """The shared pint UnitRegistry (created lazily). Parsing pint's definitions is most
    of a command's start-up, so the parsed registry is kept on disk (pint's own
    ``cache_folder``, keyed by the definitions' content) in ``<cache>/vedapy/pint``; a
    cache that cannot be used (a read-only home, a file another process is still
    writing) falls back to parsing."""
    import pint

    try:
        reg = pint.UnitRegistry(cache_folder=_pint_cache_folder())
    except Exception:  # noqa: BLE001 - any failure of the cache: parse instead
        reg = pint.UnitRegistry()
    if "um" not in reg:       # (pint reads the u of um as micro itself; older versions did not)
        reg.define("@alias micrometer = um")
    return reg


def _pint_cache_folder():
    import os
    from pathlib import Path
    root = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "vedapy" / "pint"
    try:
        root.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    return root if os.access(root, os.W_OK) else None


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


# What each physical dimension measures and the magnitudes it plausibly takes, in SI.
# A bare number in a config is read in the field's GUI unit (nm, GPa, kHz ...); one whose
# reading lies outside these generous ranges was almost surely written in another unit
# (5e9 meant in Pa, read as 5e9 GPa = 5e18 Pa). Only bare numbers are checked: a value
# written with its unit is taken as given (the field's own bounds still apply). Zero is
# never implausible (offsets, switched-off forces); signs are ignored (charges, biases).
# Dimensionless fields (Q, ratios, angles, percentages) have no range here.
DIMENSIONS = (
    # SI unit, what it measures (for messages), plausible magnitudes (lowest, highest) in that unit
    ("m", "a length", 1e-13, 1.0),               # 0.1 pm (under any atomic size) .. 1 m
    ("m/s", "a speed", 1e-14, 1e3),
    ("s", "a time", 1e-15, 1e10),                # 1 fs .. 300 years
    ("Hz", "a frequency", 1e-6, 1e11),
    ("Pa", "a modulus or pressure", 1e-3, 1e13),  # softer than any gel .. 10x diamond
    ("Pa*s", "a viscosity", 1e-8, 1e22),
    ("N", "a force", 1e-17, 0.1),
    ("N/m", "a stiffness or surface energy", 1e-9, 1e9),
    ("N*s/m", "a damping coefficient", 1e-20, 1e3),
    ("J", "an energy", 1e-27, 1e-12),             # under k_B T at 1 mK .. far above any bond
    ("V", "a voltage", 1e-9, 1e5),
    ("K", "a temperature", 1e-3, 1e5),
    ("C/m^2", "a surface charge density", 1e-12, 100.0),
    ("A*m^2", "a magnetic moment", 1e-27, 1e-3),   # under a Bohr magneton .. a bar magnet
    ("1/m^3", "a number density", 1e10, 1e32),
)


def _row_of(dimensionality) -> tuple | None:
    """The DIMENSIONS row of a pint dimensionality, or None (dimensionless or not listed)."""
    if not dimensionality:
        return None
    return next((row for row in DIMENSIONS
                 if ureg().Quantity(1.0, row[0]).dimensionality == dimensionality), None)


@functools.lru_cache(maxsize=256)
def plausible_range(unit: str) -> tuple | None:
    """(SI unit, what it measures, lowest, highest): the DIMENSIONS row of `unit`'s
    dimension, or None (dimensionless, or a dimension not listed: not checked)."""
    if unit in ("", "1", "dimensionless"):
        return None
    return _row_of(ureg().Quantity(1.0, unit).dimensionality)


def _what(quantity) -> str:
    """What a pint quantity measures, for messages: 'a length', 'a frequency' ..."""
    if not quantity.dimensionality:
        return "a plain number"
    row = _row_of(quantity.dimensionality)
    return row[1] if row else f"a quantity in {quantity.to_base_units().units:~}"


def _num(x: float) -> str:
    """A number as a user would write it: 5e9, 2.5e-17, 30."""
    return re.sub(r"e\+?(-?)0*(\d)", r"e\1\2", f"{x:.6g}")


def _expected(unit: str) -> str:
    """What a quantity field takes, for messages."""
    if unit in ("", "1", "dimensionless"):
        return "a plain number"
    return f'a number (read in {unit}) or a string with a unit such as "1 {unit}"'


def plausibility_error(number: float, unit: str, name: str = "value") -> str | None:
    """Why bare `number` read in `unit` is outside any physical range, or None if it is
    plausible (see DIMENSIONS); the message gives both readings and the string to write."""
    row = plausible_range(unit)
    if row is None or number == 0 or not math.isfinite(number):
        return None
    si_unit, what, lo, hi = row
    reading = abs(number * _factor_to_si(unit)[0] / _factor_to_si(si_unit)[0])
    if lo <= reading <= hi:
        return None
    si = si_unit.replace("*", " ")
    shown = f"{_num(number)} {unit}" + ("" if unit == si_unit else f" = {_num(reading * math.copysign(1, number))} {si}")
    msg = (f"{name} = {_num(number)}: read in {unit} this is {shown}, outside any physical range "
           f"of {what} ({_num(lo)} {si} to {_num(hi)} {si})")
    meant = abs(number)          # the number read in SI
    if unit != si_unit and lo <= meant <= hi:
        msg += (f'; if you meant {_num(number)} {si} write '
                f'"{_num(number * _factor_to_si(si_unit)[0] / _factor_to_si(unit)[0])} {unit}"')
    return msg + " (a value written with its unit is taken as given)"


def to_si(value: Any, default_unit: str, *, name: str = "value", plausible: bool = True) -> float:
    """Convert a config quantity to a float in SI units.

    Parameters
    ----------
    value : str | float | int
        ``"30 nm"`` or a bare number meaning `default_unit`.
    default_unit : str
        The GUI unit of the field (pint syntax), ``""`` for dimensionless.
    name : str
        Parameter name used in error messages.
    plausible : bool
        Refuse a bare number whose reading in `default_unit` is outside any physical
        range of its dimension (``plausibility_error``); strings with a unit are never
        checked.

    Raises
    ------
    ValueError
        If the value cannot be parsed, has incompatible dimensions or (a bare number) is
        implausible; the message names the parameter, the value and the expected unit.
    """
    if isinstance(value, bool):
        raise ValueError(f"{name} = {str(value).lower()}: expected {_expected(default_unit)}, "
                         "not true/false")
    if not isinstance(value, (numbers.Real, str)):
        raise ValueError(f"{name} = {_show(value)}: expected {_expected(default_unit)}")
    text = value.strip() if isinstance(value, str) else value
    try:
        number = float(text)
    except ValueError:
        return _clean(_parse_with_unit(value, default_unit, name))
    if plausible:
        problem = plausibility_error(number, default_unit, name)
        if problem:
            raise ValueError(problem)
    return _clean(number * _factor_to_si(default_unit)[0])


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _parse_with_unit(value: str, default_unit: str, name: str) -> float:
    """A string with a unit, in SI; dimensions must match `default_unit`'s."""
    import pint

    reg = ureg()
    try:
        q = reg.Quantity(value.strip())
    except (pint.errors.UndefinedUnitError, pint.errors.DefinitionSyntaxError, ValueError,
            AttributeError, TypeError, AssertionError) as exc:
        reason = str(exc).replace("is not defined in the unit registry", "is not a known unit")
        raise ValueError(f"{name} = {value!r} is not a quantity ({reason}); expected "
                         f"{_expected(default_unit)}") from None
    if not isinstance(q, pint.Quantity):
        return float(q)
    target = reg.Quantity(1.0, default_unit or "dimensionless")
    if q.dimensionality != target.dimensionality:
        if not default_unit:
            raise ValueError(f"{name} = {value!r} is {_what(q)}, but {name} is a plain number; "
                             "write it without a unit")
        kind = _what(target) if target.dimensionality else "a value"
        raise ValueError(f"{name} = {value!r} is {_what(q)}, expected {kind} in "
                         f'{default_unit} (e.g. "1 {default_unit}")')
    return float(q.to_base_units().magnitude)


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
