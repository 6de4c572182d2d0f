"""DMT contact with surface energy hysteresis (manual IV A 20).

References
----------
Manual IV A 20. Forming the interface costs more energy than breaking it releases: the
force on retraction is more attractive than on approach by the surface-energy change
gamma [J/m^2] (one parameter, continuous at a0):

    F_app(d) = DMT (manual eq. 8)
    F_ret(d) = F_app(d) - 4 pi R gamma min(1, a0^2 / d^2)

and the force follows F_app while the tip approaches (d' < 0) and F_ret while it
retracts. The manual's continuous transition: when the velocity reverses at the gap d0,
with F* the force there, the force becomes

    F(d) = F_m(d) + (F* - F_m(d0)) exp(-|d - d0| / lambda)

(m the new direction's law, lambda a transition length, 0.1 nm by default), which
allows any number of reversals at any gaps (bimodal) and keeps the force continuous.

State: the branch is the contact state (0: d > a0, 1: d <= a0, the DMT convention);
the direction m, the reversal gap d0 and the offset F* - F_m(d0) are the model's
memory, kept in its packed parameters (the last three slots) and updated at the
velocity-reversal events (``next_branch``) and set from the initial motion
(``initial_branch``). The switching function is the smaller of
the contact boundary's and the velocity sign's. A full cycle that enters contact to
d_min and retracts to d_max dissipates
W = 4 pi R gamma [(a0 - d_min) - lambda (1 - e^-(a0 - d_min)/lambda) + a0 (1 - a0/d_max)]
(up to the transition tail beyond a0).
"""
from __future__ import annotations

import math

from ..config.fields import Quantity, quantity
from ..numerics.jit import kernel
from .base import MODELS, InteractionModel, entry_dispatch, pack
from .common import ElasticContact, SphericalTip, VanDerWaalsAdhesion
from .dmt import dmt_force
from .laws import hertz_sphere_coefficient

__all__ = ["DMTSurfaceEnergyHysteresisParams", "seh_work"]

# the first three slots are DMT's packed parameters (dmt.py), so F_app is dmt_force
A0, HR6, K_HERTZ, DGAMMA, LAMBDA, MODE, D0, OFFSET = range(8)
APPROACH, RETRACT = 0.0, 1.0


class DMTSurfaceEnergyHysteresisParams(SphericalTip, ElasticContact, VanDerWaalsAdhesion):
    """DMT with surface energy hysteresis (manual IV A 20)."""

    surface_energy_change: Quantity("J/m^2", ge=0) = quantity(
        "0.01 J/m^2", "change gamma of the surface energy between approach and retract")
    transition_length: Quantity("nm", gt=0) = quantity(
        "0.1 nm", "decay length lambda of the transition after a velocity reversal")

    def contact_gap(self) -> float:
        return self.a0()

    def kernel_id(self) -> int:
        from .kernel_table import KERNEL_IDS
        return KERNEL_IDS["dmt-seh"]

    def hysteresis_force(self) -> float:
        """4 pi R gamma [N]: how much more attractive the retract force is in contact."""
        return 4.0 * math.pi * self.tip_radius * self.surface_energy_change

    def pack(self):
        # memory (last three): approaching, no reversal yet
        return pack(self.a0(), self.hr6(), hertz_sphere_coefficient(self.e_star(), self.tip_radius),
                    self.hysteresis_force(), self.transition_length, APPROACH, 0.0, 0.0)


def seh_work(params: DMTSurfaceEnergyHysteresisParams, d_min: float, d_max: float) -> float:
    """Energy [J] dissipated by one cycle from d_max down to d_min < a0 and back."""
    a0, lam = params.a0(), params.transition_length
    c = params.hysteresis_force()
    depth = a0 - d_min
    return c * (depth - lam * (1.0 - math.exp(-depth / lam)) + a0 * (1.0 - a0 / d_max))


MODELS.add("dmt-seh", InteractionModel(
    "dmt-seh", DMTSurfaceEnergyHysteresisParams,
    "DMT with surface energy hysteresis: retract force more attractive by 4 pi R gamma",
    "manual IV A 20", memory=True))


@kernel(inline=True)
def _law(branch, mode, gap, aux, p):
    """F_app (DMT) or F_ret (mode) at gap, in the branch's form (contact or not)."""
    f = dmt_force(branch, gap, 0.0, aux, p)
    if mode != RETRACT:
        return f
    a0 = p[A0]
    if branch == 0:   # (held below a0/2 like DMT's continuation)
        return f - (p[DGAMMA] * a0 * a0 / (gap * gap) if gap > 0.5 * a0 else 4.0 * p[DGAMMA])
    return f - p[DGAMMA]


@kernel(inline=True)
def dmt_seh_force(branch, gap, rate, aux, p):
    return _law(branch, p[MODE], gap, aux, p) + p[OFFSET] * math.exp(-abs(gap - p[D0]) / p[LAMBDA])


@kernel(inline=True)
def dmt_seh_switch(branch, gap, rate, aux, p):
    contact = gap - p[A0] if branch == 0 else p[A0] - gap
    # approaching: until the gap rate turns positive; retracting: until it turns negative
    # (a rate scale keeps the two functions comparable: 1 m/s ~ 1 nm)
    direction = -rate if p[MODE] == APPROACH else rate
    return min(contact, 1e-9 * direction)


@kernel(inline=True)
def dmt_seh_next_branch(branch, gap, rate, aux, p):
    # which boundary was reached: the contact one or the velocity sign's (the nearer)
    if abs(gap - p[A0]) <= 1e-9 * abs(rate):
        return 1 - branch
    # a velocity reversal: remember where and at which force, then follow the other law
    f_star = dmt_seh_force(branch, gap, rate, aux, p)
    new_mode = RETRACT if p[MODE] == APPROACH else APPROACH
    p[MODE] = new_mode
    p[D0] = gap
    p[OFFSET] = f_star - _law(branch, new_mode, gap, aux, p)
    return branch


@kernel(inline=True)
def dmt_seh_initial_branch(gap, rate, aux, p):
    # the memory starts with the direction of the initial motion, no transition
    p[MODE] = RETRACT if rate > 0.0 else APPROACH
    p[D0] = gap
    p[OFFSET] = 0.0
    return 0 if gap > p[A0] else 1


def dmt_seh_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(dmt_seh_force, dmt_seh_switch, dmt_seh_next_branch,
                          dmt_seh_initial_branch, op, branch, gap, rate, aux, n_aux, p, n_p)
