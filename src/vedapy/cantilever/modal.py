"""Per-mode cantilever properties (stiffness, frequency, Q, slopes, integrals).

This is the small "cantilever data" step of VEDA: from the first-mode
stiffness and frequency (and optionally explicit values for higher modes) it
fills in ``k_i`` (VEDA's *CalcInputK*) and ``f_i`` (*AutoCalcOmega*) from the
eigenmodes of a beam with tip mass, together with ``chi_i``, ``beta_i`` and
``mu_i`` used by the excitation models.

References
----------
VEDA manual, section IV C: eqs. 71-73 (equivalent point mass), 84, 89-91,
99 (modal equation), 102 (``chi_i``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._common import _freeze
from .eigenmodes import Eigenmodes, eigenmodes

__all__ = ["ModalProperties", "modal_properties"]


@dataclass(frozen=True)
class ModalProperties:
    """Equivalent point-mass properties of each retained eigenmode.

    Attributes
    ----------
    stiffness : ndarray
        Equivalent stiffness ``k_i`` [N/m].
    natural_frequency : ndarray
        Natural frequency ``f_i`` [Hz].
    quality_factor : ndarray
        Quality factor ``Q_i`` [-].
    chi : ndarray
        Photodiode slope calibration ``chi_i`` [-] (eq. 102).
    beta : ndarray
        ``int_0^1 Phi_i dx`` [-] of the tip-normalised mode (eqs. 103, 109).
    mu : ndarray
        ``int_0^1 Phi_i^2 dx`` [-] of the tip-normalised mode (eq. 91).
    tip_mass_ratio : float
        ``m_tip / m_c`` [-].
    modes : Eigenmodes
        The eigenmode data the arrays were derived from.

    References
    ----------
    VEDA manual, eqs. 71-73, 91, 99, 102.
    """

    stiffness: np.ndarray
    natural_frequency: np.ndarray
    quality_factor: np.ndarray
    chi: np.ndarray
    beta: np.ndarray
    mu: np.ndarray
    tip_mass_ratio: float
    modes: Eigenmodes

    @property
    def n_modes(self) -> int:
        """Number of retained modes [-]."""
        return int(self.stiffness.size)

    @property
    def angular_frequency(self) -> np.ndarray:
        """Natural angular frequency ``omega_i = 2 pi f_i`` [rad/s]."""
        return 2.0 * math.pi * self.natural_frequency

    @property
    def modal_mass(self) -> np.ndarray:
        """Equivalent mass ``m_i = k_i / omega_i**2`` [kg] (eq. 71)."""
        return self.stiffness / self.angular_frequency**2


def _per_mode(name: str, value, n: int, auto: bool) -> np.ndarray | None:
    """Validate a positive per-mode input.

    Returns the n values, or None when a single value was given and ``auto``
    (the caller then derives modes 2..n from the eigenmodes); a single value
    with ``auto=False`` is used for every mode.
    """
    try:
        arr = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{name} must be a positive number or a 1-D sequence, got {value!r}")
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    if arr.size == n:
        return arr
    if arr.size == 1:
        return None if auto else np.full(n, arr[0])
    raise ValueError(
        f"{name} must have 1 or {n} value(s) for n_modes={n}, got {arr.size}: {value!r}"
    )


def modal_properties(
    n_modes: int,
    stiffness,
    natural_frequency,
    quality_factor,
    tip_mass_ratio: float = 0.0,
    chi=None,
) -> ModalProperties:
    """Per-mode stiffness, frequency, Q, ``chi``, ``beta`` and ``mu``.

    Parameters
    ----------
    n_modes : int
        Number of eigenmodes retained, 1 to 9.
    stiffness : float or sequence of float
        ``k_1`` [N/m], or ``k_1..k_n`` [N/m]. With a single value the higher
        modes are auto-calculated as ``k_i = k_1 * stiffness_ratio_i`` (VEDA's
        *CalcInputK*: ratio of the strain energies of the tip-normalised modes,
        ``k_1 (alpha_i/alpha_1)^4 (mu_i + m_tip)/(mu_1 + m_tip)``).
    natural_frequency : float or sequence of float
        ``f_1`` [Hz], or ``f_1..f_n`` [Hz]. With a single value
        ``f_i = f_1 (alpha_i/alpha_1)^2`` (VEDA's *AutoCalcOmega*, eq. 84).
    quality_factor : float or sequence of float
        ``Q_i`` [-]: one value used for all modes, or one per mode.
    tip_mass_ratio : float, optional
        ``m_tip / m_c`` [-], 0 to 1000.
    chi : sequence of float, optional
        User slope calibrations ``chi_1..chi_n`` [-]; by default
        ``chi_i = Phi_i'(1)/Phi_1'(1)`` (eq. 102).

    Returns
    -------
    ModalProperties

    Raises
    ------
    ValueError
        On a bad count, non-positive or non-finite value; the message names
        the parameter, its value and what is allowed.

    References
    ----------
    VEDA manual, eqs. 71-73, 84, 89-91, 102.
    """
    modes = eigenmodes(n_modes, tip_mass_ratio)
    n = modes.n_modes
    k = _per_mode("stiffness", stiffness, n, auto=True)
    if k is None:
        k = np.asarray(stiffness, dtype=float).reshape(-1)[0] * modes.stiffness_ratio
    f = _per_mode("natural_frequency", natural_frequency, n, auto=True)
    if f is None:
        f = np.asarray(natural_frequency, dtype=float).reshape(-1)[0] * modes.frequency_ratio
    q = _per_mode("quality_factor", quality_factor, n, auto=False)
    if chi is None:
        c = np.array(modes.chi)
    else:
        c = np.atleast_1d(np.asarray(chi, dtype=float))
        if c.ndim != 1 or c.size != n or not np.all(np.isfinite(c)):
            raise ValueError(f"chi must be {n} finite value(s) for n_modes={n}, got {chi!r}")
    return ModalProperties(
        stiffness=_freeze(k),
        natural_frequency=_freeze(f),
        quality_factor=_freeze(q),
        chi=_freeze(c),
        beta=modes.beta,
        mu=modes.mu,
        tip_mass_ratio=modes.tip_mass_ratio,
        modes=modes,
    )
