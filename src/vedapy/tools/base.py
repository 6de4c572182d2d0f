"""What a tool is: a config schema (sections), a protocol over the engine, a figure."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

from pydantic import ValidationError

from ..config.errors import ConfigError, from_validation_error
from ..config.sample import SampleSpec, build_sample
from ..registry import Registry, did_you_mean

__all__ = ["Tool", "ParsedConfig", "TOOLS", "Progress", "unused_setting", "plot_defaults"]


class Progress:
    """Progress reporting and cancellation hook for long runs (no-op by default)."""

    def start(self, total: int, description: str = "") -> None:  # pragma: no cover - trivial
        pass

    def update(self, n: int = 1) -> None:  # pragma: no cover - trivial
        pass

    def close(self) -> None:  # pragma: no cover - trivial
        pass

    def note(self, text: str) -> None:  # pragma: no cover - trivial
        """A line about what the run is doing that is not integration (compiling)."""


@dataclass(frozen=True)
class ParsedConfig:
    """A validated tool configuration: its sections, the sample and the raw input."""

    tool: str
    sections: dict
    sample: SampleSpec | None
    raw: dict

    def __getattr__(self, name: str) -> Any:
        try:
            return self.sections[name]
        except KeyError:
            raise AttributeError(name) from None


@dataclass(frozen=True)
class Tool:
    """A registered VEDA tool."""

    name: str
    summary: str
    sections: dict                      # section name -> pydantic class
    run: Callable                       # run(ParsedConfig, Progress) -> xarray.Dataset
    figure: Callable                    # figure(Dataset) -> matplotlib Figure
    needs_sample: bool = True
    reference: str = ""
    checks: tuple = field(default_factory=tuple)   # callables(ParsedConfig) raising ConfigError
    estimate: Callable | None = None    # estimate(ParsedConfig) -> tools.size.RunSize
    movie: bool = False                 # records the sample surface of a model that resolves it
    # keys of the (shared) section classes that this tool never uses: section -> {key: why};
    # parse rejects them, the config reference lists them (a key unused only with some
    # other settings is warned about by a check instead: unused_setting)
    unused: dict = field(default_factory=dict)
    # what `vedapy plot` draws by default: these variables (those the results have) against
    # plot_x (a result's own 'x_axis' attribute, the approach's output.x_axis, wins)
    plot_variables: tuple = ()
    plot_x: str = ""

    def accepts(self, section: str, key: str) -> bool:
        """Whether the tool takes ``section.key`` (a top-level key of the section)."""
        return key not in self.unused.get(section, {})

    def _reject_unused(self, raw: dict) -> None:
        bad = [f"{name}.{k}: not used by tool {self.name!r}: {why}"
               for name, keys in self.unused.items() if isinstance(raw.get(name), dict)
               for k, why in keys.items() if k in raw[name]]
        if bad:
            raise ConfigError.listing(bad)

    def parse(self, raw: dict) -> ParsedConfig:
        raw = dict(raw)
        tool = raw.pop("tool", self.name)
        if tool != self.name:
            raise ConfigError(f"tool = {tool!r} does not match {self.name!r}")
        allowed = set(self.sections) | ({"sample"} if self.needs_sample else set())
        unknown = [k for k in raw if k not in allowed]
        if unknown:
            raise ConfigError.listing(
                f"{k}: unknown section for tool {self.name!r}{did_you_mean(k, allowed)}; "
                f"sections: {', '.join(sorted(allowed))}" for k in unknown)
        self._reject_unused(raw)
        sections = {}
        for name, cls in self.sections.items():
            table = raw.get(name, {})
            if not isinstance(table, dict):
                raise ConfigError(f"{name}: expected a table, got {table!r}")
            try:
                sections[name] = cls(**table)
            except ValidationError as exc:
                raise from_validation_error(exc, name, cls) from None
        sample = None
        if self.needs_sample:
            if "sample" not in raw:
                raise ConfigError(f"[sample] is missing: tool {self.name!r} needs a tip-sample model")
            sample = build_sample(raw["sample"])
        parsed = ParsedConfig(self.name, sections, sample, {"tool": self.name, **raw})
        for check in self.checks:
            check(parsed)
        return parsed


def unused_setting(cfg: ParsedConfig, key: str, why: str) -> None:
    """Warn (UnusedSettingWarning) that ``key`` (dotted, e.g. "curve.velocity"), if the
    config sets it, has no effect with the run's other settings, and why."""
    node = cfg.raw
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            return
        node = node[part]
    from ..notices import UnusedSettingWarning, warn
    warn(f"{key} = {node!r} has no effect: {why}", UnusedSettingWarning)


TOOLS: Registry[Tool] = Registry("tool")


def plot_defaults(ds) -> tuple[tuple[str, ...], str | None]:
    """(variables, x) that `vedapy plot` draws for the result `ds` by default: those its
    tool declares (Tool.plot_variables, Tool.plot_x; an approach's output.x_axis wins)."""
    tool = ds.attrs.get("tool", "")
    if tool not in TOOLS:
        return (), ds.attrs.get("x_axis") or None
    t = TOOLS.get(tool)
    return t.plot_variables, ds.attrs.get("x_axis") or t.plot_x or None
