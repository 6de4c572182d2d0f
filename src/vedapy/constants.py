"""Physical constants [SI] (CODATA 2018 recommended values; k_B exact since 2019)."""
from __future__ import annotations

__all__ = ["EPSILON_0", "MU_0", "K_B"]

EPSILON_0 = 8.8541878128e-12
"""Vacuum permittivity epsilon_0 [F/m]."""

MU_0 = 1.25663706212e-6
"""Vacuum permeability mu_0 [N/A^2]."""

K_B = 1.380649e-23
"""Boltzmann constant k_B [J/K]."""
