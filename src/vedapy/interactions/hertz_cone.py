"""Hertz (Sneddon) contact of a conical tip with an elastic half-space.

References
----------
Manual IV A 4, eq. 7, theta the half opening angle (cone axis to surface; VEDA's GUI
"cone half-angle", the manual's "interior angle"):
    F(d) = 0                              d > 0
    F(d) = 2 E* tan(theta) / pi (-d)^2    d <= 0

With ``viscoelastic = { model = "maxwell" | "three-element" | "prony", ... }`` a relaxing
sample for any contact history (manual IV B 3-6, eq. 39; kernel ``viscoelastic-mdr``, rigid
tip, see viscoelastic/mdr.py).

Branches: 0 = no contact (d > 0), 1 = contact (d <= 0).
"""
from __future__ import annotations


from pydantic import model_validator

from ..config.fields import quantity
from .base import MODELS, InteractionModel, pack
from .common import ConicalTip, ElasticContact
from .laws import power_2, sneddon_cone_coefficient
from .viscoelastic import RelaxingSample, ViscoelasticOption, check_viscoelastic
from .viscoelastic.mdr import cone_profile
from ..numerics.jit import kernel
from .base import entry_dispatch

__all__ = ["HertzConeParams", "hertz_cone_force", "hertz_cone_switch",
           "hertz_cone_next_branch", "hertz_cone_initial_branch"]

K_CONE = 0


CONE_MESH_DEPTH = 20e-9     # [m] default depth of a relaxing sample's mesh under a cone


class HertzConeParams(RelaxingSample, ConicalTip, ElasticContact):
    """Parameters of the conical-tip Hertz model (manual eq. 7)."""

    viscoelastic: ViscoelasticOption = quantity(
        None, "relaxing sample (manual IV B 3-6): maxwell, three-element or prony "
              "(see the user guide)")

    @model_validator(mode="after")
    def _check_viscoelastic(self):
        check_viscoelastic(self.viscoelastic, "hertz-cone", "viscosity", kelvin_voigt=False)
        self.check_relaxing()
        return self

    def tip_profile(self):
        return (*cone_profile(self.tip_half_angle), CONE_MESH_DEPTH)

    def contact_gap(self) -> float:
        return 0.0

    def kernel_id(self) -> int:
        from .kernel_table import KERNEL_IDS
        return KERNEL_IDS["viscoelastic-mdr" if self.relaxing() else "hertz-cone"]

    def pack(self):
        if self.relaxing():
            return self.pack_relaxing()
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
