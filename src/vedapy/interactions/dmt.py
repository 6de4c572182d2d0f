"""Derjaguin-Muller-Toporov contact: van der Waals attraction plus Hertz repulsion.

References
----------
Manual IV A 5, eq. 8:
    F(d) = -H R / (6 d^2)                                     d >  a0
    F(d) = -H R / (6 a0^2) + 4/3 E* sqrt(R) (a0 - d)^(3/2)    d <= a0
The van der Waals adhesion (pull-off) force is F_ad = H R / (6 a0^2); either a0 or
F_ad may be given (manual III A 1, "Auto calculate intermolecular distance").
With ``viscoelastic = { model = "kelvin-voigt", viscosity = ... }`` the Hertz part is
the Kelvin-Voigt contact of manual IV B 2 with indentation a0 - d, plus the saturated
van der Waals force (last equation of IV B 2; kernel ``hertz-kv``, rigid tip; ``form =
"ad-hoc"``: eq. 31 with indentation a0 - d, VEDA's ad-hoc Kelvin-Voigt); with
``maxwell``, ``three-element`` or ``prony`` the relaxing sample of viscoelastic/mdr.py
with the same attraction added.

Branches: 0 = no contact (d > a0), 1 = contact (d <= a0); Kelvin-Voigt: see
``viscoelastic.kelvin_voigt``.
"""
from __future__ import annotations

from pydantic import model_validator

from ..config.fields import quantity
from .base import MODELS, InteractionModel, pack
from .common import ElasticContact, SphericalTip, VanDerWaalsAdhesion
from .laws import hertz_sphere_coefficient, power_15, vdw_continued, vdw_saturated
from .viscoelastic import RelaxingSample, ViscoelasticOption, check_viscoelastic, pack_hertz_kv
from .viscoelastic.mdr import sphere_profile
from ..numerics.jit import kernel
from .base import entry_dispatch

__all__ = ["DMTParams", "dmt_force", "dmt_switch", "dmt_next_branch", "dmt_initial_branch"]

# packed parameter layout
A0, HR6, K_HERTZ = 0, 1, 2


class DMTParams(RelaxingSample, SphericalTip, ElasticContact, VanDerWaalsAdhesion):
    """Parameters of the DMT model (manual eq. 8)."""

    viscoelastic: ViscoelasticOption = quantity(
        None, "viscoelasticity of the Hertz part (manual IV B): { model = \"kelvin-voigt\", "
              "viscosity = \"500 Pa s\" }, maxwell, three-element or prony (see the user guide)")

    @model_validator(mode="after")
    def _check_viscoelastic(self):
        check_viscoelastic(self.viscoelastic, "dmt", "viscosity")
        self.check_relaxing()
        return self

    def tip_profile(self):
        return (*sphere_profile(self.tip_radius), self.tip_radius)

    def contact_gap(self) -> float:
        return self.a0()

    def kernel_id(self) -> int:
        from .kernel_table import KERNEL_IDS
        if self.relaxing():
            return KERNEL_IDS["viscoelastic-mdr"]
        return KERNEL_IDS["hertz-kv" if self.viscoelastic is not None else "dmt"]

    def pack(self):
        if self.relaxing():
            return self.pack_relaxing(a0=self.a0(), hr6=self.hr6())
        if self.viscoelastic is not None:
            return pack_hertz_kv(self.e_star_rigid_tip(), self.poisson, self.shear_modulus(),
                                 self.tip_radius, self.viscoelastic.viscosity,
                                 a0=self.a0(), hr6=self.hr6(),
                                 ad_hoc=self.viscoelastic.form == "ad-hoc")
        return pack(self.a0(), self.hr6(), hertz_sphere_coefficient(self.e_star(), self.tip_radius))


MODELS.add("dmt", InteractionModel(
    "dmt", DMTParams, "DMT: van der Waals attraction, Hertz contact below a0",
    "manual eq. 8 (Kelvin-Voigt: IV B 2)"))


@kernel(inline=True)
def dmt_force(branch, gap, rate, aux, p):
    a0 = p[A0]
    if branch == 0:
        return vdw_continued(p[HR6], gap, a0)
    return vdw_saturated(p[HR6], a0, a0) + p[K_HERTZ] * power_15(a0 - gap)


@kernel(inline=True)
def dmt_switch(branch, gap, rate, aux, p):
    return gap - p[A0] if branch == 0 else p[A0] - gap


@kernel(inline=True)
def dmt_next_branch(branch, gap, rate, aux, p):
    return 1 - branch


@kernel(inline=True)
def dmt_initial_branch(gap, rate, aux, p):
    return 0 if gap > p[A0] else 1


def dmt_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(dmt_force, dmt_switch, dmt_next_branch, dmt_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)
