"""VEDA's amplitude-reduction steady-state tool (rappture/amp_red_avg) as an
am-approach-steady-state config (manual III E).

VEDA drives one mode (single frequency) or two (bimodal) at their natural frequencies:
omega1 is f_1 (only its first value is read), omega2_omega1_ratio the ratio before
rounding, omega1_omega2_rounding the rounding (10, 100, 1000: to 1, 2, 3 decimals; -q: the
best p/q with a denominator at most q). Its setpoints are Asp_i down to Asp_f in Asp_n
steps, solved to AmpRedIterTol with numincycle samples per cycle. Its Z range, approach
speed, drive source and lock-in are inactive in this tool.
"""
from __future__ import annotations

import math

from .source import Source, fmt

__all__ = ["map_steady_state"]

_DECIMALS = {10: 1, 100: 2, 1000: 3}


def map_steady_state(src: Source, config: dict) -> None:
    from .mapping import _cantilever, _display_only, _numincycle, _time_histories, _tip_sample
    bimodal = src.choice("op.freqchoice") == "2"
    src.maps("op.freqchoice", "excitation.free_amplitude (two values: bimodal)")
    drives = 2 if bimodal else 1
    _cantilever(src, config)
    c = config["cantilever"]
    c["modes"] = drives
    if drives == 2:
        if not src.flag("op.CalcInputK"):
            c["k"] = [f"{fmt(k)} N/m" for k in src.numlist("op.Keq1", "N/m")[:2]]
        q = src.numlist("op.Quality1")
        c["Q"] = q[:2] if len(q) > 1 else q[0]
    c["f"] = f"{fmt(src.numlist('op.omega1', 'kHz')[0])} kHz"
    src.maps("op.omega1", "cantilever.f (= the drive frequency: VEDA reads its first value)")
    e = {"free_amplitude": f"{fmt(src.num('op.Ainitial', 'nm'))} nm"}
    src.maps("op.Ainitial", "excitation.free_amplitude")
    if bimodal:
        e["free_amplitude"] = [e["free_amplitude"], f"{fmt(src.num('op.Ainitial2', 'nm'))} nm"]
        src.maps("op.Ainitial2", "excitation.free_amplitude[1]")
        e["frequency_ratio"] = src.num("op.omega2_omega1_ratio")
        src.maps("op.omega2_omega1_ratio", "excitation.frequency_ratio")
        r = int(round(src.num("op.omega1_omega2_rounding")))
        src.maps("op.omega1_omega2_rounding", "excitation.ratio_decimals / ratio_max_denominator")
        if r < 0:
            e["ratio_max_denominator"] = -r
        elif r in _DECIMALS:
            e["ratio_decimals"] = _DECIMALS[r]
        else:
            e["ratio_max_denominator"] = r
            src.notes.append(f"omega1_omega2_rounding = {r} (VEDA rounds the ratio to the nearest "
                             f"multiple of 1/{r}) is read as excitation.ratio_max_denominator = {r}: "
                             "the same ratio when the rounded value's denominator divides it")
    else:
        src.inactive("op.Ainitial2", "op.omega2_omega1_ratio", "op.omega1_omega2_rounding")
    config["excitation"] = e
    n = src.integer("op.Asp_n")
    start, end = src.num("op.Asp_i"), src.num("op.Asp_f")
    config["approach"] = {"setpoints": {"start": start, "end": end if n > 1 else start, "points": n}}
    for name in ("op.Asp_i", "op.Asp_f", "op.Asp_n"):
        src.maps(name, "approach.setpoints")
    _tip_sample(src, config)
    sim = {"points_per_cycle": _numincycle(src), "setpoint_tolerance": src.num("sim.AmpRedIterTol")}
    src.maps("sim.numincycle", "simulation.points_per_cycle")
    src.maps("sim.AmpRedIterTol", "simulation.setpoint_tolerance")
    config["simulation"] = sim
    method = src.choice("sim.backwards_compat.iteration_method")
    src.maps("sim.backwards_compat.iteration_method", "(vedapy: bracket search and Brent's method)")
    if method != "2":
        src.notes.append(f"VEDA's iteration_method {method} (hard-coded Z or Bahram's iteration) is "
                         "not reproduced: vedapy solves every setpoint for Z to "
                         "simulation.setpoint_tolerance with Brent's method (VEDA's method 2)")
    solver = src.choice("sim.backwards_compat.ode_solver")
    src.maps("sim.backwards_compat.ode_solver", "(vedapy: RK4 for internal states)")
    if solver != "2":
        src.notes.append(f"VEDA's ode_solver {solver} (forward Euler) is not reproduced: vedapy "
                         "advances internal states (Attard's surface) by RK4 (VEDA's solver 2)")
    src.inactive("sim.backwards_compat.debug_z_nm", "sim.backwards_compat.debug_A2_nm")
    out = {}
    x = src.choice("sim.xchoice")
    out["x_axis"] = "amplitude_ratio" if x == "1" else "z"
    src.maps("sim.xchoice", "output.x_axis")
    th = _time_histories(src, "ratio")
    if th is not None:
        out["time_histories"] = {"amplitude_ratios": th["amplitude_ratios"]}
    config["output"] = out
    _display_only(src)
    src.inactive("op.operating_mode", "op.modulation_type", "op.fexcite", "op.omegad_string",
                 "op.AprchS", "op.Z0", "op.Zf", "op.LockInOrder", "op.Want_AutoCalcTC",
                 "op.Abase_direct", "sim.WantHH", "sim.Want_ContTrans", "sim.timehist.Nhist")
    if math.isclose(start, end) and n > 1:
        src.notes.append("Asp_i = Asp_f with several points: VEDA refuses this")
