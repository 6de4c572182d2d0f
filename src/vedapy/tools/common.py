"""Pieces shared by the dynamic tools: cantilever and drive setup from config sections."""
from __future__ import annotations

import math

import numpy as np

from ..cantilever import (ModalForcing, ModalProperties, modal_forcing, modal_forcing_from_drive,
                          modal_properties)
from ..config.errors import ConfigError

__all__ = ["cantilever_and_drive", "undriven_cantilever", "require_one_mode_one_drive", "fourier_frequencies", "transient_cycles", "whole_cycles",
           "window_cycles", "drive_leakage", "window_attrs", "PERIOD_RECORD_FLOATS", "history_bytes",
           "internal_values"]

WHOLE_PERIODS = 1e-6    # a window holds a whole number of periods of a drive to this (periods)
# floats kept per integrated period (its quadratures and monitors), for size estimates
PERIOD_RECORD_FLOATS = 64


def cantilever_and_drive(cant, exc) -> tuple[ModalProperties, ModalForcing]:
    """Modal properties and calibrated modal forcing from the config sections."""
    try:
        modes = modal_properties(cant.modes, list(cant.k), list(cant.f), list(cant.Q),
                                 cant.tip_mass_ratio, None if cant.chi is None else list(cant.chi))
        forcing = modal_forcing(exc.source, modes, list(exc.frequency), list(exc.free_amplitude),
                                cant.observed)
    except ValueError as exc_:
        raise ConfigError(f"cantilever/excitation: {exc_}") from None
    return modes, forcing


def undriven_cantilever(cant) -> tuple[ModalProperties, ModalForcing]:
    """Modal properties and a zero drive for the tools without excitation (force-distance,
    contact-scan): VEDA's fexcite = NO_EXC, whose drive frequency is f_1 and force zero."""
    try:
        modes = modal_properties(cant.modes, list(cant.k), list(cant.f), list(cant.Q),
                                 cant.tip_mass_ratio, None if cant.chi is None else list(cant.chi))
    except ValueError as exc:
        raise ConfigError(f"cantilever: {exc}") from None
    forcing = modal_forcing_from_drive("magnetic-lorentz", modes, float(modes.natural_frequency[0]),
                                       0.0, cant.observed)
    return modes, forcing


def whole_cycles(x: float) -> int:
    """ceil(x) that ignores floating-point noise (61250.0000000001 -> 61250)."""
    r = round(x)
    return int(r) if abs(x - r) < 1e-9 * max(1.0, abs(x)) else int(math.ceil(x))


def drive_leakage(cycles, frequencies) -> np.ndarray:
    """Per drive after the first (rows): its periods in ``cycles`` periods of drive 1 minus
    the nearest whole number, i.e. the fraction of a period by which a window of that
    length cuts the drive (its Fourier integral's leakage; 0 for a whole number)."""
    periods = np.outer(np.asarray(frequencies[1:]) / frequencies[0], np.atleast_1d(cycles))
    return periods - np.round(periods)


def window_cycles(base: int, frequencies) -> int:
    """Drive-1 cycles per output window, at least ``base`` (VEDA's ceil(cycles / points)),
    holding a whole number of periods of every drive.

    With one drive it is ``base``. With two, f2/f1 = p/q in lowest terms repeats every q
    cycles of drive 1 (the winding number, manual III E): the window is the smallest
    multiple of q from ``base`` on when q <= 2 base (e.g. 6.5 = 13/2: an even number of
    cycles). A ratio with a larger q (or an irrational one) would stretch the window
    beyond twice VEDA's; the window is then the one in [base, 2 base] that cuts the
    second drive least (its best rational approximation: the manual's "intelligent
    rounding" of the ratio, applied to the window instead of the frequency), and the
    result reports the leakage that remains (drive_leakage).
    """
    if len(frequencies) < 2:
        return base
    n = np.arange(base, 2 * base + 1 if base <= 10**6 else base + 10**6, dtype=np.int64)
    leak = np.abs(drive_leakage(n, frequencies)).max(axis=0)
    whole = np.flatnonzero(leak <= WHOLE_PERIODS)
    return int(n[whole[0]] if whole.size else n[int(np.argmin(leak))])


def window_attrs(cycles: int, drives) -> dict:
    """Result attributes saying what an output window of ``cycles`` drive-1 cycles holds
    of the second drive: its periods and the fraction of a period it cuts (0: whole)."""
    if len(drives) < 2:
        return {}
    return {"drive_2_periods_per_point": cycles * drives[1] / drives[0],
            "drive_2_leakage_periods": float(drive_leakage(cycles, drives)[0, 0])}


