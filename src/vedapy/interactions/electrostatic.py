"""Long-range (non-contact) electrostatic forces between a biased tip and the sample.

References
----------
Manual IV A 13. The tip-sample potential difference is
V = V_DC - phi_surface + V_AC cos(omega_AC t); only the DC part is supported (the
kernel contract has no time argument), so V = V_DC - phi_surface.

``electrostatic-xu``, eq. 17 (sphere over a dielectric):
    F(d) = -4 pi eps0 (eps - 1)/(eps + 1) R^2 V^2 / d^2
``electrostatic-gil``, eq. 18 (truncated cone of height h and opening angle theta_tip
ending in a paraboloid of radius R, delta = R / tan^2(theta_tip / 2), plus the lever
of length l, width w, tilted by theta_lever, plus van der Waals):
    F(d) = -4 pi eps eps0 V^2 / (pi - theta_lever)^2
             [ ln((d - delta/2 + h) / (d + delta/2))
               - sin(theta_tip/2) (h - delta) (d - delta/2) / ((d - delta/2 + h)(d + delta/2)) ]
           - eps eps0 V^2 w l (tan theta_lever / theta_lever)^2
             / ((h + d)(h + d + 2 l tan(theta_lever / 2)))
           - H R / (6 d^2)
Eq. 18 as printed gives the cone term with a positive (repulsive) sign and omits the
lever term although it defines the lever's l, w and theta_lever; the attractive sign
and the lever term above are those of VEDA's implementation (the lever term vanishes
for w = 0, leaving the printed cone term). Both models have one smooth branch on
d > 0 and no contact: the force is NaN for d <= 0 (VEDA halts with a tip-crash error).
"""
from __future__ import annotations

import math

from pydantic import model_validator

from ..config.fields import Quantity, Strict, quantity
from ..constants import EPSILON_0
from .base import MODELS, InteractionModel, pack
from .common import SphericalTip
from .vdw import VanDerWaalsSphere, inverse_square_attraction
from ..numerics.jit import kernel
from .base import entry_dispatch

__all__ = ["ElectrostaticXuParams", "ElectrostaticGilParams",
           "electrostatic_xu_force", "electrostatic_xu_switch",
           "electrostatic_xu_next_branch", "electrostatic_xu_initial_branch",
           "electrostatic_gil_force", "electrostatic_gil_switch",
           "electrostatic_gil_next_branch", "electrostatic_gil_initial_branch"]


class TipBias(Strict):
    """Tip-sample bias and the dielectric constant of the imaging medium."""

    dielectric_constant: Quantity("", ge=1) = quantity(
        80, "dielectric constant eps of the imaging medium (air ~ 1, water ~ 80)")
    dc_bias_voltage: Quantity("V") = quantity("5 V", "tip-sample DC bias V_DC")
    surface_potential: Quantity("V") = quantity("0 V", "surface potential phi_surface")
    ac_bias_voltage: Quantity("V") = quantity(
        "0 V", "tip-sample AC bias V_AC (only 0 is supported so far)")
    bias_frequency: Quantity("kHz", ge=0) = quantity(
        "5 kHz", "frequency of the AC bias (unused while V_AC = 0)")

    @model_validator(mode="after")
    def _dc_only(self):
        if self.ac_bias_voltage != 0.0:
            raise ValueError(
                f"ac_bias_voltage = {self.ac_bias_voltage:g} V: an AC bias makes the force "
                "time dependent, which the tip-sample kernels do not support yet; set "
                "ac_bias_voltage = 0 (DC bias and surface potential are supported)")
        return self

    def voltage(self) -> float:
        """Tip-sample potential difference V = V_DC - phi_surface [V]."""
        return self.dc_bias_voltage - self.surface_potential


# --- Xu & Salmeron, eq. 17 -------------------------------------------------------------

XU_K = 0


class ElectrostaticXuParams(TipBias, SphericalTip):
    """Parameters of the sphere-dielectric electrostatic model (manual eq. 17)."""

    def contact_gap(self) -> float:
        return 0.0

    def kernel_id(self) -> int:
        from .kernel_table import KERNEL_IDS
        return KERNEL_IDS["electrostatic-xu"]

    def pack(self):
        eps = self.dielectric_constant
        return pack(4.0 * math.pi * EPSILON_0 * (eps - 1.0) / (eps + 1.0)
                    * self.tip_radius**2 * self.voltage()**2)


MODELS.add("electrostatic-xu", InteractionModel(
    "electrostatic-xu", ElectrostaticXuParams,
    "Long-range electrostatic force on a biased sphere over a dielectric (non-contact)",
    "manual IV A 13, eq. 17"))


