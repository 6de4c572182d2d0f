"""Hertz contact of a spherical (paraboloidal) tip with an elastic half-space.

References
----------
Manual IV A 3, eq. 4-5:
    F(d) = 0                              d > 0
    F(d) = 4/3 E* sqrt(R) (-d)^(3/2)      d <= 0
With ``viscoelastic = { model = "kelvin-voigt", viscosity = ... }`` the Kelvin-Voigt
contact of manual IV B 2 (kernel ``hertz-kv``; rigid tip, E* = E / (1 - nu^2), as VEDA;
``form = "ad-hoc"``: eq. 31, VEDA's ad-hoc Kelvin-Voigt);
with ``maxwell``, ``three-element`` or ``prony`` a relaxing sample for any contact
history (manual IV B 4-6; kernel ``viscoelastic-mdr``, see viscoelastic/mdr.py).

Branches: 0 = no contact (d > 0), 1 = contact (d <= 0); Kelvin-Voigt: see
``viscoelastic.kelvin_voigt``.
"""
from __future__ import annotations

from pydantic import model_validator

from ..config.fields import quantity
from .base import MODELS, InteractionModel, pack
from .common import ElasticContact, SphericalTip
from .laws import hertz_sphere_coefficient, power_15
from .viscoelastic import RelaxingSample, ViscoelasticOption, check_viscoelastic, pack_hertz_kv
from .viscoelastic.mdr import sphere_profile
from ..numerics.jit import kernel
from .base import entry_dispatch

__all__ = ["HertzParams", "hertz_force", "hertz_switch", "hertz_next_branch",
           "hertz_initial_branch"]

K_HERTZ = 0


class HertzParams(RelaxingSample, SphericalTip, ElasticContact):
    """Parameters of the Hertz model (manual eq. 4)."""

    viscoelastic: ViscoelasticOption = quantity(
        None, "viscoelastic sample (manual IV B): { model = \"kelvin-voigt\", viscosity = "
              "\"500 Pa s\" }, maxwell, three-element or prony (see the user guide)")

    @model_validator(mode="after")
    def _check_viscoelastic(self):
        check_viscoelastic(self.viscoelastic, "hertz", "viscosity")
        self.check_relaxing()
        return self

    def tip_profile(self):
        return (*sphere_profile(self.tip_radius), self.tip_radius)

    def contact_gap(self) -> float:
        return 0.0

    def kernel_id(self) -> int:
        from .kernel_table import KERNEL_IDS
        if self.relaxing():
            return KERNEL_IDS["viscoelastic-mdr"]
        return KERNEL_IDS["hertz-kv" if self.viscoelastic is not None else "hertz"]

    def pack(self):
        if self.relaxing():
            return self.pack_relaxing()
        if self.viscoelastic is not None:
            return pack_hertz_kv(self.e_star_rigid_tip(), self.poisson, self.shear_modulus(),
                                 self.tip_radius, self.viscoelastic.viscosity,
                                 ad_hoc=self.viscoelastic.form == "ad-hoc")
        return pack(hertz_sphere_coefficient(self.e_star(), self.tip_radius))


MODELS.add("hertz", InteractionModel(
    "hertz", HertzParams, "Hertz contact of a spherical tip, no attraction",
    "manual eq. 4-5 (Kelvin-Voigt: IV B 2)"))


@kernel(inline=True)
def hertz_force(branch, gap, rate, aux, p):
    if branch == 0:
        return 0.0
    return p[K_HERTZ] * power_15(-gap)


@kernel(inline=True)
def hertz_switch(branch, gap, rate, aux, p):
    return gap if branch == 0 else -gap


@kernel(inline=True)
def hertz_next_branch(branch, gap, rate, aux, p):
    return 1 - branch


@kernel(inline=True)
def hertz_initial_branch(gap, rate, aux, p):
    return 0 if gap > 0.0 else 1


def hertz_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(hertz_force, hertz_switch, hertz_next_branch, hertz_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)
