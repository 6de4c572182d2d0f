"""Viscous (rate-dependent) forces in liquids, added on top of a contact model.

References
----------
Manual IV A 17 (non-conservative solvation) and IV A 19 (tip-sample squeeze film,
eq. 24-25 and VEDA's correction below a0). Both are dampers, F = -gamma(d) d_dot with
gamma >= 0: positive (repulsive) while the tip approaches (d_dot < 0), attractive while
it retracts, so they always take energy out of the cantilever. (The manual prints them
as +gamma d_dot, with its own sign convention for the velocity; VEDA's dissipated energy
is positive, which is what the sign here gives.)

``squeeze-film`` (eq. 24-25 with VEDA's correction), a0 the cut-off gap:
    gamma = 6 pi eta R^2 / d           d > a0
    gamma = 6 pi eta R^2 d / a0^2      0 < d < a0
    gamma = 0                          d < 0
continuous at a0 and at 0 (kinks there: three branches).

``solvation-damping`` (IV A 17), s = d - d_c the distance from the sample surface:
    gamma = c exp(-s / lambda)         s > 0
    gamma = c                          s < 0 (saturated in contact)
"""
from __future__ import annotations

import math
from typing import Optional

from ..config.fields import Quantity, Strict, quantity
from ..numerics.jit import kernel
from .base import ADDITIVE_FORCES, InteractionModel, entry_dispatch, pack

__all__ = ["SqueezeFilmParams", "SolvationDampingParams",
           "squeeze_film_force", "squeeze_film_switch", "squeeze_film_next_branch",
           "squeeze_film_initial_branch", "solvation_damping_force", "solvation_damping_switch",
           "solvation_damping_next_branch", "solvation_damping_initial_branch"]

# ---- squeeze film ------------------------------------------------------------------
SF_GAMMA, SF_A0 = 0, 1          # packed: 6 pi eta R^2 [N s], cut-off a0 [m]
SF_OUTSIDE, SF_NEAR, SF_CONTACT = 0, 1, 2
DEFAULT_CUTOFF = 0.2e-9         # [m] VEDA's default intermolecular distance a0


class SqueezeFilmParams(Strict):
    """Reynolds squeeze-film damping between tip and sample (manual IV A 19)."""

    viscosity: Quantity("Pa s", ge=0) = quantity("1e-3 Pa s", "liquid viscosity eta")
    tip_radius: Quantity("nm", gt=0) = quantity("10 nm", "tip radius R of the squeeze film")
    cutoff: Optional[Quantity("nm", gt=0)] = quantity(
        None, "gap a0 below which the damping falls linearly to zero at contact "
              "(default: the contact model's contact gap, e.g. DMT's a0, or 0.2 nm, VEDA's "
              "default a0, for models whose contact gap is 0)",
        json_schema_extra={"unit": "nm"})

    def kernel_id(self) -> int:
        from .kernel_table import KERNEL_IDS
        return KERNEL_IDS["squeeze-film"]

    def pack(self, contact_gap: float):
        a0 = self.cutoff if self.cutoff is not None else (contact_gap if contact_gap > 0.0
                                                           else DEFAULT_CUTOFF)
        return pack(6.0 * math.pi * self.viscosity * self.tip_radius**2, a0)


ADDITIVE_FORCES.add("squeeze-film", InteractionModel(
    "squeeze-film", SqueezeFilmParams,
    "Reynolds squeeze-film damping 6 pi eta R^2 / d, linear below a0, zero in contact",
    "manual IV A 19, eq. 24-25"))


@kernel(inline=True)
def squeeze_film_force(branch, gap, rate, aux, p):
    a0 = p[SF_A0]
    if branch == SF_OUTSIDE:
        d = gap if gap > 0.5 * a0 else 0.5 * a0    # continuation held short of d = 0
        return -p[SF_GAMMA] / d * rate
    if branch == SF_NEAR:
        return -p[SF_GAMMA] * gap / (a0 * a0) * rate
    return 0.0


@kernel(inline=True)
def squeeze_film_switch(branch, gap, rate, aux, p):
    if branch == SF_OUTSIDE:
        return gap - p[SF_A0]
    if branch == SF_NEAR:
        return min(p[SF_A0] - gap, gap)
    return -gap


@kernel(inline=True)
def squeeze_film_next_branch(branch, gap, rate, aux, p):
    if branch == SF_NEAR:
        return SF_OUTSIDE if abs(gap - p[SF_A0]) < abs(gap) else SF_CONTACT
    return SF_NEAR


@kernel(inline=True)
def squeeze_film_initial_branch(gap, rate, aux, p):
    if gap > p[SF_A0]:
        return SF_OUTSIDE
    return SF_NEAR if gap > 0.0 else SF_CONTACT


def squeeze_film_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(squeeze_film_force, squeeze_film_switch, squeeze_film_next_branch,
                          squeeze_film_initial_branch, op, branch, gap, rate, aux, n_aux, p, n_p)


# ---- non-conservative solvation ------------------------------------------------------
SD_C, SD_LAMBDA, SD_SURFACE = 0, 1, 2     # packed: c [kg/s], lambda [m], d_c [m]
SD_OUTSIDE, SD_CONTACT = 0, 1


class SolvationDampingParams(Strict):
    """Viscous solvation damping, monotonic in the gap (manual IV A 17)."""

    scale: Quantity("kg/s", ge=0) = quantity("1e-5 kg/s", "damping coefficient c at contact")
    decay_length: Quantity("nm", gt=0) = quantity("1 nm", "decay length lambda")

    def kernel_id(self) -> int:
        from .kernel_table import KERNEL_IDS
        return KERNEL_IDS["solvation-damping"]

    def pack(self, contact_gap: float):
        return pack(self.scale, self.decay_length, contact_gap)


ADDITIVE_FORCES.add("solvation-damping", InteractionModel(
    "solvation-damping", SolvationDampingParams,
    "viscous solvation damping c exp(-s/lambda), saturated in contact",
    "manual IV A 17"))


@kernel(inline=True)
def solvation_damping_force(branch, gap, rate, aux, p):
    if branch == SD_OUTSIDE:
        return -p[SD_C] * math.exp(-(gap - p[SD_SURFACE]) / p[SD_LAMBDA]) * rate
    return -p[SD_C] * rate


@kernel(inline=True)
def solvation_damping_switch(branch, gap, rate, aux, p):
    s = gap - p[SD_SURFACE]
    return s if branch == SD_OUTSIDE else -s


@kernel(inline=True)
def solvation_damping_next_branch(branch, gap, rate, aux, p):
    return SD_CONTACT if branch == SD_OUTSIDE else SD_OUTSIDE


@kernel(inline=True)
def solvation_damping_initial_branch(gap, rate, aux, p):
    return SD_OUTSIDE if gap > p[SD_SURFACE] else SD_CONTACT


def solvation_damping_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(solvation_damping_force, solvation_damping_switch,
                          solvation_damping_next_branch, solvation_damping_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)
