"""Magnetic dipole-dipole attraction between a magnetic tip and a coated particle.

References
----------
Manual IV A 18 (after Rasa, Kuipers & Philipse, J. Colloid Interface Sci. 250, 303
(2002), eq. 6): tip and superparamagnetic particle are coaxial point dipoles m_t, m_p
at the centre distance r = d + R/2 + d_m/2 + delta (R tip radius, d_m effective
magnetic diameter of the particle, delta thickness of its non-magnetic coating):
    F(d) = -3 mu0 m_p m_t / (2 pi r^4)
i.e. minus the derivative of U = -mu0 m_p m_t / (2 pi r^3). The manual prints the
prefactor as 3 mu0 m_p m_t / pi; the 1/(2 pi) of the coaxial dipole-dipole force is
what VEDA implements. One smooth branch; NaN for r <= 0.
"""
from __future__ import annotations

import math


from ..config.fields import Quantity, quantity
from ..constants import MU_0
from .base import MODELS, InteractionModel, pack
from .common import SphericalTip
from ..numerics.jit import kernel
from .base import entry_dispatch

__all__ = ["MagneticDipoleParams", "magnetic_dipole_force", "magnetic_dipole_switch",
           "magnetic_dipole_next_branch", "magnetic_dipole_initial_branch"]

# packed parameter layout
K_DIPOLE, Z0 = 0, 1


class MagneticDipoleParams(SphericalTip):
    """Parameters of the magnetic dipole-dipole model (manual IV A 18)."""

    sample_magnetic_moment: Quantity("A*m^2") = quantity(
        "8e-20 A*m^2", "magnetic moment m_p of the sample particle")
    tip_magnetic_moment: Quantity("A*m^2") = quantity(
        "5e-17 A*m^2", "magnetic moment m_t of the tip (same sign as m_p: attraction)")
    particle_magnetic_diameter: Quantity("nm", ge=0) = quantity(
        "10 nm", "effective magnetic diameter d_m of the sample particle")
    nonmagnetic_layer_thickness: Quantity("nm", ge=0) = quantity(
        "1 nm", "thickness delta of the particle's non-magnetic coating")

    def dipole_offset(self) -> float:
        """Centre distance minus gap, R/2 + d_m/2 + delta [m]."""
        return (0.5 * self.tip_radius + 0.5 * self.particle_magnetic_diameter
                + self.nonmagnetic_layer_thickness)

    def contact_gap(self) -> float:
        return 0.0

    def kernel_id(self) -> int:
        from .kernel_table import KERNEL_IDS
        return KERNEL_IDS["magnetic-dipole"]

    def pack(self):
        return pack(1.5 * MU_0 * self.sample_magnetic_moment * self.tip_magnetic_moment
                    / math.pi, self.dipole_offset())


MODELS.add("magnetic-dipole", InteractionModel(
    "magnetic-dipole", MagneticDipoleParams,
    "Magnetic dipole-dipole attraction of a tip above a coated superparamagnetic particle",
    "manual IV A 18"))


@kernel(inline=True)
def magnetic_dipole_force(branch, gap, rate, aux, p):
    r = gap + p[Z0]
    if r <= 0.0:
        return math.nan
    r2 = r * r
    return -p[K_DIPOLE] / (r2 * r2)


@kernel(inline=True)
def magnetic_dipole_switch(branch, gap, rate, aux, p):
    return 1.0


@kernel(inline=True)
def magnetic_dipole_next_branch(branch, gap, rate, aux, p):
    return branch


@kernel(inline=True)
def magnetic_dipole_initial_branch(gap, rate, aux, p):
    return 0


def magnetic_dipole_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(magnetic_dipole_force, magnetic_dipole_switch, magnetic_dipole_next_branch, magnetic_dipole_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)
