"""Drive calibration and equivalent modal forcing (acoustic and magnetic).

Modal-equation convention (dimensional, SI) that the engine integrates::

    q_i'' + (w_i/Q_i) q_i' + w_i^2 q_i
        = (w_i^2/k_i) * [ F_ts(d, d') + sum_j F_ij cos(w_dj t + phi_ij) + F^Z_i ]

    d     = Z + sum_i q_i + y(t)                 (tip-sample gap)
    y(t)  = sum_j A_base,j cos(w_dj t)           (acoustic only; 0 for magnetic)
    u(t)  = sum_i chi_i q_i   ('photodiode')  or  sum_i q_i  ('deflection')

``q_i`` [m] is the tip deflection in mode ``i`` relative to the base (positive
away from the sample), ``w_i = 2 pi f_i``, ``w_dj = 2 pi f_dj`` and ``F_ij``,
``phi_ij`` are :attr:`ModalForcing.amplitude` and :attr:`ModalForcing.phase`
(``F^Z_i`` is the Z-drag of :func:`vedapy.cantilever.z_drag_force`). Every
drive has zero reference phase: the base motion (acoustic) or the magnetic
force distribution is ``cos(w_dj t)``; the modal phases ``phi_ij`` follow.

Acoustic (eqs. 109-112): ``F_ij cos(w t + phi_ij) = Re[k_i A_base N_i e^{iwt}]``
with ``N_i = W^2 (beta_i + m)/(mu_i + m) - i W beta_i/(mu_i Q_i)``,
``W = w_dj / w_i``, ``m = m_tip/m_c``; so ``F_ij = k_i A_base |N_i| >= 0`` and
``phi_ij = arg N_i`` (the manual writes ``cos(W tau - angle N)`` with
``angle N = atan2(-Im N, Re N)``: the same thing). ``A_base`` is chosen so
``|sum_i chi_i G^AC_i| A_base = A_0`` (eq. 112),
``G^AC_i = N_i / (1 - W^2 + i W/Q_i)``.

Magnetic (eqs. 103-108): ``F_ij = B_i F_mag,j`` (signed) with ``phi_ij = 0``;
``B_i = beta_i`` for Lorentz-force actuation, ``B_i = 1`` for a torque
(magnetised lever, eq. 104); ``F_mag = A_0 / |sum_i chi_i B_i G^mag_i / k_i|``
(eq. 107, dimensional: ``F_mag = f_mag L_c`` [N]),
``G^mag_i = 1 / (1 - W^2 + i W/Q_i)`` (eq. 105).

VEDA reference numbers, reproduced exactly (``output_string_Misc``):

* AMAC_EX1 (acoustic, 1 mode, k = 40 N/m, Q = 400, f = f_d = 350 kHz,
  A0 = 30 nm) prints ``Abase 0.047893 nm``, not ``A0/Q = 0.075 nm``: at
  resonance ``|G^AC| = Q (beta_1/mu_1) sqrt(1 + 1/Q^2)`` and
  ``beta_1/mu_1 = 0.3915/0.25 = 1.566`` is the participation of the
  distributed inertial load ``-rho_c y''`` in mode 1 (the tip moves 1.566
  times more than a point mass base-driven with the same ``y``).
  ``A_base = 30 nm / (400 * 1.566) = 0.047893 nm``.
* ``phid1: -0.250E-02`` is ``phi_11 = arg N_1 = -atan(1/(Q W)) = -0.0025 rad``
  at ``W = 1``: the viscous drag of the moving base,
  ``-(k/(w_1 Q))(beta/mu) y'``, is 90 deg behind the inertial load
  ``-(k/w_1^2)(beta/mu) y''`` and 1/Q of it in size, so the total modal force
  lags the base motion by ``atan(1/Q)``. A mode with ``beta_i < 0`` gets
  ``phid ~ +3.14`` (e.g. AMAC_adv_Ex5, mode 2).
* ``F1: 0.30000E-08, 0, 0.3E-06`` lists ``F_1i`` [N] of drive 1 on modes
  1, 2, 3: ``k_1 A_base |N_1| = 40 * 0.047893e-9 * 1.566 * (1+Q^-2)^0.5 =
  3.0e-9 N = k A0 / Q``. The third slot (mode 3 is not simulated in any
  reference) equals ``10 N/m * A0`` in every driven reference: a filler
  value of an unused mode, not a force of the model; it has no counterpart
  here. For
  magnetic drives ``F1`` is the signed ``beta_i F_mag`` (AMAC_adv_Ex1:
  ``0.30056e-9, -0.16657e-9`` N) and ``phid`` is 0.

References
----------
VEDA manual, section IV C: eqs. 99-101 (modal equation), 102 (photodiode),
103-108 (magnetic), 109-112 (acoustic), 115 (two frequencies).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._common import _freeze
from .modal import ModalProperties
from .transfer import (
    OBSERVED,
    SOURCES,
    _check_choice,
    _check_modes,
    modal_force_per_drive,
    transfer_function,
)

__all__ = [
    "ModalForcing",
    "modal_forcing",
    "modal_forcing_from_drive",
]

MAX_DRIVES = 2
"""Largest number of simultaneous drive frequencies (VEDA: bimodal)."""


@dataclass(frozen=True)
class ModalForcing:
    """Harmonic modal forcing of one or two drive frequencies.

    The modal force on mode ``i`` is ``sum_j amplitude[i, j] *
    cos(2 pi drive_frequency[j] t + phase[i, j])`` [N], entering the modal
    equation documented in :mod:`vedapy.cantilever.excitation`.

    Attributes
    ----------
    source : str
        'acoustic', 'magnetic-lorentz' or 'magnetic-torque'.
    observed : str
        'photodiode' or 'deflection' (signal the calibration refers to).
    modes : ModalProperties
        Per-mode properties the forcing was computed for.
    drive_frequency : ndarray, shape (n_drives,)
        Drive frequencies ``f_dj`` [Hz].
    free_amplitude : ndarray, shape (n_drives,)
        Observed free (unconstrained) amplitude at each drive ``A_0,j`` [m].
    drive_amplitude : ndarray, shape (n_drives,)
        Calibrated base amplitude ``A_base,j`` [m] (acoustic) or magnetic
        force ``F_mag,j = f_mag L_c`` [N] (magnetic).
    amplitude : ndarray, shape (n_modes, n_drives)
        ``F_ij`` [N]: ``>= 0`` for acoustic, signed (``B_i F_mag``) for
        magnetic, as VEDA prints 'F1', 'F2'.
    phase : ndarray, shape (n_modes, n_drives)
        ``phi_ij`` [rad]: ``arg N^AC_i`` for acoustic (VEDA 'phid'), 0 for
        magnetic.

    References
    ----------
    VEDA manual, eqs. 101, 103-112, 115.
    """

    source: str
    observed: str
    modes: ModalProperties
    drive_frequency: np.ndarray
    free_amplitude: np.ndarray
    drive_amplitude: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray

    @property
    def n_drives(self) -> int:
        """Number of drive frequencies [-]."""
        return int(self.drive_frequency.size)

    @property
    def drive_angular_frequency(self) -> np.ndarray:
        """``w_dj = 2 pi f_dj`` [rad/s]."""
        return 2.0 * math.pi * self.drive_frequency

    @property
    def complex_amplitude(self) -> np.ndarray:
        """``F_ij exp(i phi_ij)`` [N], shape (n_modes, n_drives)."""
        return self.amplitude * np.exp(1j * self.phase)

    @property
    def base_amplitude(self) -> np.ndarray:
        """``A_base,j`` [m] (zeros for magnetic drives)."""
        if self.source == "acoustic":
            return self.drive_amplitude
        return np.zeros_like(self.drive_amplitude)

    @property
    def magnetic_force(self) -> np.ndarray:
        """``F_mag,j`` [N] (zeros for acoustic drives)."""
        if self.source == "acoustic":
            return np.zeros_like(self.drive_amplitude)
        return self.drive_amplitude

    def force(self, t) -> np.ndarray:
        """Modal drive force ``sum_j F_ij cos(w_dj t + phi_ij)`` [N].

        Parameters
        ----------
        t : float or array_like
            Time [s].

        Returns
        -------
        ndarray, shape (n_modes,) + shape(t)
        """
        t = np.asarray(t, dtype=float)
        arg = self.drive_angular_frequency.reshape((1, -1) + (1,) * t.ndim) * t + \
            self.phase.reshape(self.phase.shape + (1,) * t.ndim)
        amp = self.amplitude.reshape(self.amplitude.shape + (1,) * t.ndim)
        return np.sum(amp * np.cos(arg), axis=1)

    def base_displacement(self, t) -> np.ndarray:
        """Base motion ``y(t) = sum_j A_base,j cos(w_dj t)`` [m] (0 if magnetic)."""
        t = np.asarray(t, dtype=float)
        w = self.drive_angular_frequency.reshape((-1,) + (1,) * t.ndim)
        a = self.base_amplitude.reshape((-1,) + (1,) * t.ndim)
        return np.sum(a * np.cos(w * t), axis=0)

    def base_velocity(self, t) -> np.ndarray:
        """Base velocity ``y'(t)`` [m/s] (0 if magnetic)."""
        t = np.asarray(t, dtype=float)
        w = self.drive_angular_frequency.reshape((-1,) + (1,) * t.ndim)
        a = self.base_amplitude.reshape((-1,) + (1,) * t.ndim)
        return np.sum(-a * w * np.sin(w * t), axis=0)


