"""Three-element (standard linear solid) and Maxwell samples on linear contact.

References
----------
Manual IV B 1, eq. 29-30: a spring k1 (the contact stiffness k_ts) in series with a
Kelvin-Voigt pair (spring k2, dashpot eta). With the indentation delta = -d and d2 the
compression of the Kelvin-Voigt pair (an internal state), the force is the spring-1
force and the pair obeys eq. 29:

    F = k1 (delta - d2)                        in contact
    eta d2' = k1 delta - (k1 + k2) d2          in contact (eq. 29)
    eta d2' = -k2 d2                           out of contact (the surface recovers)

The sample surface sits at indentation d2, so the tip is in contact while
delta > d2: contact begins when the tip meets the (recovering) surface and ends when
the force k1 (delta - d2) falls to zero -- the surface relaxes behind a retracting tip
and the force is never attractive. The force and d2' are continuous at both events.
k2 = 0 is the Maxwell sample (spring k1 in series with the dashpot), which keeps its
deformation once released. For a sinusoidal indentation in permanent contact the
complex stiffness is k1 (k2 + i w eta) / (k1 + k2 + i w eta): energy per cycle
pi A^2 k1^2 w eta / ((k1 + k2)^2 + w^2 eta^2), loss tangent
k1 w eta / (k2 (k1 + k2) + w^2 eta^2) (manual, after eq. 30).

Branches: 0 = free (the surface recovering), 1 = contact. Internal state: aux[0] = d2 [m].
"""
from __future__ import annotations

from ..base import aux_dispatch, entry_dispatch, pack
from ...numerics.jit import kernel

__all__ = ["pack_linear_sls", "linear_sls_force", "linear_sls_switch",
           "linear_sls_next_branch", "linear_sls_initial_branch", "linear_sls_aux_rhs"]

K1, K2, ETA = 0, 1, 2
FREE, CONTACT = 0, 1


def pack_linear_sls(k1: float, k2: float, eta: float):
    return pack(k1, k2, eta)


@kernel(inline=True)
def linear_sls_force(branch, gap, rate, aux, p):
    if branch == FREE:
        return 0.0
    return p[K1] * (-gap - aux[0])


@kernel(inline=True)
def linear_sls_switch(branch, gap, rate, aux, p):
    g = -gap - aux[0]            # > 0 while the tip is below the sample surface
    return g if branch == CONTACT else -g


@kernel(inline=True)
def linear_sls_next_branch(branch, gap, rate, aux, p):
    return 1 - branch


@kernel(inline=True)
def linear_sls_initial_branch(gap, rate, aux, p):
    return CONTACT if -gap - aux[0] > 0.0 else FREE


@kernel(inline=True)
def linear_sls_aux_rhs(branch, gap, rate, aux, p, daux):
    d2 = aux[0]
    if branch == CONTACT:
        daux[0] = (p[K1] * -gap - (p[K1] + p[K2]) * d2) / p[ETA]
    else:
        daux[0] = -p[K2] * d2 / p[ETA]


def linear_sls_entry(op, branch, gap, rate, aux, n_aux, p, n_p):
    """The compiled entry of the model (base.py, kernels.py)."""
    return entry_dispatch(linear_sls_force, linear_sls_switch, linear_sls_next_branch,
                          linear_sls_initial_branch, op, branch, gap, rate, aux, n_aux, p, n_p)


def linear_sls_aux_entry(branch, gap, rate, aux, n_aux, p, n_p, out):
    """The compiled derivative entry of the model's internal state (base.py)."""
    return aux_dispatch(linear_sls_aux_rhs, branch, gap, rate, aux, n_aux, p, n_p, out)
