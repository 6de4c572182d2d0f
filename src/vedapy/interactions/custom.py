"""User-defined tip-sample force laws: a Python function or a table of force versus gap.

``model = "custom"`` with ``force = "forces.py:my_force"`` (a file or an importable
module, then the function's name) or, from Python, ``force = my_force``: a function
``F(gap, gap_rate)`` of the gap [m] and gap rate [m/s] returning the force [N]
(positive = repulsive). vedapy compiles it with numba (``numba.njit``; write it with
``math``/``numpy`` scalar functions) and calls it through its own entry, so the engine
is not recompiled (numerics.fnptr).

``model = "custom-table"`` with ``table = "force.csv"``: columns ``gap [nm]`` and
``force [nN]`` (units in brackets, any pint unit); the force is the monotone cubic
(PCHIP) interpolant of the table, held at its last value above the table and continued
linearly below it.

Both declare ``switching_gaps`` (nm): the gaps where the force has a kink or a jump
(contact at a0, a cut-off ...). They split the gap axis into branches (branch 0 above
the largest, then downwards); the integrator locates every crossing and never steps
over one. Any branch but 0 counts as contact (``surface_gap``, default the largest switching gap or 0, is where the
tip touches the sample: indentation = surface_gap - gap). At build time the force is evaluated on a probe grid (gaps from
-5 nm to +30 nm around the contact gap, rates up to 1 m/s) and a non-finite value is
an error that names the function and the probe.
"""
from __future__ import annotations

import csv
import importlib
import importlib.util
import math
import re
import sys
from pathlib import Path
from typing import Any, Optional

import numpy as np
from numba import cfunc, njit
from pydantic import Field, field_validator

from ..config.fields import Quantity, QuantityList, Strict, quantity
from ..numerics.fnptr import ENTRY_SIGNATURE
from ..numerics.jit import kernel
from ..units import format_length_nm, to_si
from .base import MODELS, InteractionModel, entry_dispatch, pack

__all__ = ["CustomParams", "CustomTableParams", "load_force_function"]

MAX_SWITCHING_GAPS = 32
PROBE_GAPS = np.arange(-20, 121) * 0.25e-9      # -5 nm to 30 nm, 0 included exactly
PROBE_RATES = (-1.0, -1e-3, 0.0, 1e-3, 1.0)


# ---- branches from declared switching gaps (shared by both) ---------------------------
# packed layout: p[0] = n switching gaps, p[1:1+n] = the gaps in descending order,
# then the model's own parameters

@kernel(inline=True)
def interval_switch(branch, gap, p):
    """Branch b lies between s_b (above; +inf for b = 0) and s_{b+1} (below; -inf for
    the last); the switching function is the distance to the nearer end."""
    n = int(p[0])
    up = p[branch] if branch >= 1 else 1e300
    down = p[1 + branch] if branch < n else -1e300
    return min(up - gap, gap - down)


@kernel(inline=True)
def interval_next(branch, gap, p):
    n = int(p[0])
    up = p[branch] if branch >= 1 else 1e300
    down = p[1 + branch] if branch < n else -1e300
    return branch - 1 if abs(up - gap) < abs(gap - down) else branch + 1


@kernel(inline=True)
def interval_initial(gap, p):
    n = int(p[0])
    b = 0
    for k in range(n):
        if gap < p[1 + k]:
            b = k + 1
    return b


def _switching_pack(gaps) -> list:
    g = sorted(gaps, reverse=True)
    return [float(len(g))] + list(g)


class _Declared(Strict):
    switching_gaps: Optional[QuantityList("nm", max_len=MAX_SWITCHING_GAPS)] = quantity(
        None, "gaps where the force has a kink or a jump (the integrator stops at each)",
        json_schema_extra={"unit": "nm"})
    surface_gap: Optional[Quantity("nm")] = quantity(
        None, "gap at which the tip touches the sample (default: the largest switching gap, or 0)",
        json_schema_extra={"unit": "nm"})

    def gaps(self) -> tuple:
        return tuple(self.switching_gaps or ())

    def contact_gap(self) -> float:
        if self.surface_gap is not None:
            return self.surface_gap
        return max(self.gaps()) if self.gaps() else 0.0


# ---- a user's function ----------------------------------------------------------------

