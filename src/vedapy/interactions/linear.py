"""Piecewise linear contact: a spring of stiffness k_ts below the sample surface.

References
----------
Manual IV A 1, eq. 2:
    F(d) = 0            d > 0
    F(d) = -k_ts d      d <= 0
With ``viscoelastic = { model = "kelvin-voigt", damping = ... }`` the corrected
Kelvin-Voigt contact of manual IV B 1, eq. 27 (kernel ``linear-kv``; ``form = "ad-hoc"``:
eq. 26, VEDA's ad-hoc Kelvin-Voigt); with
``three-element``, ``maxwell`` or ``prony`` a relaxing sample (eq. 29-30 and their
generalisation; kernel ``viscoelastic-mdr`` with a single element: the surface relaxes
behind the retracting tip, the force is never attractive).

Branches: 0 = no contact (d > 0), 1 = contact (d <= 0); Kelvin-Voigt: see
``viscoelastic.kelvin_voigt``.
"""
from __future__ import annotations

from pydantic import model_validator

from ..config.fields import Quantity, Strict, quantity
from .base import MODELS, InteractionModel, pack
from .viscoelastic import RelaxingSample, ViscoelasticOption, check_viscoelastic, pack_linear_kv
from ..numerics.jit import kernel
from .base import entry_dispatch

__all__ = ["LinearParams", "linear_force", "linear_switch", "linear_next_branch",
           "linear_initial_branch"]

K_TS = 0


class LinearParams(RelaxingSample, Strict):
    """Parameters of the linear contact model (manual eq. 2)."""

    stiffness: Quantity("N/m", gt=0) = quantity("10 N/m", "sample (contact) stiffness k_ts")
    viscoelastic: ViscoelasticOption = quantity(
        None, "viscoelastic sample (manual IV B 1): { model = \"kelvin-voigt\", damping = "
              "\"1e-6 N s/m\" }, { model = \"three-element\", stiffness2 = \"5 N/m\", "
              "damping = ... }, { model = \"maxwell\", damping = ... } or { model = "
              "\"prony\", stiffnesses = [...], relaxation_times = [...] }")

    @model_validator(mode="after")
    def _check_viscoelastic(self):
        check_viscoelastic(self.viscoelastic, "linear", "damping")
        self.check_relaxing()
        return self

    def contact_gap(self) -> float:
        return 0.0

    def kernel_id(self) -> int:
        from .kernel_table import KERNEL_IDS
        if self.viscoelastic is None:
            return KERNEL_IDS["linear"]
        return KERNEL_IDS["viscoelastic-mdr" if self.relaxing() else "linear-kv"]

    def pack(self):
        ve = self.viscoelastic
        if ve is None:
            return pack(self.stiffness)
        if self.relaxing():
            return self.pack_relaxing()
        return pack_linear_kv(self.stiffness, ve.damping, ad_hoc=ve.form == "ad-hoc")


MODELS.add("linear", InteractionModel(
    "linear", LinearParams, "linear contact: a spring of stiffness k_ts below d = 0",
    "manual eq. 2 (Kelvin-Voigt: eq. 27)"))


@kernel(inline=True)
def linear_force(branch, gap, rate, aux, p):
    if branch == 0:
        return 0.0
    return -p[K_TS] * gap


@kernel(inline=True)
def linear_switch(branch, gap, rate, aux, p):
    return gap if branch == 0 else -gap


@kernel(inline=True)
def linear_next_branch(branch, gap, rate, aux, p):
    return 1 - branch


@kernel(inline=True)
def linear_initial_branch(gap, rate, aux, p):
    return 0 if gap > 0.0 else 1


def linear_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(linear_force, linear_switch, linear_next_branch, linear_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)
