"""The compiled dispatch table: one integer kernel id per tip-sample kernel.

The engine is compiled once against these functions; a model is selected at run time
by its integer id, so no recompilation happens per model or per parameter set. Every
kernel module's four functions are listed here (see ``base.py`` for the contract).

Compilation cost: the model kernels are ``kernel(inline=True)`` and are inlined here,
so the whole library compiles as these four functions; compiled one by one, the ~80
small model functions cost ~6 s of numba's per-function overhead on a cold cache. The
four dispatchers themselves are not inlined into their callers (the engine's
functions): inlining them copied the library into each caller and cost another ~5 s.
"""
from __future__ import annotations


from .dmt import dmt_force, dmt_initial_branch, dmt_next_branch, dmt_switch
from .linear import linear_force, linear_initial_branch, linear_next_branch, linear_switch
from .linear_attractive import (
    linear_attractive_force, linear_attractive_initial_branch, linear_attractive_next_branch,
    linear_attractive_switch)
from .hertz import hertz_force, hertz_initial_branch, hertz_next_branch, hertz_switch
from .hertz_cone import (
    hertz_cone_force, hertz_cone_initial_branch, hertz_cone_next_branch, hertz_cone_switch)
from .dmt_dlvo import (
    dmt_dlvo_force, dmt_dlvo_initial_branch, dmt_dlvo_next_branch, dmt_dlvo_switch)
from .jkr import jkr_force, jkr_initial_branch, jkr_next_branch, jkr_switch
from .chadwick import (
    chadwick_force, chadwick_initial_branch, chadwick_next_branch, chadwick_switch)
from .hertz_bottom_effect import (
    hertz_bottom_effect_force, hertz_bottom_effect_initial_branch,
    hertz_bottom_effect_next_branch, hertz_bottom_effect_switch)
from .cone_bottom_effect import (
    cone_bottom_effect_force, cone_bottom_effect_initial_branch,
    cone_bottom_effect_next_branch, cone_bottom_effect_switch)
from .viscoelastic.kelvin_voigt import (
    hertz_kv_force, hertz_kv_initial_branch, hertz_kv_next_branch, hertz_kv_switch,
    linear_kv_force, linear_kv_initial_branch, linear_kv_next_branch, linear_kv_switch)
from .capillary import (
    capillary_force, capillary_initial_branch, capillary_next_branch, capillary_switch)
from .electrostatic import (
    electrostatic_gil_force, electrostatic_gil_initial_branch, electrostatic_gil_next_branch,
    electrostatic_gil_switch, electrostatic_xu_force, electrostatic_xu_initial_branch,
    electrostatic_xu_next_branch, electrostatic_xu_switch)
from .lennard_jones import (lennard_jones_force, lennard_jones_initial_branch,
                            lennard_jones_next_branch, lennard_jones_switch)
from .magnetic import (magnetic_dipole_force, magnetic_dipole_initial_branch,
                       magnetic_dipole_next_branch, magnetic_dipole_switch)
from .morse import morse_force, morse_initial_branch, morse_next_branch, morse_switch
from .solvation import (hydration_force, hydration_initial_branch, hydration_next_branch,
                        hydration_switch, solvation_force, solvation_initial_branch,
                        solvation_next_branch, solvation_switch)
from ..numerics.jit import kernel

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


@kernel
def kernel_force(kid, branch, gap, rate, aux, p):
    if kid == 0:
        return dmt_force(branch, gap, rate, aux, p)
    if kid == 1:
        return linear_force(branch, gap, rate, aux, p)
    if kid == 2:
        return linear_attractive_force(branch, gap, rate, aux, p)
    if kid == 3:
        return hertz_force(branch, gap, rate, aux, p)
    if kid == 4:
        return hertz_cone_force(branch, gap, rate, aux, p)
    if kid == 5:
        return dmt_dlvo_force(branch, gap, rate, aux, p)
    if kid == 6:
        return jkr_force(branch, gap, rate, aux, p)
    if kid == 7:
        return chadwick_force(branch, gap, rate, aux, p)
    if kid == 8:
        return hertz_bottom_effect_force(branch, gap, rate, aux, p)
    if kid == 9:
        return cone_bottom_effect_force(branch, gap, rate, aux, p)
    if kid == 10:
        return linear_kv_force(branch, gap, rate, aux, p)
    if kid == 11:
        return hertz_kv_force(branch, gap, rate, aux, p)
    if kid == 12:
        return capillary_force(branch, gap, rate, aux, p)
    if kid == 50:
        return lennard_jones_force(branch, gap, rate, aux, p)
    if kid == 51:
        return morse_force(branch, gap, rate, aux, p)
    if kid == 52:
        return electrostatic_xu_force(branch, gap, rate, aux, p)
    if kid == 53:
        return electrostatic_gil_force(branch, gap, rate, aux, p)
    if kid == 54:
        return solvation_force(branch, gap, rate, aux, p)
    if kid == 55:
        return hydration_force(branch, gap, rate, aux, p)
    if kid == 56:
        return magnetic_dipole_force(branch, gap, rate, aux, p)
    return math_nan()


# the right-hand side's own copy, inlined into it: the force is its hottest call (the
# call itself, with the parameter arrays passed as flattened structs, cost ~5 ns of a
# ~30 ns evaluation); every other caller shares the one compiled kernel_force
kernel_force_inlined = kernel(inline=True)(kernel_force.py_func)


