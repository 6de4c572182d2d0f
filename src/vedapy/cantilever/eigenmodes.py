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
from numbers import Integral, Real

import numpy as np
from numpy.polynomial.legendre import leggauss
from scipy.optimize import brentq

__all__ = [
    "MAX_MODES",
    "MAX_TIP_MASS_RATIO",
    "Eigenmodes",
    "eigenmodes",
    "dispersion_residual",
    "mode_shape",
    "mode_slope",
]

MAX_MODES = 9
"""Largest number of eigenmodes supported (VEDA allows up to 9)."""

MAX_TIP_MASS_RATIO = 1000.0
"""Largest tip-mass ratio ``m_tip / m_c`` accepted."""

# Gauss-Legendre rule on [0, 1]; 160 nodes integrate the mode-shape products
# of modes up to 9 (alpha < 30) to machine precision.
_GL_X, _GL_W = leggauss(160)
_GL_X = 0.5 * (_GL_X + 1.0)
_GL_W = 0.5 * _GL_W


def _check_tip_mass(tip_mass_ratio: float) -> float:
    if isinstance(tip_mass_ratio, bool) or not isinstance(tip_mass_ratio, Real):
        raise ValueError(
            f"tip_mass_ratio must be a real number in [0, {MAX_TIP_MASS_RATIO:g}], "
            f"got {tip_mass_ratio!r}"
        )
    value = float(tip_mass_ratio)
    if not (math.isfinite(value) and 0.0 <= value <= MAX_TIP_MASS_RATIO):
        raise ValueError(
            f"tip_mass_ratio must be in [0, {MAX_TIP_MASS_RATIO:g}], got {tip_mass_ratio!r}"
        )
    return value


def _check_n_modes(n_modes: int) -> int:
    if (
        isinstance(n_modes, bool)
        or not isinstance(n_modes, Integral)
        or not 1 <= int(n_modes) <= MAX_MODES
    ):
        raise ValueError(
            f"n_modes must be an integer from 1 to {MAX_MODES}, got {n_modes!r}"
        )
    return int(n_modes)


def dispersion_residual(alpha, tip_mass_ratio: float = 0.0):
    """Residual of the dispersion relation, divided by ``cosh(alpha)``.

    Eq. 89 reads ``cos a cosh a + 1 + m a (cos a sinh a - sin a cosh a) = 0``.
    Dividing by ``cosh a`` (which is > 0) leaves the roots unchanged and keeps
    the residual O(1) for large ``a``, so it can be tested against an absolute
    tolerance.

    Parameters
    ----------
    alpha : float or array_like
        Non-dimensional wavenumber ``alpha`` [-].
    tip_mass_ratio : float, optional
        Tip mass over beam mass, ``m_tip / m_c`` [-].

    Returns
    -------
    float or ndarray
        ``cos a + 1/cosh a + m a (cos a tanh a - sin a)`` [-].

    References
    ----------
    VEDA manual, eq. 89.
    """
    a = np.asarray(alpha, dtype=float)
    m = float(tip_mass_ratio)
    res = np.cos(a) + 1.0 / np.cosh(a) + m * a * (np.cos(a) * np.tanh(a) - np.sin(a))
    return res if res.ndim else float(res)


def _raw_shape(x, alpha, derivative: int):
    """``d^n/dx^n`` of eq. 90 (c1 = 1, not tip-normalised), overflow-free.

    Uses ``sinh u - s cosh u = ((1-s) e^u - (1+s) e^-u) / 2`` with ``1 - s``
    evaluated without cancellation, ``s = (sin a + sinh a)/(cos a + cosh a)``.
    """
    a = np.asarray(alpha, dtype=float)
    u = a * np.asarray(x, dtype=float)
    e = np.exp(-a)
    dn = 0.5 + np.cos(a) * e + 0.5 * e * e  # (cos a + cosh a) * e^-a
    sigma = (np.sin(a) * e + 0.5 * (1.0 - e * e)) / dn
    one_minus_sigma_eu = (np.cos(a) - np.sin(a) + e) * np.exp(u - a) / dn
    half_p = 0.5 * one_minus_sigma_eu  # (1 - s) e^u / 2
    half_m = 0.5 * (1.0 + sigma) * np.exp(-u)  # (1 + s) e^-u / 2
    if derivative % 2 == 0:
        trig = np.sin(u) - sigma * np.cos(u)
        hyp = half_p - half_m  # sinh u - s cosh u
    else:
        trig = np.cos(u) + sigma * np.sin(u)
        hyp = half_p + half_m  # cosh u - s sinh u
    if derivative % 4 in (2, 3):
        trig = -trig
    return a**derivative * (trig - hyp)


def mode_shape(x, alpha, tip_mass_ratio: float | None = None, derivative: int = 0):
    """Tip-normalised eigenfunction ``Phi(x) / Phi(1)`` or one of its derivatives.

    Parameters
    ----------
    x : float or array_like
        Axial position ``x / L_c`` [-], 0 at the base and 1 at the free end.
    alpha : float or array_like
        Root of the dispersion relation [-]; broadcasts against ``x``.
    tip_mass_ratio : float, optional
        ``m_tip / m_c`` [-]. The shape (eq. 90) depends on the tip mass only
        through ``alpha``; when given, ``alpha`` is checked to be a root of
        eq. 89 for this tip mass and a ValueError is raised otherwise.
    derivative : {0, 1, 2, 3}, optional
        Order of the derivative with respect to ``x / L_c``.

    Returns
    -------
    ndarray
        ``d^n Phi / dx^n`` with ``Phi(1) = 1`` [-] (multiply by ``L_c**-n``
        for dimensional derivatives [m^-n]).

    References
    ----------
    VEDA manual, eqs. 71 and 90.
    """
    if derivative not in (0, 1, 2, 3):
        raise ValueError(f"derivative must be 0, 1, 2 or 3, got {derivative!r}")
    a = np.asarray(alpha, dtype=float)
    if np.any(~np.isfinite(a)) or np.any(a <= 0):
        raise ValueError(f"alpha must be finite and > 0, got {alpha!r}")
    if tip_mass_ratio is not None:
        m = _check_tip_mass(tip_mass_ratio)
        res = np.abs(np.asarray(dispersion_residual(a, m)))
        if np.any(res > 1e-8):
            raise ValueError(
                f"alpha={alpha!r} is not a root of the dispersion relation (eq. 89) "
                f"for tip_mass_ratio={tip_mass_ratio!r} (residual {res.max():.3g})"
            )
    return _raw_shape(x, a, derivative) / _raw_shape(1.0, a, 0)


def mode_slope(x, alpha, tip_mass_ratio: float | None = None):
    """Slope ``dPhi/dx`` of the tip-normalised eigenfunction [-].

    Parameters
    ----------
    x : float or array_like
        Axial position ``x / L_c`` [-].
    alpha : float or array_like
        Root of the dispersion relation [-].
    tip_mass_ratio : float, optional
        If given, ``alpha`` is checked against eq. 89 (see :func:`mode_shape`).

    Returns
    -------
    ndarray
        ``Phi'(x)`` with ``Phi(1) = 1`` [-]; divide by ``L_c`` for [1/m].

    References
    ----------
    VEDA manual, eqs. 90 and 102.
    """
    return mode_shape(x, alpha, tip_mass_ratio, derivative=1)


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


def _freeze(a) -> np.ndarray:
    arr = np.array(a, dtype=float)
    arr.setflags(write=False)
    return arr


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
