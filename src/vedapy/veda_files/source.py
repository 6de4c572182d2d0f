"""A VEDA input file as the mapping reads it: values by VEDA's name, in VEDA's GUI units,
the tool's default where the file is silent, and a record of what became of each one."""
from __future__ import annotations

import re
from dataclasses import dataclass, field

from ..units import from_si, to_si
from .defaults import DEFAULTS
from .inputs import RawInputs, VedaFileError, fortran_float

__all__ = ["Source", "fmt"]

_TRUE = {"yes", "on", "true", "1"}
_FALSE = {"no", "off", "false", "0", "of"}     # "of": a typo VEDA's own example files hold


def fmt(x: float) -> str:
    """A number as a config writes it: 12 significant digits, no trailing noise."""
    text = f"{x:.12g}"
    return text


@dataclass
class Source:
    """The inputs of one file for one VEDA tool (``veda_tool``: dac, adac, scanbasic ...)."""

    raw: RawInputs
    veda_tool: str
    used: set = field(default_factory=set)
    defaulted: list = field(default_factory=list)
    unmapped: list = field(default_factory=list)     # (VEDA name, reason)
    mapped: dict = field(default_factory=dict)       # VEDA name -> vedapy key(s)
    notes: list = field(default_factory=list)

    # ---- reading ---------------------------------------------------------------------
    def text(self, name: str, kind: str | None = None) -> str:
        """The ``<current>`` text of `name` (``kind`` picks one of two leaves that share
        a name), or the tool's default when the file is silent."""
        key = f"{name}:{kind}" if kind else name
        self.used.add(name)
        if key in self.raw.values:
            return self.raw.values[key][1]
        table = DEFAULTS.get(self.veda_tool, {})
        if key in table:
            if key not in self.defaulted:
                self.defaulted.append(key)
            return table[key]
        raise VedaFileError(f"{self.raw.path}: the file has no value for VEDA's {key} and "
                            f"vedapy knows no default of the {self.veda_tool} tool for it; add "
                            f"<current> to it (VEDA's GUI writes every input)")

    def present(self, name: str) -> bool:
        return name in self.raw.values

    def flag(self, name: str) -> bool:
        t = self.text(name).lower()
        if t in _TRUE:
            return True
        if t in _FALSE:
            return False
        raise VedaFileError(f"{self.raw.path}: VEDA's {name} = {t!r} is not yes or no")

    def choice(self, name: str, kind: str | None = None) -> str:
        t = self.text(name, kind)
        try:        # "2" and "2.0" are the same option
            v = fortran_float(t)
            return str(int(v)) if v == int(v) else t
        except ValueError:
            return t

    def num(self, name: str, unit: str = "", kind: str | None = None) -> float:
        """A number in `unit` (VEDA's GUI unit of `name`); a value written with its own
        unit, as Rappture allows ("350kHz"), is converted through vedapy's unit layer."""
        return self._number(self.text(name, kind), name, unit)

    def integer(self, name: str, kind: str | None = None) -> int:
        v = self.num(name, "", kind)
        if v != int(v):
            raise VedaFileError(f"{self.raw.path}: VEDA's {name} = {v!r} is not a whole number")
        return int(v)

    def numlist(self, name: str, unit: str = "") -> list[float]:
        """A comma-separated list (VEDA's per-mode strings: "0.036, 1.4")."""
        t = self.text(name)
        items = [s for s in re.split(r"[,;\s]+", t.strip()) if s]
        if not items:
            raise VedaFileError(f"{self.raw.path}: VEDA's {name} is empty; give one value per mode")
        return [self._number(s, name, unit) for s in items]

    def _number(self, text: str, name: str, unit: str) -> float:
        try:
            return fortran_float(text)
        except ValueError:
            pass
        try:
            si = to_si(text, unit or "", name=f"VEDA's {name}", plausible=False)
        except ValueError as exc:
            raise VedaFileError(f"{self.raw.path}: {exc}") from None
        return from_si(si, unit) if unit else si

    # ---- recording -------------------------------------------------------------------
    def maps(self, name: str, key: str) -> None:
        self.used.add(name)
        self.mapped.setdefault(name, key)

    def cannot(self, name: str, reason: str) -> None:
        """`name` is active in this file but vedapy has no counterpart: kept as a comment."""
        self.used.add(name)
        if all(n != name for n, _ in self.unmapped):
            self.unmapped.append((name, reason))

    def inactive(self, *names: str) -> None:
        """Read to decide, but without effect under the file's other choices."""
        self.used.update(names)
