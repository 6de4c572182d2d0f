"""Reading a Rappture run file safely: its ``<input>`` tree flattened to named values,
and Fortran-style numbers.

A Rappture driver (``driver.xml``) or run file (``run.xml``) holds, under ``<input>``,
``<phase id=..>`` / ``<group id=..>`` elements whose leaves are ``<number>``,
``<integer>``, ``<string>``, ``<boolean>`` and ``<choice>`` elements with a ``<current>``
value, in the GUI's units (docs/veda-algorithms.md 6). Each leaf is named here by its ids
joined with dots, ``op.Keq1`` or ``ts.nc.VEHertz.etasampleHertz``; a name that two kinds
share (VEDA's ``sim`` phase has a choice and an integer ``numincycle``) is also kept as
``name:kind``.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["VedaFileError", "RawInputs", "read_inputs", "parse_document", "fortran_float",
           "MAX_BYTES"]

MAX_BYTES = 200 * 2**20        # a run.xml of VEDA's longest example is 2 MB; 200 MB is no VEDA file
_LEAVES = ("number", "integer", "string", "boolean", "choice")


class VedaFileError(ValueError):
    """A file that is not a VEDA (Rappture) file vedapy can read, or one refused as unsafe."""


def parse_document(path):
    """The root element of a VEDA XML file, parsed with defusedxml.

    Raises
    ------
    VedaFileError
        Missing or oversized file, not XML, or XML with a DTD, entity declarations or
        external references (refused whatever they contain: VEDA never writes them).
    """
    from defusedxml import DefusedXmlException
    from defusedxml.ElementTree import fromstring
    from xml.etree.ElementTree import ParseError

    p = Path(path)
    if not p.is_file():
        raise VedaFileError(f"{path}: no such file" if not p.exists() else f"{path}: is not a file")
    size = p.stat().st_size
    if size > MAX_BYTES:
        raise VedaFileError(f"{path}: {size / 2**20:.0f} MiB is far larger than any VEDA file "
                            f"(at most {MAX_BYTES // 2**20} MiB read); is it the right file?")
    data = p.read_bytes()
    try:
        # forbid_dtd: a DTD is where entity bombs and external entities live; VEDA writes none
        return fromstring(data, forbid_dtd=True, forbid_entities=True, forbid_external=True)
    except DefusedXmlException as exc:
        raise VedaFileError(f"{path}: refused: the file declares a DTD, entities or external "
                            f"references ({type(exc).__name__}), which VEDA's files never hold "
                            "and which can expand without bound or read other files") from None
    except ParseError as exc:
        raise VedaFileError(f"{path}: not a readable XML file ({exc})") from None


@dataclass
class RawInputs:
    """The leaves of a run file's ``<input>``: name -> (kind, text of ``<current>``)."""

    path: str
    values: dict = field(default_factory=dict)
    order: list = field(default_factory=list)      # names in file order (first occurrence)

    def has(self, name: str) -> bool:
        return name in self.values

    def phases(self) -> set:
        return {n.split(".")[0] for n in self.order}


def read_inputs(path) -> RawInputs:
    """The input values of a VEDA ``driver.xml`` or ``run.xml``."""
    root = parse_document(path)
    if root.tag != "run":
        raise VedaFileError(f"{path}: not a VEDA file (its root element is <{root.tag}>, a Rappture "
                            "driver.xml or run.xml has <run>)")
    top = root.find("input")
    if top is None:
        raise VedaFileError(f"{path}: has no <input> section: not a VEDA driver.xml or run.xml")
    raw = RawInputs(str(path))
    _walk(top, (), raw)
    if not raw.values:
        raise VedaFileError(f"{path}: its <input> section holds no parameters")
    return raw


def _walk(element, ids, raw: RawInputs) -> None:
    for child in element:
        ident = child.get("id")
        if child.tag in _LEAVES and ident is not None:
            current = child.find("current")
            if current is None:
                continue                # a parameter without a value: the tool's default applies
            name = ".".join(ids + (ident,))
            text = (current.text or "").strip()
            if name not in raw.values:
                raw.values[name] = (child.tag, text)
                raw.order.append(name)
            raw.values[f"{name}:{child.tag}"] = (child.tag, text)
        elif child.tag in ("phase", "group") and ident is not None:
            _walk(child, ids + (ident,), raw)


# gfortran's E format drops the E when the exponent has three digits: 1.234-105, 5.0+100
_FORTRAN = re.compile(r"^\s*([+-]?(?:\d+\.?\d*|\.\d+))([+-]\d{2,4})\s*$")


def fortran_float(text: str) -> float:
    """A number as Fortran writes it: ``3.49E+001``, ``1.0D-03``, and ``1.234-105`` (an E
    format whose three-digit exponent took the E's place).

    Raises
    ------
    ValueError
        Not a number in any of these forms.
    """
    s = text.strip()
    try:
        return float(s)
    except ValueError:
        pass
    t = s.replace("D", "E").replace("d", "e")
    try:
        return float(t)
    except ValueError:
        pass
    m = _FORTRAN.match(t)
    if m:
        return float(f"{m.group(1)}e{m.group(2)}")
    low = s.lower()
    if low in ("nan", "+nan", "-nan", "infinity", "-infinity", "+infinity"):
        return float(low.replace("infinity", "inf"))
    raise ValueError(f"{text!r} is not a number")


def is_finite_number(text: str) -> bool:
    try:
        return math.isfinite(fortran_float(text))
    except ValueError:
        return False
