"""Kelvin-Voigt viscoelastic contact: linear contact and Hertz (sphere) contact.

Two forms. The default follows VEDA's corrected Kelvin-Voigt models. With the
indentation delta = a0 - d (a0 = 0 except for DMT) and the gap rate d':

Linear contact (manual IV B 1, eq. 27), tau = eta / k:
    F = -k d - eta d' = k (delta - tau d')   while that is >= 0, else 0.

Hertz contact (manual IV B 2, final force model), rigid tip, G = E / (2 (1 + nu)),
tau = eta / (2 G):
    loading   (d' < 0):  F = 4/3 E* sqrt(R) delta^(3/2) - 2/(1 - nu) eta d' sqrt(R delta)
    unloading (d' > 0):  F = 4/3 E* sqrt(R) (delta - tau d')^(3/2)
contact ends when d > a0 or delta - tau d' < 0. DMT adds the saturated van der Waals
force -H R / (6 max(d, a0)^2) (manual IV B 2, last equation; E* = E / (1 - nu^2)).

The ad-hoc form (``form = "ad-hoc"``; manual eq. 26 and 31, VEDA's "Ad-hoc
Kelvin-Voigt", its ``VEchoice`` 4, read in its source: module contactModels,
``Fts_cons`` + ``Fts_nc_vel_dep``, coefficient ``Dts`` of ``computeForceCoeff``) keeps the
loading law over the whole contact, whatever the sign of d' and of the force:
    linear:  F = -k d - eta d'                                        d <= 0
    Hertz:   F = 4/3 E* sqrt(R) delta^(3/2) - eta sqrt(R delta) d'     d <= a0
(no 2/(1 - nu): the viscous term of eq. 31, not of the corrected eq. 32; E* of the rigid
tip as for every viscoelastic option in VEDA; DMT adds the saturated attraction). It pulls
on a withdrawing tip (the manual's objection to it) and is continuous at contact for
Hertz; for linear contact it jumps by -eta d' there, as the corrected form does.

Branches (both models)
----------------------
 0  no contact, d > a0
 1  loading: in contact, d <= a0 and d' < 0 (indentation increasing); ad-hoc form: in
    contact, d <= a0 (the only contact branch)
 2  unloading: in contact, d' > 0, delta - tau d' >= 0
 3  detached below the undeformed surface: d < a0, d' > 0 and delta - tau d' < 0 (the
    tip withdraws faster than the sample relaxes; no contact force). VEDA's model has no
    memory: contact resumes (force continuous, from zero) when delta - tau d' returns
    to zero, and the state becomes ``0`` when d rises above a0.

Branches 1-3 are the tip below the undeformed surface (d <= a0), so the contact time,
the impacts and the indentation count them all (the engine's "branch >= 1" convention):
VEDA's definition, the time with d < a0, even while the relaxing sample lags behind the
withdrawing tip and pushes on it no more.

Every switch between branches 1, 2 and 3 is continuous in the force; entering
contact (0 -> 1) is continuous for Hertz and jumps by -eta d' for linear contact
(manual IV B 1: "the viscous force is discontinuous").

References
----------
Manual IV B 1, eq. 26-27; IV B 2 (eq. 31, eq. 32-36 and the final piecewise force model).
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

NO_CONTACT, LOADING, UNLOADING, DETACHED = 0, 1, 2, 3

# packed layouts (ADHOC: 1.0 for the ad-hoc form, 0.0 for the corrected one)
H_A0, H_HR6, H_K, H_D, H_TAU, H_TS, H_ADHOC = 0, 1, 2, 3, 4, 5, 6   # hertz-kv (Hertz, DMT)
L_K, L_TAU, L_TS, L_ADHOC = 0, 1, 2, 3                               # linear-kv

_DEFAULT_TS = 1e-6  # [s] rate scale of the switching functions when tau = 0
# [m] a state this far outside its branch jumped there: located crossings end within the
# engine's event tolerance (1e-21 m) plus rounding of a gap of nanometres (~1e-24 m)
JUMPED = 1e-18


def _time_scale(tau: float) -> float:
    return tau if tau > 0.0 else _DEFAULT_TS


def pack_hertz_kv(e_star_rigid: float, poisson: float, shear_modulus: float, radius: float,
                  viscosity: float, a0: float = 0.0, hr6: float = 0.0, ad_hoc: bool = False):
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
    ad_hoc : bool
        The ad-hoc form (eq. 31): viscous coefficient eta sqrt(R) instead of the corrected
        2 eta sqrt(R) / (1 - nu), over the whole contact.
    """
    tau = viscosity / (2.0 * shear_modulus)
    damping = (1.0 if ad_hoc else 2.0 / (1.0 - poisson)) * viscosity * math.sqrt(radius)
    return pack(a0, hr6, hertz_sphere_coefficient(e_star_rigid, radius), damping, tau,
                _time_scale(tau), 1.0 if ad_hoc else 0.0)