def transient_cycles(setting, modes: ModalProperties, drive_frequency: float,
                     lockin_time_constant: float | None = None, lockin_order: int = 2) -> int:
    """Drive cycles simulated before recording.

    'auto' follows VEDA: 3 Q_i natural periods of the slowest-decaying mode, i.e.
    3 Q_i f_d / f_i drive cycles, or, with a lock-in, 2.5 TC sqrt(order) if longer.
    Starting from the linear steady state (as vedapy does), this settles the weak
    long-range forces and the lock-in's ripple at the start.
    """
    if setting != "auto":
        return int(setting)
    cyc = 3.0 * np.asarray(modes.quality_factor) * drive_frequency / np.asarray(modes.natural_frequency)
    n = float(cyc.max())
    if lockin_time_constant is not None:
        n = max(n, 2.5 * lockin_time_constant * math.sqrt(lockin_order) * drive_frequency)
    return whole_cycles(n)


def fourier_frequencies(cfg) -> list[float]:
    """Frequencies [Hz] of the Fourier integrals: the drive frequencies first, then the
    requested harmonics of the first drive (output.harmonics)."""
    fd = list(cfg.excitation.frequency)
    return fd + [n * fd[0] for n in cfg.output.harmonics]


def repeats_every_cycle(excitation) -> bool:
    """Whether the steady motion repeats every drive cycle: with one drive frequency it
    does (the integrator's step memory then pays, engine.run.Integrator); a second,
    incommensurate one (bimodal) makes every cycle different."""
    return len(excitation.frequency) == 1


def history_bytes(n_modes: int, samples: float) -> float:
    """Memory [bytes] of `samples` time-history rows of the engine (engine.system)."""
    from ..engine.system import history_width
    return 8.0 * samples * history_width(n_modes)


def require_one_mode_one_drive(cfg, advanced: str) -> None:
    """The basic tools' limit: one eigenmode, one drive frequency; the error names the
    key and the `advanced` tool that has more."""
    if cfg.cantilever.modes != 1:
        raise ConfigError(f"cantilever.modes = {cfg.cantilever.modes}: {cfg.tool} is single-mode; "
                          f"use {advanced} for several eigenmodes")
    if len(cfg.excitation.frequency) != 1:
        raise ConfigError(f"excitation.frequency: {cfg.tool} drives one frequency; "
                          f"use {advanced} for a bimodal drive")


def internal_values(modes: ModalProperties, forcing: ModalForcing, sample=None) -> dict:
    """VEDA's "Misc internal values" (its output_string_Misc) as result attributes: the
    scaling frequency (the first drive's), per mode the natural frequency, stiffness, Q,
    chi and the eigenmode constants alpha, mu, beta (manual eq. 71-91), the calibrated
    modal forces [N] and phases [rad] of each drive (mode-major: F[mode, drive], eq.
    109-112), the base amplitude (acoustic) and, with a sample, the contact gap a0 and the
    effective modulus E* its model uses (VEDA's "Estar (subs)": the rigid tip's E/(1 -
    nu^2) under a viscoelastic option, manual IV B 2)."""
    out = {
        "scaling_frequency_hz": float(forcing.drive_frequency[0]),
        "natural_frequencies_hz": [float(v) for v in modes.natural_frequency],
        "stiffnesses_n_per_m": [float(v) for v in modes.stiffness],
        "quality_factors": [float(v) for v in modes.quality_factor],
        "chi": [float(v) for v in modes.chi],
        "eigenmode_alpha": [float(v) for v in modes.modes.alpha[:modes.n_modes]],
        "eigenmode_mu": [float(v) for v in modes.mu],
        "eigenmode_beta": [float(v) for v in modes.beta],
        "modal_forces_n": [float(v) for v in np.ravel(forcing.amplitude)],
        "modal_force_phases_rad": [float(v) for v in np.ravel(forcing.phase)],
        "base_amplitudes_m": [float(v) for v in forcing.drive_amplitude] if forcing.source == "acoustic"
                             else [0.0] * len(forcing.drive_frequency),
    }
    if sample is not None:
        p = sample.params
        out["contact_gap_m"] = float(sample.contact_gap())
        if hasattr(p, "e_star"):
            rigid = getattr(p, "viscoelastic", None) is not None and hasattr(p, "e_star_rigid_tip")
            out["effective_modulus_pa"] = float(p.e_star_rigid_tip() if rigid else p.e_star())
    return out
