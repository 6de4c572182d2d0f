"""The tip-sample model contract.

A tip-sample model is
  * a frozen pydantic parameter class (``Strict`` subclass, quantity fields in SI),
    with ``kernel_id()`` (which compiled kernel implements it), ``pack()`` (a float64
    array of parameters the kernels read) and ``contact_gap()`` (the gap [m] at which
    contact with the sample surface begins: a0 for DMT, 0 for Hertz);
  * four module-level numba kernels, ``kernel(inline=True)`` (see kernels.py), named ``<model>_force``, ``<model>_switch``,
    ``<model>_next_branch`` and ``<model>_initial_branch`` (SI units throughout):

    force(branch, gap, rate, aux, p) -> F [N]
        Tip-sample force, positive = repulsive (pushes the tip away from the sample),
        for the discrete state ``branch`` (int). Within one branch the force must be a
        smooth function of (gap, rate) and finite beyond the branch's region: the
        integrator never switches branch inside a step, so a step that ends past a
        boundary evaluates the branch's force there before the crossing is located.
        Continue the formula analytically where it exists (e.g. -HR/6d^2 below a0, which
        lets such a step be accepted) and clamp only where it does not
        (``max(0, -gap)**1.5``).
    switch(branch, gap, rate, aux, p) -> g
        Switching function of the branch: g >= 0 while the state belongs to the
        branch; the integrator locates the time where g crosses zero (event location
        on its dense output), stops the step there and calls ``next_branch``. Models
        with several exits from a branch return the minimum of their functions.
        Smooth models return 1.0.
    next_branch(branch, gap, rate, aux, p) -> int
        The branch entered at an event (gap and rate are the values at the event). It
        is also called where the gap jumped (a controller sample moves Z and the sample
        height at once), where the state may lie well inside another branch, past more
        than one boundary: it must then return that branch (the engine calls it again
        while the new branch's g < 0, at most four times), never decide by which
        function is the smaller alone. A model with memory (registered with ``memory=True``, e.g. surface energy
        hysteresis) may also update slots of its packed parameters here (and set them
        in ``initial_branch``): they are the run's own copy.
    initial_branch(gap, rate, aux, p) -> int
        The branch of a state away from any boundary (start of a run).

  ``aux`` is the model's slice of auxiliary continuous states (empty for most models;
  the relaxing viscoelastic samples and Attard's surface integrate theirs).

  * for a model with internal (auxiliary) continuous states, e.g. a viscoelastic
    sample's creep: ``<model>_aux_rhs(branch, gap, rate, aux, p, daux)`` writing their
    time derivatives (per second, SI) into daux, joined by ``aux_dispatch`` into
    ``<model>_aux_entry`` (listed in kernels.AUX_ENTRIES); the parameter class then
    has ``n_aux()``, ``aux_initial()`` (SI values at the start) and ``aux_scales()``
    (typical sizes, SI: they set the states' absolute tolerances). The states are
    integrated with the cantilever, under error control, and the force, switching
    function and branch updates read them (``aux``).
  * one entry function, ``<model>_entry``, listed in kernels.py: it joins the four
    kernels into the C-callable entry of numerics.fnptr (``op`` = OP_FORCE, OP_SWITCH,
    OP_NEXT_BRANCH or OP_INITIAL_BRANCH; a branch is returned as a float). The entry is
    compiled on first use, on its own, and cached; the engine calls it through its
    address, so adding a model never recompiles the engine.

Convention for outputs: a branch number >= 1 means "in contact with the sample" for
the contact model (the first component), and the indentation is
``contact_gap - gap``. Additive forces (capillary, ...) are further components summed
on top, each with its own branch.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from numba import carray

from ..numerics.jit import generic
from ..registry import Registry

__all__ = ["InteractionModel", "MODELS", "ADDITIVE_FORCES", "effective_modulus", "n_internal_states",
           "OP_FORCE", "OP_SWITCH", "OP_NEXT_BRANCH", "OP_INITIAL_BRANCH", "entry_dispatch",
           "aux_dispatch"]

OP_FORCE, OP_SWITCH, OP_NEXT_BRANCH, OP_INITIAL_BRANCH = 0, 1, 2, 3


@generic(inline=True)
def entry_dispatch(force, switch, next_branch, initial_branch,
                   op, branch, gap, rate, aux, n_aux, p, n_p):
    """The body of every model entry: the four kernels behind one op code."""
    a = carray(aux, n_aux)
    q = carray(p, n_p)
    if op == OP_FORCE:
        return force(branch, gap, rate, a, q)
    if op == OP_SWITCH:
        return switch(branch, gap, rate, a, q)
    if op == OP_NEXT_BRANCH:
        return float(next_branch(branch, gap, rate, a, q))
    return float(initial_branch(gap, rate, a, q))


@generic(inline=True)
def aux_dispatch(aux_rhs, branch, gap, rate, aux, n_aux, p, n_p, out):
    """The body of every derivative entry: the model's aux_rhs on C arrays."""
    aux_rhs(branch, gap, rate, carray(aux, n_aux), carray(p, n_p), carray(out, n_aux))
    return 0.0


@dataclass(frozen=True)
class InteractionModel:
    """A registered tip-sample model: its name, parameter class and documentation."""

    name: str
    params: type
    summary: str
    reference: str
    example: Optional[dict] = None   # parameters for models without usable defaults
    memory: bool = False             # next_branch also updates memory slots of the parameters

    def example_params(self):
        """An instance: the defaults, or the documented example for models that need
        user input (custom force laws)."""
        return self.params(**(self.example or {}))

    def parameters(self) -> list[tuple[str, str, object, str]]:
        """(name, unit, default in SI, description) of every parameter."""
        out = []
        for fname, field in self.params.model_fields.items():
            extra = field.json_schema_extra or {}
            unit = extra.get("unit", "") if isinstance(extra, dict) else ""
            out.append((fname, unit, field.default, field.description or ""))
        return out


MODELS: Registry[InteractionModel] = Registry("tip-sample model")
"""Contact / interaction models, chosen by ``sample.model``."""

ADDITIVE_FORCES: Registry[InteractionModel] = Registry("additive force")
"""Forces added on top of the contact model, each a table under ``[sample]``
(e.g. ``capillary``); their ``pack(contact_gap)`` receives the contact model's
contact gap."""


def n_internal_states(params) -> int:
    """Internal (auxiliary) states of a model's parameter object; 0 for most models."""
    return params.n_aux() if hasattr(params, "n_aux") else 0


def effective_modulus(e_tip: float, nu_tip: float, e_sample: float, nu_sample: float) -> float:
    """Effective modulus E* [Pa] of tip and sample.

    References
    ----------
    Manual eq. 5: 1/E* = (1 - nu_tip^2)/E_tip + (1 - nu_sample^2)/E_sample.
    """
    return 1.0 / ((1.0 - nu_tip**2) / e_tip + (1.0 - nu_sample**2) / e_sample)


def pack(*values: float) -> np.ndarray:
    """A contiguous float64 parameter array for a kernel."""
    return np.ascontiguousarray(values, dtype=np.float64)
