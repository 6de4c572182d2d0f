"""The kernels' ids and the store of compiled entries, apart from the table of entries.

A model names its kernel by id (``KERNEL_IDS``); a force law compiled at run time (a
custom force, Attard's solver) registers its entry here and gets an id. The table of the
library's entries (interactions.kernels) imports every model, so the models take their ids
from here, not from it: no model depends on the table that lists it.
"""
from __future__ import annotations

__all__ = ["KERNEL_IDS", "FIRST_RUNTIME_ID", "register_entry", "register_aux_entry"]

KERNEL_IDS = {
    "dmt": 0,
    # 0-49: contact models, viscoelastic contact, capillary
    "linear": 1,
    "linear-attractive": 2,
    "hertz": 3,
    "hertz-cone": 4,
    "dmt-dlvo": 5,
    "jkr": 6,
    "chadwick": 7,
    "hertz-bottom-effect": 8,
    "cone-bottom-effect": 9,
    "linear-kv": 10,
    "hertz-kv": 11,
    "capillary": 12,
    "squeeze-film": 13,
    "solvation-damping": 14,
    "wlc": 15,
    "custom-table": 16,
    "viscoelastic-mdr": 17,
    "dmt-seh": 18,
    "attard": 19,
    # 50-99: non-contact and liquid models (lennard_jones, morse, electrostatic,
    # solvation, magnetic)
    "lennard-jones": 50,
    "morse": 51,
    "electrostatic-xu": 52,
    "electrostatic-gil": 53,
    "solvation": 54,
    "hydration": 55,
    "magnetic-dipole": 56,
}


_COMPILED: dict[int, object] = {}
_COMPILED_AUX: dict[int, object] = {}
FIRST_RUNTIME_ID = 1000          # ids of entries compiled at run time (custom force laws)


def register_entry(compiled) -> int:
    """An id for an entry compiled at run time (a ``numba.cfunc`` of ENTRY_SIGNATURE)."""
    for kid, fn in _COMPILED.items():
        if fn is compiled:
            return kid
    kid = max([FIRST_RUNTIME_ID - 1] + [k for k in _COMPILED if k >= FIRST_RUNTIME_ID]) + 1
    _COMPILED[kid] = compiled
    return kid


def register_aux_entry(kid: int, compiled) -> None:
    """The derivative entry (a ``numba.cfunc`` of AUX_SIGNATURE) of runtime entry ``kid``."""
    _COMPILED_AUX[kid] = compiled
