"""Hertz (Sneddon) contact of a conical tip with an elastic half-space.

References
----------
Manual IV A 4, eq. 7, theta the half opening angle (cone axis to surface; VEDA's GUI
"cone half-angle", the manual's "interior angle"):
    F(d) = 0                              d > 0
    F(d) = 2 E* tan(theta) / pi (-d)^2    d <= 0

Branches: 0 = no contact (d > 0), 1 = contact (d <= 0).
"""
from __future__ import annotations


from .base import MODELS, InteractionModel, pack
from .common import ConicalTip, ElasticContact
from .laws import power_2, sneddon_cone_coefficient
from ..numerics.jit import kernel
from .base import entry_dispatch

__all__ = ["HertzConeParams", "hertz_cone_force", "hertz_cone_switch",
           "hertz_cone_next_branch", "hertz_cone_initial_branch"]

K_CONE = 0


class HertzConeParams(ConicalTip, ElasticContact):
    """Parameters of the conical-tip Hertz model (manual eq. 7)."""

    def contact_gap(self) -> float:
        return 0.0

    def kernel_id(self) -> int:
        from .kernels import KERNEL_IDS
        return KERNEL_IDS["hertz-cone"]

    def pack(self):
        return pack(sneddon_cone_coefficient(self.e_star(), self.tip_half_angle))


MODELS.add("hertz-cone", InteractionModel(
    "hertz-cone", HertzConeParams, "Hertz (Sneddon) contact of a conical tip, no attraction",
    "manual eq. 7"))


@kernel(inline=True)
def hertz_cone_force(branch, gap, rate, aux, p):
    if branch == 0:
        return 0.0
    return p[K_CONE] * power_2(-gap)


@kernel(inline=True)
def hertz_cone_switch(branch, gap, rate, aux, p):
    return gap if branch == 0 else -gap


@kernel(inline=True)
def hertz_cone_next_branch(branch, gap, rate, aux, p):
    return 1 - branch


@kernel(inline=True)
def hertz_cone_initial_branch(gap, rate, aux, p):
    return 0 if gap > 0.0 else 1


def hertz_cone_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(hertz_cone_force, hertz_cone_switch, hertz_cone_next_branch, hertz_cone_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)
