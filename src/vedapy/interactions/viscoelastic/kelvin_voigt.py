"""Kelvin-Voigt viscoelastic contact: linear contact and Hertz (sphere) contact.

Both follow VEDA's corrected (not the "ad-hoc") Kelvin-Voigt models. With the
indentation delta = a0 - d (a0 = 0 except for DMT) and the gap rate d':

Linear contact (manual IV B 1, eq. 27), tau = eta / k:
    F = -k d - eta d' = k (delta - tau d')   while that is >= 0, else 0.

Hertz contact (manual IV B 2, final force model), rigid tip, G = E / (2 (1 + nu)),
tau = eta / (2 G):
    loading   (d' < 0):  F = 4/3 E* sqrt(R) delta^(3/2) - 2/(1 - nu) eta d' sqrt(R delta)
    unloading (d' > 0):  F = 4/3 E* sqrt(R) (delta - tau d')^(3/2)
contact ends when d > a0 or delta - tau d' < 0. DMT adds the saturated van der Waals
force -H R / (6 max(d, a0)^2) (manual IV B 2, last equation; E* = E / (1 - nu^2)).

Branches (both models)
----------------------
 0  no contact, d > a0
 1  loading: in contact, d <= a0 and d' < 0 (indentation increasing)
 2  unloading: in contact, d' > 0, delta - tau d' >= 0
-1  detached below the undeformed surface: d < a0, d' > 0 and delta - tau d' < 0 (the
    tip withdraws faster than the sample relaxes; no contact force). VEDA's model has no
    memory: contact resumes (force continuous, from zero) when delta - tau d' returns
    to zero, and the state becomes ``0`` when d rises above a0.

Every switch between branches 1, 2 and -1 is continuous in the force; entering
contact (0 -> 1) is continuous for Hertz and jumps by -eta d' for linear contact
(manual IV B 1: "the viscous force is discontinuous").

References
----------
Manual IV B 1, eq. 26-27; IV B 2 (eq. 32-36 and the final piecewise force model).
"""
from __future__ import annotations

import math


from ..base import pack
from ..laws import hertz_sphere_coefficient, power_15, vdw_saturated
from ...numerics.jit import kernel
from ..base import entry_dispatch

__all__ = ["NO_CONTACT", "LOADING", "UNLOADING", "DETACHED",
           "pack_hertz_kv", "pack_linear_kv",
           "hertz_kv_force", "hertz_kv_switch", "hertz_kv_next_branch", "hertz_kv_initial_branch",
           "linear_kv_force", "linear_kv_switch", "linear_kv_next_branch",
           "linear_kv_initial_branch"]

NO_CONTACT, LOADING, UNLOADING, DETACHED = 0, 1, 2, -1

# packed layouts
H_A0, H_HR6, H_K, H_D, H_TAU, H_TS = 0, 1, 2, 3, 4, 5     # hertz-kv (Hertz and DMT)
L_K, L_TAU, L_TS = 0, 1, 2                                 # linear-kv

_DEFAULT_TS = 1e-6  # [s] rate scale of the switching functions when tau = 0


def _time_scale(tau: float) -> float:
    return tau if tau > 0.0 else _DEFAULT_TS


def pack_hertz_kv(e_star_rigid: float, poisson: float, shear_modulus: float, radius: float,
                  viscosity: float, a0: float = 0.0, hr6: float = 0.0):
    """Parameters of the Hertz Kelvin-Voigt kernels.

    Parameters
    ----------
    e_star_rigid : float
        E / (1 - nu^2) [Pa] (rigid tip, as VEDA).
    poisson, shear_modulus : float
        nu and G [Pa] of the sample.
    radius, viscosity : float
        Tip radius R [m], sample viscosity eta [Pa s].
    a0, hr6 : float
        DMT contact gap [m] and van der Waals constant H R / 6 [N m] (0 for Hertz).
    """
    tau = viscosity / (2.0 * shear_modulus)
    return pack(a0, hr6, hertz_sphere_coefficient(e_star_rigid, radius),
                2.0 / (1.0 - poisson) * viscosity * math.sqrt(radius), tau, _time_scale(tau))


