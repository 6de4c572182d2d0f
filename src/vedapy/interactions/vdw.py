"""Sphere-plane van der Waals attraction shared by the non-contact models.

References
----------
Manual IV A 10, 12 and 13 (eqs. 15, 16 and 18): the van der Waals force of a
sphere of radius R on a half-space at gap d, F = -H R / (6 d^2), without the
saturation at a0 of the DMT model (eq. 8): these models have no contact, so the
force is singular at d = 0.
"""
from __future__ import annotations

import math


from ..config.fields import Quantity, quantity
from .common import SphericalTip
from ..numerics.jit import kernel

__all__ = ["VanDerWaalsSphere", "inverse_square_attraction"]


class VanDerWaalsSphere(SphericalTip):
    """A spherical tip with van der Waals attraction -H R / (6 d^2) (no saturation)."""

    hamaker: Quantity("J", ge=0) = quantity(
        "3.4e-20 J", "Hamaker constant H of the van der Waals attraction (0 switches it off)")

    def hr6(self) -> float:
        """The van der Waals coefficient H R / 6 [J m]."""
        return self.hamaker * self.tip_radius / 6.0


@kernel(inline=True)
def inverse_square_attraction(k, gap):
    """Attractive force -k / gap^2 [N] of a non-contact model, k [N m^2].

    NaN for ``gap <= 0``: the tip has crashed into the sample and the model has no
    contact force (VEDA halts there, manual IV A 13); the engine reports the
    non-finite state.
    """
    if gap <= 0.0:
        return math.nan
    return -k / (gap * gap)
