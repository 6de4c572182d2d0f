"""The model contract (interactions/base.py), checked for EVERY registered tip-sample
model and additive force, so models registered later are covered automatically.

Each model is tested with its default parameters and, where it has a ``viscoelastic``
option, with Kelvin-Voigt switched on (both its forms). The branches of a model are discovered by
walking states in (gap, rate) across the switching functions, exactly as the
integrator does (bisection to the zero, then ``next_branch``).
"""
from __future__ import annotations

import functools
import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

from vedapy.interactions import ADDITIVE_FORCES, MODELS
from vedapy.interactions.base import n_internal_states
from vedapy.interactions.kernels import (FIRST_RUNTIME_ID, KERNEL_IDS, entry_address, model_force,
                                         model_initial_branch, model_next_branch, model_switch)

NM = 1e-9
GAP_RANGE = (-3 * NM, 6 * NM)          # states sampled: gaps [m] ...
RATE_RANGE = (-0.05, 0.05)             # ... and gap rates [m/s] (tip speeds of dynamic AFM)
GAP_SCALE, RATE_SCALE = 1 * NM, 0.01   # to walk along mixed directions
KV_VALUES = {"viscosity": "500 Pa s", "damping": "1e-6 N s/m"}
CONTACT_GAPS = (0.0, 0.2 * NM)         # contact gaps given to additive forces' pack()
POSITIVE_PARAMETER = re.compile(r"radius|modulus|stiffness")   # must be > 0
SIZE_PARAMETER = re.compile(r"thickness|length|distance")        # must be >= 0 (coatings: 0)

REGISTRIES = {"model": MODELS, "additive": ADDITIVE_FORCES}
ENTRIES = ([("model", n) for n in MODELS.names()]
           + [("additive", n) for n in ADDITIVE_FORCES.names()])


def _entry_id(e):
    return f"{e[0]}:{e[1]}"


def _viscoelastic_variant(cls, form="corrected"):
    """Params with Kelvin-Voigt on, with whichever parameter the model takes, or None
    (a model whose viscoelastic option has only relaxing samples, e.g. hertz-cone: those
    have internal states and memory, tests/physics/test_viscoelastic_mdr.py)."""
    for key, value in KV_VALUES.items():
        try:
            return cls(viscoelastic={"model": "kelvin-voigt", "form": form, key: value})
        except ValidationError:
            continue
    return None


def _configurations():
    out = []
    for kind, name in ENTRIES:
        cls = REGISTRIES[kind].get(name).params
        if kind == "model":
            out.append((kind, name, "default", None))
            if "viscoelastic" in cls.model_fields and _viscoelastic_variant(cls) is not None:
                out.append((kind, name, "kelvin-voigt", None))
                out.append((kind, name, "kelvin-voigt-ad-hoc", None))
        else:
            for a0 in CONTACT_GAPS:
                out.append((kind, name, "default", a0))
    return out


CONFIGS = _configurations()


def _config_id(c):
    kind, name, variant, a0 = c
    tail = "" if a0 is None else f"(a0={a0 / NM:g}nm)"
    return f"{kind}:{name}:{variant}{tail}"


@functools.lru_cache(maxsize=None)
def kernels_of(config):
    """(entry address, packed parameters, internal states) of a configuration: a model
    with internal states (Attard's surface, relaxing samples) gets its initial ones, as
    the engine starts it (its kernels read them; an empty array would be read past its
    end)."""
    kind, name, variant, a0 = config
    cls = REGISTRIES[kind].get(name).params
    if variant.startswith("kelvin-voigt"):
        prm = _viscoelastic_variant(cls, "ad-hoc" if variant.endswith("ad-hoc") else "corrected")
    else:
        prm = REGISTRIES[kind].get(name).example_params()
    p = prm.pack() if a0 is None else prm.pack(a0)
    aux = np.asarray(prm.aux_initial() if n_internal_states(prm) else (), dtype=float)
    return entry_address(prm.kernel_id()), p, aux


# the kernels are called through their compiled entries, as the engine calls them
def _f(config, b, g, r):
    kid, p, aux = kernels_of(config)
    return model_force(kid, b, g, r, aux, p)


