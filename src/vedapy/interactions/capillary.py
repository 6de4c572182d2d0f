"""Hysteretic capillary force (Kober et al.), added on top of a contact model.

References
----------
Manual IV A 14, eq. 19, with a0 the contact model's contact gap (DMT's intermolecular
distance, 0 for Hertz), D0 the gap at which the neck breaks and Delta E the energy
dissipated per cycle:
    F = 0                                   m = 0
    F = 2 Delta E / D0^2 (d - D0)           d >= a0, m = 1
    F = 2 Delta E / D0^2 (a0 - D0) = F_ad,cap  d < a0, m = 1
The meniscus forms (m: 0 -> 1) when d < a0 and breaks (m: 1 -> 0) when d > D0;
otherwise m keeps its value. One approach-retract loop below a0 dissipates
Delta E (1 - a0/D0)^2, i.e. exactly Delta E for a0 = 0 (Hertz-type contact).

Branches (the meniscus state m): 0 = no meniscus (m = 0); 1 = meniscus, stretched
(m = 1, d >= a0); 2 = meniscus, saturated (m = 1, d < a0). The force jumps from 0 to
F_ad,cap when the meniscus forms (0 -> 2), is continuous between 1 and 2, and is
continuous (zero) where the neck breaks at D0 (1 -> 0).
"""
from __future__ import annotations


from ..config.fields import Quantity, Strict, quantity
from .base import ADDITIVE_FORCES, InteractionModel, pack
from ..numerics.jit import kernel
from .base import entry_dispatch

__all__ = ["CapillaryParams", "capillary_force", "capillary_switch", "capillary_next_branch",
           "capillary_initial_branch"]

A0, D0, C_CAP = 0, 1, 2
OFF, STRETCHED, SATURATED = 0, 1, 2


class CapillaryParams(Strict):
    """Parameters of the capillary force (manual eq. 19)."""

    critical_gap: Quantity("nm", gt=0) = quantity(
        "0.6 nm", "critical gap D0 at which the capillary neck breaks")
    energy: Quantity("eV", ge=0) = quantity(
        "5 eV", "energy Delta E dissipated per approach-retract cycle")

    def kernel_id(self) -> int:
        from .kernel_table import KERNEL_IDS
        return KERNEL_IDS["capillary"]

    def pack(self, contact_gap: float):
        """Packed parameters; `contact_gap` is the contact model's a0 [m] (0 for Hertz)."""
        if not self.critical_gap > contact_gap:
            raise ValueError(
                f"capillary critical_gap D0 = {self.critical_gap * 1e9:.6g} nm must exceed the "
                f"contact model's contact gap a0 = {contact_gap * 1e9:.6g} nm")
        d0 = self.critical_gap
        return pack(contact_gap, d0, 2.0 * self.energy / (d0 * d0))


ADDITIVE_FORCES.add("capillary", InteractionModel(
    "capillary", CapillaryParams,
    "hysteretic capillary neck: forms below a0, breaks above D0, dissipates Delta E",
    "manual eq. 19"))


@kernel(inline=True)
def capillary_force(branch, gap, rate, aux, p):
    if branch == OFF:
        return 0.0
    if branch == STRETCHED:
        return p[C_CAP] * (gap - p[D0])
    return p[C_CAP] * (p[A0] - p[D0])


@kernel(inline=True)
def capillary_switch(branch, gap, rate, aux, p):
    if branch == OFF:
        return gap - p[A0]
    if branch == STRETCHED:
        return min(gap - p[A0], p[D0] - gap)
    return p[A0] - gap


@kernel(inline=True)
def capillary_next_branch(branch, gap, rate, aux, p):
    if branch == OFF:
        return SATURATED
    if branch == SATURATED:
        return STRETCHED
    return SATURATED if abs(gap - p[A0]) < abs(p[D0] - gap) else OFF


@kernel(inline=True)
def capillary_initial_branch(gap, rate, aux, p):
    return SATURATED if gap < p[A0] else OFF


def capillary_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(capillary_force, capillary_switch, capillary_next_branch, capillary_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)
