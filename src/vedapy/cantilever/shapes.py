"""Tip-normalised eigenfunctions (eq. 90) and the dispersion relation (eq. 89).

Coordinates are non-dimensional, ``x = x_dim / L_c``; the tip mass is the
ratio ``m_tip / m_c`` with ``m_c = rho_c L_c``.

References
----------
VEDA manual, section IV C: eqs. 85-90.
"""

from __future__ import annotations

import numpy as np

from ._common import _check_tip_mass

__all__ = ["dispersion_residual", "mode_shape", "mode_slope"]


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
