"""Bernoulli-Euler eigenmodes of a cantilever with a tip (point) mass.

All quantities are non-dimensional: the axial coordinate is ``x = x_dim / L_c``
(0 at the clamped base, 1 at the free end), and the tip mass is the ratio
``m_tip / m_c`` with ``m_c = rho_c L_c`` the mass of the beam.

Eigenfunctions are *tip-normalised* (``Phi_i(1) = 1``), as in the equivalent
point-mass model of the manual, so the generalised coordinate ``q_i`` is the
tip deflection in mode ``i`` and ``mu_i``, ``beta_i``, ``chi_i`` are unique.

References
----------
VEDA manual, section IV C: eqs. 70-73 (equivalent point mass), 83-90
(dispersion relation eq. 89 and eigenfunctions eq. 90), 91 (orthogonality,
``mu_i``), 102 (photodiode slopes ``chi_i``), 103 and 109 (``beta_i``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.polynomial.legendre import leggauss
from scipy.optimize import brentq

from ._common import MAX_MODES, MAX_TIP_MASS_RATIO, _check_n_modes, _check_tip_mass, _freeze
from .shapes import dispersion_residual, mode_shape, mode_slope

__all__ = [
    "MAX_MODES",
    "MAX_TIP_MASS_RATIO",
    "Eigenmodes",
    "eigenmodes",
    "dispersion_residual",
    "mode_shape",
    "mode_slope",
]

# Gauss-Legendre rule on [0, 1]; 160 nodes integrate the mode-shape products
# of modes up to 9 (alpha < 30) to machine precision.
_GL_X, _GL_W = leggauss(160)
_GL_X = 0.5 * (_GL_X + 1.0)
_GL_W = 0.5 * _GL_W


def _roots(n_modes: int, m: float) -> np.ndarray:
    """First ``n_modes`` positive roots of eq. 89, each bracketed for brentq."""
    # The scaled residual equals 2 at alpha = 0 and is smooth; consecutive
    # roots are about pi apart (the first one tends to (3/m)^(1/4) for a
    # large tip mass), so a grid of pi/64 isolates every root.
    hi = (n_modes + 1.0) * math.pi
    grid = np.concatenate(([1e-6], np.arange(1, int(hi / (math.pi / 64)) + 2) * (math.pi / 64)))
    vals = np.asarray(dispersion_residual(grid, m))
    roots: list[float] = []
    for k in range(len(grid) - 1):
        if vals[k] == 0.0:
            roots.append(float(grid[k]))
        elif vals[k] * vals[k + 1] < 0.0:
            roots.append(
                brentq(dispersion_residual, grid[k], grid[k + 1], args=(m,),
                       xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)
            )
        if len(roots) == n_modes:
            break
    if len(roots) != n_modes:  # pragma: no cover - guarded by the grid choice
        raise RuntimeError(f"found only {len(roots)} of {n_modes} roots of eq. 89")
    return np.array(roots)


@dataclass(frozen=True)
class Eigenmodes:
    """Modal constants of a cantilever with tip mass (read-only arrays).

    Attributes
    ----------
    tip_mass_ratio : float
        ``m_tip / m_c`` [-].
    alpha : ndarray
        Roots of the dispersion relation, eq. 89 [-].
    frequency_ratio : ndarray
        ``omega_i / omega_1 = (alpha_i / alpha_1)**2`` [-] (eq. 84).
    stiffness_ratio : ndarray
        ``k_i / k_1`` [-], ratio of strain-energy integrals of the
        tip-normalised modes, eq. 73 (VEDA's auto-calculated ``k_i``); equal to
        ``(alpha_i/alpha_1)**4 (mu_i + m_tip)/(mu_1 + m_tip)``.
    mu : ndarray
        ``int_0^1 Phi_i^2 dx`` [-], beam part of the modal mass, eq. 91
        (``m_i = m_c (mu_i + m_tip/m_c)``, eq. 71).
    beta : ndarray
        ``int_0^1 Phi_i dx`` [-] (eqs. 103, 109).
    tip_slope : ndarray
        ``Phi_i'(1)`` [-] (multiply by ``1/L_c`` for [1/m]).
    chi : ndarray
        Photodiode slope calibration ``Phi_i'(1) / Phi_1'(1)`` [-], eq. 102.

    References
    ----------
    VEDA manual, eqs. 71, 73, 84, 89-91, 102, 103, 109.
    """

    tip_mass_ratio: float
    alpha: np.ndarray
    frequency_ratio: np.ndarray
    stiffness_ratio: np.ndarray
    mu: np.ndarray
    beta: np.ndarray
    tip_slope: np.ndarray
    chi: np.ndarray

    @property
    def n_modes(self) -> int:
        """Number of modes [-]."""
        return int(self.alpha.size)

    @property
    def mass_ratio(self) -> np.ndarray:
        """Equivalent modal mass over beam mass, ``mu_i + m_tip/m_c`` [-] (eq. 71)."""
        return self.mu + self.tip_mass_ratio


def eigenmodes(n_modes: int, tip_mass_ratio: float = 0.0) -> Eigenmodes:
    """Eigenvalues and modal constants of a cantilever with a tip mass.

    Parameters
    ----------
    n_modes : int
        Number of eigenmodes, 1 to 9.
    tip_mass_ratio : float, optional
        Tip mass over beam mass ``m_tip / (rho_c L_c)`` [-], 0 to 1000.

    Returns
    -------
    Eigenmodes
        ``alpha``, ``frequency_ratio``, ``stiffness_ratio``, ``mu``, ``beta``,
        ``tip_slope`` and ``chi`` for modes 1..n_modes.

    Raises
    ------
    ValueError
        If ``n_modes`` or ``tip_mass_ratio`` is out of range.

    Notes
    -----
    Without tip mass: ``alpha = 1.8751, 4.6941, 7.8548, 10.9955, ...``,
    ``mu_i = 1/4``, ``beta = 0.3915, -0.2170, 0.1272, -0.0909, ...`` and
    ``chi = 1, 3.4731, 5.7039, ...`` (VEDA prints ``Chi: 1.0 3.4731``).

    References
    ----------
    VEDA manual, eqs. 71, 73, 89-91, 102.
    """
    n = _check_n_modes(n_modes)
    m = _check_tip_mass(tip_mass_ratio)
    alpha = _roots(n, m)
    a = alpha[:, None]
    phi = mode_shape(_GL_X[None, :], a)
    phi2 = mode_shape(_GL_X[None, :], a, derivative=2)
    mu = (phi**2) @ _GL_W
    beta = phi @ _GL_W
    strain = (phi2**2) @ _GL_W  # int Phi''^2 dx, k_i = E I / L^3 * strain (eq. 73)
    slope = mode_shape(1.0, alpha, derivative=1)
    return Eigenmodes(
        tip_mass_ratio=m,
        alpha=_freeze(alpha),
        frequency_ratio=_freeze((alpha / alpha[0]) ** 2),
        stiffness_ratio=_freeze(strain / strain[0]),
        mu=_freeze(mu),
        beta=_freeze(beta),
        tip_slope=_freeze(slope),
        chi=_freeze(slope / slope[0]),
    )
