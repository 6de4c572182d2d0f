"""Checking a config as the user edits it: vedapy's own validation (``vedapy.parse``), its
messages placed at the fields they name."""
from __future__ import annotations

import re
import warnings

__all__ = ["check_config", "errors_by_key", "server_file_keys", "SERVER_FILE_KEYS"]

_PREFIX = "invalid configuration:"
# a message starts with the dotted key it is about: "cantilever.k = -40 N/m is out of range"
_KEY = re.compile(r"^\s*([A-Za-z_][\w-]*(?:\.[A-Za-z_][\w-]*)*)(?:\[\d+\])*(?=\s*=|:|\s|$)")


def errors_by_key(message: str) -> dict[str, str]:
    """The lines of a ConfigError's message by the dotted key each names ('' for a line
    that names none)."""
    text = message[len(_PREFIX):] if message.startswith(_PREFIX) else message
    out: dict[str, str] = {}
    for line in (ln.strip() for ln in text.strip().splitlines()):
        if not line:
            continue
        m = _KEY.match(line)
        key = m.group(1) if m and "." in m.group(1) else ""
        out[key] = f"{out[key]}\n{line}" if key in out else line
    return out


# Keys whose value names a file (or a Python module) on the machine that runs the config:
# read, or imported and called, while the config is validated (Attard's pressure law too:
# "file.py:function" or "module:function"). A GUI served to a browser
# takes none of them: nothing a user types becomes a path on the server, and no code is
# imported for it. (table kind -> keys; "height_map" is the section, the others a model.)
SERVER_FILE_KEYS = {"height_map": ("file", "material_file"), "custom": ("force",),
                    "custom-table": ("table",), "attard": ("pressure",)}


def server_file_keys(raw, path: tuple = ()) -> list[str]:
    """The dotted keys of `raw` (any depth: [sample], [feature.sample] ...) whose values
    name files or modules on the machine that runs it (SERVER_FILE_KEYS)."""
    if not isinstance(raw, dict):
        return []
    kinds = [path[-1]] if path else []
    if isinstance(raw.get("model"), str):
        kinds.append(raw["model"])
    found = [".".join(path + (k,)) for kind in kinds for k in SERVER_FILE_KEYS.get(kind, ()) if k in raw]
    for k, v in raw.items():
        found += server_file_keys(v, path + (k,))
    return found


def check_config(raw: dict, files_allowed: bool = True) -> tuple[dict[str, str], list[str]]:
    """({dotted key: message}, [warnings]) of `raw` by vedapy.parse: empty when valid.
    With `files_allowed` False (a served GUI), a key that names a file or module on the
    server is an error, and the config is not validated (validation would read it)."""
    from ..api import parse
    if not files_allowed:
        named = server_file_keys(raw)
        if named:
            return {k: (f"{k}: names a file or Python module on the server, which the GUI served "
                        "to a browser does not read or import; give the values themselves (e.g. "
                        "height_map.heights), or run this config with `vedapy run` or in Jupyter "
                        "(vedapy.gui.app())") for k in named}, []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            parse(raw)
            errors = {}
        except ValueError as exc:          # ConfigError (a ValueError)
            errors = errors_by_key(str(exc))
        except Exception as exc:  # noqa: BLE001 - a check that fails is shown, never a traceback
            errors = {"": f"{type(exc).__name__}: {exc}"}
    notes = [str(w.message) for w in caught if "vedapy" in type(w.message).__module__]
    return errors, notes