def _drive_arrays(frequencies, amplitudes, amp_name: str):
    try:
        f = np.atleast_1d(np.asarray(frequencies, dtype=float))
    except (TypeError, ValueError):
        f = None
    if f is None or f.ndim != 1 or not 1 <= f.size <= MAX_DRIVES:
        raise ValueError(
            f"drive_frequencies must be 1 or {MAX_DRIVES} frequencies [Hz], got {frequencies!r}"
        )
    if not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise ValueError(f"drive_frequencies must be finite and > 0 [Hz], got {frequencies!r}")
    try:
        a = np.atleast_1d(np.asarray(amplitudes, dtype=float))
    except (TypeError, ValueError):
        a = None
    if a is None or a.ndim != 1 or a.size != f.size:
        raise ValueError(
            f"{amp_name} must have one value per drive frequency ({f.size}), got {amplitudes!r}"
        )
    if not np.all(np.isfinite(a)) or np.any(a < 0):
        raise ValueError(f"{amp_name} must be finite and >= 0, got {amplitudes!r}")
    return f, a


def _build(source, observed, modes, f, free, drive) -> ModalForcing:
    per_unit = modal_force_per_drive(source, modes, f) * drive[None, :]
    if source == "acoustic":
        amplitude, phase = np.abs(per_unit), np.angle(per_unit)
    else:
        amplitude, phase = per_unit.real.copy(), np.zeros(per_unit.shape)
    return ModalForcing(
        source=source, observed=observed, modes=modes,
        drive_frequency=_freeze(f), free_amplitude=_freeze(free),
        drive_amplitude=_freeze(drive), amplitude=_freeze(amplitude), phase=_freeze(phase),
    )


