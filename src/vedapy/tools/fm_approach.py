"""FM approach curves (manual III I; VEDA's fmac): the cantilever is driven at resonance by
a phase-locked loop, its amplitude held at A0 by an amplitude controller (manual IV F),
while Z approaches the sample at constant speed; the frequency shift and the drive
amplitude are the observables.

Protocol:

1. The engine starts from the free linear steady state at Z0 at the initial drive
   frequency f_d0 (``excitation.frequency``, calibrated to ``excitation.free_amplitude``).
   The PLL's phase setpoint is the free cantilever's phase at f_d0 (closed form, every
   mode: 90 deg for one mode driven at its resonance). The PLL and the amplitude
   controller (instruments.fm) sample the lock-in at ``fm.sampling_frequency`` from the
   start; the drive's frequency follows the PLL with its phase continuous and its
   amplitude the controller's factor (engine.clock input "fm", engine.system
   set_drive_amplitude; an acoustic drive's forces follow the frequency, the frequency law).
2. Z is held for the transient (``simulation.transient_cycles``; 'auto': 50 ultimate
   periods of the loops, the lock-in's 2.5 TC sqrt(order), or 3 Q_i periods of the modes
   above the first, whichever is longest: the loops control the first mode's amplitude
   and phase, so its ringdown of 3 Q_1 cycles need not be waited for). The loop must
   then be locked (phase within LOCK_PHASE_DEG, amplitude within LOCK_AMPLITUDE of A0),
   or the run stops with advice on the gains.
3. Z moves from Z0 to Zf at ``approach.velocity``; the output windows are whole cycles
   of the PLL's drive (engine.drive.end_periods_at_cycles), ceil(cycles / points) each.
   Per window: the mean drive frequency (its phase advance over its length) gives
   ``frequency_shift`` = f - f_d0 (VEDA's reference, its omegad_dim) and its normalised
   form; ``drive_amplitude`` and the lock-in (amplitude, phase and their errors) are read
   at the window's end; the forces, energies and ``min_gap`` are the window's exact
   integrals and extrema; ``z`` is the window's mean Z.
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
import xarray as xr
from pydantic import Field

from ..cantilever import linear_response
from ..config.errors import ConfigError
from ..config.fields import Strict
from ..config.instruments import FMConfig, LockinConfig
from ..config.sections import ApproachConfig, CantileverConfig, ExcitationConfig, SimulationConfig
from ..engine import clock as C
from ..engine import drive as D
from ..engine.build import ZProgram, build_engine
from ..engine.clock import SampleClock
from ..engine.run import Integrator
from ..numerics.status import SimulationError
from ..instruments.fm import FM_AMP_ERR, FM_DRIVE, FM_OMEGA, FM_PHASE_ERR, FMGains, fm_gains, fm_params, fm_window_means
from ..observables import window_observables
from ..results.dataset import point_variables, variable
from ..units import format_length_nm as nm
from ..units import format_quantity
from .approach import z_range
from .base import TOOLS, ParsedConfig, Progress, Tool, unused_setting
from .common import PERIOD_RECORD_FLOATS, cantilever_and_drive, internal_values, whole_cycles
from .size import RunSize

__all__ = ["run_fm_approach", "FMOutputConfig", "fm_loop", "LOCK_PHASE_DEG", "LOCK_AMPLITUDE"]

LOCK_PHASE_DEG = 1.0        # locked: |phase - setpoint| below this after the transient [deg]
LOCK_AMPLITUDE = 0.01       # and |A/A0 - 1| below this
NOMINAL_PERIOD = 1.5        # the loop's nominal period in free cycles (periods end at the drive's cycles)
TRANSIENT_CHUNK = 500
AUTO_LOOP_PERIODS = 50      # 'auto' transient: ultimate periods of the loops
OMEGA_LIMITS = (0.5, 2.0)   # a PLL frequency outside these x f_d0 has lost the resonance
LOST_PHASE_DEG = 45.0       # so has a phase this far from its setpoint


class FMOutputConfig(Strict):
    """What an FM approach plots against."""

    x_axis: Literal["z", "min_gap"] = Field(
        "z", description="x axis of the default figure: Z, or the minimum gap of each point "
        "(the distance of closest approach, manual III I 1)")


def _sample_period(cfg: ParsedConfig) -> float:
    return 2.0 * math.pi * cfg.excitation.frequency[0] / cfg.fm.sampling_frequency


def fm_loop(cfg: ParsedConfig, modes, forcing) -> tuple[FMGains, float, dict]:
    """(gains, phase setpoint [rad], attributes): the FM loop's gains, automatic ones by
    Ziegler-Nichols (instruments.fm.fm_gains) unless given, and the free phase at f_d0."""
    fm, lk = cfg.fm, cfg.lockin
    fd = cfg.excitation.frequency[0]
    rc = lk.seconds(fd) / (2.0 * math.pi) * (2.0 * math.pi * fd)      # nondim RC (time scale 2 pi f_d0)
    given = {k: getattr(fm, k) for k in ("pll_proportional_gain", "pll_integral_gain",
                                         "amplitude_proportional_gain", "amplitude_integral_gain")}
    auto = None
    if any(v == "auto" for v in given.values()):
        try:
            auto = fm_gains(float(modes.quality_factor[0]), float(modes.natural_frequency[0]) / fd,
                            lk.order, rc)
        except ValueError as err:
            raise ConfigError(str(err)) from None
    pick = lambda key, field: float(getattr(auto, field) if given[key] == "auto" else given[key])  # noqa: E731
    gains = FMGains(pick("pll_proportional_gain", "pll_proportional"), pick("pll_integral_gain", "pll_integral"),
                    pick("amplitude_proportional_gain", "amplitude_proportional"),
                    pick("amplitude_integral_gain", "amplitude_integral"),
                    auto.ultimate_gain if auto else math.nan, auto.ultimate_period if auto else math.nan)
    resp = complex(np.atleast_1d(linear_response(forcing))[0])
    setpoint = -math.atan2(resp.imag, resp.real)          # the lag (lock-in Y = -Im)
    attrs = {"pll_proportional_gain": gains.pll_proportional, "pll_integral_gain": gains.pll_integral,
             "amplitude_proportional_gain": gains.amplitude_proportional,
             "amplitude_integral_gain": gains.amplitude_integral,
             "gains_auto": [k for k, v in given.items() if v == "auto"],
             "gains_method": "Ziegler-Nichols PI on the loop's envelope model (Kilpatrick et al., "
                             "Rev. Sci. Instrum. 80, 023701 (2009)); docs/veda-algorithms.md",
             "phase_setpoint_deg": math.degrees(setpoint)}
    if auto:
        attrs["ultimate_gain"], attrs["ultimate_period_cycles"] = auto.ultimate_gain, auto.ultimate_period / (2 * math.pi)
    return gains, setpoint, attrs


def fm_transient_cycles(cfg: ParsedConfig, modes, gains: FMGains) -> int:
    """The transient's drive cycles ('auto': see the module docstring)."""
    setting = cfg.simulation.transient_cycles
    if setting != "auto":
        return int(setting)
    fd = cfg.excitation.frequency[0]
    n = 2.5 * cfg.lockin.seconds(fd) * math.sqrt(cfg.lockin.order) * fd
    if math.isfinite(gains.ultimate_period):
        n = max(n, AUTO_LOOP_PERIODS * gains.ultimate_period / (2.0 * math.pi))
    else:       # gains given: the loop's speed is unknown; VEDA's lock-in allowance times 20
        n = max(n, 20.0 * 2.5 * cfg.lockin.seconds(fd) * fd)
    for Q, f in zip(modes.quality_factor[1:], modes.natural_frequency[1:]):
        n = max(n, 3.0 * Q * fd / f)
    return whole_cycles(n)


