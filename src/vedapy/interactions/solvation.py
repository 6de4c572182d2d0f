"""Conservative solvation forces in liquids: oscillatory solvation and hydration.

References
----------
Manual IV A 16 (after Jeffery et al., PRB 2004, with one slice of the tip, as VEDA
uses: the slice series does not converge, see the manual under eq. 22). With the
distance from the sample surface s = d - d_c (d_c the contact gap of the contact
model: a0 for DMT, 0 for Hertz), positive = repulsive:

``solvation`` (oscillatory, eq. 21 with one slice):
    F(s) = 2 pi R_s^2 k_B T rho cos(2 pi s / sigma) exp(-s / sigma)
``hydration`` (eq. 23):
    F(s) = 2 pi R_s^2 p_h exp(-s / lambda)

R_s is the effective tip radius of the solvation shells (may differ from the contact
model's tip radius). Both saturate at their value F(0) for s <= 0 (branch 1, a kink
the integrator locates); with ``continuous_gradient`` the formula continues below
s = 0 and there is one branch. In VEDA both are options added on top of any contact
model, hence they are registered as additive forces (``pack(contact_gap)``); the
oscillatory force is also a stand-alone model ``solvation`` whose sample surface is
at d = 0. The hysteretic (non-conservative) hydration force and the viscous
solvation damping (manual IV A 17) are not part of this module.
"""
from __future__ import annotations

import math

from pydantic import Field

from ..config.fields import Quantity, Strict, quantity
from ..constants import K_B
from .base import ADDITIVE_FORCES, MODELS, InteractionModel, pack
from ..numerics.jit import kernel
from .base import entry_dispatch

__all__ = ["SolvationParams", "HydrationParams",
           "solvation_force", "solvation_switch", "solvation_next_branch",
           "solvation_initial_branch",
           "hydration_force", "hydration_switch", "hydration_next_branch",
           "hydration_initial_branch"]

# packed parameter layout (both forces)
CONTACT_GAP, AMPLITUDE, LENGTH, CONTINUOUS = 0, 1, 2, 3


class _SolvationShell(Strict):
    """Parameters common to the solvation forces (manual IV A 16)."""

    solvation_tip_radius: Quantity("nm", gt=0) = quantity(
        "10 nm", "effective tip radius R_s for the solvation shells")
    continuous_gradient: bool = Field(
        False, description="continue the force below the sample surface instead of "
                           "saturating it at its surface value (stiff samples only)")

    def contact_gap(self) -> float:
        """Gap of the sample surface when used as a stand-alone model [m]."""
        return 0.0

    def _pack(self, contact_gap: float, amplitude: float, length: float):
        return pack(contact_gap, amplitude, length, 1.0 if self.continuous_gradient else 0.0)


class SolvationParams(_SolvationShell):
    """Oscillatory solvation force (manual eq. 21, one slice)."""

    sigma: Quantity("nm", gt=0) = quantity(
        "0.256 nm", "period and decay length sigma (about the liquid molecule diameter)")
    density: Quantity("1/m^3", ge=0) = quantity(
        "3.33e28 1/m^3", "number density rho of the liquid")
    temperature: Quantity("K", gt=0) = quantity("300 K", "temperature T")

    def kernel_id(self) -> int:
        from .kernel_table import KERNEL_IDS
        return KERNEL_IDS["solvation"]

    def pack(self, contact_gap: float = 0.0):
        return self._pack(contact_gap, 2.0 * math.pi * self.solvation_tip_radius**2 * K_B
                          * self.temperature * self.density, self.sigma)


class HydrationParams(_SolvationShell):
    """Monotonic hydration force (manual eq. 23)."""

    decay_length: Quantity("nm", gt=0) = quantity("0.245 nm", "decay length lambda")
    scaling: Quantity("Pa") = quantity(
        "2e7 Pa", "hydration scaling p_h (empirical; negative values attract)")

    def kernel_id(self) -> int:
        from .kernel_table import KERNEL_IDS
        return KERNEL_IDS["hydration"]

    def pack(self, contact_gap: float = 0.0):
        return self._pack(contact_gap, 2.0 * math.pi * self.solvation_tip_radius**2
                          * self.scaling, self.decay_length)


_SOLVATION = InteractionModel(
    "solvation", SolvationParams,
    "Oscillatory solvation force of an ordered liquid, saturating at the sample surface",
    "manual IV A 16, eq. 21")
MODELS.add("solvation", _SOLVATION)
ADDITIVE_FORCES.add("solvation", _SOLVATION)
ADDITIVE_FORCES.add("hydration", InteractionModel(
    "hydration", HydrationParams,
    "Monotonic hydration force, saturating at the sample surface", "manual IV A 16, eq. 23"))


# --- branches: 0 above the surface (formula), 1 at or below it (saturated) --------------

@kernel(inline=True)
def _saturation_switch(branch, gap, p):
    if p[CONTINUOUS] != 0.0:
        return 1.0
    return gap - p[CONTACT_GAP] if branch == 0 else p[CONTACT_GAP] - gap


@kernel(inline=True)
def _saturation_initial_branch(gap, p):
    return 0 if (p[CONTINUOUS] != 0.0 or gap > p[CONTACT_GAP]) else 1


@kernel(inline=True)
def solvation_force(branch, gap, rate, aux, p):
    if branch != 0:
        return p[AMPLITUDE]
    x = (gap - p[CONTACT_GAP]) / p[LENGTH]
    return p[AMPLITUDE] * math.cos(2.0 * math.pi * x) * math.exp(-x)


@kernel(inline=True)
def solvation_switch(branch, gap, rate, aux, p):
    return _saturation_switch(branch, gap, p)


@kernel(inline=True)
def solvation_next_branch(branch, gap, rate, aux, p):
    return 1 - branch


@kernel(inline=True)
def solvation_initial_branch(gap, rate, aux, p):
    return _saturation_initial_branch(gap, p)


@kernel(inline=True)
def hydration_force(branch, gap, rate, aux, p):
    if branch != 0:
        return p[AMPLITUDE]
    return p[AMPLITUDE] * math.exp(-(gap - p[CONTACT_GAP]) / p[LENGTH])


@kernel(inline=True)
def hydration_switch(branch, gap, rate, aux, p):
    return _saturation_switch(branch, gap, p)


@kernel(inline=True)
def hydration_next_branch(branch, gap, rate, aux, p):
    return 1 - branch


@kernel(inline=True)
def hydration_initial_branch(gap, rate, aux, p):
    return _saturation_initial_branch(gap, p)


def solvation_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(solvation_force, solvation_switch, solvation_next_branch, solvation_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)


def hydration_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(hydration_force, hydration_switch, hydration_next_branch, hydration_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)
