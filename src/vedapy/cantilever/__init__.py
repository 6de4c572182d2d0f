"""Cantilever dynamics: eigenmodes, modal properties, excitation, steady state.

The engine integrates, for each mode ``i`` (SI units)::

    q_i'' + (w_i/Q_i) q_i' + w_i^2 q_i
        = (w_i^2/k_i) [F_ts(d, d') + sum_j F_ij cos(w_dj t + phi_ij) + F^Z_i]

with ``d = Z + sum_i q_i + y(t)`` (``y`` the acoustic base motion, 0 for
magnetic drives) and observes ``u = sum_i chi_i q_i`` (photodiode) or
``sum_i q_i`` (deflection); see :mod:`vedapy.cantilever.excitation`.

References
----------
VEDA manual, section IV C, eqs. 70-115.
"""

from .eigenmodes import (
    MAX_MODES,
    Eigenmodes,
    dispersion_residual,
    eigenmodes,
    mode_shape,
    mode_slope,
)
from .excitation import ModalForcing, modal_forcing, modal_forcing_from_drive
from .modal import ModalProperties, modal_properties
from .steady_state import (
    linear_response,
    modal_amplitudes,
    steady_state_initial_conditions,
    z_drag_force,
)
from .transfer import (
    OBSERVED,
    SOURCES,
    acoustic_load,
    modal_force_per_drive,
    modal_transfer_function,
    transfer_function,
)

__all__ = [
    "MAX_MODES",
    "Eigenmodes",
    "dispersion_residual",
    "eigenmodes",
    "mode_shape",
    "mode_slope",
    "OBSERVED",
    "SOURCES",
    "ModalForcing",
    "acoustic_load",
    "modal_force_per_drive",
    "modal_forcing",
    "modal_forcing_from_drive",
    "modal_transfer_function",
    "transfer_function",
    "ModalProperties",
    "modal_properties",
    "linear_response",
    "modal_amplitudes",
    "steady_state_initial_conditions",
    "z_drag_force",
]
