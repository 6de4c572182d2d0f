"""Piecewise linear attractive/repulsive contact.

References
----------
Manual IV A 2, eq. 3, with L0 = F_ad / k_a:
    F(d) = 0                   d >= L0
    F(d) = k_a (d - L0)        0 < d < L0
    F(d) = -F_ad - k_ts d      d <= 0
The manual prints the contact branch as "F_ad - k_ts d", which would jump by 2 F_ad at
d = 0; VEDA's source (and the figure, fig. 78) use -F_ad - k_ts d, continuous at d = 0.

Branches: -1 = out of range (d >= L0), 0 = attractive, not in contact (0 < d < L0),
1 = contact (d <= 0). The force is continuous everywhere.
"""
from __future__ import annotations


from ..config.fields import Quantity, Strict, quantity
from .base import MODELS, InteractionModel, pack
from ..numerics.jit import kernel
from .base import entry_dispatch

__all__ = ["LinearAttractiveParams", "linear_attractive_force", "linear_attractive_switch",
           "linear_attractive_next_branch", "linear_attractive_initial_branch"]

K_TS, K_A, F_AD, L0 = 0, 1, 2, 3
OUT_OF_RANGE, ATTRACTIVE, CONTACT = -1, 0, 1


class LinearAttractiveParams(Strict):
    """Parameters of the linear attractive/repulsive model (manual eq. 3)."""

    stiffness: Quantity("N/m", gt=0) = quantity("10 N/m", "sample (contact) stiffness k_ts")
    attractive_gradient: Quantity("N/m", gt=0) = quantity(
        "10 N/m", "attractive force gradient k_a")
    adhesion_force: Quantity("nN", gt=0) = quantity(
        "1.4167 nN", "maximum adhesion force F_ad = k_a L0")

    def range_length(self) -> float:
        """Length L0 = F_ad / k_a [m] of the attractive gradient."""
        return self.adhesion_force / self.attractive_gradient

    def contact_gap(self) -> float:
        return 0.0

    def kernel_id(self) -> int:
        from .kernel_table import KERNEL_IDS
        return KERNEL_IDS["linear-attractive"]

    def pack(self):
        return pack(self.stiffness, self.attractive_gradient, self.adhesion_force,
                    self.range_length())


MODELS.add("linear-attractive", InteractionModel(
    "linear-attractive", LinearAttractiveParams,
    "linear attractive gradient k_a over L0 = F_ad/k_a, linear contact k_ts below d = 0",
    "manual eq. 3"))


@kernel(inline=True)
def linear_attractive_force(branch, gap, rate, aux, p):
    if branch == OUT_OF_RANGE:
        return 0.0
    if branch == ATTRACTIVE:
        return p[K_A] * (gap - p[L0])
    return -p[F_AD] - p[K_TS] * gap


@kernel(inline=True)
def linear_attractive_switch(branch, gap, rate, aux, p):
    if branch == OUT_OF_RANGE:
        return gap - p[L0]
    if branch == ATTRACTIVE:
        return min(gap, p[L0] - gap)
    return -gap


@kernel(inline=True)
def linear_attractive_next_branch(branch, gap, rate, aux, p):
    if branch == ATTRACTIVE:
        return CONTACT if abs(gap) < abs(p[L0] - gap) else OUT_OF_RANGE
    return ATTRACTIVE


@kernel(inline=True)
def linear_attractive_initial_branch(gap, rate, aux, p):
    if gap >= p[L0]:
        return OUT_OF_RANGE
    return ATTRACTIVE if gap > 0.0 else CONTACT


def linear_attractive_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(linear_attractive_force, linear_attractive_switch, linear_attractive_next_branch, linear_attractive_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)
