"""Tip-sample interaction models (manual IV A, IV B): configs, packers, numba kernels.

Importing this package registers every model in ``MODELS`` / ``ADDITIVE_FORCES``.
"""
from .base import ADDITIVE_FORCES, MODELS, InteractionModel, effective_modulus  # noqa: F401
from . import dmt  # noqa: F401  (registers)
from . import (capillary, chadwick, cone_bottom_effect, dmt_dlvo, hertz,  # noqa: F401
               hertz_bottom_effect, hertz_cone, jkr, linear, linear_attractive)  # (register)
from . import electrostatic, lennard_jones, magnetic, morse, solvation  # noqa: F401  (register)
from . import custom, dissipative, molecular, surface_energy_hysteresis  # noqa: F401  (register)
from . import attard  # noqa: F401  (registers)
