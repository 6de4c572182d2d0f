"""The manual's worked examples as TOML configs, by name ``<tool>/<n>``.

Each file carries its provenance (manual section and table, the inputs of VEDA's own
run of it) in its leading comments; ``vedapy examples show NAME`` prints it.
"""
from __future__ import annotations

import tomllib
from importlib import resources

from ..registry import did_you_mean

__all__ = ["names", "load", "text", "summary"]


def _root():
    return resources.files(__name__)


def names() -> list[str]:
    """All example names, e.g. ``am-approach-basic/1``."""
    out = []
    for tool_dir in _root().iterdir():
        if tool_dir.is_dir() and not tool_dir.name.startswith("_"):
            for f in tool_dir.iterdir():
                if f.name.endswith(".toml"):
                    out.append(f"{tool_dir.name}/{f.name[:-5]}")
    return sorted(out, key=lambda n: (n.split("/")[0], int(n.split("/")[1]) if n.split("/")[1].isdigit() else 0))


def text(name: str) -> str:
    """The TOML text of an example (with its provenance comments)."""
    if name not in names():
        raise ValueError(f"unknown example {name!r}{did_you_mean(name, names())}; "
                         f"see `vedapy examples list`")
    tool, n = name.split("/")
    return (_root() / tool / f"{n}.toml").read_text()


def load(name: str) -> dict:
    """The example's config as a dict (the TOML structure), ready for ``vedapy.run``."""
    return tomllib.loads(text(name))


def summary(name: str) -> str:
    """The first comment line of the example (its title)."""
    first = text(name).splitlines()[0]
    return first.lstrip("# ").split(":", 1)[-1].strip()
