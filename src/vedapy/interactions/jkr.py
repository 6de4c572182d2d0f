"""Johnson-Kendall-Roberts adhesive contact (hysteretic, with neck formation).

References
----------
Manual IV A 7, eq. 10-11, with W = 2 F_ad / (3 pi R) the work of adhesion and a the
contact radius:
    F = 4 E* a^3 / (3 R) - sqrt(8 pi W E* a^3)        in contact (m = 1)
    d = -a^2 / R + sqrt(2 pi W a / E*)                (eq. 11, implicit in a)
    a_crit = (pi R^2 W / (8 E*))^(1/3),  d_crit = sqrt(2 pi W a_crit / E*) - a_crit^2 / R
Contact forms at d = 0 on approach and the neck breaks at d = d_crit > 0 on retract.
On the contact branch the force has its minimum -3/2 pi R W = -F_ad (the JKR pull-off
force) at a^3 = 9 pi W R^2 / (8 E*); it jumps from 0 to -4/3 pi R W when contact forms
and from -5/6 pi R W to 0 when the neck breaks.

Eq. 11 is solved for the stable root a >= a_crit: with s = sqrt(a) it reads
s^4 - c R s + d R = 0 (c = sqrt(2 pi W / E*)), convex in s, so Newton's method started
right of the largest root converges monotonically. Beyond d_crit the gap is clamped
to d_crit (the branch is left there).

Branches: 0 = no contact (m = 0), 1 = contact (m = 1; includes the neck, d > 0).
"""
from __future__ import annotations

import math


from ..config.fields import Quantity, quantity
from .base import MODELS, InteractionModel, pack
from .common import ElasticContact, SphericalTip
from ..numerics.jit import kernel
from .base import entry_dispatch

__all__ = ["JKRParams", "jkr_force", "jkr_switch", "jkr_next_branch", "jkr_initial_branch",
           "jkr_contact_radius"]

# packed layout
R, CR, S_START, S_CRIT, D_CRIT, K1, K2 = 0, 1, 2, 3, 4, 5, 6


class JKRParams(SphericalTip, ElasticContact):
    """Parameters of the JKR model (manual eq. 10-11)."""

    adhesion_force: Quantity("nN", gt=0) = quantity(
        "1.4167 nN", "adhesion (pull-off) force F_ad = 3/2 pi R W")

    def work_of_adhesion(self) -> float:
        """W = 2 F_ad / (3 pi R) [J/m^2]."""
        return 2.0 * self.adhesion_force / (3.0 * math.pi * self.tip_radius)

    def critical_radius(self) -> float:
        """Contact radius a_crit [m] at the neck break."""
        r, w = self.tip_radius, self.work_of_adhesion()
        return (math.pi * r * r * w / (8.0 * self.e_star())) ** (1 / 3)

    def critical_gap(self) -> float:
        """Gap d_crit [m] at which the neck breaks on retract."""
        a = self.critical_radius()
        w = self.work_of_adhesion()
        return math.sqrt(2.0 * math.pi * w * a / self.e_star()) - a * a / self.tip_radius

    def contact_gap(self) -> float:
        return 0.0

    def kernel_id(self) -> int:
        from .kernel_table import KERNEL_IDS
        return KERNEL_IDS["jkr"]

    def pack(self):
        r, e, w = self.tip_radius, self.e_star(), self.work_of_adhesion()
        cr = math.sqrt(2.0 * math.pi * w / e) * r
        return pack(r, cr, (2.0 * cr) ** (1 / 3), math.sqrt(self.critical_radius()),
                    self.critical_gap(), 4.0 * e / (3.0 * r), math.sqrt(8.0 * math.pi * w * e))


MODELS.add("jkr", InteractionModel(
    "jkr", JKRParams, "JKR adhesive contact: contact at d = 0, neck breaks at d_crit",
    "manual eq. 10-11"))


@kernel(inline=True)
def jkr_contact_radius(gap, p):
    """Contact radius a [m] of eq. 11 on the stable branch (a >= a_crit)."""
    d = gap if gap < p[D_CRIT] else p[D_CRIT]
    dr = d * p[R]
    cr = p[CR]
    s = p[S_START]
    if dr < 0.0:
        s = max(s, (-2.0 * dr) ** 0.25)
    for _ in range(200):
        s2 = s * s
        step = (s2 * s2 - cr * s + dr) / (4.0 * s2 * s - cr)
        s -= step
        if step <= 1e-15 * s:
            break
    if s < p[S_CRIT]:
        s = p[S_CRIT]
    return s * s


@kernel(inline=True)
def jkr_force(branch, gap, rate, aux, p):
    if branch == 0:
        return 0.0
    a = jkr_contact_radius(gap, p)
    a3 = a * a * a
    return p[K1] * a3 - p[K2] * math.sqrt(a3)


@kernel(inline=True)
def jkr_switch(branch, gap, rate, aux, p):
    return gap if branch == 0 else p[D_CRIT] - gap


@kernel(inline=True)
def jkr_next_branch(branch, gap, rate, aux, p):
    return 1 - branch


@kernel(inline=True)
def jkr_initial_branch(gap, rate, aux, p):
    return 0 if gap > 0.0 else 1


def jkr_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(jkr_force, jkr_switch, jkr_next_branch, jkr_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)
