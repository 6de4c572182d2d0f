"""The one entry point: ``vedapy.run(config) -> xarray.Dataset``."""
from __future__ import annotations

from typing import Any

import xarray as xr

from . import __version__
from .config.load import apply_overrides, dumps_toml, load_raw
from .config.errors import ConfigError, show_value
from .registry import did_you_mean
from .tools import TOOLS, ParsedConfig, Progress

__all__ = ["run", "parse"]


def parse(config: Any, overrides=()) -> ParsedConfig:
    """Validate a config (path, result file, dict or ParsedConfig) for its tool."""
    if isinstance(config, ParsedConfig):
        if overrides:
            config = config.raw
        else:
            return config
    raw = apply_overrides(load_raw(config), overrides)
    name = raw.get("tool")
    if name is None:
        raise ConfigError(f"the config names no tool; set tool = one of: {', '.join(TOOLS.names())}")
    if not isinstance(name, str) or name not in TOOLS:
        raise ConfigError(f"tool = {show_value(name)} is not a known tool"
                          f"{did_you_mean(str(name), TOOLS.names())}; known: {', '.join(TOOLS.names())}")
    return TOOLS.get(name).parse(raw)


def run(config: Any, *, overrides=(), progress: Progress | None = None) -> xr.Dataset:
    """Run a simulation and return its results (SI units, standard names).

    Parameters
    ----------
    config : str | Path | dict | ParsedConfig
        A TOML file, a result file (reruns its stored config), the TOML structure as a
        dict (e.g. ``vedapy.examples.load("am-approach-basic/1")``) or a parsed config.
    overrides : sequence of str
        ``"section.key=value"`` changes applied before validation.
    progress : Progress, optional
        Receives progress updates (the CLI passes a progress bar).

    Returns
    -------
    xarray.Dataset
        Carries the full input config (attribute ``config``, TOML text), the vedapy
        version and the run status.
    """
    parsed = parse(config, overrides)
    tool = TOOLS.get(parsed.tool)
    ds = tool.run(parsed, progress)
    ds.attrs.update({"config": dumps_toml(parsed.raw), "vedapy_version": __version__,
                     "status": "complete", "tool": parsed.tool})
    return ds
