"""A sweep's plan: its axes, every run's resolved config, key and noise seed, all
validated before any run starts.

Designs:

* ``grid`` (the default): each varied key is an axis (its own dimension, named by the
  key's last part); axes are crossed (every combination, the first key outermost);
  ``zip`` groups keys that step together along one dimension (named by the group's first
  key; the others are coordinates on it); their value lists must have the same length.
* ``random`` and ``lhs`` (Latin hypercube, scipy.stats.qmc): ``samples`` points drawn with
  ``seed`` in the box of the keys' ranges (``start:stop``, ``start:stop:log`` for
  log-uniform), along one dimension ``design_point`` with each key a coordinate on it.

A run's key is a hash of its resolved config (TOML text) and the vedapy version: a store
holds each run under its key, so a resumed sweep knows which runs it has. A run's noise
seed (tools with ``[noise]`` and noise on) is derived from the sweep's seed and the run's
config, so any run can be rerun alone (its config is stored) with the same noise.
"""
from __future__ import annotations

import copy
import hashlib
import itertools
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import __version__
from ..config.errors import ConfigError, show_value
from ..config.load import apply_overrides, dumps_toml, load_raw
from ..registry import did_you_mean
from .fields import NOT_FOUND, field_unit, resolve
from .values import Range, Spec, parse_spec

__all__ = ["Axis", "Run", "Plan", "plan_sweep", "DESIGNS", "RESERVED", "set_key", "derived_seed"]

DESIGNS = ("grid", "random", "lhs")
DESIGN_DIM = "design_point"
RESERVED = ("run_status", "run_key", "run_message", "run_seconds", "noise_seed", DESIGN_DIM)
MAX_ERRORS = 5            # problems listed at once


@dataclass(frozen=True)
class Axis:
    """One dimension of the design: its keys (several when zipped) and their config
    values along it."""

    dim: str
    keys: tuple
    values: dict          # key -> tuple of config values (one per position)
    names: dict           # key -> coordinate name (the first key's is `dim`)

    @property
    def size(self) -> int:
        return len(next(iter(self.values.values())))


@dataclass(frozen=True)
class Run:
    """One run of the sweep."""

    index: int            # position in the flattened design (C order of the axes)
    position: tuple       # index along each axis
    settings: dict        # key -> config value
    raw: dict             # the resolved config
    key: str              # hash of the resolved config and the vedapy version
    noise_seed: int | None = None
    seconds: float = float("nan")     # the tool's size estimate

    def describe(self) -> str:
        return ", ".join(f"{k} = {show_value(v)}" for k, v in self.settings.items())


@dataclass
class Plan:
    """A validated sweep: base config, axes, runs, coordinates (parsed SI values)."""

    base: dict
    tool: str
    axes: list
    runs: list
    coords: dict                      # key -> numpy array along its axis
    units: dict                       # key -> SI unit of its coordinate (None: not a quantity)
    design: dict                      # how it was asked for (stored with the results)
    seed: int
    has_noise: bool = False
    warnings: list = field(default_factory=list)

    @property
    def shape(self) -> tuple:
        return tuple(a.size for a in self.axes)

    @property
    def dims(self) -> tuple:
        return tuple(a.dim for a in self.axes)


def set_key(raw: dict, key: str, value: Any) -> dict:
    """`raw` with dotted `key` set to `value` (tables created as needed), in place."""
    parts = key.split(".")
    node = raw
    for p in parts[:-1]:
        node = node.setdefault(p, {})
        if not isinstance(node, dict):
            raise ConfigError(f"--vary {key}: {p!r} is not a table in the config")
    node[parts[-1]] = value
    return raw


def derived_seed(sweep_seed: int, config_text: str) -> int:
    """The noise seed of a run: a hash of the sweep's seed and the run's config (its
    noise seed left out), in [0, 2^63)."""
    digest = hashlib.sha256(f"vedapy-sweep-noise\0{int(sweep_seed)}\0{config_text}".encode()).digest()
    return int.from_bytes(digest[:8], "little") >> 1


def run_key(raw: dict) -> str:
    """A run's key: hash of its resolved config and the vedapy version."""
    return hashlib.sha256(f"{dumps_toml(raw)}\0vedapy {__version__}".encode()).hexdigest()[:20]


def _si_name(unit: str) -> str:
    """The SI unit of GUI unit `unit`, as results write units ('Pa', 'm', 'Hz', '1')."""
    from ..units import plausible_range, si_unit_of
    if unit in ("", "1"):
        return "1"
    row = plausible_range(unit)
    return row[0].replace("*", " ") if row else si_unit_of(unit)


def _config_number(si: float, unit: str | None):
    """A value computed in SI as a config value: a string with its SI unit (exact), a
    number for dimensionless keys and plain numbers (an integer when it is one)."""
    if unit:
        return f"{si!r} {_si_name(unit)}"
    if float(si).is_integer() and unit is None:
        return int(si)
    return float(si)


