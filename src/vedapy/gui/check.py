"""Checking a config as the user edits it: vedapy's own validation (``vedapy.parse``), its
messages placed at the fields they name."""
from __future__ import annotations

import re
import warnings

__all__ = ["check_config", "errors_by_key"]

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


def check_config(raw: dict) -> tuple[dict[str, str], list[str]]:
    """({dotted key: message}, [warnings]) of `raw` by vedapy.parse: empty when valid."""
    from ..api import parse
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
