"""Hertz contact with the bottom-effect correction for thin samples (Dimitriadis et al.).

A rigid spherical tip indents an incompressible (nu = 0.5) layer of thickness h that
slips without friction on a rigid substrate (the bonded case is not implemented, as
in VEDA). E is the sample's Young's modulus (no tip compliance, no Poisson's ratio).

References
----------
Manual IV A 9, eq. 13, with delta = -d and chi = sqrt(R delta) / h:
    F = 16 E / 9 R^(1/2) delta^(3/2) [1 + 0.884 chi + 0.781 chi^2 + 0.386 chi^3
        + 0.0048 chi^4]                                                 d <= 0
    F = 0                                                               d > 0

Branches: 0 = no contact (d > 0), 1 = contact (d <= 0).
"""
from __future__ import annotations

import math


from .base import MODELS, InteractionModel, pack
from .common import IncompressibleLayer, LayerThickness, SphericalTip
from .laws import power_15
from ..numerics.jit import kernel
from .base import entry_dispatch

__all__ = ["HertzBottomEffectParams", "hertz_bottom_effect_force", "hertz_bottom_effect_switch",
           "hertz_bottom_effect_next_branch", "hertz_bottom_effect_initial_branch"]

K_BEC, SQRT_R_OVER_H = 0, 1


class HertzBottomEffectParams(SphericalTip, IncompressibleLayer, LayerThickness):
    """Parameters of the bottom-effect corrected Hertz model (manual eq. 13)."""

    def contact_gap(self) -> float:
        return 0.0

    def kernel_id(self) -> int:
        from .kernel_table import KERNEL_IDS
        return KERNEL_IDS["hertz-bottom-effect"]

    def pack(self):
        return pack(16.0 / 9.0 * self.youngs_modulus * math.sqrt(self.tip_radius),
                    math.sqrt(self.tip_radius) / self.thickness)


MODELS.add("hertz-bottom-effect", InteractionModel(
    "hertz-bottom-effect", HertzBottomEffectParams,
    "Hertz sphere on a thin incompressible layer, bottom-effect corrected (Dimitriadis)",
    "manual eq. 13"))


@kernel(inline=True)
def hertz_bottom_effect_force(branch, gap, rate, aux, p):
    if branch == 0 or gap >= 0.0:
        return 0.0
    chi = p[SQRT_R_OVER_H] * math.sqrt(-gap)
    series = 1.0 + chi * (0.884 + chi * (0.781 + chi * (0.386 + chi * 0.0048)))
    return p[K_BEC] * power_15(-gap) * series


@kernel(inline=True)
def hertz_bottom_effect_switch(branch, gap, rate, aux, p):
    return gap if branch == 0 else -gap


@kernel(inline=True)
def hertz_bottom_effect_next_branch(branch, gap, rate, aux, p):
    return 1 - branch


@kernel(inline=True)
def hertz_bottom_effect_initial_branch(gap, rate, aux, p):
    return 0 if gap > 0.0 else 1


def hertz_bottom_effect_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(hertz_bottom_effect_force, hertz_bottom_effect_switch, hertz_bottom_effect_next_branch, hertz_bottom_effect_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)
