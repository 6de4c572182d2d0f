"""An imported config as TOML text: the tables in the order of the hand-written examples,
provenance and the inputs that could not be mapped as comments."""
from __future__ import annotations

from pathlib import Path

import tomli_w

__all__ = ["to_toml", "comment_lines"]

_ORDER = ("cantilever", "excitation", "approach", "curve", "motion", "frequency_sweep", "scan",
          "controller", "lockin", "noise", "feature", "sample", "simulation", "output")


def comment_lines(imported) -> list[str]:
    """The header comments: source, tool, notes, unmapped inputs with reasons, defaults."""
    lines = [f"Imported by `vedapy import-veda` from {Path(imported.path).name} "
             f"(VEDA tool rappture/{imported.veda_tool})."]
    if imported.tool:
        lines.append(f"vedapy tool: {imported.tool}; quantities in VEDA's GUI units.")
    for note in imported.notes:
        lines.append(f"Note: {note}")
    if imported.unmapped:
        lines.append(f"Not mapped ({len(imported.unmapped)}): VEDA inputs vedapy cannot express yet:")
        lines += [f"  {name}: {reason}" for name, reason in imported.unmapped]
    else:
        lines.append("Every active VEDA input is mapped.")
    if imported.defaulted:
        lines.append(f"Taken from the VEDA tool's defaults (the file is silent): "
                     f"{', '.join(imported.defaulted)}")
    if imported.ignored:
        lines.append(f"{len(imported.ignored)} further VEDA inputs are inactive under these settings "
                     "(other models' parameters, plot selections) and were not used.")
    return lines


def _wrap(text: str, width: int = 92) -> list[str]:
    out, line = [], ""
    indent = "    " if text.startswith("  ") else ""
    for word in text.split(" "):
        if line and len(line) + 1 + len(word) > width:
            out.append(line)
            line = indent + word
        else:
            line = f"{line} {word}" if line else word
    out.append(line)
    return out


def to_toml(imported) -> str:
    header = []
    for line in comment_lines(imported):
        header += [f"# {piece}".rstrip() for piece in _wrap(line)]
    if imported.config is None:
        return "\n".join(header) + "\n"
    config = dict(imported.config)
    ordered = {"tool": config.pop("tool")}
    for key in _ORDER:
        if key in config:
            ordered[key] = config.pop(key)
    ordered.update(config)
    body = tomli_w.dumps(ordered)
    return "\n".join(header) + "\n" + body
