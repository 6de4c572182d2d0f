"""Linear steady state of the driven modal equations, and the Z-drag force.

For the modal equation of :mod:`vedapy.cantilever.excitation` without
tip-sample force, the steady state is
``q_i(t) = Re[ sum_j Qhat_ij exp(i w_dj t) ]`` with
``Qhat_ij = F_ij exp(i phi_ij) / (k_i (1 - W_ij^2 + i W_ij / Q_i))``,
``W_ij = w_dj / w_i``. The engine starts every simulation from
``q_i(0), q_i'(0)`` of this state (:func:`steady_state_initial_conditions`).

References
----------
VEDA manual, section IV C: eqs. 99-101, 102, 105, 110, 113-114.
"""

from __future__ import annotations

import numpy as np

from .excitation import ModalForcing
from .modal import ModalProperties

__all__ = [
    "modal_amplitudes",
    "linear_response",
    "steady_state_initial_conditions",
    "z_drag_force",
]


def _check_forcing(forcing) -> ModalForcing:
    if not isinstance(forcing, ModalForcing):
        raise ValueError(
            f"forcing must be a ModalForcing (see modal_forcing), got {type(forcing).__name__}"
        )
    return forcing


def modal_amplitudes(forcing: ModalForcing) -> np.ndarray:
    """Complex steady-state tip displacement of each mode at each drive.

    Parameters
    ----------
    forcing : ModalForcing
        Modal forcing.

    Returns
    -------
    ndarray, complex, shape (n_modes, n_drives)
        ``Qhat_ij`` [m]; ``q_i(t) = Re sum_j Qhat_ij exp(i w_dj t)``.

    References
    ----------
    VEDA manual, eqs. 99, 105.
    """
    forcing = _check_forcing(forcing)
    modes = forcing.modes
    w = forcing.drive_frequency[None, :] / modes.natural_frequency[:, None]
    denom = 1.0 - w**2 + 1j * w / modes.quality_factor[:, None]
    return forcing.complex_amplitude / (modes.stiffness[:, None] * denom)


def linear_response(forcing: ModalForcing, observed: str | None = None) -> np.ndarray:
    """Complex steady-state observed signal at each drive frequency.

    Parameters
    ----------
    forcing : ModalForcing
        Modal forcing.
    observed : {'photodiode', 'deflection'}, optional
        Signal to return; defaults to the one the forcing was calibrated for.

    Returns
    -------
    ndarray, complex, shape (n_drives,)
        ``Uhat_j = sum_i w_i Qhat_ij`` [m] with ``w_i = chi_i`` or 1, so
        ``u(t) = Re sum_j Uhat_j exp(i w_dj t)`` (relative to the base; the
        drive reference is ``cos(w_dj t)``). ``|Uhat_j|`` equals the free
        amplitude for a calibrated forcing; ``angle(Uhat_j) + pi/2`` is the
        free phase VEDA prints as ``fm_initial_phase`` (degrees, last drive).

    References
    ----------
    VEDA manual, eqs. 102, 106, 112.
    """
    forcing = _check_forcing(forcing)
    observed = forcing.observed if observed is None else observed
    if observed not in ("photodiode", "deflection"):
        raise ValueError(f"observed must be 'photodiode' or 'deflection'; got {observed!r}")
    weights = forcing.modes.chi if observed == "photodiode" else np.ones(forcing.modes.n_modes)
    return weights @ modal_amplitudes(forcing)


def steady_state_initial_conditions(forcing: ModalForcing, t0: float = 0.0):
    """Modal displacements and velocities of the linear steady state at ``t0``.

    Parameters
    ----------
    forcing : ModalForcing
        Modal forcing.
    t0 : float, optional
        Time [s] (the drive phases refer to ``t = 0``).

    Returns
    -------
    q0 : ndarray, shape (n_modes,)
        ``q_i(t0)`` [m].
    v0 : ndarray, shape (n_modes,)
        ``q_i'(t0)`` [m/s].

    References
    ----------
    VEDA manual, eqs. 99, 105.
    """
    forcing = _check_forcing(forcing)
    t0 = float(t0)
    if not np.isfinite(t0):
        raise ValueError(f"t0 must be a finite time [s], got {t0!r}")
    w = forcing.drive_angular_frequency
    rot = modal_amplitudes(forcing) * np.exp(1j * w * t0)[None, :]
    q0 = rot.real.sum(axis=1)
    v0 = (1j * w[None, :] * rot).real.sum(axis=1)
    return q0, v0


def z_drag_force(modes: ModalProperties, drag_coefficient: float, approach_velocity: float):
    """Equivalent modal force of the hydrodynamic drag due to Z-piezo motion.

    Parameters
    ----------
    modes : ModalProperties
        Per-mode properties (``beta_i`` is used).
    drag_coefficient : float
        Z-drag coefficient ``gamma_d`` [N s/m] (drag force on the whole lever
        per unit Z velocity, VEDA's 'gamma (Z drag)'), >= 0.
    approach_velocity : float
        ``v_aprch = -dZ/dt`` [m/s], positive while approaching the sample.

    Returns
    -------
    ndarray, shape (n_modes,)
        ``F^Z_i = beta_i gamma_d v_aprch`` [N]; a constant added to the
        bracket of the modal equation (positive: away from the sample).
        Equivalent to eq. 114 ``(Omega_i^2/k_i) v_aprch Omega beta_i gamma_d``
        in the non-dimensional form.

    References
    ----------
    VEDA manual, eqs. 78, 113-114.
    """
    if not isinstance(modes, ModalProperties):
        raise ValueError(f"modes must be a ModalProperties, got {type(modes).__name__}")
    gamma = float(drag_coefficient)
    v = float(approach_velocity)
    if not np.isfinite(gamma) or gamma < 0:
        raise ValueError(f"drag_coefficient must be finite and >= 0 [N s/m], got {drag_coefficient!r}")
    if not np.isfinite(v):
        raise ValueError(f"approach_velocity must be finite [m/s], got {approach_velocity!r}")
    return modes.beta * gamma * v