@kernel
def kernel_switch(kid, branch, gap, rate, aux, p):
    if kid == 0:
        return dmt_switch(branch, gap, rate, aux, p)
    if kid == 1:
        return linear_switch(branch, gap, rate, aux, p)
    if kid == 2:
        return linear_attractive_switch(branch, gap, rate, aux, p)
    if kid == 3:
        return hertz_switch(branch, gap, rate, aux, p)
    if kid == 4:
        return hertz_cone_switch(branch, gap, rate, aux, p)
    if kid == 5:
        return dmt_dlvo_switch(branch, gap, rate, aux, p)
    if kid == 6:
        return jkr_switch(branch, gap, rate, aux, p)
    if kid == 7:
        return chadwick_switch(branch, gap, rate, aux, p)
    if kid == 8:
        return hertz_bottom_effect_switch(branch, gap, rate, aux, p)
    if kid == 9:
        return cone_bottom_effect_switch(branch, gap, rate, aux, p)
    if kid == 10:
        return linear_kv_switch(branch, gap, rate, aux, p)
    if kid == 11:
        return hertz_kv_switch(branch, gap, rate, aux, p)
    if kid == 12:
        return capillary_switch(branch, gap, rate, aux, p)
    if kid == 50:
        return lennard_jones_switch(branch, gap, rate, aux, p)
    if kid == 51:
        return morse_switch(branch, gap, rate, aux, p)
    if kid == 52:
        return electrostatic_xu_switch(branch, gap, rate, aux, p)
    if kid == 53:
        return electrostatic_gil_switch(branch, gap, rate, aux, p)
    if kid == 54:
        return solvation_switch(branch, gap, rate, aux, p)
    if kid == 55:
        return hydration_switch(branch, gap, rate, aux, p)
    if kid == 56:
        return magnetic_dipole_switch(branch, gap, rate, aux, p)
    return 1.0


@kernel
def kernel_next_branch(kid, branch, gap, rate, aux, p):
    if kid == 0:
        return dmt_next_branch(branch, gap, rate, aux, p)
    if kid == 1:
        return linear_next_branch(branch, gap, rate, aux, p)
    if kid == 2:
        return linear_attractive_next_branch(branch, gap, rate, aux, p)
    if kid == 3:
        return hertz_next_branch(branch, gap, rate, aux, p)
    if kid == 4:
        return hertz_cone_next_branch(branch, gap, rate, aux, p)
    if kid == 5:
        return dmt_dlvo_next_branch(branch, gap, rate, aux, p)
    if kid == 6:
        return jkr_next_branch(branch, gap, rate, aux, p)
    if kid == 7:
        return chadwick_next_branch(branch, gap, rate, aux, p)
    if kid == 8:
        return hertz_bottom_effect_next_branch(branch, gap, rate, aux, p)
    if kid == 9:
        return cone_bottom_effect_next_branch(branch, gap, rate, aux, p)
    if kid == 10:
        return linear_kv_next_branch(branch, gap, rate, aux, p)
    if kid == 11:
        return hertz_kv_next_branch(branch, gap, rate, aux, p)
    if kid == 12:
        return capillary_next_branch(branch, gap, rate, aux, p)
    if kid == 50:
        return lennard_jones_next_branch(branch, gap, rate, aux, p)
    if kid == 51:
        return morse_next_branch(branch, gap, rate, aux, p)
    if kid == 52:
        return electrostatic_xu_next_branch(branch, gap, rate, aux, p)
    if kid == 53:
        return electrostatic_gil_next_branch(branch, gap, rate, aux, p)
    if kid == 54:
        return solvation_next_branch(branch, gap, rate, aux, p)
    if kid == 55:
        return hydration_next_branch(branch, gap, rate, aux, p)
    if kid == 56:
        return magnetic_dipole_next_branch(branch, gap, rate, aux, p)
    return branch


@kernel
def kernel_initial_branch(kid, gap, rate, aux, p):
    if kid == 0:
        return dmt_initial_branch(gap, rate, aux, p)
    if kid == 1:
        return linear_initial_branch(gap, rate, aux, p)
    if kid == 2:
        return linear_attractive_initial_branch(gap, rate, aux, p)
    if kid == 3:
        return hertz_initial_branch(gap, rate, aux, p)
    if kid == 4:
        return hertz_cone_initial_branch(gap, rate, aux, p)
    if kid == 5:
        return dmt_dlvo_initial_branch(gap, rate, aux, p)
    if kid == 6:
        return jkr_initial_branch(gap, rate, aux, p)
    if kid == 7:
        return chadwick_initial_branch(gap, rate, aux, p)
    if kid == 8:
        return hertz_bottom_effect_initial_branch(gap, rate, aux, p)
    if kid == 9:
        return cone_bottom_effect_initial_branch(gap, rate, aux, p)
    if kid == 10:
        return linear_kv_initial_branch(gap, rate, aux, p)
    if kid == 11:
        return hertz_kv_initial_branch(gap, rate, aux, p)
    if kid == 12:
        return capillary_initial_branch(gap, rate, aux, p)
    if kid == 50:
        return lennard_jones_initial_branch(gap, rate, aux, p)
    if kid == 51:
        return morse_initial_branch(gap, rate, aux, p)
    if kid == 52:
        return electrostatic_xu_initial_branch(gap, rate, aux, p)
    if kid == 53:
        return electrostatic_gil_initial_branch(gap, rate, aux, p)
    if kid == 54:
        return solvation_initial_branch(gap, rate, aux, p)
    if kid == 55:
        return hydration_initial_branch(gap, rate, aux, p)
    if kid == 56:
        return magnetic_dipole_initial_branch(gap, rate, aux, p)
    return 0


@kernel(inline=True)
def math_nan():
    return float("nan")
