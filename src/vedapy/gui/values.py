"""Between a config's values (the TOML structure) and the text a form field shows.

Pure functions, no Panel: a quantity is shown as its number(s) and a unit chosen beside
them ("350" and "kHz" for ``"350 kHz"``); what the user types is written back as the
config would hold it. Nothing here checks a value: vedapy's config validation does.
"""
from __future__ import annotations

import re
import tomllib
from typing import Any

from ..units import from_si, to_si

__all__ = ["split_quantity", "join_quantity", "convert_numbers", "literal_text", "parse_literal",
           "get_path", "set_path"]

_NUMBER = re.compile(r"^\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*$")
_WITH_UNIT = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.+?)\s*$")


def _is_number(text: str) -> bool:
    return bool(_NUMBER.match(text))


def split_quantity(value: Any, gui_unit: str, units: tuple) -> tuple[str, str]:
    """(text, unit) shown for a quantity value: ``"350 kHz"`` -> ("350", "kHz"); a bare
    number is in the GUI unit; a list shows its numbers comma-separated when they share
    one unit; anything else (``"auto"``, units not offered) is shown as written."""
    items = list(value) if isinstance(value, (list, tuple)) else [value]
    parts, seen = [], set()
    for item in items:
        if isinstance(item, bool) or item is None:
            return literal_text(value), gui_unit
        if isinstance(item, (int, float)):
            parts.append(repr(item) if isinstance(item, float) else str(item))
            seen.add(gui_unit)
            continue
        m = _WITH_UNIT.match(str(item))
        if m and (m.group(2) in units or (not units and m.group(2) == gui_unit)):
            parts.append(m.group(1))
            seen.add(m.group(2))
        else:
            parts.append(str(item))
            seen.add(None)
    if len(seen) == 1 and None not in seen:
        return ", ".join(parts), seen.pop()
    return ", ".join(str(i) for i in items), gui_unit


def join_quantity(text: str, unit: str, is_list: bool = False) -> Any:
    """The config value of what a quantity field shows: each bare number gets `unit`
    ("350", "kHz" -> "350 kHz"; dimensionless: the number), other words are kept as
    typed ("auto", "2 um"); several comma-separated values, or a list field, give a list.
    Empty text: None (the key is left out: its default applies)."""
    text = text.strip()
    if not text:
        return None
    items = [t.strip() for t in text.strip("[]").split(",")] if ("," in text or text.startswith("[")) else [text]
    out = []
    for item in items:
        if _is_number(item):
            number = float(item) if any(c in item for c in ".eE") else int(item)
            out.append(f"{item} {unit}" if unit else number)
        else:
            out.append(item.strip('"').strip("'"))
    return out if len(out) > 1 or (is_list and "," in text) else out[0]


def convert_numbers(text: str, old: str, new: str) -> str:
    """The numbers of `text` in unit `old` written in unit `new` (the unit selector)."""
    def one(item: str) -> str:
        if not _is_number(item) or not old or not new:
            return item
        return f"{from_si(to_si(float(item), old, plausible=False), new):.6g}"
    return ", ".join(one(t.strip()) for t in text.split(",")) if text.strip() else text


def literal_text(value: Any) -> str:
    """A value as TOML writes it (the text of a plain field): 500, 1e-08, [2, 7], "auto"."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return value
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_inner(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {_inner(v)}" for k, v in value.items()) + " }"
    return repr(value) if isinstance(value, float) else str(value)


def _inner(value: Any) -> str:
    return f'"{value}"' if isinstance(value, str) else literal_text(value)


def parse_literal(text: str) -> Any:
    """A TOML value if `text` is one (500, [2, 7], { ... }, true), else the plain text; empty
    text: None (the key is left out)."""
    text = text.strip()
    if not text:
        return None
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text.strip('"').strip("'")


def get_path(raw: dict, path: tuple, default: Any = None) -> Any:
    node = raw
    for p in path:
        if not isinstance(node, dict) or p not in node:
            return default
        node = node[p]
    return node


def set_path(raw: dict, path: tuple, value: Any) -> None:
    """Set `path` of `raw` to `value`; None removes the key (and tables left empty)."""
    if value is None:
        nodes = [raw]
        for p in path[:-1]:
            nxt = nodes[-1].get(p)
            if not isinstance(nxt, dict):
                return
            nodes.append(nxt)
        nodes[-1].pop(path[-1], None)
        for node, key in zip(reversed(nodes[:-1]), reversed(path[:-1])):
            if node.get(key) == {}:
                node.pop(key)
        return
    node = raw
    for p in path[:-1]:
        if not isinstance(node.get(p), dict):
            node[p] = {}
        node = node[p]
    node[path[-1]] = value
