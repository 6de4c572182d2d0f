"""Tip-sample interaction models (manual IV A, IV B): configs, packers, numba kernels.

Every model is declared here by name with the module that registers it in ``MODELS`` /
``ADDITIVE_FORCES``; a module is imported on the first use of one of its names, so a run
loads (and compiles) only the models it uses while ``MODELS.names()`` lists them all.
"""
from .base import ADDITIVE_FORCES, MODELS, InteractionModel, effective_modulus  # noqa: F401

_MODEL_MODULES = {
    "dmt": ("dmt",), "hertz": ("hertz",), "hertz_cone": ("hertz-cone",),
    "dmt_dlvo": ("dmt-dlvo",), "jkr": ("jkr",), "chadwick": ("chadwick",),
    "hertz_bottom_effect": ("hertz-bottom-effect",), "cone_bottom_effect": ("cone-bottom-effect",),
    "linear": ("linear",), "linear_attractive": ("linear-attractive",),
    "lennard_jones": ("lennard-jones",), "morse": ("morse",),
    "electrostatic": ("electrostatic-xu", "electrostatic-gil"), "magnetic": ("magnetic-dipole",),
    "solvation": ("solvation",), "custom": ("custom", "custom-table"),
    "surface_energy_hysteresis": ("dmt-seh",), "attard.model": ("attard",),
}
_ADDITIVE_MODULES = {
    "capillary": ("capillary",), "dissipative": ("squeeze-film", "solvation-damping"),
    "molecular": ("wlc",), "solvation": ("solvation", "hydration"),
}
for _module, _names in _MODEL_MODULES.items():
    MODELS.declare(f"{__name__}.{_module}", *_names)
for _module, _names in _ADDITIVE_MODULES.items():
    ADDITIVE_FORCES.declare(f"{__name__}.{_module}", *_names)
del _module, _names
