"""Molecular recognition: a worm-like chain tethered to the tip (manual IV A 15, eq. 20).

With s = d - d_c the distance from the sample surface (d_c the contact model's contact
gap) and x = s / L0, the chain pulls the tip towards the sample while it is bound:

    F = -(k_B T / L_p) [1 / (4 (1 - x)^2) - 1/4 + x]     bound, s >= 0
    F = 0                                               bound and s < 0, or unbound

The chain forms (binds) when the tip reaches the surface (s = 0) and ruptures when it is
stretched to L_r, the extension at which its tension equals the rupture force F_r
(F(L_r) = -F_r, solved once at pack time; L_r < L0). The force is continuous where the
chain forms (F(0) = 0) and drops from -F_r to 0 at rupture. One bind-rupture cycle
takes the energy W = (k_B T / L_p) [L0/4 (1/(1 - x_r) - 1) - L_r/4 + L_r^2 / (2 L0)]
out of the cantilever (``rupture_work``).

Branches: 0 unbound; 1 bound and stretched (s >= 0); 2 bound, tip in contact (s < 0).
"""
from __future__ import annotations

from ..config.fields import Quantity, Strict, quantity
from ..constants import K_B
from ..numerics.jit import kernel
from .base import ADDITIVE_FORCES, InteractionModel, entry_dispatch, pack

__all__ = ["WLCParams", "wlc_tension", "wlc_force", "wlc_switch", "wlc_next_branch",
           "wlc_initial_branch"]

W_KT_LP, W_L0, W_LR, W_SURFACE = 0, 1, 2, 3
UNBOUND, STRETCHED, CONTACT = 0, 1, 2


@kernel(inline=True)
def wlc_tension(x):
    """Dimensionless WLC tension F L_p / (k_B T) at relative extension x = s / L0 < 1."""
    return 1.0 / (4.0 * (1.0 - x) * (1.0 - x)) - 0.25 + x


class WLCParams(Strict):
    """A ligand on a worm-like chain tethered to the tip (manual IV A 15)."""

    # defaults: VEDA's (manual VIII)
    contour_length: Quantity("nm", gt=0) = quantity("1 nm", "contour length L0 of the chain")
    persistence_length: Quantity("nm", gt=0) = quantity("1 nm", "persistence length L_p")
    rupture_force: Quantity("nN", gt=0) = quantity("10 nN", "bond rupture force F_r")
    temperature: Quantity("K", gt=0) = quantity("300 K", "temperature T")

    def kernel_id(self) -> int:
        from .kernel_table import KERNEL_IDS
        return KERNEL_IDS["wlc"]

    def rupture_extension(self) -> float:
        """L_r [m]: the extension at which the tension reaches the rupture force."""
        from scipy.optimize import brentq
        target = self.rupture_force * self.persistence_length / (K_B * self.temperature)
        # tension rises monotonically from 0 at x = 0 to infinity at x = 1
        x = brentq(lambda v: wlc_tension(v) - target, 0.0, 1.0 - 1e-15, xtol=1e-15, rtol=1e-15)
        return x * self.contour_length

    def rupture_work(self) -> float:
        """Energy [J] taken from the cantilever by one bind-stretch-rupture cycle."""
        l0, lr = self.contour_length, self.rupture_extension()
        xr = lr / l0
        return (K_B * self.temperature / self.persistence_length
                * (l0 / 4.0 * (1.0 / (1.0 - xr) - 1.0) - lr / 4.0 + lr * lr / (2.0 * l0)))

    def pack(self, contact_gap: float):
        return pack(K_B * self.temperature / self.persistence_length, self.contour_length,
                    self.rupture_extension(), contact_gap)


ADDITIVE_FORCES.add("wlc", InteractionModel(
    "wlc", WLCParams,
    "worm-like chain: binds at the surface, pulls the tip back, ruptures at F_r",
    "manual IV A 15, eq. 20"))


@kernel(inline=True)
def wlc_force(branch, gap, rate, aux, p):
    if branch != STRETCHED:
        return 0.0
    x = (gap - p[W_SURFACE]) / p[W_L0]
    # past the rupture point the formula is only a continuation: hold it short of x = 1
    x_cap = 0.5 * (1.0 + p[W_LR] / p[W_L0])
    if x > x_cap:
        x = x_cap
    return -p[W_KT_LP] * wlc_tension(x)


@kernel(inline=True)
def wlc_switch(branch, gap, rate, aux, p):
    s = gap - p[W_SURFACE]
    if branch == UNBOUND:
        return s
    if branch == STRETCHED:
        return min(s, p[W_LR] - s)
    return -s


@kernel(inline=True)
def wlc_next_branch(branch, gap, rate, aux, p):
    s = gap - p[W_SURFACE]
    if branch == STRETCHED:
        return CONTACT if abs(s) < abs(p[W_LR] - s) else UNBOUND
    if branch == UNBOUND:
        return CONTACT
    return STRETCHED


@kernel(inline=True)
def wlc_initial_branch(gap, rate, aux, p):
    return UNBOUND if gap > p[W_SURFACE] else CONTACT


def wlc_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(wlc_force, wlc_switch, wlc_next_branch, wlc_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)