def _range_ends(key: str, rng: Range, unit: str | None, text: str) -> tuple[float, float]:
    from ..units import to_si
    ends = []
    for end in (rng.start, rng.stop):
        if unit is None:
            if isinstance(end, str):
                raise ConfigError(f"--vary {key}={text}: {key} is not a quantity with a unit; give "
                                  "its range as plain numbers")
            ends.append(float(end))
            continue
        try:
            ends.append(to_si(end, unit, name=key))
        except ValueError as exc:
            raise ConfigError(f"--vary {key}={text}: {exc}") from None
    lo, hi = ends
    if rng.log and (lo == 0 or hi == 0 or (lo < 0) != (hi < 0)):
        raise ConfigError(f"--vary {key}={text}: a log range needs start and stop of the same sign, "
                          f"neither zero (got {show_value(rng.start)} and {show_value(rng.stop)})")
    return lo, hi


def _grid_values(spec: Spec, unit: str | None) -> tuple:
    if spec.items is not None:
        return spec.items
    rng = spec.range
    if rng.n is None:
        raise ConfigError(f"--vary {spec.key}={spec.text}: a range on a grid needs the number of "
                          "values: start:stop:n (a range without n is for --design random or lhs)")
    lo, hi = _range_ends(spec.key, rng, unit, spec.text)
    if rng.n > 1 and lo == hi:
        raise ConfigError(f"--vary {spec.key}={spec.text}: the range is empty (start = stop) but asks "
                          f"for {rng.n} values")
    si = np.geomspace(lo, hi, rng.n) if rng.log else np.linspace(lo, hi, rng.n)
    return tuple(_config_number(float(v), unit) for v in si)


def _drawn_values(specs: list, units: dict, design: str, samples: int, seed: int) -> dict:
    """Values of a random or Latin-hypercube design: `samples` points in the keys' box."""
    from scipy.stats import qmc
    d = len(specs)
    for s in specs:
        if s.range is None or s.range.n is not None:
            raise ConfigError(f"--vary {s.key}={s.text}: a {design} design draws from ranges "
                              "start:stop (or start:stop:log for log-uniform), without n and without "
                              "lists; the number of points is --samples")
    if design == "lhs":
        u = qmc.LatinHypercube(d=d, seed=np.random.default_rng(seed)).random(samples)
    else:
        u = np.random.default_rng(seed).random((samples, d))
    out = {}
    for j, s in enumerate(specs):
        lo, hi = _range_ends(s.key, s.range, units[s.key], s.text)
        if lo == hi:
            raise ConfigError(f"--vary {s.key}={s.text}: the range is empty (start = stop)")
        if s.range.log:
            v = np.sign(lo) * np.exp(np.log(abs(lo)) + u[:, j] * (np.log(abs(hi)) - np.log(abs(lo))))
        else:
            v = lo + u[:, j] * (hi - lo)
        out[s.key] = tuple(_config_number(float(x), units[s.key]) for x in v)
    return out


def _dim_names(keys: list) -> dict:
    """Each key's name in the results: its last part; the full key with '_' for '.' where
    two keys share a last part or the name is one the sweep uses itself."""
    last = [k.rsplit(".", 1)[-1] for k in keys]
    out = {}
    for k, name in zip(keys, last):
        out[k] = k.replace(".", "_") if last.count(name) > 1 or name in RESERVED else name
    return out


class _RememberedParses:
    """A tool whose ``parse`` remembers each config it parsed (by its TOML text), with the
    warnings it gave: planning parses the same config several times (a value alone, the
    run, its coordinate) and a parse costs tens of milliseconds (units through pint)."""

    def __init__(self, tool):
        self._tool, self._parsed = tool, {}

    def __getattr__(self, name):
        return getattr(self._tool, name)

    def parse(self, raw: dict):
        text = dumps_toml(raw)
        if text not in self._parsed:
            with warnings.catch_warnings(record=True) as seen:
                warnings.simplefilter("always")
                try:
                    self._parsed[text] = (self._tool.parse(raw), None, list(seen))
                except ConfigError as exc:
                    self._parsed[text] = (None, exc, list(seen))
        parsed, error, seen = self._parsed[text]
        for w in seen:                 # (as the parse gave them: the caller filters them)
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
        if error is not None:
            raise error
        return parsed


def _parse_run(tool, raw: dict, what: str):
    try:
        return tool.parse(raw)
    except ConfigError as exc:
        text = str(exc)
        if text.startswith("invalid configuration:"):
            text = text[len("invalid configuration:"):].strip()
        raise ConfigError(f"sweep run with {what}: {text}") from None