def modal_forcing(
    source: str,
    modes: ModalProperties,
    drive_frequencies,
    free_amplitudes,
    observed: str = "photodiode",
) -> ModalForcing:
    """Calibrate the drive from free amplitudes and return the modal forcing.

    Parameters
    ----------
    source : {'acoustic', 'magnetic-lorentz', 'magnetic-torque'}
        Excitation source.
    modes : ModalProperties
        Per-mode properties (:func:`vedapy.cantilever.modal_properties`).
    drive_frequencies : float or sequence of float
        One or two drive frequencies ``f_dj`` [Hz].
    free_amplitudes : float or sequence of float
        Wanted free amplitude of the observed signal at each drive ``A_0,j`` [m].
    observed : {'photodiode', 'deflection'}, optional
        Signal the amplitudes refer to: ``sum chi_i q_i`` (eq. 102) or
        ``sum q_i``.

    Returns
    -------
    ModalForcing
        Each drive is calibrated independently (linear superposition, eq. 115):
        the linear steady-state observed signal has amplitude ``A_0,j`` at
        ``f_dj``.

    Raises
    ------
    ValueError
        On an unknown source/observed value or bad drive input.

    References
    ----------
    VEDA manual, eqs. 105-107 (magnetic), 110-112 (acoustic), 115.
    """
    _check_choice("source", source, SOURCES)
    _check_choice("observed", observed, OBSERVED)
    modes = _check_modes(modes)
    f, a0 = _drive_arrays(drive_frequencies, free_amplitudes, "free_amplitudes")
    gain = np.abs(transfer_function(source, modes, f, observed))
    if np.any(gain <= 0) or not np.all(np.isfinite(gain)):
        raise ValueError(
            f"the observed response vanishes at drive_frequencies={drive_frequencies!r}; "
            "the drive cannot be calibrated"
        )
    return _build(source, observed, modes, f, a0, a0 / gain)


def modal_forcing_from_drive(
    source: str,
    modes: ModalProperties,
    drive_frequencies,
    drive_amplitudes,
    observed: str = "photodiode",
) -> ModalForcing:
    """Modal forcing for a directly given drive (VEDA's *direct input*).

    Parameters
    ----------
    source : {'acoustic', 'magnetic-lorentz', 'magnetic-torque'}
        Excitation source.
    modes : ModalProperties
        Per-mode properties.
    drive_frequencies : float or sequence of float
        One or two drive frequencies [Hz].
    drive_amplitudes : float or sequence of float
        Base amplitude ``A_base`` [m] (acoustic) or ``F_mag`` [N] (magnetic).
    observed : {'photodiode', 'deflection'}, optional
        Signal used to report :attr:`ModalForcing.free_amplitude`.

    Returns
    -------
    ModalForcing
        With ``free_amplitude`` the resulting linear observed amplitude [m].

    References
    ----------
    VEDA manual, eqs. 103-111.
    """
    _check_choice("source", source, SOURCES)
    _check_choice("observed", observed, OBSERVED)
    modes = _check_modes(modes)
    f, drive = _drive_arrays(drive_frequencies, drive_amplitudes, "drive_amplitudes")
    free = np.abs(transfer_function(source, modes, f, observed)) * drive
    return _build(source, observed, modes, f, free, drive)