def pack_linear_kv(stiffness: float, damping: float):
    """Parameters of the linear Kelvin-Voigt kernels: k [N/m], eta [N s/m]."""
    tau = damping / stiffness
    return pack(stiffness, tau, _time_scale(tau))


# ---- branch logic shared by both models (x = d - a0, tau, ts in seconds) ----------

@kernel(inline=True)
def kv_switch(branch, x, rate, tau, ts):
    """Switching function of a Kelvin-Voigt branch (>= 0 inside), in metres."""
    if branch == NO_CONTACT:
        return x
    if branch == LOADING:
        return min(-ts * rate, -x)
    if branch == UNLOADING:
        return min(ts * rate, -x - tau * rate)
    return min(-x, x + tau * rate)


@kernel(inline=True)
def kv_next_branch(branch, x, rate, tau, ts):
    """Branch entered at an event of `branch` (the function that reached zero decides)."""
    if branch == NO_CONTACT:
        if rate <= 0.0:
            return LOADING
        return UNLOADING if -x - tau * rate >= 0.0 else DETACHED
    if branch == LOADING:
        return UNLOADING if abs(ts * rate) < abs(x) else NO_CONTACT
    if branch == UNLOADING:
        if abs(ts * rate) < abs(-x - tau * rate):
            return LOADING
        return NO_CONTACT if x >= 0.0 else DETACHED
    if abs(x) <= abs(x + tau * rate):
        return NO_CONTACT
    return UNLOADING


@kernel(inline=True)
def kv_initial_branch(x, rate, tau):
    """Branch of a state away from the boundaries."""
    if x > 0.0:
        return NO_CONTACT
    if rate < 0.0:
        return LOADING
    if -x - tau * rate >= 0.0:
        return UNLOADING
    return DETACHED


# ---- Hertz (and DMT) ---------------------------------------------------------------

@kernel(inline=True)
def hertz_kv_force(branch, gap, rate, aux, p):
    a0 = p[H_A0]
    if branch == NO_CONTACT:
        return vdw_saturated(p[H_HR6], gap, a0)
    f = vdw_saturated(p[H_HR6], a0, a0)
    delta = a0 - gap
    if branch == LOADING:
        s = math.sqrt(delta) if delta > 0.0 else 0.0
        return f + p[H_K] * power_15(delta) - p[H_D] * rate * s
    if branch == UNLOADING:
        return f + p[H_K] * power_15(delta - p[H_TAU] * rate)
    return f


@kernel(inline=True)
def hertz_kv_switch(branch, gap, rate, aux, p):
    return kv_switch(branch, gap - p[H_A0], rate, p[H_TAU], p[H_TS])


@kernel(inline=True)
def hertz_kv_next_branch(branch, gap, rate, aux, p):
    return kv_next_branch(branch, gap - p[H_A0], rate, p[H_TAU], p[H_TS])


@kernel(inline=True)
def hertz_kv_initial_branch(gap, rate, aux, p):
    return kv_initial_branch(gap - p[H_A0], rate, p[H_TAU])


# ---- linear contact ----------------------------------------------------------------

@kernel(inline=True)
def linear_kv_force(branch, gap, rate, aux, p):
    if branch == LOADING or branch == UNLOADING:
        return p[L_K] * (-gap - p[L_TAU] * rate)
    return 0.0


@kernel(inline=True)
def linear_kv_switch(branch, gap, rate, aux, p):
    return kv_switch(branch, gap, rate, p[L_TAU], p[L_TS])


@kernel(inline=True)
def linear_kv_next_branch(branch, gap, rate, aux, p):
    return kv_next_branch(branch, gap, rate, p[L_TAU], p[L_TS])


@kernel(inline=True)
def linear_kv_initial_branch(gap, rate, aux, p):
    return kv_initial_branch(gap, rate, p[L_TAU])


def linear_kv_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(linear_kv_force, linear_kv_switch, linear_kv_next_branch, linear_kv_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)


def hertz_kv_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(hertz_kv_force, hertz_kv_switch, hertz_kv_next_branch, hertz_kv_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)
