"""DMT contact plus the DLVO electrostatic double-layer force (liquids).

References
----------
Manual IV A 6, eq. 9, with K_D = 1 / (Debye length):
    F(d) = 4 pi R sigma_T sigma_S / (eps eps0 K_D) exp(-K_D d) - H R / (6 d^2)     d > a0
    F(d) = 4 pi R sigma_T sigma_S / (eps eps0 K_D) exp(-K_D a0) - H R / (6 a0^2)
           + 4/3 E* sqrt(R) (a0 - d)^(3/2)                                           d <= a0
i.e. the DMT force of eq. 8 plus a double-layer force saturated at a0. When F_ad is
given it sets a0 from the van der Waals part only (manual fig. 81 caption).
Note: VEDA's source lets the exponential keep growing below a0; this follows the
manual's eq. 9 (saturated, so the force stays continuous and the contact branch smooth).

Branches: 0 = no contact (d > a0), 1 = contact (d <= a0).
"""
from __future__ import annotations

import math


from ..config.fields import Quantity, quantity
from ..constants import EPSILON_0
from .base import MODELS, InteractionModel, pack
from .common import ElasticContact, SphericalTip, VanDerWaalsAdhesion
from .dmt import A0, dmt_force, dmt_initial_branch, dmt_next_branch, dmt_switch
from .laws import hertz_sphere_coefficient
from ..numerics.jit import kernel
from .base import entry_dispatch

__all__ = ["DMTDLVOParams", "dmt_dlvo_force", "dmt_dlvo_switch", "dmt_dlvo_next_branch",
           "dmt_dlvo_initial_branch"]

# packed layout: the DMT layout (A0, HR6, K_HERTZ) followed by the double layer
C_DLVO, K_D = 3, 4


class DMTDLVOParams(SphericalTip, ElasticContact, VanDerWaalsAdhesion):
    """Parameters of the DMT + DLVO model (manual eq. 9)."""

    debye_length: Quantity("um", gt=0) = quantity("0.001 um", "Debye length 1/K_D of the liquid")
    dielectric_constant: Quantity("", gt=0) = quantity(80, "dielectric constant eps of the medium")
    tip_charge_density: Quantity("C/m^2") = quantity(
        "-0.0025 C/m^2", "surface charge density sigma_T of the tip")
    sample_charge_density: Quantity("C/m^2") = quantity(
        "-0.032 C/m^2", "surface charge density sigma_S of the sample")

    def double_layer_coefficient(self) -> float:
        """4 pi R sigma_T sigma_S / (eps eps0 K_D) [N] of eq. 9."""
        return (4.0 * math.pi * self.tip_radius * self.tip_charge_density
                * self.sample_charge_density * self.debye_length
                / (self.dielectric_constant * EPSILON_0))

    def contact_gap(self) -> float:
        return self.a0()

    def kernel_id(self) -> int:
        from .kernel_table import KERNEL_IDS
        return KERNEL_IDS["dmt-dlvo"]

    def pack(self):
        return pack(self.a0(), self.hr6(), hertz_sphere_coefficient(self.e_star(), self.tip_radius),
                    self.double_layer_coefficient(), 1.0 / self.debye_length)


MODELS.add("dmt-dlvo", InteractionModel(
    "dmt-dlvo", DMTDLVOParams, "DMT plus DLVO electrostatic double-layer force (liquids)",
    "manual eq. 9"))


@kernel(inline=True)
def dmt_dlvo_force(branch, gap, rate, aux, p):
    d = gap if (branch == 0 and gap > p[A0]) else p[A0]
    return dmt_force(branch, gap, rate, aux, p) + p[C_DLVO] * math.exp(-p[K_D] * d)


@kernel(inline=True)
def dmt_dlvo_switch(branch, gap, rate, aux, p):
    return dmt_switch(branch, gap, rate, aux, p)


@kernel(inline=True)
def dmt_dlvo_next_branch(branch, gap, rate, aux, p):
    return dmt_next_branch(branch, gap, rate, aux, p)


@kernel(inline=True)
def dmt_dlvo_initial_branch(gap, rate, aux, p):
    return dmt_initial_branch(gap, rate, aux, p)


def dmt_dlvo_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(dmt_dlvo_force, dmt_dlvo_switch, dmt_dlvo_next_branch, dmt_dlvo_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)