def _g(config, b, g, r):
    kid, p, aux = kernels_of(config)
    return model_switch(kid, b, g, r, aux, p)


def _next(config, b, g, r):
    kid, p, aux = kernels_of(config)
    return model_next_branch(kid, b, g, r, aux, p)


def _initial(config, g, r):
    kid, p, aux = kernels_of(config)
    return model_initial_branch(kid, g, r, aux, p)


def _grid():
    rng = np.random.default_rng(12345)
    gaps = rng.uniform(*GAP_RANGE, 48)
    rates = np.concatenate([rng.uniform(*RATE_RANGE, 12), [-1e-4, 1e-4, -1e-6, 1e-6]])
    return [(float(g), float(r)) for g in gaps for r in rates]


GRID = _grid()
DIRECTIONS = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (-1, 1), (1, -1), (-1, -1)]


def _walk_to_exit(config, b, g0, r0, direction, steps=120, length=9.0):
    """First zero of branch b's switching function along a straight line in (gap, rate),
    or None; returns (event state, state a little beyond it)."""
    dg, dr = direction[0] * GAP_SCALE, direction[1] * RATE_SCALE
    h = length / steps

    def state(t):
        return g0 + t * dg, r0 + t * dr

    t_lo = 0.0
    for i in range(1, steps + 1):
        t_hi = i * h
        g, r = state(t_hi)
        if not (GAP_RANGE[0] - 1 * NM <= g <= GAP_RANGE[1] + 1 * NM
                and RATE_RANGE[0] * 1.5 <= r <= RATE_RANGE[1] * 1.5):
            return None
        if _g(config, b, g, r) < 0.0:
            for _ in range(100):
                mid = 0.5 * (t_lo + t_hi)
                if mid in (t_lo, t_hi):
                    break
                if _g(config, b, *state(mid)) >= 0.0:
                    t_lo = mid
                else:
                    t_hi = mid
            return state(t_lo), state(t_lo + 1e-6 * h)
        t_lo = t_hi
    return None


@functools.lru_cache(maxsize=None)
def explore(config):
    """Branches of a configuration and the transitions found by walking: a dict
    {branch: list of (event state, state beyond, next branch)}."""
    found = {}
    todo = sorted({_initial(config, g, r) for g, r in GRID})
    while todo:
        b = todo.pop()
        if b in found:
            continue
        found[b] = []
        starts = [(g, r) for g, r in GRID if _g(config, b, g, r) > 0.0][::7][:24]
        for g0, r0 in starts:
            for direction in DIRECTIONS:
                hit = _walk_to_exit(config, b, g0, r0, direction)
                if hit is None:
                    continue
                event, beyond = hit
                nb_ = _next(config, b, *event)
                found[b].append((event, beyond, nb_))
                if nb_ not in found and nb_ not in todo:
                    todo.append(nb_)
    return found


# --- parameters ----------------------------------------------------------------------------

@pytest.mark.parametrize("entry", ENTRIES, ids=_entry_id)
def test_default_params_construct_and_pack(entry):
    kind, name = entry
    model = REGISTRIES[kind].get(name)
    prm = model.example_params()
    p = prm.pack() if kind == "model" else prm.pack(0.0)
    assert isinstance(p, np.ndarray) and p.dtype == np.float64 and p.ndim == 1
    assert p.flags.c_contiguous
    assert np.all(np.isfinite(p))
    assert prm.kernel_id() in KERNEL_IDS.values() or prm.kernel_id() >= FIRST_RUNTIME_ID
    if kind == "model":
        assert math.isfinite(prm.contact_gap()) and prm.contact_gap() >= 0.0
    assert model.name == name and model.summary and model.reference
    assert len(model.parameters()) == len(model.params.model_fields)


@pytest.mark.parametrize("config", [c for c in CONFIGS if c[2] == "kelvin-voigt"], ids=_config_id)
def test_viscoelastic_variant_packs(config):
    kind, name, variant, a0 = config
    prm = _viscoelastic_variant(REGISTRIES[kind].get(name).params)
    p = prm.pack()
    assert prm.kernel_id() in KERNEL_IDS.values() and p.dtype == np.float64 and p.flags.c_contiguous


