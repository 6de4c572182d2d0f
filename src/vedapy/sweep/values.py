"""The values of a swept key as written: lists with units, linear and log ranges.

The syntax (``vedapy sweep --vary KEY=VALUES`` and the values of ``vedapy.sweep(vary=...)``):

* a list, ``"1,5,10 GPa"``: a unit after the last value applies to every value written
  without one (``"1 GPa, 500 MPa"`` gives each its own); bare numbers are read in the
  key's GUI unit (as in a config file); words are taken as they are (``"dmt,hertz"``);
* a linear range, ``"start:stop:n"`` (``"100:500:5"``, ``"1:10:4 GPa"``, ``"1 GPa:10 GPa:4"``):
  n values from start to stop, both included (numpy.linspace);
* a log range, ``"start:stop:n:log"`` (``"1:100:3:log GPa"``): n values evenly spaced in
  log(value) (numpy.geomspace): start and stop of the same sign, neither zero;
* for a random or Latin-hypercube design, a range without n: ``"start:stop"`` (uniform) or
  ``"start:stop:log"`` (log-uniform);
* from Python also a list, tuple or array of values (numbers in the key's GUI unit, or
  strings with units).
"""
from __future__ import annotations

import re
from dataclasses import dataclass

from ..config.errors import ConfigError

__all__ = ["Spec", "Range", "parse_spec"]

_NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")
_HEAD = re.compile(r"^\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*(.*?)\s*$")


@dataclass(frozen=True)
class Range:
    """A range as written: its ends (numbers or strings with units), n (None: drawn by a
    random design), linear or log."""

    start: object
    stop: object
    n: int | None
    log: bool


@dataclass(frozen=True)
class Spec:
    """The values of one key as given: ``items`` (a list of config values) or ``range``."""

    key: str
    text: str                      # as the user wrote it (for messages and the stored design)
    items: tuple | None = None
    range: Range | None = None


def _bad(key: str, text: str, why: str) -> ConfigError:
    return ConfigError(f"--vary {key}={text}: {why}; write a list \"1,5,10 GPa\", a linear range "
                       "\"start:stop:n\" (\"100:500:5\") or a log range \"start:stop:n:log\" "
                       "(\"1:100:3:log GPa\")")


def _split_unit(part: str) -> tuple[str, str]:
    """("5", "GPa") for "5 GPa"; ("5", "") for "5"; (part, "") for a word."""
    m = _HEAD.match(part)
    if m is None:
        return part.strip(), ""
    return m.group(1), m.group(2)


def _item(number: str, unit: str, default_unit: str):
    """The config value of one list item: a number, or a string with its unit."""
    unit = unit or default_unit
    if unit:
        return f"{number} {unit}"
    return int(number) if re.fullmatch(r"[+-]?\d+", number) else float(number)


def _word(text: str):
    """A list item that is not a number: a TOML value (true, a quoted string) or the word."""
    from ..config.load import _parse_value
    return _parse_value(text)


def parse_spec(key: str, value) -> Spec:
    """The Spec of `key`'s values (see the module's docstring for the syntax)."""
    if isinstance(value, Spec):
        return value
    if not isinstance(value, str):
        try:
            items = tuple(v.item() if hasattr(v, "item") else v for v in value)
        except TypeError:
            raise _bad(key, repr(value), "expected a string of values or a list of values") from None
        if not items:
            raise _bad(key, "[]", "no values")
        return Spec(key, repr(list(items)), items=items)
    text = value.strip()
    if not text:
        raise _bad(key, repr(value), "no values")
    if ":" in text and not text.startswith(("'", '"')):
        return Spec(key, text, range=_parse_range(key, text))
    parts = [p.strip() for p in text.split(",")]
    if any(not p for p in parts):
        raise _bad(key, text, "an empty value between commas")
    heads = [_split_unit(p) for p in parts]
    default_unit = heads[-1][1] if _NUMBER.match(heads[-1][0]) else ""
    items = []
    for p, (number, unit) in zip(parts, heads):
        items.append(_item(number, unit, default_unit) if _NUMBER.match(number) else _word(p))
    return Spec(key, text, items=tuple(items))


def _parse_range(key: str, text: str) -> Range:
    parts = [p.strip() for p in text.split(":")]
    log = False
    unit = ""
    last = parts[-1]
    m = re.fullmatch(r"log\b\s*(.*)", last)
    if m:                              # ...:log [unit]
        log, unit = True, m.group(1)
        parts = parts[:-1]
    if len(parts) not in (2, 3):
        raise _bad(key, text, f"a range has 2 or 3 parts before an optional ':log' "
                              f"(got {len(parts)})")
    n = None
    if len(parts) == 3:
        number, tail = _split_unit(parts[2])
        if not re.fullmatch(r"\d+", number):
            raise _bad(key, text, f"the number of values n = {parts[2]!r} is not a whole number")
        n = int(number)
        if n < 1:
            raise _bad(key, text, "the range is empty (n = 0): give n >= 1")
        if tail:
            if unit:
                raise _bad(key, text, "two units for the range")
            unit = tail
        parts = parts[:2]
    elif not log:                      # start:stop [unit]
        number, tail = _split_unit(parts[1])
        if tail and _NUMBER.match(number):
            parts[1], unit = number + "", tail
            # a unit after stop applies to start too unless start has its own
    ends = []
    for p in parts:
        number, own = _split_unit(p)
        if not _NUMBER.match(number):
            raise _bad(key, text, f"the range end {p!r} is not a number")
        ends.append(_item(number, own, unit))
    return Range(ends[0], ends[1], n, log)
