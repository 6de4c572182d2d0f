"""Calls from compiled code to a tip-sample model through its entry's address.

The engine and the tools' compiled helpers reach a model only through these (the
entry's address in an int64, numerics.fnptr), never by importing the model: so the
engine's compiled code, and its cache key (vedapy._numba_locator), do not depend on any
model's source. ``interactions.kernels`` compiles the entries and hands out addresses.
"""
from __future__ import annotations

from ..numerics.fnptr import call_aux_entry, call_entry
from ..numerics.jit import kernel
from .base import OP_FORCE, OP_INITIAL_BRANCH, OP_NEXT_BRANCH, OP_SWITCH

__all__ = ["model_force", "model_switch", "model_next_branch", "model_initial_branch", "model_aux_rhs"]


@kernel(inline=True)
def model_force(address, branch, gap, rate, aux, p):
    """Force [N] of the kernel at ``address`` in ``branch``."""
    return call_entry(address, OP_FORCE, branch, gap, rate, aux, p)


@kernel(inline=True)
def model_switch(address, branch, gap, rate, aux, p):
    """Switching function of ``branch`` (>= 0 inside)."""
    return call_entry(address, OP_SWITCH, branch, gap, rate, aux, p)


@kernel(inline=True)
def model_next_branch(address, branch, gap, rate, aux, p):
    """Branch entered at an event leaving ``branch``."""
    return int(call_entry(address, OP_NEXT_BRANCH, branch, gap, rate, aux, p))


@kernel(inline=True)
def model_initial_branch(address, gap, rate, aux, p):
    """Branch of a state away from any boundary."""
    return int(call_entry(address, OP_INITIAL_BRANCH, 0, gap, rate, aux, p))


@kernel(inline=True)
def model_aux_rhs(address, branch, gap, rate, aux, p, out):
    """Time derivatives [1/s] of a model's internal states into ``out`` (its derivative
    entry at ``address``)."""
    call_aux_entry(address, branch, gap, rate, aux, p, out)
