"""The table of tip-sample kernels: an integer id and a compiled entry per kernel.

A model's four kernels (``base.py``) are joined into one C-callable entry
(``<kernel>_entry``, numerics.fnptr's signature). ``entry_address(kid)`` compiles the
entry on first use (the model kernels are ``kernel(inline=True)`` and are inlined into
it: one compilation per model, cached on disk) and returns its address, which the
engine stores per force component and calls through (engine.system). The engine thus
compiles once, without any model in it; a run compiles only the models it uses, once.

The njit helpers ``model_force`` / ``model_switch`` / ``model_next_branch`` /
``model_initial_branch`` (interactions.calls, re-exported here) call an entry by its
address from compiled code;
``kernel_force`` / ``kernel_switch`` / ``kernel_next_branch`` / ``kernel_initial_branch``
do the same from Python, by kernel id (tests, tools, notebooks).
"""
from __future__ import annotations

import importlib

from numba import cfunc

from ..numerics.fnptr import AUX_SIGNATURE, ENTRY_SIGNATURE
from .calls import model_aux_rhs, model_force, model_initial_branch, model_next_branch, model_switch
from .kernel_table import (_COMPILED, _COMPILED_AUX, FIRST_RUNTIME_ID, KERNEL_IDS,  # noqa: F401
                           register_aux_entry, register_entry)

# each kernel's entry: (its module in this package, the entry's name), imported on first
# use, so that a run imports only the models it uses
ENTRIES = {
    0: ("dmt", "dmt_entry"),
    1: ("linear", "linear_entry"),
    2: ("linear_attractive", "linear_attractive_entry"),
    3: ("hertz", "hertz_entry"),
    4: ("hertz_cone", "hertz_cone_entry"),
    5: ("dmt_dlvo", "dmt_dlvo_entry"),
    6: ("jkr", "jkr_entry"),
    7: ("chadwick", "chadwick_entry"),
    8: ("hertz_bottom_effect", "hertz_bottom_effect_entry"),
    9: ("cone_bottom_effect", "cone_bottom_effect_entry"),
    10: ("viscoelastic.kelvin_voigt", "linear_kv_entry"),
    11: ("viscoelastic.kelvin_voigt", "hertz_kv_entry"),
    12: ("capillary", "capillary_entry"),
    13: ("dissipative", "squeeze_film_entry"),
    14: ("dissipative", "solvation_damping_entry"),
    15: ("molecular", "wlc_entry"),
    16: ("custom", "custom_table_entry"),
    17: ("viscoelastic.mdr", "mdr_entry"),
    18: ("surface_energy_hysteresis", "dmt_seh_entry"),
    19: ("attard.model", "attard_entry"),
    50: ("lennard_jones", "lennard_jones_entry"),
    51: ("morse", "morse_entry"),
    52: ("electrostatic", "electrostatic_xu_entry"),
    53: ("electrostatic", "electrostatic_gil_entry"),
    54: ("solvation", "solvation_entry"),
    55: ("solvation", "hydration_entry"),
    56: ("magnetic", "magnetic_dipole_entry"),
}


# derivative entries of the kernels with internal states (base.py)
AUX_ENTRIES = {
    17: ("viscoelastic.mdr", "mdr_aux_entry"),
    19: ("attard.model", "attard_aux_entry"),
}


def _entry(table: dict, kid: int):
    """The Python function of entry ``kid`` of ``table`` (its module imported)."""
    module, name = table[kid]
    return getattr(importlib.import_module(f"{__package__}.{module}"), name)


def aux_entry_address(kid: int) -> int:
    """Address of kernel ``kid``'s derivative entry, or 0 if it has no internal states."""
    if kid not in AUX_ENTRIES and kid not in _COMPILED_AUX:
        return 0
    fn = _COMPILED_AUX.get(kid)
    if fn is None:
        fn = cfunc(AUX_SIGNATURE, cache=True, error_model="numpy")(_entry(AUX_ENTRIES, kid))
        _COMPILED_AUX[kid] = fn
    return int(fn.address)


def entry_address(kid: int) -> int:
    """Address of the compiled entry of kernel ``kid`` (compiled on first use, cached)."""
    fn = _COMPILED.get(kid)
    if fn is None:
        if kid not in ENTRIES:
            raise KeyError(f"no tip-sample kernel with id {kid}")
        fn = cfunc(ENTRY_SIGNATURE, cache=True, error_model="numpy")(_entry(ENTRIES, kid))
        _COMPILED[kid] = fn
    return int(fn.address)


def kernel_force(kid: int, branch: int, gap: float, rate: float, aux, p) -> float:
    """Force [N] of kernel ``kid`` (Python convenience; see model_force)."""
    return model_force(entry_address(kid), branch, gap, rate, aux, p)


def kernel_switch(kid: int, branch: int, gap: float, rate: float, aux, p) -> float:
    """Switching function of kernel ``kid`` in ``branch`` (Python convenience)."""
    return model_switch(entry_address(kid), branch, gap, rate, aux, p)


def kernel_next_branch(kid: int, branch: int, gap: float, rate: float, aux, p) -> int:
    """Branch kernel ``kid`` enters at an event leaving ``branch`` (Python convenience)."""
    return model_next_branch(entry_address(kid), branch, gap, rate, aux, p)


def kernel_aux_rhs(kid: int, branch: int, gap: float, rate: float, aux, p, out) -> None:
    """Derivatives of kernel ``kid``'s internal states into ``out`` (Python convenience)."""
    model_aux_rhs(aux_entry_address(kid), branch, gap, rate, aux, p, out)


def kernel_initial_branch(kid: int, gap: float, rate: float, aux, p) -> int:
    """Branch of kernel ``kid`` for a state away from boundaries (Python convenience)."""
    return model_initial_branch(entry_address(kid), gap, rate, aux, p)
