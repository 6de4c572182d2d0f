"""Conical-tip contact with the bottom-effect correction for thin samples (Gavara-Chadwick).

A rigid conical tip (half opening angle theta) indents an incompressible layer of
thickness h that slips without friction on a rigid substrate; E is the sample's
Young's modulus.

References
----------
Manual IV A 9, eq. 14 ("bottom effect cone corrected"), with delta = -d:
    F = 8 E tan(theta) delta^2 / (3 pi) [1 + 1.7795 (2 tan(theta) / pi^2) (delta / h)
        + 16 (1.7795^2) tan^2(theta) (delta^2 / h^2)]                   d <= 0
    F = 0                                                               d > 0

Branches: 0 = no contact (d > 0), 1 = contact (d <= 0).
"""
from __future__ import annotations

import math


from .base import MODELS, InteractionModel, pack
from .common import ConicalTip, IncompressibleLayer, LayerThickness
from .laws import power_2
from ..numerics.jit import kernel
from .base import entry_dispatch

__all__ = ["ConeBottomEffectParams", "cone_bottom_effect_force", "cone_bottom_effect_switch",
           "cone_bottom_effect_next_branch", "cone_bottom_effect_initial_branch"]

K_BEC, C1, C2 = 0, 1, 2
ALPHA = 1.7795


class ConeBottomEffectParams(ConicalTip, IncompressibleLayer, LayerThickness):
    """Parameters of the bottom-effect corrected cone model (manual eq. 14)."""

    def contact_gap(self) -> float:
        return 0.0

    def kernel_id(self) -> int:
        from .kernel_table import KERNEL_IDS
        return KERNEL_IDS["cone-bottom-effect"]

    def pack(self):
        t, h = math.tan(self.tip_half_angle), self.thickness
        return pack(8.0 * self.youngs_modulus * t / (3.0 * math.pi),
                    ALPHA * 2.0 * t / (math.pi**2 * h), 16.0 * ALPHA**2 * t * t / (h * h))


MODELS.add("cone-bottom-effect", InteractionModel(
    "cone-bottom-effect", ConeBottomEffectParams,
    "conical tip on a thin incompressible layer, bottom-effect corrected (Gavara-Chadwick)",
    "manual eq. 14"))


@kernel(inline=True)
def cone_bottom_effect_force(branch, gap, rate, aux, p):
    if branch == 0 or gap >= 0.0:
        return 0.0
    delta = -gap
    return p[K_BEC] * power_2(delta) * (1.0 + delta * (p[C1] + delta * p[C2]))


@kernel(inline=True)
def cone_bottom_effect_switch(branch, gap, rate, aux, p):
    return gap if branch == 0 else -gap


@kernel(inline=True)
def cone_bottom_effect_next_branch(branch, gap, rate, aux, p):
    return 1 - branch


@kernel(inline=True)
def cone_bottom_effect_initial_branch(gap, rate, aux, p):
    return 0 if gap > 0.0 else 1


def cone_bottom_effect_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(cone_bottom_effect_force, cone_bottom_effect_switch, cone_bottom_effect_next_branch, cone_bottom_effect_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)
