"""Single-harmonic balance of one eigenmode: the check of the shooting solution where
the motion is nearly sinusoidal (soft tapping).

With the tip's modal coordinate q(theta) = c0 + a cos(theta) + b sin(theta), theta the
drive phase (tau = theta / w, w = omega_d / Omega), the modal equation (manual eq. 101)

    q'' + (Omega_1/Q) q' + Omega_1^2 q = g [F_ts(d, d_dot) + F_c cos(theta) - F_s sin(theta)]

is projected on 1, cos(theta) and sin(theta) (Galerkin) and the three equations are
solved for (c0, a, b). The tip-sample force is the engine's own (the components'
compiled kernels, each in the branch its initial rule gives at the sample: a static
force law), the gap the engine's (Z, the modal coordinate and an acoustic drive's base
motion). The integrals over theta are means over N_THETA equally spaced phases (the
trapezoidal rule, spectrally accurate for a smooth periodic integrand, and of order
N^-2.5 across DMT's contact kink). This is the first-harmonic balance behind VEDA's
amplitude-reduction approximation (manual IV H), independent of the time integrator.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import root

from ..engine import system as S
from ..engine.build import EngineSetup
from ..interactions.calls import model_initial_branch
from ..numerics.jit import kernel

__all__ = ["harmonic_balance", "HarmonicBalance", "N_THETA"]

N_THETA = 1024


@kernel
def static_forces(ys, fp, ip, out):
    """Tip-sample force [N] at each state row of ys, every component in the branch its
    initial rule gives there."""
    for k in range(ys.shape[0]):
        y = ys[k]
        gap, rate, _ = S.gap_and_rate(0.0, y, fp, ip)
        for c in range(ip[S.IP_NCOMP]):
            b = S.IP_COMP + c * S.COMP_STRIDE
            ao = ip[b + S.C_AOFF]
            ip[b + S.C_BRANCH] = model_initial_branch(ip[b + S.C_ENTRY], gap, rate,
                                                      y[ao:ao + ip[b + S.C_NAUX]], fp[ip[b + S.C_POFF]:])
        out[k] = S.tip_sample_force(gap, rate, y, fp, ip)


class HarmonicBalance:
    """The single-harmonic solution: mean c0, a, b of q (nondim), and the observed
    signal's first-harmonic amplitude [m] and phase [deg] (the Fourier convention of
    observables.fourier_amplitude_phase)."""

    def __init__(self, c0, a, b, weight, length_scale, converged, residual):
        self.c0, self.a, self.b = c0, a, b
        self.amplitude = weight * math.hypot(a, b) * length_scale
        self.phase = math.degrees(math.atan2(b, a))
        self.converged, self.residual = converged, residual


def harmonic_balance(setup: EngineSetup, fp: np.ndarray, omega: float, guess) -> HarmonicBalance:
    """Solve the single-harmonic balance for a one-mode engine with the parameters `fp`
    (a period map's template: Z held, drive at omega, nondim); guess = (c0, a, b)."""
    if setup.n_modes != 1 or int(setup.ip[S.IP_NAUX]) != 0 or int(setup.ip[S.IP_NDRIVES]) != 1:
        raise ValueError("harmonic_balance: one eigenmode, one drive and no internal model states only")
    if int(setup.ip[S.IP_DRIVE_LAW]) != 0:
        raise ValueError("harmonic_balance: a drive with its frequency law (drive_law) is not covered")
    m = S.FP_MODES
    om1, damp, gain = fp[m + S.M_OMEGA], fp[m + S.M_DAMP], fp[m + S.M_GAIN]
    d0 = S.drive_offset(1)
    fc, fs = fp[d0 + 1], fp[d0 + 2]
    theta = 2.0 * math.pi * np.arange(N_THETA) / N_THETA
    cos, sin = np.cos(theta), np.sin(theta)
    ys = np.zeros((N_THETA, setup.n_state))
    ys[:, 2], ys[:, 3] = cos, sin            # the drive phase's cos, sin states
    ip = setup.ip.copy()
    force = np.empty(N_THETA)
    w = float(omega)

    def residual(u):
        c0, a, b = u
        q = c0 + a * cos + b * sin
        v = w * (-a * sin + b * cos)
        ys[:, 0], ys[:, 1] = q, v
        static_forces(ys, fp, ip, force)
        r = -w * w * (q - c0) + damp * v + om1 * om1 * q - gain * (force + fc * cos - fs * sin)
        return np.array([r.mean(), 2.0 * (r * cos).mean(), 2.0 * (r * sin).mean()])

    sol = root(residual, np.asarray(guess, dtype=float), method="hybr", tol=1e-13)
    res = float(np.max(np.abs(residual(sol.x))))
    c0, a, b = sol.x
    return HarmonicBalance(c0, a, b, float(fp[m + S.M_WEIGHT]), setup.length_scale, bool(sol.success), res)
