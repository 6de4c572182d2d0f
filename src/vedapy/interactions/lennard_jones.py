"""Lennard-Jones potential plus van der Waals attraction (non-contact FM-AFM).

References
----------
Manual IV A 10, eq. 15:
    F(d) = -H R / (6 d^2) + (12 E0 / r0) [ (r0/d)^13 - (r0/d)^7 ]
the force of the potential U(d) = E0 [ (r0/d)^12 - 2 (r0/d)^6 ] - H R / (6 d), whose
Lennard-Jones part has its minimum -E0 at d = r0. The model has no contact: it is
meant for the attractive regime only (manual: not for tapping mode or any repulsive
regime). One smooth branch on d > 0; the force is NaN for d <= 0 (VEDA halts).
"""
from __future__ import annotations

import math


from ..config.fields import Quantity, quantity
from .base import MODELS, InteractionModel, pack
from .vdw import VanDerWaalsSphere, inverse_square_attraction
from ..numerics.jit import kernel
from .base import entry_dispatch

__all__ = ["LennardJonesParams", "lennard_jones_force", "lennard_jones_switch",
           "lennard_jones_next_branch", "lennard_jones_initial_branch"]

# packed parameter layout
HR6, C_LJ, R0 = 0, 1, 2


class LennardJonesParams(VanDerWaalsSphere):
    """Parameters of the Lennard-Jones + van der Waals model (manual eq. 15)."""

    equilibrium_position: Quantity("nm", gt=0) = quantity(
        "0.3 nm", "LJ equilibrium position r0 (force zero, potential minimum)")
    binding_energy: Quantity("J", ge=0) = quantity(
        "4.806e-19 J", "LJ binding energy E0 (depth of the potential well)")

    def contact_gap(self) -> float:
        return 0.0

    def kernel_id(self) -> int:
        from .kernel_table import KERNEL_IDS
        return KERNEL_IDS["lennard-jones"]

    def pack(self):
        return pack(self.hr6(), 12.0 * self.binding_energy / self.equilibrium_position,
                    self.equilibrium_position)


MODELS.add("lennard-jones", InteractionModel(
    "lennard-jones", LennardJonesParams,
    "Lennard-Jones potential plus van der Waals attraction (non-contact only)",
    "manual IV A 10, eq. 15"))


@kernel(inline=True)
def lennard_jones_force(branch, gap, rate, aux, p):
    if gap <= 0.0:
        return math.nan
    f = inverse_square_attraction(p[HR6], gap)
    s = p[R0] / gap
    s2 = s * s
    s7 = s2 * s2 * s2 * s
    return f + p[C_LJ] * (s7 * s2 * s2 * s2 - s7)


@kernel(inline=True)
def lennard_jones_switch(branch, gap, rate, aux, p):
    return 1.0


@kernel(inline=True)
def lennard_jones_next_branch(branch, gap, rate, aux, p):
    return branch


@kernel(inline=True)
def lennard_jones_initial_branch(gap, rate, aux, p):
    return 0


def lennard_jones_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(lennard_jones_force, lennard_jones_switch, lennard_jones_next_branch, lennard_jones_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)