def _check(cfg: ParsedConfig) -> None:
    z_range(cfg)
    if len(cfg.excitation.frequency) != 1:
        raise ConfigError("excitation.frequency: fm-approach drives one frequency (the PLL's); give one")
    fd, fs = cfg.excitation.frequency[0], cfg.fm.sampling_frequency
    tc = cfg.lockin.seconds(fd)
    if 1.0 / tc > fd:
        raise ConfigError(f"lockin.time_constant = {format_quantity(tc, 'us')} is out of range: the PLL's "
                          f"lock-in bandwidth 1/TC = {format_quantity(1 / tc, 'kHz')} must be below the "
                          f"drive frequency {format_quantity(fd, 'kHz')} (allowed TC > "
                          f"{format_quantity(1 / fd, 'us')}), or the lock-in passes the 2 f_d ripple into the loop")
    if fs * tc < 2.0:
        raise ConfigError(f"fm.sampling_frequency = {format_quantity(fs, 'MHz')} is out of range: allowed >= "
                          f"{format_quantity(2.0 / tc, 'MHz')} (two samples per lock-in time constant "
                          f"{format_quantity(tc, 'us')}); the loop cannot follow its own lock-in")


def run_fm_approach(cfg: ParsedConfig, progress: Progress | None = None) -> xr.Dataset:
    """Run an FM approach curve; returns the result Dataset on ``z`` (SI)."""
    progress = progress or Progress()
    sim = cfg.simulation
    modes, forcing = cantilever_and_drive(cfg.cantilever, cfg.excitation)
    fd = cfg.excitation.frequency[0]
    a0 = cfg.excitation.free_amplitude[0]
    z0, zf = z_range(cfg)
    velocity = math.copysign(cfg.approach.velocity, zf - z0)
    gains, setpoint, loop_attrs = fm_loop(cfg, modes, forcing)
    n_trans = fm_transient_cycles(cfg, modes, gains)
    n_cycles = whole_cycles(abs(zf - z0) / cfg.approach.velocity * fd)
    per_point = max(1, whole_cycles(n_cycles / sim.points))
    n_points = max(1, n_cycles // per_point)
    om = 2.0 * math.pi * fd
    tc = cfg.lockin.seconds(fd)
    par = fm_params(gains, sample_period=_sample_period(cfg), phase_setpoint=setpoint, free_amplitude=1.0,
                    direct=cfg.fm.direct_control)
    clock = SampleClock(cfg.fm.sampling_frequency, input="fm", fm=par)
    setup = build_engine(modes, forcing, cfg.sample, ZProgram(z0, velocity, n_trans / fd),
                         time_scale=om, length_scale=a0, harmonic_frequencies=[fd],
                         z_drag=cfg.cantilever.z_drag, lockin_time_constant=tc,
                         lockin_order=cfg.lockin.order, clock=clock, drive_quadratures=True,
                         drive_law=forcing.source == "acoustic")
    fp = setup.fp
    D.end_periods_at_cycles(fp, 0.0)
    period = NOMINAL_PERIOD * 2.0 * math.pi
    integ = Integrator(setup, period, rtol=sim.rtol, atol=sim.atol, max_steps=sim.max_steps,
                       method=sim.method, repeating=True, progress=progress)
    state = C.fm_state(fp)
    progress.start(n_trans + n_points * per_point, cfg.tool)
    done = 0
    while done < n_trans:
        k = min(TRANSIENT_CHUNK, n_trans - done)
        _advance(integ, k, state, cfg, "the transient")
        done += k
    lock = _lock_report(setup, integ, state, setpoint, a0)
    if lock["phase_deg"] > LOCK_PHASE_DEG or lock["amplitude"] > LOCK_AMPLITUDE:
        raise ConfigError(_not_locked(cfg, n_trans, lock, "at the end of the transient"))

    rows, extra = [], {k: [] for k in ("f", "drive", "phase_err", "amp_err")}
    lay = setup.layout
    fm_window_means(state)
    # each point's window is a whole number of the drive's cycles lasting (nearly) the same
    # time, as VEDA's points are equally spaced in Z: the PLL's frequency rises by 40 % on
    # fm-approach/2, and windows of a fixed cycle count ended the approach 0.17 nm early
    window_time = per_point / fd
    f_now, elapsed = fd, 0.0         # (the last window's mean frequency; the windows' time [s])
    for p in range(n_points):
        cycles = max(1, round(((p + 1) * window_time - elapsed) * f_now))
        rec = _advance(integ, cycles, state, cfg, f"point {p + 1} of the approach")
        obs = window_observables(setup, rec.quad, rec.mon, period)
        obs["lockin"] = setup.lockin(integ.y)
        tot = rec.quad.sum(axis=0)
        dur = float(lay.get("quad", tot, "duration"))
        elapsed += dur / om
        obs["z"] = float(lay.get("quad", tot, "z")) / dur * a0
        f_now = float(lay.get("quad", tot, "drive_phase")[0]) / dur * om / (2.0 * math.pi)
        extra["f"].append(f_now)
        drive, e_phi, e_a = fm_window_means(state)
        extra["drive"].append(drive)
        extra["phase_err"].append(e_phi)
        extra["amp_err"].append(e_a)
        rows.append(obs)
    progress.close()
    ds = point_variables(rows, setup, fourier=[fd], n_drives=1, free_amplitudes=[a0], drive_frequency=fd,
                         harmonics=[], coord="z")
    df = np.array(extra["f"]) - fd
    ds["frequency_shift"] = variable("frequency_shift", "z", df)
    ds["frequency_shift_normalized"] = variable("frequency_shift_normalized", "z", df / fd)
    ds["drive_amplitude"] = variable("drive_amplitude", "z", extra["drive"])
    # the loop's errors, means over the point's samples (the lock-in's values at one instant
    # carry its 2 f_d ripple): amplitude - A0, phase - setpoint (direct control; with X/Y
    # control the errors of the X and Y channels, in the same units)
    ds["amplitude_error"] = variable("amplitude_error", "z", -np.array(extra["amp_err"]) * a0,
                                     long_name="FM: lock-in amplitude - A0, mean over the point's samples")
    ds["phase_error"] = variable("phase_error", "z", -np.degrees(extra["phase_err"]))
    ds.attrs.update({
        "tool": cfg.tool,
        **internal_values(modes, forcing, cfg.sample),
        "x_axis": cfg.output.x_axis,
        "title": f"FM approach {nm(z0)} to {nm(zf)} at {format_quantity(fd, 'kHz')}: {cfg.sample.model}",
        "drive_cycles": n_cycles,
        "cycles_per_point": per_point, "window_s": window_time,   # (the windows: whole cycles lasting window_s)
        "transient_cycles": n_trans,
        "initial_drive_frequency_hz": fd,
        "sampling_frequency_hz": cfg.fm.sampling_frequency,
        "lockin_time_constant_s": tc,
        "direct_control": int(cfg.fm.direct_control),
        "lock_phase_error_deg": lock["phase_deg"],
        "lock_amplitude_error": lock["amplitude"],
        "max_abs_phase_error_deg": float(np.max(np.abs(ds["phase_error"].values))),
        "max_abs_amplitude_error_ratio": float(np.max(np.abs(ds["amplitude_error"].values))) / a0,
        "z_start_m": z0,
        "z_end_m": zf,
        **loop_attrs,
        **{f"integrator_{k}": v for k, v in integ.counters().items() if not isinstance(v, list)},
    })
    return ds


def _lock_report(setup, integ, state, setpoint: float, a0: float) -> dict:
    amp, ph = setup.lockin(integ.y)[0]
    return {"phase_deg": abs(ph - math.degrees(setpoint)), "amplitude": abs(amp / a0 - 1.0),
            "omega": float(state[FM_OMEGA]), "drive": float(state[FM_DRIVE])}


def _advice(cfg: ParsedConfig) -> str:
    return ("if the errors oscillate and grow, lower the gains (fm.pll_proportional_gain, "
            "fm.pll_integral_gain, fm.amplitude_proportional_gain, fm.amplitude_integral_gain); if they "
            "creep, raise them or set them to 'auto'; a longer lock-in time constant or a higher "
            "fm.sampling_frequency also steadies the loop (manual III I 1, III J)")


def _not_locked(cfg, n_trans, lock, when) -> str:
    return (f"the FM loop did not lock {when} ({n_trans} cycles): the phase is "
            f"{lock['phase_deg']:.3g} deg from its setpoint (allowed {LOCK_PHASE_DEG} deg) and the amplitude "
            f"{100 * lock['amplitude']:.3g}% from A0 (allowed {100 * LOCK_AMPLITUDE}%); drive factor "
            f"{lock['drive']:.4g}, frequency {lock['omega']:.6g} f_d0. Give more transient cycles "
            f"(simulation.transient_cycles) or: {_advice(cfg)}")


def _advance(integ, n: int, state, cfg, when: str):
    """integ.advance(n), stopping when the PLL has left the resonance (its frequency beyond
    OMEGA_LIMITS f_d0, or its phase error beyond LOST_PHASE_DEG), or when the integration
    fails while the loop's errors are large (an unstable loop throws the tip at the sample)."""
    try:
        rec = integ.advance(n)
    except SimulationError as err:
        if abs(math.degrees(float(state[FM_PHASE_ERR]))) > LOCK_PHASE_DEG or abs(float(state[FM_AMP_ERR])) > LOCK_AMPLITUDE:
            raise ConfigError(f"the FM loop lost the resonance during {when}, and then {err} (phase error "
                              f"{math.degrees(float(state[FM_PHASE_ERR])):.3g} deg, amplitude error "
                              f"{100 * float(state[FM_AMP_ERR]):.3g}%); {_advice(cfg)}") from None
        raise
    w = float(state[FM_OMEGA])
    lost = abs(math.degrees(float(state[FM_PHASE_ERR]))) > LOST_PHASE_DEG
    if lost or not (OMEGA_LIMITS[0] < w < OMEGA_LIMITS[1]) or not math.isfinite(float(state[FM_DRIVE])):
        raise ConfigError(f"the FM loop lost the resonance during {when}: the PLL's frequency is {w:.4g} "
                          f"f_d0 (allowed {OMEGA_LIMITS[0]} to {OMEGA_LIMITS[1]}), its phase error "
                          f"{math.degrees(float(state[FM_PHASE_ERR])):.3g} deg (allowed {LOST_PHASE_DEG}); "
                          f"{_advice(cfg)}")
    return rec


def estimate_fm_approach(cfg: ParsedConfig) -> RunSize:
    modes, forcing = cantilever_and_drive(cfg.cantilever, cfg.excitation)
    fd = cfg.excitation.frequency[0]
    z0, zf = z_range(cfg)
    gains, _, _ = fm_loop(cfg, modes, forcing)
    n_trans = fm_transient_cycles(cfg, modes, gains)
    n_cycles = abs(zf - z0) / cfg.approach.velocity * fd
    per_point = max(1.0, n_cycles / cfg.simulation.points)
    memory = 8.0 * PERIOD_RECORD_FLOATS * (per_point + min(n_trans, TRANSIENT_CHUNK) + cfg.simulation.points)
    return RunSize(n_trans + n_cycles, modes.n_modes, cfg.simulation.points, 0, memory,
                   stiff=cfg.simulation.method == "radau")


def _check_outputs(cfg: ParsedConfig) -> None:
    unused_setting(cfg, "simulation.points_per_cycle", "fm-approach records no time histories")


def _figure(ds):
    from ..results.figures import FM_PANELS, approach_figure
    return approach_figure(ds, ds.attrs.get("x_axis"), FM_PANELS)


TOOLS.add("fm-approach", Tool(
    "fm-approach", "FM approach curves: PLL on the drive frequency, amplitude controller on the drive, "
    "Z at constant speed; frequency shift and drive amplitude against Z or the minimum gap (manual III I)",
    {"cantilever": CantileverConfig, "excitation": ExcitationConfig, "approach": ApproachConfig,
     "fm": FMConfig, "lockin": LockinConfig, "simulation": SimulationConfig, "output": FMOutputConfig},
    run_fm_approach, _figure, reference="manual III I", checks=(_check, _check_outputs),
    estimate=estimate_fm_approach,
    plot_variables=("frequency_shift", "drive_amplitude", "lockin_amplitude", "lockin_phase"), plot_x="z"))