def _parse_value(tool, base: dict, key: str, value, where: str):
    """The base config with `key` set to `value`, parsed; an error names key and value."""
    trial = set_key(copy.deepcopy(base), key, value)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            return tool.parse(trial)
        except ConfigError as exc:
            text = str(exc)
            if text.startswith("invalid configuration:"):
                text = text[len("invalid configuration:"):].strip()
            raise ConfigError(f"--vary {key} = {show_value(value)}{where}: {text}") from None


def _invalid(problems: list) -> ConfigError:
    if len(problems) == 1:
        return ConfigError(f"invalid sweep (no run was started): {problems[0]}")
    more = len(problems) - MAX_ERRORS
    lines = problems[:MAX_ERRORS] + ([f"... and {more} more"] if more > 0 else [])
    return ConfigError("invalid sweep (no run was started):\n  " + "\n  ".join(lines))


def _base_raw(config, overrides) -> dict:
    from ..tools import ParsedConfig
    if isinstance(overrides, str):
        overrides = (overrides,)
    if isinstance(config, ParsedConfig):
        config = config.raw
    return apply_overrides(load_raw(config), overrides or ())


def plan_sweep(config, vary: dict, *, zip=(), design: str = "grid", samples: int | None = None,
               seed: int = 0, overrides=(), allow_long_run: bool = False) -> Plan:
    """Validate a sweep and resolve every run (see the module's docstring).

    Raises ConfigError for an unknown key, a value of the wrong unit or out of range, an
    empty range, zipped lists of different lengths, a run estimated to be too long (unless
    `allow_long_run`): before any run starts.
    """
    from ..api import parse
    from ..tools import TOOLS
    from ..tools.size import check_run_size

    if not isinstance(vary, dict) or not vary:
        raise ConfigError("sweep: say what to vary: vary={'section.key': values} "
                          "(command line: --vary section.key=VALUES)")
    if design not in DESIGNS:
        raise ConfigError(f"design = {design!r} is not a design{did_you_mean(str(design), DESIGNS)}; "
                          f"choose one of: {', '.join(DESIGNS)}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**63:
        raise ConfigError(f"seed = {show_value(seed)}: expected a whole number from 0 to 2^63 - 1")
    base = _base_raw(config, overrides)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        parsed_base = parse(base)
    tool = _RememberedParses(TOOLS.get(parsed_base.tool))
    base = dict(parsed_base.raw)
    keys = list(vary)
    for k in keys:
        if not isinstance(k, str) or not k or any(not p for p in k.split(".")):
            raise ConfigError(f"--vary {k!r}: expected a dotted config key such as sample.youngs_modulus")
        if k == "tool":
            raise ConfigError("--vary tool: a sweep runs one tool; run one sweep per tool")
    specs = {k: parse_spec(k, v) for k, v in vary.items()}

    # each key must lead somewhere valid: set to its first value as written, the base parses
    units = {}
    for k, s in specs.items():
        probe = s.items[0] if s.items is not None else s.range.start
        parsed = _parse_value(tool, base, k, probe, "")
        value, fld = resolve(parsed, k)
        units[k] = field_unit(fld) if value is not NOT_FOUND else None

    groups = _zip_groups(zip, keys)
    if design == "grid":
        values = {k: _grid_values(specs[k], units[k]) for k in keys}
        names = _dim_names(keys)
        axes = []
        for group in groups:
            lengths = {k: len(values[k]) for k in group}
            if len(set(lengths.values())) > 1:
                raise ConfigError("zipped keys step together and need as many values each: "
                                  + ", ".join(f"{k} has {n}" for k, n in lengths.items()))
            axes.append(Axis(names[group[0]], tuple(group), {k: values[k] for k in group},
                             {k: names[k] for k in group}))
    else:
        if zip:
            raise ConfigError(f"zip: a {design} design already draws every key together; leave out zip")
        if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 1:
            raise ConfigError(f"samples = {show_value(samples)}: a {design} design needs the number of "
                              "points, a whole number >= 1 (command line: --samples N)")
        drawn = _drawn_values([specs[k] for k in keys], units, design, int(samples), int(seed))
        axes = [Axis(DESIGN_DIM, tuple(keys), drawn, _dim_names(keys))]

    # every value alone (the other keys as in the base config): an error names its value
    problems = []
    for a in axes:
        for k in a.keys:
            vals = a.values[k] if design == "grid" else (specs[k].range.start, specs[k].range.stop)
            for j, v in enumerate(vals):
                where = (f"value {j + 1} of {len(vals)}" if design == "grid"
                         else ("the range's start" if j == 0 else "the range's stop"))
                try:
                    _parse_value(tool, base, k, v, f" ({where})")
                except ConfigError as exc:
                    problems.append(str(exc))
    if problems:
        raise _invalid(problems)
    runs, problems, caught = _resolve_runs(tool, base, axes, int(seed), allow_long_run, check_run_size)
    if problems:
        raise _invalid(problems)
    coords = _coordinates(tool, axes, runs)
    return Plan(base=base, tool=tool.name, axes=axes, runs=runs, coords=coords,
                units={k: (None if units[k] is None else _si_name(units[k])) for k in keys},
                design={"design": design, "vary": {k: specs[k].text for k in keys},
                        "zip": [list(g) for g in groups if len(g) > 1],
                        "samples": None if design == "grid" else int(samples), "seed": int(seed)},
                seed=int(seed), has_noise="noise" in tool.sections, warnings=caught)


def _zip_groups(zip, keys: list) -> list:
    """The axes' key groups, in the order of the keys (a zipped group where its first key is)."""
    if isinstance(zip, str):
        zip = [zip]
    elif zip and all(isinstance(k, str) for k in zip) and not any("," in k for k in zip):
        zip = [tuple(zip)]      # one group given as its keys, ("a.b", "c.d")
    # (otherwise groups: "a.b,c.d" strings, as --zip gives them, or sequences of keys)
    groups, seen = [], set()
    for g in zip or ():
        g = tuple(g.split(",") if isinstance(g, str) else g)
        g = tuple(k.strip() for k in g)
        for k in g:
            if k not in keys:
                raise ConfigError(f"zip {','.join(g)}: {k!r} is not a varied key{did_you_mean(k, keys)}; "
                                  f"varied: {', '.join(keys)}")
            if k in seen:
                raise ConfigError(f"zip: {k} is in two zipped groups")
            seen.add(k)
        if len(g) < 2:
            raise ConfigError(f"zip {','.join(g)}: name two or more varied keys to step together")
        groups.append(g)
    by_first = {g[0]: g for g in groups}
    out = []
    for k in keys:
        if k in by_first:
            out.append(by_first[k])
        elif k not in seen:
            out.append((k,))
    return out


def _resolve_runs(tool, base, axes, seed, allow_long_run, check_run_size):
    """Every run's config parsed, keyed and sized; (runs, problems, warnings seen)."""
    runs, problems, caught = [], [], {}
    confirmed = allow_long_run or bool(base.get("simulation", {}).get("allow_long_run", False))
    for index, position in enumerate(itertools.product(*(range(a.size) for a in axes))):
        settings = {k: a.values[k][j] for a, j in zip(axes, position) for k in a.keys}
        raw = copy.deepcopy(base)
        for k, v in settings.items():
            set_key(raw, k, v)
        noise_seed = None
        noise = raw.get("noise")
        if ("noise" in tool.sections and isinstance(noise, dict) and noise.get("signal_to_noise") is not None
                and "noise.seed" not in settings):
            noise_seed = derived_seed(seed, dumps_toml({**raw, "noise": {k: v for k, v in noise.items()
                                                                         if k != "seed"}}))
            noise["seed"] = noise_seed
        what = ", ".join(f"{k} = {show_value(v)}" for k, v in settings.items())
        with warnings.catch_warnings(record=True) as seen:
            warnings.simplefilter("always")
            try:
                parsed = _parse_run(tool, raw, what)
                seconds = float("nan")
                if tool.estimate is not None:
                    size = tool.estimate(parsed)
                    seconds = size.seconds
                    try:
                        check_run_size(size, confirmed=confirmed)
                    except ConfigError as exc:
                        raise ConfigError(f"sweep run with {what}: {exc} (a sweep: --yes or "
                                          "allow_long_run=True)") from None
            except ConfigError as exc:
                problems.append(str(exc))
                if len(problems) > 50:
                    break
                continue
        for w in seen:
            caught.setdefault(str(w.message), w)
        runs.append(Run(index, position, settings, parsed.raw, run_key(parsed.raw), noise_seed, seconds))
    return runs, problems, list(caught.values())


def _coordinates(tool, axes, runs) -> dict:
    """Each key's parsed values along its axis (SI floats for quantities)."""
    coords = {}
    strides = np.cumprod([1] + [a.size for a in axes[::-1]])[::-1][1:]
    for ai, a in enumerate(axes):
        for k in a.keys:
            values = []
            for j in range(a.size):
                run = runs[int(j * strides[ai])]
                value, _ = resolve(tool.parse(run.raw), k)
                if value is NOT_FOUND:
                    value = run.settings[k]
                if isinstance(value, tuple) and value:
                    value = value[0]
                values.append(value)
            coords[k] = _as_array(values)
    return coords


def _as_array(values: list) -> np.ndarray:
    if all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) for v in values):
        return np.asarray(values, dtype=np.int64)
    if all(isinstance(v, (int, float, np.number)) and not isinstance(v, bool) for v in values):
        return np.asarray(values, dtype=np.float64)
    if all(isinstance(v, bool) for v in values):
        return np.asarray(values, dtype=bool)
    return np.asarray([str(v) for v in values], dtype=object)