def pack_linear_kv(stiffness: float, damping: float, ad_hoc: bool = False):
    """Parameters of the linear Kelvin-Voigt kernels: k [N/m], eta [N s/m]; ``ad_hoc``:
    eq. 26 over the whole contact instead of eq. 27."""
    tau = damping / stiffness
    return pack(stiffness, tau, _time_scale(tau), 1.0 if ad_hoc else 0.0)


# ---- branch logic shared by both models (x = d - a0, tau, ts in seconds; adhoc: the
# ad-hoc form, whose only contact branch is LOADING, left when d rises above a0) ------

@kernel(inline=True)
def kv_switch(branch, x, rate, tau, ts, adhoc):
    """Switching function of a Kelvin-Voigt branch (>= 0 inside), in metres."""
    if branch == NO_CONTACT:
        return x
    if adhoc:
        return -x
    if branch == LOADING:
        return min(-ts * rate, -x)
    if branch == UNLOADING:
        return min(ts * rate, -x - tau * rate)
    return min(-x, x + tau * rate)


@kernel(inline=True)
def kv_next_branch(branch, x, rate, tau, ts, adhoc):
    """Branch entered at an event of `branch`.

    On the boundary (a located crossing: the state is within the event tolerance and
    rounding of it), the function that reached zero decides. A state well outside its
    branch got there by a jump of the gap (a controller sample moves Z and the sample
    height at once), perhaps past two boundaries: the branch is a function of (x, rate),
    so :func:`kv_initial_branch` names it. (Deciding by the smaller function there sent
    a state that had jumped to d > a0 while unloading between loading and unloading
    forever; deciding by the classification on the boundary, where rounding picks the
    side, did the same between unloading and detached when eta = 0.)"""
    if adhoc:
        return LOADING if branch == NO_CONTACT else NO_CONTACT
    if kv_switch(branch, x, rate, tau, ts, adhoc) < -JUMPED:
        return kv_initial_branch(x, rate, tau, adhoc)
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
def kv_initial_branch(x, rate, tau, adhoc):
    """Branch of a state away from the boundaries."""
    if x > 0.0:
        return NO_CONTACT
    if adhoc or rate < 0.0:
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
    return kv_switch(branch, gap - p[H_A0], rate, p[H_TAU], p[H_TS], p[H_ADHOC] != 0.0)


@kernel(inline=True)
def hertz_kv_next_branch(branch, gap, rate, aux, p):
    return kv_next_branch(branch, gap - p[H_A0], rate, p[H_TAU], p[H_TS], p[H_ADHOC] != 0.0)


@kernel(inline=True)
def hertz_kv_initial_branch(gap, rate, aux, p):
    return kv_initial_branch(gap - p[H_A0], rate, p[H_TAU], p[H_ADHOC] != 0.0)


# ---- linear contact ----------------------------------------------------------------

@kernel(inline=True)
def linear_kv_force(branch, gap, rate, aux, p):
    if branch == LOADING or branch == UNLOADING:
        return p[L_K] * (-gap - p[L_TAU] * rate)
    return 0.0


@kernel(inline=True)
def linear_kv_switch(branch, gap, rate, aux, p):
    return kv_switch(branch, gap, rate, p[L_TAU], p[L_TS], p[L_ADHOC] != 0.0)


@kernel(inline=True)
def linear_kv_next_branch(branch, gap, rate, aux, p):
    return kv_next_branch(branch, gap, rate, p[L_TAU], p[L_TS], p[L_ADHOC] != 0.0)


@kernel(inline=True)
def linear_kv_initial_branch(gap, rate, aux, p):
    return kv_initial_branch(gap, rate, p[L_TAU], p[L_ADHOC] != 0.0)


def linear_kv_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(linear_kv_force, linear_kv_switch, linear_kv_next_branch, linear_kv_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)


def hertz_kv_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(hertz_kv_force, hertz_kv_switch, hertz_kv_next_branch, hertz_kv_initial_branch,
                          op, branch, gap, rate, aux, n_aux, p, n_p)
