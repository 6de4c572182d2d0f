"""Cycle-averaged observables from the engine's exact per-period integrals.

Every quantity here is computed once, from the quadratures and monitors the engine
records per drive period (engine.system Q_* and MON_*), over a window of whole
periods. All results are SI.

References
----------
Manual III A (outputs of the approach tools), IV D (Fourier amplitude and phase),
IV I (energy outputs, eq. 118-123, virial).
"""
from __future__ import annotations

import math

import numpy as np

from .engine import system as S
from .engine.build import EngineSetup

__all__ = ["window_observables", "fourier_amplitude_phase", "anczykowski_dissipation"]


def fourier_amplitude_phase(a: float, b: float, duration: float) -> tuple[float, float]:
    """Amplitude and phase [deg] of a Fourier pair a = int u cos, b = int u sin.

    With u = A cos(w t - phi): a = A cos(phi) T/2 and b = A sin(phi) T/2, so
    A = 2 sqrt(a^2 + b^2) / T and phi = atan2(b, a): 90 deg at free resonance and
    above 90 deg in the attractive regime (manual III A 1).
    """
    return 2.0 * math.hypot(a, b) / duration, math.degrees(math.atan2(b, a))


def anczykowski_dissipation(k: float, Q: float, f_natural: float, f_drive: float,
                            A0: float, A: float, phase_deg: float) -> float:
    """Energy lost from the first harmonic per drive cycle [J] (manual eq. 123).

    E = pi k / Q [A0 A sin(phi) - A^2 f_d / f_1]; eq. 123 gives the power per radian
    (1/2 k w/Q [...]); one drive cycle is 2 pi radians (VEDA reports J per cycle).
    """
    return math.pi * k / Q * (A0 * A * math.sin(math.radians(phase_deg)) - A * A * f_drive / f_natural)


def window_observables(setup: EngineSetup, quad: np.ndarray, mon: np.ndarray,
                       drive_period: float) -> dict:
    """Observables averaged over the periods of `quad`/`mon` (rows = periods).

    Parameters
    ----------
    setup : EngineSetup
        Gives the scales and layout.
    quad, mon : ndarray
        Per-period quadratures and monitors (engine.run.PeriodRecord).
    drive_period : float
        One period in nondimensional time.

    Returns
    -------
    dict
        ``harmonics`` (list of (amplitude [m], phase [deg]) per Fourier frequency of
        the setup), ``mean_force`` [N], ``peak_force_repulsive`` / ``_attractive`` [N]
        (maximum / minimum of the force over the window), ``indentation`` [m]
        (maximum), ``contact_time`` [s per cycle], ``dissipated_energy`` [J per cycle]
        (E_ts = -int F d_dot dt), ``virial`` [J] (-(1/T) int F sum q dt, VEDA's sign:
        negative for attractive interaction), ``impacts`` [per cycle], ``min_gap`` [m],
        per-mode ``energy_medium``, ``energy_drive``, ``energy_propagated`` [J per cycle]
        and ``energy_base`` [J per cycle]. ``indentation``, ``contact_time`` and
        ``impacts`` are NaN (undefined) for a model without a contact branch
        (``setup.has_contact`` false: Attard's).
    """
    n_per = quad.shape[0]
    om = setup.time_scale
    lam = setup.length_scale
    duration = n_per * drive_period          # nondim
    tot = quad.sum(axis=0)
    n = setup.n_modes
    hq = S.Q_MODES + 3 * n
    harm = []
    for h in range(setup.harmonic_frequencies.size):
        amp, ph = fourier_amplitude_phase(tot[hq + 2 * h], tot[hq + 2 * h + 1], duration)
        harm.append((amp * lam, ph))
    has_contact = setup.n_components > 0
    modes = np.arange(n)
    per_cycle = 1.0 / (om * n_per)
    out = {
        "harmonics": harm,
        "mean_force": tot[S.Q_FORCE] / duration,
        "peak_force_repulsive": float(mon[:, S.MON_FMAX].max()) if has_contact else 0.0,
        "peak_force_attractive": float(mon[:, S.MON_FMIN].min()) if has_contact else 0.0,
        "indentation": float(mon[:, S.MON_INDENT].max()),
        "contact_time": tot[S.Q_CONTACT] * per_cycle,
        "dissipated_energy": -tot[S.Q_ETS] * per_cycle,
        "virial": -tot[S.Q_VIRIAL] / duration,
        "impacts": float(mon[:, S.MON_IMPACTS].sum()) / n_per,
        "min_gap": float(mon[:, S.MON_GAPMIN].min()),
        "energy_medium": tot[S.Q_MODES + 3 * modes + S.QM_MED] * per_cycle,
        "energy_drive": tot[S.Q_MODES + 3 * modes + S.QM_DRIVE] * per_cycle,
        "energy_propagated": tot[S.Q_MODES + 3 * modes + S.QM_PROP] * per_cycle,
        "energy_base": tot[S.Q_EBS] * per_cycle,
    }
    if not setup.has_contact:
        for name in ("indentation", "contact_time", "impacts"):
            out[name] = math.nan
    return out