def load_force_function(spec: Any, key: str = "force"):
    """The callable named by ``"file.py:name"`` / ``"module:name"``, or `spec` itself
    (``key``: the config key, for the messages)."""
    if callable(spec):
        return spec
    if not isinstance(spec, str) or ":" not in spec:
        raise ValueError(f"{key} = {spec!r}: expected 'file.py:function' or 'module:function'")
    where, name = spec.rsplit(":", 1)
    if where.endswith(".py"):
        path = Path(where).expanduser()
        if not path.is_file():
            raise ValueError(f"{key} = {spec!r}: no file {path}")
        mod_name = f"vedapy_user_force_{abs(hash(str(path.resolve())))}"
        module_spec = importlib.util.spec_from_file_location(mod_name, path)
        module = importlib.util.module_from_spec(module_spec)
        sys.modules[mod_name] = module
        module_spec.loader.exec_module(module)
    else:
        module = importlib.import_module(where)
    fn = getattr(module, name, None)
    if not callable(fn):
        raise ValueError(f"{key} = {spec!r}: {where} has no function {name!r}")
    return fn


_FUNCTION_ENTRIES: dict = {}


def _function_entry(fn):
    """Compile `fn` and an entry around it (once per function object)."""
    key = id(fn)
    if key in _FUNCTION_ENTRIES:
        return _FUNCTION_ENTRIES[key][1]
    try:
        f = fn if hasattr(fn, "py_func") else njit(error_model="numpy")(fn)
        f(1e-9, 0.0)
    except Exception as exc:
        raise ValueError(f"custom force {getattr(fn, '__name__', fn)!r} cannot be compiled by "
                         f"numba as F(gap, gap_rate) -> float: {exc}".splitlines()[0]) from None

    def force(branch, gap, rate, aux, p):
        return f(gap, rate)

    def switch(branch, gap, rate, aux, p):
        return interval_switch(branch, gap, p)

    def next_branch(branch, gap, rate, aux, p):
        return interval_next(branch, gap, p)

    def initial_branch(gap, rate, aux, p):
        return interval_initial(gap, p)

    fk, sk, nk, ik = (njit(inline="always")(g) for g in (force, switch, next_branch, initial_branch))

    def entry(op, branch, gap, rate, aux, n_aux, p, n_p):
        return entry_dispatch(fk, sk, nk, ik, op, branch, gap, rate, aux, n_aux, p, n_p)

    compiled = cfunc(ENTRY_SIGNATURE, error_model="numpy")(entry)
    _probe(f"custom force {getattr(fn, '__name__', fn)!r}", lambda d, r: float(f(d, r)))
    _FUNCTION_ENTRIES[key] = (fn, compiled)     # keep fn alive: the key is its id
    return compiled


def _probe(name: str, evaluate) -> None:
    for d in PROBE_GAPS:
        for r in PROBE_RATES:
            v = evaluate(d, r)
            if not math.isfinite(v):
                raise ValueError(f"{name} returns {v} at gap = {format_length_nm(d)}, gap rate = {r:g} m/s; "
                                 "a force law must be finite at every gap the tip can reach")


class CustomParams(_Declared):
    """A force law F(gap, gap_rate) written in Python (compiled with numba)."""

    force: Any = Field(..., description="'file.py:function' or 'module:function' "
                                        "(or, from Python, the function itself)")

    @field_validator("force", mode="before")
    @classmethod
    def _load(cls, v):
        fn = load_force_function(v)
        _function_entry(fn)       # compile and probe now: errors name the config key
        return v if isinstance(v, str) else fn

    def function(self):
        return load_force_function(self.force)

    def kernel_id(self) -> int:
        from .kernel_table import register_entry
        return register_entry(_function_entry(self.function()))

    def pack(self):
        return pack(*_switching_pack(self.gaps()))


MODELS.add("custom", InteractionModel(
    "custom", CustomParams, "a force law F(gap, gap_rate) supplied as a Python function",
    "vedapy extension (manual IV: any force law)",
    example={"force": "vedapy.examples.forces:dmt", "switching_gaps": ["0.164 nm"]}))


# ---- a table --------------------------------------------------------------------------
_HEADER = re.compile(r"^\s*(\w+)\s*(?:\[(.*)\])?\s*$")


