"""Stability of a single-drive steady state, from the averaged (slow-flow) equations.

With q = A cos(w t - phi) and A, phi slowly varying (first-order averaging of the mode's
equation at resonance, w = w_0, F_0 = k A0 / Q), the projections on sin and cos of the
phase give

    m w A'     = F_0 sin(phi) - k A / Q - D(A) / (pi A)        = g_1(A, phi)
    m w A phi' = F_0 cos(phi) - 2 V(A) / A                     = A g_2(A, phi)

whose fixed points are the steady states solved for (kernel.py; V the virial, D the
dissipation per cycle at the given Z). A fixed point is stable when the Jacobian of
(g_1, g_2) has a negative trace and a positive determinant:

    dg_1/dA = -k / Q - d(D / (pi A)) / dA,   dg_1/dphi = F_0 cos(phi)
    dg_2/dA = -(2 / A) d(V / A) / dA,        dg_2/dphi = -F_0 sin(phi) / A

(at the fixed point; the derivatives in A at fixed Z by a forward difference: one more
cycle, at A (1 + STEP)). References: Nayfeh & Mook, Nonlinear Oscillations (1979), ch. 4 (averaging);
the same equations give VEDA's amplitude-reduction formula (manual III E).
"""
from __future__ import annotations

import math

import numpy as np

from . import layout as L
from .kernel import cycle

__all__ = ["jacobian", "is_stable", "STEP"]

STEP = 1e-4            # relative step in A of the central differences


def _v_over_a_and_d(system, z: float, a: float) -> tuple[float, float]:
    """(V / A, D / (pi A)) of the cycle at (z, a) [N, N]."""
    cycle(z, a, 0.0, *system.args(), system.empty_rec, system.empty_x, system.out)
    out = system.out
    period = system.n * system.d[L.D_DT]
    v = -out[L.S_FQ1] / period
    dis = -out[L.S_FV1] / system.d[L.D_CYC1]
    return v / a, dis / (math.pi * a)


def jacobian(system, z: float, a: float, k: float, q: float, a0: float, phase_rad: float,
             v: float | None = None, dis: float | None = None) -> np.ndarray:
    """The slow flow's Jacobian d(g_1, g_2)/d(A, phi) at the steady state (z, a) [SI];
    ``v``, ``dis``: its virial [J] and dissipation [J per cycle] if known (else one more
    cycle)."""
    h = STEP * a
    if v is None or dis is None:
        vm, dm = _v_over_a_and_d(system, z, a)
    else:
        vm, dm = v / a, dis / (math.pi * a)
    vp, dp = _v_over_a_and_d(system, z, a + h)
    f0 = k * a0 / q
    return np.array([[-k / q - (dp - dm) / h, f0 * math.cos(phase_rad)],
                     [-(2.0 / a) * (vp - vm) / h, -f0 * math.sin(phase_rad) / a]])


def is_stable(j: np.ndarray) -> bool:
    """Both eigenvalues of the 2 x 2 Jacobian in the left half-plane."""
    return bool(np.trace(j) < 0.0 and np.linalg.det(j) > 0.0)
