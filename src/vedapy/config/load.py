"""Loading configs: TOML files, dicts, result files; ``--set key=value`` overrides."""
from __future__ import annotations

import copy
import tomllib
from pathlib import Path
from typing import Any

from .errors import ConfigError

__all__ = ["load_raw", "apply_overrides", "dumps_toml"]


def load_raw(source: Any) -> dict:
    """The raw config dict from a TOML path, a result file (.nc), TOML text or a dict."""
    if isinstance(source, dict):
        return copy.deepcopy(source)
    path = Path(source)
    if path.suffix == ".nc":
        from ..results.io import read_config_from_result
        return read_config_from_result(path)
    if not path.exists():
        raise ConfigError(f"config file {str(path)!r} does not exist")
    try:
        return tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from None


def _parse_value(text: str) -> Any:
    """A TOML value if it parses as one (number, list, bool, quoted), else the plain string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text.strip().strip('"').strip("'")


def apply_overrides(raw: dict, overrides) -> dict:
    """Apply ``section.key=value`` overrides (dotted keys, TOML or plain values)."""
    out = copy.deepcopy(raw)
    for item in overrides or ():
        if "=" not in item:
            raise ConfigError(f"--set {item!r}: expected key=value, e.g. sample.youngs_modulus=\"5 GPa\"")
        key, value = item.split("=", 1)
        parts = key.strip().split(".")
        node = out
        for p in parts[:-1]:
            node = node.setdefault(p, {})
            if not isinstance(node, dict):
                raise ConfigError(f"--set {key}: {p!r} is not a table")
        node[parts[-1]] = _parse_value(value)
    return out


def _serialisable(value):
    """A Python object given to the API (a custom force function) is recorded by name:
    ``"python:module.qualname"`` (a result made that way is not rerunnable from its file;
    give the force as "file.py:function" for that)."""
    if isinstance(value, dict):
        return {k: _serialisable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_serialisable(v) for v in value]
    if callable(value):
        fn = getattr(value, "py_func", value)
        return f"python:{getattr(fn, '__module__', '?')}.{getattr(fn, '__qualname__', repr(fn))}"
    return value


def dumps_toml(raw: dict) -> str:
    """TOML text of a raw config (tool first, then scalars, then tables)."""
    import tomli_w
    raw = _serialisable(raw)
    ordered = {}
    if "tool" in raw:
        ordered["tool"] = raw["tool"]
    ordered.update({k: v for k, v in raw.items() if k != "tool" and not isinstance(v, dict)})
    ordered.update({k: v for k, v in raw.items() if isinstance(v, dict)})
    return tomli_w.dumps(ordered)
