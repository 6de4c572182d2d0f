"""Transfer functions of the driven modal equations (acoustic and magnetic).

``W = f_d / f_i`` is the drive frequency over the natural frequency of mode
``i``. Magnetic: ``G^mag_i = 1/(1 - W^2 + i W/Q_i)`` (eq. 105); acoustic:
``G^AC_i = N^AC_i G^mag_i`` with
``N^AC_i = W^2 (beta_i + m)/(mu_i + m) - i W beta_i/(mu_i Q_i)`` (eq. 110).

References
----------
VEDA manual, section IV C: eqs. 102-112.
"""

from __future__ import annotations

import numpy as np

from .modal import ModalProperties

__all__ = [
    "SOURCES",
    "OBSERVED",
    "acoustic_load",
    "modal_force_per_drive",
    "modal_transfer_function",
    "transfer_function",
]

SOURCES = ("acoustic", "magnetic-lorentz", "magnetic-torque")
"""Excitation sources."""

OBSERVED = ("photodiode", "deflection")
"""Observed signals: ``sum chi_i q_i`` or ``sum q_i`` (both relative to the base)."""


def _check_choice(name: str, value, allowed) -> str:
    if not isinstance(value, str) or value not in allowed:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, allowed))}; got {value!r}")
    return value


def _check_modes(modes) -> ModalProperties:
    if not isinstance(modes, ModalProperties):
        raise ValueError(
            f"modes must be a ModalProperties (see modal_properties), got {type(modes).__name__}"
        )
    return modes


def _weights(modes: ModalProperties, observed: str) -> np.ndarray:
    return modes.chi if observed == "photodiode" else np.ones(modes.n_modes)


def _freq_ratio(modes: ModalProperties, frequency) -> np.ndarray:
    """``W_ij = f_j / f_i``, shape (n_modes, n_freq)."""
    f = np.atleast_1d(np.asarray(frequency, dtype=float))
    return f[None, :] / modes.natural_frequency[:, None]


def _mechanical_gain(modes: ModalProperties, w: np.ndarray) -> np.ndarray:
    """``G^mag_i = 1 / (1 - W^2 + i W / Q_i)`` (eq. 105)."""
    return 1.0 / (1.0 - w**2 + 1j * w / modes.quality_factor[:, None])


def acoustic_load(modes: ModalProperties) -> tuple[np.ndarray, np.ndarray]:
    """The two parts of an acoustic drive's modal force, per mode.

    A base moving as ``y(t)`` loads mode ``i`` with the distributed inertial force and
    the drag of the moving base, ``F_i = -k_i [a_i y''/w_i^2 + b_i y'/w_i]`` (eqs.
    109-111); for ``y = A_base cos(w t)`` this is ``Re[k_i A_base N^AC_i e^{iwt}]``,
    ``N^AC_i = W^2 a_i - i W b_i``. Written through the base motion's derivatives it
    holds for any base motion, a drive whose frequency changes included (a sweep).

    Returns
    -------
    (a, b) : ndarrays, shape (n_modes,)
        ``a_i = (beta_i + m)/(mu_i + m)`` (inertia) and ``b_i = beta_i/(mu_i Q_i)`` (drag).

    References
    ----------
    VEDA manual, eqs. 109-111.
    """
    modes = _check_modes(modes)
    m = modes.tip_mass_ratio
    return (modes.beta + m) / (modes.mu + m), modes.beta / (modes.mu * modes.quality_factor)


def modal_force_per_drive(source: str, modes: ModalProperties, frequency) -> np.ndarray:
    """Complex modal force per unit drive amplitude.

    Parameters
    ----------
    source : {'acoustic', 'magnetic-lorentz', 'magnetic-torque'}
        Excitation source.
    modes : ModalProperties
        Per-mode properties.
    frequency : float or array_like
        Drive frequency ``f_d`` [Hz].

    Returns
    -------
    ndarray, complex, shape (n_modes, n_freq)
        Acoustic: ``k_i N^AC_i`` [N per m of base amplitude] (eqs. 109-111).
        Magnetic: ``B_i`` [N per N of ``F_mag``] (``beta_i`` or 1, eqs. 103-104).

    References
    ----------
    VEDA manual, eqs. 103, 104, 109-111.
    """
    _check_choice("source", source, SOURCES)
    modes = _check_modes(modes)
    w = _freq_ratio(modes, frequency)
    if source == "acoustic":
        inertia, drag = acoustic_load(modes)
        numerator = w**2 * inertia[:, None] - 1j * w * drag[:, None]
        return modes.stiffness[:, None] * numerator
    weights = modes.beta if source == "magnetic-lorentz" else np.ones(modes.n_modes)
    return np.broadcast_to(weights[:, None], w.shape).astype(complex)


def modal_transfer_function(source: str, modes: ModalProperties, frequency) -> np.ndarray:
    """Complex tip response of each mode per unit drive amplitude.

    Parameters
    ----------
    source : {'acoustic', 'magnetic-lorentz', 'magnetic-torque'}
        Excitation source.
    modes : ModalProperties
        Per-mode properties.
    frequency : float or array_like
        Drive frequency [Hz].

    Returns
    -------
    ndarray, complex, shape (n_modes, n_freq)
        Acoustic: ``G^AC_i`` [m/m] (eq. 110). Magnetic: ``B_i G^mag_i / k_i``
        [m/N] (eqs. 105-106). ``q_i(t) = Re[H_i X e^{i w t}]`` for a drive
        ``X cos(w t)``.

    References
    ----------
    VEDA manual, eqs. 105, 106, 110.
    """
    force = modal_force_per_drive(source, modes, frequency)
    gain = _mechanical_gain(modes, _freq_ratio(modes, frequency))
    return force * gain / modes.stiffness[:, None]


def transfer_function(
    source: str, modes: ModalProperties, frequency, observed: str = "photodiode"
) -> np.ndarray:
    """Complex observed response per unit drive amplitude.

    Parameters
    ----------
    source : {'acoustic', 'magnetic-lorentz', 'magnetic-torque'}
        Excitation source.
    modes : ModalProperties
        Per-mode properties.
    frequency : float or array_like
        Drive frequency [Hz].
    observed : {'photodiode', 'deflection'}, optional
        ``sum_i chi_i q_i`` (eq. 102) or ``sum_i q_i``.

    Returns
    -------
    ndarray, complex, shape (n_freq,)
        ``sum_i w_i H_i``: [m/m] (acoustic) or [m/N] (magnetic), the sums of
        eqs. 106/107 and 112. Its angle plus 90 deg is VEDA's
        ``fm_initial_phase`` for the last drive frequency.

    References
    ----------
    VEDA manual, eqs. 102, 106, 107, 112.
    """
    _check_choice("observed", observed, OBSERVED)
    h = modal_transfer_function(source, modes, frequency)
    return _weights(modes, observed) @ h