def read_force_table(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """(gap [m], force [N]) from a CSV with columns 'gap [nm]' and 'force [nN]'."""
    path = Path(path).expanduser()
    try:
        rows = [r for r in csv.reader(path.open(newline="")) if r and not r[0].lstrip().startswith("#")]
    except OSError as exc:
        raise ValueError(f"table = {str(path)!r}: cannot read it ({exc.strerror})") from None
    if len(rows) < 3:
        raise ValueError(f"table {path}: needs a header 'gap [nm], force [nN]' and at least 2 rows")
    units = {}
    for i, h in enumerate(rows[0]):
        m = _HEADER.match(h)
        if m and m.group(1).lower() in ("gap", "force"):
            units[m.group(1).lower()] = (i, m.group(2) or ("nm" if m.group(1).lower() == "gap" else "nN"))
    if set(units) != {"gap", "force"}:
        raise ValueError(f"table {path}: header {rows[0]!r} must name the columns gap and force")
    scale = {c: to_si(f"1 {u}", u, name=c) for c, (i, u) in units.items()}
    gap, force = [], []
    for k, row in enumerate(rows[1:], start=2):
        try:
            gap.append(float(row[units["gap"][0]]) * scale["gap"])
            force.append(float(row[units["force"][0]]) * scale["force"])
        except (ValueError, IndexError):
            raise ValueError(f"table {path}, row {k}: not a number") from None
    gap, force = np.asarray(gap), np.asarray(force)
    if not np.all(np.isfinite(force)):
        raise ValueError(f"table {path}: a force is not finite")
    if np.any(np.diff(gap) <= 0):
        raise ValueError(f"table {path}: gaps must increase strictly from row to row")
    return gap, force


class CustomTableParams(_Declared):
    """A force law given as a table of force versus gap (monotone cubic interpolation)."""

    table: str = Field(..., description="CSV file with columns 'gap [nm]' and 'force [nN]'")

    @field_validator("table")
    @classmethod
    def _readable(cls, v):
        read_force_table(v)
        return v

    def kernel_id(self) -> int:
        from .kernel_table import KERNEL_IDS
        return KERNEL_IDS["custom-table"]

    def pack(self):
        from scipy.interpolate import PchipInterpolator
        gap, force = read_force_table(self.table)
        c = PchipInterpolator(gap, force).c          # (4, n-1), highest power first
        head = _switching_pack(self.gaps())
        return pack(*head, float(gap.size), *gap, *c.T.ravel())


MODELS.add("custom-table", InteractionModel(
    "custom-table", CustomTableParams, "a force law given as a table of force versus gap (PCHIP)",
    "vedapy extension",
    example={"table": str(Path(__file__).resolve().parent.parent / "examples" / "data"
                          / "dmt-force-table.csv"), "switching_gaps": ["0.164 nm"]}))


@kernel(inline=True)
def custom_table_force(branch, gap, rate, aux, p):
    t = 1 + int(p[0])           # table block: n, gaps[n], coefficients[(n-1) x 4]
    n = int(p[t])
    xs = t + 1
    cs = xs + n
    if gap >= p[xs + n - 1]:
        k = n - 2
        h = p[xs + n - 1] - p[xs + k]
        return ((p[cs + 4 * k] * h + p[cs + 4 * k + 1]) * h + p[cs + 4 * k + 2]) * h + p[cs + 4 * k + 3]
    if gap <= p[xs]:
        # linear continuation with the end slope
        return p[cs + 3] + p[cs + 2] * (gap - p[xs])
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if p[xs + mid] <= gap:
            lo = mid
        else:
            hi = mid
    h = gap - p[xs + lo]
    k = cs + 4 * lo
    return ((p[k] * h + p[k + 1]) * h + p[k + 2]) * h + p[k + 3]


@kernel(inline=True)
def custom_table_switch(branch, gap, rate, aux, p):
    return interval_switch(branch, gap, p)


@kernel(inline=True)
def custom_table_next_branch(branch, gap, rate, aux, p):
    return interval_next(branch, gap, p)


@kernel(inline=True)
def custom_table_initial_branch(gap, rate, aux, p):
    return interval_initial(gap, p)


def custom_table_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(custom_table_force, custom_table_switch, custom_table_next_branch,
                          custom_table_initial_branch, op, branch, gap, rate, aux, n_aux, p, n_p)

