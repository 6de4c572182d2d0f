"""The one entry point: ``vedapy.run(config) -> xarray.Dataset``."""
from __future__ import annotations

import re

from typing import TYPE_CHECKING, Any

from . import __version__
from .config.load import apply_overrides, dumps_toml, load_raw
from .config.errors import ConfigError, show_value
from .registry import did_you_mean
from .tools import TOOLS, ParsedConfig, Progress
from .tools.size import check_run_size

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["run", "parse", "progress_sink"]


class ProgressBar(Progress):
    """A tqdm progress bar in drive cycles (tqdm.auto: a widget in a notebook)."""

    def __init__(self, auto: bool = True, **options):
        self.auto, self.options, self.bar, self._ticker = auto, options, None, None

    def start(self, total, description=""):
        if self.auto:
            from tqdm.auto import tqdm
        else:
            from tqdm import tqdm
        self.close()
        self.bar = tqdm(total=total, desc=description, unit="cycle", unit_scale=True,
                        bar_format="{l_bar}{bar}| {n:,.0f}/{total:,.0f} cycles [{elapsed}<{remaining}]",
                        **self.options)

    def update(self, n=1):
        if self.bar is not None:
            self.bar.update(n)

    def close(self):
        self._end_note()
        if self.bar is not None:
            self.bar.close()
            self.bar = None

    def note(self, text):
        """A line about work that is not integration (compiling). On a terminal a line that
        ends in "..." counts the seconds at its end until the next note replaces it: one
        line, ``vedapy: compiling the engine (...) ... 12 s``, then ``... compiled in 40 s``."""
        import sys
        file = self.options.get("file", sys.stderr)
        self._end_note()
        isatty = getattr(file, "isatty", None)
        if text.endswith("...") and isatty is not None and isatty():
            self._ticker = _Ticker(text, file)
        else:
            print(text, file=file, flush=True)

    def _end_note(self):
        ticker = getattr(self, "_ticker", None)
        if ticker is not None:
            ticker.end()
            self._ticker = None


class _Ticker:
    """A terminal line ``TEXT N s`` rewritten every second until ``end`` clears it."""

    def __init__(self, text, file):
        import threading
        import time
        self.text, self.file, self.start = text, file, time.perf_counter()
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        import shutil
        import time
        while True:
            seconds = f" {time.perf_counter() - self.start:.0f} s"
            # shortened to the terminal's width: a line that wraps could not be rewritten
            width = shutil.get_terminal_size((80, 24)).columns - 1
            text = self.text if len(self.text) + len(seconds) <= width else \
                self.text[:max(0, width - len(seconds) - 4)] + " ..."
            self.file.write(f"\r{text}{seconds}")
            self.file.flush()
            if self.stop.wait(1.0):
                return

    def end(self):
        self.stop.set()
        self.thread.join()
        self.file.write("\r\x1b[K")       # (the line is cleared: the next note takes its place)
        self.file.flush()


def progress_sink(progress) -> Progress:
    """The Progress a tool reports to: ``True`` -> a bar, ``None``/``False`` -> none."""
    if progress is True:
        return ProgressBar()
    if progress is None or progress is False:
        return Progress()
    if not all(callable(getattr(progress, m, None)) for m in ("start", "update", "close")):
        raise TypeError(f"progress: expected True, False or an object with start(total, description), "
                        f"update(n) and close() methods, got {progress!r}")
    return progress


# a second "section.key=" after whitespace: several overrides written as one string
_SEVERAL_OVERRIDES = re.compile(r"\s+[A-Za-z_][\w-]*(?:\.[A-Za-z_][\w-]*)+\s*=")


def _split(text: str) -> list[str]:
    """The overrides a string of several holds, split where each key starts."""
    starts = [0] + [m.start() + len(m.group(0)) - len(m.group(0).lstrip()) for m in _SEVERAL_OVERRIDES.finditer(text)]
    return [text[a:b].strip() for a, b in zip(starts, starts[1:] + [len(text)])]


def parse(config: Any, overrides=()) -> ParsedConfig:
    """Validate a config (path, result file, dict or ParsedConfig) for its tool."""
    if isinstance(overrides, str):
        several = _SEVERAL_OVERRIDES.findall(overrides)
        if several:
            raise ConfigError(f"overrides = {overrides!r} holds more than one override (one string is one "
                              f"key=value); pass a list, e.g. [{', '.join(repr(o) for o in _split(overrides))}]")
        overrides = (overrides,)
    elif not all(isinstance(o, str) for o in overrides or ()):
        raise ConfigError(f"overrides: expected \"section.key=value\" strings, got {overrides!r}")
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
    if "continuation" in raw:
        raise ConfigError("[continuation] is the section of `vedapy continue` (vedapy.continuation."
                          "run_continuation), which continues this config's periodic orbits; "
                          "`vedapy run` runs the config without it")
    return TOOLS.get(name).parse(raw)


def run(config: Any, *, overrides=(), progress: "Progress | bool | None" = None,
        allow_long_run: bool = False) -> xr.Dataset:
    """Run a simulation and return its results (SI units, standard names).

    Parameters
    ----------
    config : str | Path | dict | ParsedConfig
        A TOML file, a result file (reruns its stored config), the TOML structure as a
        dict (e.g. ``vedapy.examples.load("am-approach-basic/1")``) or a parsed config.
    overrides : str or sequence of str
        ``"section.key=value"`` changes applied before validation (one string or several).
    progress : bool or Progress, optional
        ``True`` shows a progress bar (tqdm.auto: a widget in Jupyter, text in a
        terminal); or an object with ``start(total, description)``, ``update(n)`` and
        ``close()`` (tools.Progress) that receives the drive cycles done.
    allow_long_run : bool
        Run even if the run is estimated to be long or large (as the config's
        ``simulation.allow_long_run = true``; a run that cannot fit in memory is refused).

    Returns
    -------
    xarray.Dataset
        Carries the full input config (attribute ``config``, TOML text), the vedapy
        version and the run status.

    Raises
    ------
    ConfigError
        For an invalid config, and for a run estimated to exceed the machine's memory, or
        to take more than 10 minutes or 2 GiB unless ``simulation.allow_long_run = true``.
    SimulationError
        For a simulation that cannot proceed (the message says why and what to change).
    """
    parsed = parse(config, overrides)
    tool = TOOLS.get(parsed.tool)
    if tool.estimate is not None:
        sim = parsed.sections.get("simulation")
        confirmed = allow_long_run or bool(getattr(sim, "allow_long_run", False))
        check_run_size(tool.estimate(parsed), confirmed=confirmed)
    sink = progress_sink(progress)
    try:
        ds = tool.run(parsed, sink)
    finally:
        sink.close()
    ds.attrs.update({"config": dumps_toml(parsed.raw), "vedapy_version": __version__,
                     "status": "complete", "tool": parsed.tool})
    return ds
