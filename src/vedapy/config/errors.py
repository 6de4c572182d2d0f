"""Configuration errors with messages that name the key, the value and the fix."""
from __future__ import annotations

from pydantic import ValidationError

from ..registry import did_you_mean

__all__ = ["ConfigError", "from_validation_error"]


class ConfigError(ValueError):
    """An invalid configuration; the message names every offending key."""


def from_validation_error(exc: ValidationError, prefix: str, model_cls=None) -> ConfigError:
    """Turn a pydantic ValidationError into a ConfigError with dotted key names."""
    lines = []
    known = list(getattr(model_cls, "model_fields", {}) or {})
    for err in exc.errors():
        loc = ".".join(str(p) for p in err["loc"] if not isinstance(p, int) or True)
        key = f"{prefix}.{loc}" if prefix and loc else (prefix or loc)
        if err["type"] == "extra_forbidden":
            last = str(err["loc"][-1])
            hint = did_you_mean(last, known) if len(err["loc"]) == 1 else ""
            allowed = f"; allowed keys: {', '.join(known)}" if known and len(err["loc"]) == 1 else ""
            lines.append(f"{key}: unknown key{hint}{allowed}")
            continue
        msg = err["msg"]
        if msg.startswith("Value error, "):
            msg = msg[len("Value error, "):]
        lines.append(f"{key}: {msg} (got {err.get('input')!r})" if err["type"] != "value_error"
                     else f"{key}: {msg}")
    return ConfigError("invalid configuration:\n  " + "\n  ".join(lines))