def _fields(pattern):
    out = []
    for kind, name in ENTRIES:
        cls = REGISTRIES[kind].get(name).params
        out += [(kind, name, f) for f in cls.model_fields if pattern.search(f)]
    return out


def _rejected(case, bad):
    kind, name, field = case
    cls = REGISTRIES[kind].get(name).params
    with pytest.raises(ValidationError) as err:
        cls(**{field: bad})
    assert field in str(err.value)


@pytest.mark.parametrize("case", _fields(POSITIVE_PARAMETER), ids=lambda c: f"{c[0]}:{c[1]}:{c[2]}")
@pytest.mark.parametrize("bad", [0, -1, -1e-3])
def test_non_positive_radius_modulus_stiffness_rejected(case, bad):
    _rejected(case, bad)


@pytest.mark.parametrize("case", _fields(SIZE_PARAMETER), ids=lambda c: f"{c[0]}:{c[1]}:{c[2]}")
def test_negative_thickness_or_length_rejected(case):
    _rejected(case, -1)


# --- kernels ---------------------------------------------------------------------------------

@pytest.mark.parametrize("config", CONFIGS, ids=_config_id)
@settings(max_examples=60, deadline=None)
@given(gap=st.floats(*GAP_RANGE), rate=st.floats(*RATE_RANGE))
def test_initial_branch_consistent_and_forces_finite(config, gap, rate):
    branches = explore(config)
    b = _initial(config, gap, rate)
    assert b in branches
    assert _g(config, b, gap, rate) >= 0.0
    single = len(branches) == 1
    if single and gap <= 1e-3 * NM:
        return   # a smooth non-contact model may be undefined at gap <= 0 (tip crash)
    for branch in (branches if not single else [b]):
        # every branch, also a little outside its own region, gives a finite force
        f = _f(config, branch, gap, rate)
        assert math.isfinite(f), (branch, gap, rate, f)
        assert math.isfinite(_g(config, branch, gap, rate))


@pytest.mark.parametrize("config", CONFIGS, ids=_config_id)
def test_next_branch_changes_branch_and_lands_inside(config):
    if REGISTRIES[config[0]].get(config[1]).memory:
        pytest.skip("a model with memory: its branch updates depend on the history "
                    "(tested with its own physics in tests/physics)")
    branches = explore(config)
    for b, exits in branches.items():
        for event, beyond, nb_ in exits:
            assert nb_ != b, (b, event)
            assert nb_ in branches
            # just past the event the new branch applies: its switch is >= 0 there
            g_new = _g(config, nb_, *beyond)
            assert g_new >= 0.0, (b, nb_, event, beyond, g_new)
    multi = len(branches) > 1
    if multi:   # a model with branches has exits from every branch found
        assert all(branches[b] for b in branches), {b: len(v) for b, v in branches.items()}


def _redecide(config, b, gap, rate, tries=4):
    """The engine's re-decision after the gap jumped (engine.system.sample_clock): while
    the branch's switching function is negative, next_branch, at most `tries` times."""
    for _ in range(tries):
        if _g(config, b, gap, rate) >= 0.0:
            break
        b = _next(config, b, gap, rate)
    return b


@pytest.mark.parametrize("config", CONFIGS, ids=_config_id)
def test_a_jump_into_another_branch_is_redecided_into_a_branch_that_holds(config):
    """A controller sample moves the gap at once: from any branch, a state well inside
    some other branch (past one boundary or several) ends, after the engine's
    re-decision, in a branch whose switching function holds (g >= 0). Memoryless
    models only (a model with memory decides by its history)."""
    if REGISTRIES[config[0]].get(config[1]).memory:
        pytest.skip("a model with memory: tested with its own physics in tests/physics")
    branches = explore(config)
    for b in branches:
        for gap, rate in GRID[::5]:
            end = _redecide(config, b, gap, rate)
            assert _g(config, end, gap, rate) >= 0.0, (b, gap, rate, end)
