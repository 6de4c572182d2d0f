"""Loading configs: TOML files, dicts, result files; ``--set key=value`` overrides."""
from __future__ import annotations

import copy
import tomllib
from pathlib import Path
from typing import Any

from .errors import ConfigError

__all__ = ["load_raw", "apply_overrides", "dumps_toml"]


HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"     # the first bytes of a NetCDF4 (HDF5) file


def load_raw(source: Any) -> dict:
    """The raw config dict from a TOML path, a result file (.nc) or a dict.

    A file is recognised by its content (a result file is HDF5, whatever its name); a
    missing file, a folder, an unreadable, binary or non-UTF-8 file and invalid TOML are
    ConfigErrors that name the file.
    """
    if isinstance(source, dict):
        return copy.deepcopy(source)
    if not isinstance(source, (str, Path)):
        raise ConfigError(f"config: expected a file path, a dict or a parsed config, got "
                          f"{type(source).__name__}")
    path = Path(source)
    if not path.exists():
        raise ConfigError(f"config file {str(path)!r} does not exist")
    if path.is_dir():
        raise ConfigError(f"{str(path)!r} is a folder, not a config file (TOML or a result .nc)")
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ConfigError(f"cannot read {str(path)!r}: {exc.strerror or exc}") from None
    if data.startswith(HDF5_SIGNATURE):
        from ..results.io import read_config_from_result
        try:
            return read_config_from_result(path)
        except OSError as exc:     # (h5py: a damaged or truncated file)
            raise ConfigError(f"{str(path)!r} is not a readable result file: {exc}") from None
    if path.suffix.lower() == ".nc":
        raise ConfigError(f"{str(path)!r} is not a NetCDF4 result file (it does not start with the "
                          "HDF5 signature): truncated, or another format")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigError(f"{str(path)!r} is not a text file (not UTF-8): a config is a TOML "
                          "text file, a result a .nc file") from None
    if "\x00" in text:
        raise ConfigError(f"{str(path)!r} is a binary file, not a TOML config")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{str(path)!r} is not valid TOML: {exc}") from None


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
    give the force as "file.py:function" for that); a NumPy array (a height map) as its
    nested lists of values."""
    if isinstance(value, dict):
        return {k: _serialisable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_serialisable(v) for v in value]
    if hasattr(value, "__array__") and hasattr(value, "tolist"):    # a NumPy array (a height map)
        return value.tolist()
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
