"""Chadwick contact of a spherical tip with a thin incompressible membrane.

The membrane (thickness h, small relative to the contact area) slips without friction
on a rigid substrate; the bonded case of the reference is not implemented (as VEDA).

References
----------
Manual IV A 8, eq. 12:
    F(d) = 0                          d > 0
    F(d) = 2 pi E* R d^2 / (3 h)      d <= 0

Branches: 0 = no contact (d > 0), 1 = contact (d <= 0).
"""
from __future__ import annotations

import math


from .base import MODELS, InteractionModel, pack
from .common import ElasticContact, LayerThickness, SphericalTip
from .laws import power_2
from ..numerics.jit import kernel
from .base import entry_dispatch

__all__ = ["ChadwickParams", "chadwick_force", "chadwick_switch", "chadwick_next_branch",
           "chadwick_initial_branch"]

K_CHAD = 0


class ChadwickParams(SphericalTip, ElasticContact, LayerThickness):
    """Parameters of the Chadwick thin-membrane model (manual eq. 12)."""

    def contact_gap(self) -> float:
        return 0.0

    def kernel_id(self) -> int:
        from .kernel_table import KERNEL_IDS
        return KERNEL_IDS["chadwick"]

    def pack(self):
        return pack(2.0 * math.pi * self.e_star() * self.tip_radius / (3.0 * self.thickness))


MODELS.add("chadwick", InteractionModel(
    "chadwick", ChadwickParams, "Chadwick: thin membrane loosely bound to a stiff substrate",
    "manual eq. 12"))


@kernel(inline=True)
def chadwick_force(branch, gap, rate, aux, p):
    if branch == 0:
        return 0.0
    return p[K_CHAD] * power_2(-gap)


@kernel(inline=True)
def chadwick_switch(branch, gap, rate, aux, p):
    return gap if branch == 0 else -gap


@kernel(inline=True)
def chadwick_next_branch(branch, gap, rate, aux, p):
    return 1 - branch


@kernel(inline=True)
def chadwick_initial_branch(gap, rate, aux, p):
    return 0 if gap > 0.0 else 1


def chadwick_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(chadwick_force, chadwick_switch, chadwick_next_branch, chadwick_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)
