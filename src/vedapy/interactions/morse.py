"""Morse potential plus van der Waals attraction (non-contact FM-AFM).

References
----------
Manual IV A 12, eq. 16, written with the sign that makes rc the bottom of a well of
depth U0 (repulsive for d < rc, positive = repulsive):
    F(d) = -H R / (6 d^2) + (2 U0 / lam) [ exp(2 (rc - d) / lam) - exp((rc - d) / lam) ]
the force of U(d) = U0 [ exp(-2 (d - rc) / lam) - 2 exp(-(d - rc) / lam) ] - H R / (6 d),
U(rc) = -U0 (without van der Waals). The manual prints the bracket with the opposite
sign, which would put a maximum at rc; VEDA's implementation (and the manual's
"depth" U0 and its use for FM approach curves, manual III I) use the well written
here. One smooth branch on d > 0; NaN for d <= 0 (VEDA halts).
"""
from __future__ import annotations

import math


from ..config.fields import Quantity, quantity
from .base import MODELS, InteractionModel, pack
from .vdw import VanDerWaalsSphere, inverse_square_attraction
from ..numerics.jit import kernel
from .base import entry_dispatch

__all__ = ["MorseParams", "morse_force", "morse_switch", "morse_next_branch",
           "morse_initial_branch"]

# packed parameter layout
HR6, C_MORSE, RC, LAM = 0, 1, 2, 3


class MorseParams(VanDerWaalsSphere):
    """Parameters of the Morse + van der Waals model (manual eq. 16)."""

    equilibrium_position: Quantity("nm", ge=0) = quantity(
        "0.2357 nm", "Morse equilibrium position rc (bottom of the well)")
    range: Quantity("nm", gt=0) = quantity("0.12 nm", "Morse range lambda (decay length)")
    depth: Quantity("J", ge=0) = quantity("3.641e-19 J", "Morse depth U0 of the well")

    def contact_gap(self) -> float:
        return 0.0

    def kernel_id(self) -> int:
        from .kernel_table import KERNEL_IDS
        return KERNEL_IDS["morse"]

    def pack(self):
        return pack(self.hr6(), 2.0 * self.depth / self.range, self.equilibrium_position,
                    self.range)


MODELS.add("morse", InteractionModel(
    "morse", MorseParams, "Morse potential plus van der Waals attraction (non-contact only)",
    "manual IV A 12, eq. 16"))


@kernel(inline=True)
def morse_force(branch, gap, rate, aux, p):
    if gap <= 0.0:
        return math.nan
    e = math.exp((p[RC] - gap) / p[LAM])
    return inverse_square_attraction(p[HR6], gap) + p[C_MORSE] * e * (e - 1.0)


@kernel(inline=True)
def morse_switch(branch, gap, rate, aux, p):
    return 1.0


@kernel(inline=True)
def morse_next_branch(branch, gap, rate, aux, p):
    return branch


@kernel(inline=True)
def morse_initial_branch(gap, rate, aux, p):
    return 0


def morse_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(morse_force, morse_switch, morse_next_branch, morse_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)