@kernel(inline=True)
def electrostatic_xu_force(branch, gap, rate, aux, p):
    return inverse_square_attraction(p[XU_K], gap)


@kernel(inline=True)
def electrostatic_xu_switch(branch, gap, rate, aux, p):
    return 1.0


@kernel(inline=True)
def electrostatic_xu_next_branch(branch, gap, rate, aux, p):
    return branch


@kernel(inline=True)
def electrostatic_xu_initial_branch(gap, rate, aux, p):
    return 0


# --- Gil et al., eq. 18 ----------------------------------------------------------------

GIL_HR6, GIL_K_CONE, GIL_HALF_DELTA, GIL_H, GIL_C3, GIL_K_LEVER, GIL_C4 = range(7)


class ElectrostaticGilParams(TipBias, VanDerWaalsSphere):
    """Parameters of the cone + lever electrostatic model with van der Waals (eq. 18)."""

    cantilever_length: Quantity("um", ge=0) = quantity("100 um", "cantilever length l")
    cantilever_width: Quantity("um", ge=0) = quantity("30 um", "cantilever width w")
    cantilever_angle: Quantity("deg", ge=0, lt=90) = quantity(
        "10 deg", "angle theta_lever of the cantilever with the sample surface")
    tip_height: Quantity("um", gt=0) = quantity("10 um", "tip (cone) height h")
    cone_opening_angle: Quantity("deg", gt=0, lt=180) = quantity(
        "10 deg", "opening angle theta_tip of the tip cone")

    @model_validator(mode="after")
    def _cone_taller_than_truncation(self):
        if not self.tip_height > self.truncation_height():
            raise ValueError(
                f"tip_height = {self.tip_height * 1e6:g} um must exceed the height "
                f"delta = tip_radius / tan^2(cone_opening_angle / 2) = "
                f"{self.truncation_height() * 1e6:g} um of the truncated part of the cone; "
                "increase tip_height or cone_opening_angle, or decrease tip_radius")
        return self

    def truncation_height(self) -> float:
        """Height delta = R / tan^2(theta_tip / 2) [m] of the truncated part of the cone."""
        return self.tip_radius / math.tan(0.5 * self.cone_opening_angle) ** 2

    def contact_gap(self) -> float:
        return 0.0

    def kernel_id(self) -> int:
        from .kernel_table import KERNEL_IDS
        return KERNEL_IDS["electrostatic-gil"]

    def pack(self):
        eeV2 = self.dielectric_constant * EPSILON_0 * self.voltage() ** 2
        th = self.cantilever_angle
        tan_ratio = math.tan(th) / th if th > 0.0 else 1.0
        delta = self.truncation_height()
        h = self.tip_height
        return pack(
            self.hr6(),
            4.0 * math.pi * eeV2 / (math.pi - th) ** 2,
            0.5 * delta,
            h,
            math.sin(0.5 * self.cone_opening_angle) * (h - delta),
            eeV2 * self.cantilever_width * self.cantilever_length * tan_ratio**2,
            2.0 * self.cantilever_length * math.tan(0.5 * th))


MODELS.add("electrostatic-gil", InteractionModel(
    "electrostatic-gil", ElectrostaticGilParams,
    "Long-range electrostatic force on a biased cone + lever, plus van der Waals "
    "(non-contact)", "manual IV A 13, eq. 18"))


@kernel(inline=True)
def electrostatic_gil_force(branch, gap, rate, aux, p):
    if gap <= 0.0:
        return math.nan
    h = p[GIL_H]
    a = gap + p[GIL_HALF_DELTA]
    b = gap - p[GIL_HALF_DELTA] + h
    cone = -p[GIL_K_CONE] * (math.log(b / a) - p[GIL_C3] * (gap - p[GIL_HALF_DELTA]) / (a * b))
    lever = -p[GIL_K_LEVER] / ((h + gap) * (h + gap + p[GIL_C4]))
    return cone + lever + inverse_square_attraction(p[GIL_HR6], gap)


@kernel(inline=True)
def electrostatic_gil_switch(branch, gap, rate, aux, p):
    return 1.0


@kernel(inline=True)
def electrostatic_gil_next_branch(branch, gap, rate, aux, p):
    return branch


@kernel(inline=True)
def electrostatic_gil_initial_branch(gap, rate, aux, p):
    return 0


def electrostatic_xu_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(electrostatic_xu_force, electrostatic_xu_switch, electrostatic_xu_next_branch, electrostatic_xu_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)


def electrostatic_gil_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(electrostatic_gil_force, electrostatic_gil_switch, electrostatic_gil_next_branch, electrostatic_gil_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)
