"""Cycle-averaged observables from the engine's exact per-period integrals.

Every quantity here is computed once, from the quadratures and monitors the engine
records per drive period (read by name through the setup's layout), over a window of whole
periods. All results are SI.

References
----------
Manual III A (outputs of the approach tools), IV D (Fourier amplitude and phase),
IV I (energy outputs, eq. 118-123, virial).
"""
from __future__ import annotations

import math

import numpy as np

from .engine.build import EngineSetup

__all__ = ["window_observables", "windows_observables", "window_rows", "fourier_amplitude_phase", "anczykowski_dissipation"]


def fourier_amplitude_phase(a, b, duration):
    """Amplitude and phase [deg] of a Fourier pair a = int u cos, b = int u sin (scalars or
    arrays).

    With u = A cos(w t - phi): a = A cos(phi) T/2 and b = A sin(phi) T/2, so
    A = 2 sqrt(a^2 + b^2) / T and phi = atan2(b, a): 90 deg at free resonance and
    above 90 deg in the attractive regime (manual III A 1).
    """
    return 2.0 * np.hypot(a, b) / duration, np.degrees(np.arctan2(b, a))


def anczykowski_dissipation(k: float, Q: float, f_natural: float, f_drive: float,
                            A0: float, A: float, phase_deg: float) -> float:
    """Energy lost from the first harmonic per drive cycle [J] (manual eq. 123).

    E = pi k / Q [A0 A sin(phi) - A^2 f_d / f_1]; eq. 123 gives the power per radian
    (1/2 k w/Q [...]); one drive cycle is 2 pi radians (VEDA reports J per cycle).
    """
    return math.pi * k / Q * (A0 * A * math.sin(math.radians(phase_deg)) - A * A * f_drive / f_natural)


def window_observables(setup: EngineSetup, quad: np.ndarray, mon: np.ndarray,
                       drive_period: float) -> dict:
    """Observables averaged over the periods of `quad`/`mon` (rows = periods): one
    window of :func:`windows_observables`, as floats (``harmonics``: a list of
    (amplitude [m], phase [deg]) per Fourier frequency of the setup)."""
    return window_rows(windows_observables(setup, quad[np.newaxis], mon[np.newaxis], drive_period))[0]


def window_rows(obs: dict, **columns) -> list[dict]:
    """The windows of :func:`windows_observables`, and further per-window `columns`
    (arrays over the windows, or lists of (amplitude, phase) arrays as ``harmonics``), as
    one dict per window, of floats (per-mode quantities: arrays over the modes)."""
    obs = {**obs, **columns}
    pairs = {k: obs.pop(k) for k in list(obs) if isinstance(obs[k], list)}
    rows = []
    for i in range(len(next(iter(obs.values())))):
        row = {k: (v[i] if np.ndim(v) > 1 else float(v[i])) for k, v in obs.items()}
        for k, v in pairs.items():
            row[k] = [(float(a[i]), float(p[i])) for a, p in v]
        rows.append(row)
    return rows


def windows_observables(setup: EngineSetup, quad: np.ndarray, mon: np.ndarray,
                        drive_period: float) -> dict:
    """Observables averaged over each window of whole periods.

    Parameters
    ----------
    setup : EngineSetup
        Gives the scales and layout.
    quad, mon : ndarray
        Per-period quadratures and monitors (engine.run.PeriodRecord), on (window,
        period in the window, position).
    drive_period : float
        One period in nondimensional time (with the ``duration`` quadrature, a drive
        whose frequency changes: the window's own length is used instead, and every
        period is one drive cycle).

    Returns
    -------
    dict
        Arrays over the windows: ``harmonics`` (a list of (amplitude [m], phase [deg])
        per Fourier frequency of the setup), ``mean_force`` [N],
        ``peak_force_repulsive`` / ``_attractive`` [N] (maximum / minimum of the force
        over the window), ``indentation`` [m] (maximum), ``contact_time`` [s per cycle],
        ``dissipated_energy`` [J per cycle] (E_ts = -int F d_dot dt), ``virial`` [J]
        (-(1/T) int F sum q dt, VEDA's sign: negative for attractive interaction),
        ``impacts`` [per cycle], ``min_gap`` [m], per-mode ``energy_medium``,
        ``energy_drive``, ``energy_propagated`` [J per cycle] (mode on the last axis) and
        ``energy_base`` [J per cycle]. ``indentation``, ``contact_time`` and ``impacts``
        are NaN (undefined) for a model without a contact branch (``setup.has_contact``
        false: Attard's).
    """
    n_per = quad.shape[1]
    om = setup.time_scale
    lam = setup.length_scale
    tot = quad.sum(axis=1)
    lay = setup.layout

    def q(name):
        return lay.get("quad", tot, name)

    def m(name):
        return lay.get("monitor", mon, name)
    # nondim; a drive whose frequency changes (periods ending at its cycles) keeps each
    # period's length as a quadrature (engine.drive): the window's length is their sum
    duration = q("duration") if "duration" in lay.names("quad") else n_per * drive_period
    harm = []
    for a, b in zip(q("fourier_cos").T, q("fourier_sin").T):
        amp, phase = fourier_amplitude_phase(a, b, duration)
        harm.append((amp * lam, phase))
    has_contact = setup.n_components > 0
    zeros = np.zeros(quad.shape[0])
    per_cycle = 1.0 / (om * n_per)
    out = {
        "harmonics": harm,
        "mean_force": q("force") / duration,
        "peak_force_repulsive": m("force_max").max(axis=1) if has_contact else zeros,
        "peak_force_attractive": m("force_min").min(axis=1) if has_contact else zeros,
        "indentation": m("indentation_max").max(axis=1),
        "contact_time": q("contact") * per_cycle,
        "dissipated_energy": -q("force_rate") * per_cycle,
        "virial": -q("force_deflection") / duration,
        "impacts": m("impacts").sum(axis=1) / n_per,
        "min_gap": m("gap_min").min(axis=1),
        "energy_medium": q("energy_medium") * per_cycle,
        "energy_drive": q("energy_drive") * per_cycle,
        "energy_propagated": q("energy_propagated") * per_cycle,
        "energy_base": q("force_base_rate") * per_cycle,
    }
    if not setup.has_contact:
        for name in ("indentation", "contact_time", "impacts"):
            out[name] = np.full(quad.shape[0], math.nan)
    return out
