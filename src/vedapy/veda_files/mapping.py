"""VEDA's inputs as a vedapy config, tool by tool.

Which VEDA tool wrote a file is read from the parameters it holds (a driver.xml does not
name its tool; the fingerprints below are the ids only that tool's tool.xml defines). Each
VEDA tool maps onto one vedapy tool (docs/veda-algorithms.md 6.4):

    dac -> am-approach-basic        adac -> am-approach-advanced
    scanbasic -> am-scan-basic      scanning -> am-scan-advanced
    scan_contact -> contact-scan    fzcurves_new -> force-distance
    forceViewer -> force-viewer     freqsweep -> frequency-sweep

    amp_red_avg -> am-approach-steady-state (steady_state_map.py)

and fmac (FM approach) and peakforcebasic (peak force), whose vedapy tools (fm-approach,
peak-force) have no import mapping yet. Every input the file's choices make active is mapped by
name and unit (bare numbers in VEDA's GUI units become quantity strings with that unit),
or listed with the reason it could not be; inputs its choices leave inactive (another
model's parameters, plot selections) are not.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from .inputs import RawInputs, VedaFileError, read_inputs
from .sample_map import map_sample
from .steady_state_map import map_steady_state
from .source import Source, fmt

__all__ = ["Imported", "import_inputs", "detect_tool", "VEDA_TOOLS", "UNSUPPORTED_TOOLS"]

VEDA_TOOLS = {
    "dac": "am-approach-basic", "adac": "am-approach-advanced", "scanbasic": "am-scan-basic",
    "scanning": "am-scan-advanced", "scan_contact": "contact-scan", "fzcurves_new": "force-distance",
    "forceViewer": "force-viewer", "freqsweep": "frequency-sweep",
    "amp_red_avg": "am-approach-steady-state",
}
UNSUPPORTED_TOOLS = {
    "fmac": "VEDA's FM approach tool (rappture/fmac): its files are not imported yet (write an "
            "fm-approach config; see vedapy examples)",
    "peakforcebasic": "VEDA's peak-force tapping tool (rappture/peakforcebasic): its files are not "
                      "imported yet (write a peak-force config; see vedapy examples)",
}
_LABELS = {**VEDA_TOOLS, **{k: None for k in UNSUPPORTED_TOOLS}}


@dataclass
class Imported:
    """What an import made of a VEDA file."""

    path: str
    veda_tool: str
    tool: str | None                      # vedapy's tool; None: VEDA's tool has none yet
    config: dict | None                   # the TOML structure; None when the tool has none
    unmapped: list = field(default_factory=list)     # (VEDA name, reason)
    mapped: dict = field(default_factory=dict)       # VEDA name -> vedapy key
    defaulted: list = field(default_factory=list)    # VEDA names the file is silent on
    notes: list = field(default_factory=list)
    ignored: list = field(default_factory=list)      # inputs inactive under the file's choices

    def toml(self) -> str:
        """The config as TOML text, with its provenance and what could not be mapped as
        comments."""
        from .toml_out import to_toml
        return to_toml(self)


def detect_tool(raw: RawInputs) -> str:
    """The VEDA tool (its rappture folder name) whose inputs the file holds."""
    has = raw.has
    if not has("op.operating_mode") and has("op.vel_model"):
        return "forceViewer"
    if any(n.startswith("fm.") for n in raw.order):
        return "fmac"
    if has("op.omega2_omega1_ratio") or has("op.Asp_n"):
        return "amp_red_avg"
    if has("op.PeakF_dim") or has("op.Zbase_amp"):
        return "peakforcebasic"
    if has("op.CurveRate") or has("op.jumpDeflLim") or has("op.fzshape"):
        return "fzcurves_new"
    if has("op.omegad_start") or has("op.sweep_time"):
        return "freqsweep"
    if "feature" in raw.phases() or has("op.LineSpeed"):
        if has("sim.plots.Want_Virial") or (has("op.Z_feedback_choice")
                                            and raw.values["op.Z_feedback_choice"][1].strip() == "4"):
            return "scan_contact"
        if has("op.output_type") or has("op.selfexc.selfexc_gain"):
            return "scanning"
        return "scanbasic"
    if has("op.operating_mode"):
        if has("op.selfexc.selfexc_gain") or has("op.LockInTC") or has("op.output_type"):
            return "adac"
        return "dac"
    raise VedaFileError(f"{raw.path}: not the inputs of a VEDA tool vedapy knows (no operating "
                        "mode, no force-viewer motion); give --veda-tool if it is one of: "
                        + ", ".join(sorted(_LABELS)))


def import_inputs(path, veda_tool: str | None = None) -> Imported:
    """A VEDA ``driver.xml`` or ``run.xml`` as a vedapy config.

    Parameters
    ----------
    path : str | Path
        The file.
    veda_tool : str, optional
        VEDA's tool (``dac``, ``adac``, ``scanbasic``, ``scanning``, ``scan_contact``,
        ``fzcurves_new``, ``forceViewer``, ``freqsweep``); default: recognised from the
        parameters the file holds.

    Returns
    -------
    Imported
        ``config`` None (and one entry in ``unmapped``) when VEDA's tool has no vedapy
        tool yet.
    """
    raw = read_inputs(path)
    tool = veda_tool or detect_tool(raw)
    if tool not in _LABELS:
        raise VedaFileError(f"--veda-tool {tool!r} is not a VEDA tool vedapy knows; known: "
                            + ", ".join(sorted(_LABELS)))
    src = Source(raw, tool)
    if tool in UNSUPPORTED_TOOLS:
        out = Imported(str(path), tool, None, None, [("tool", UNSUPPORTED_TOOLS[tool])])
        return out
    name = VEDA_TOOLS[tool]
    config = {"tool": name}
    _MAPPERS[tool](src, config)
    out = Imported(str(path), tool, name, config, list(src.unmapped), dict(src.mapped),
                   list(src.defaulted), list(dict.fromkeys(src.notes)))
    out.ignored = [n for n in raw.order if n not in src.used]
    return out


# ---- sections shared by the tools -------------------------------------------------------------

def _quantity(src: Source, name: str, unit: str, key: str, *, kind=None) -> str:
    src.maps(name, key)
    return f"{fmt(src.num(name, unit, kind))} {unit}"


def _per_mode(src: Source, name: str, unit: str, key: str, modes: int, auto: bool):
    """A per-mode list (VEDA: a comma-separated string): its first value when VEDA
    calculates the higher modes (`auto`), else one value per mode."""
    values = src.numlist(name, unit)
    src.maps(name, key)
    if auto or modes == 1:
        values = values[:1]
    elif len(values) < modes:
        raise VedaFileError(f"{src.raw.path}: VEDA's {name} = {src.text(name)!r} has "
                            f"{len(values)} values for {modes} eigenmodes; VEDA needs one per mode")
    else:
        values = values[:modes]
    shown = [f"{fmt(v)} {unit}".strip() if unit else v for v in values]
    return shown[0] if len(shown) == 1 else shown


def _cantilever(src: Source, config: dict, *, drive_tool: bool = True) -> int:
    """numModes, Keq1, Quality1, omega1 (with VEDA's auto-calculation switches), mtip,
    the photodiode calibration and the Z drag (docs/veda-algorithms.md 6.1)."""
    modes = src.integer("op.numModes") if src.present("op.numModes") or "op.numModes" in _defaults(src) else 1
    src.maps("op.numModes", "cantilever.modes")
    c = {"modes": modes}
    c["k"] = _per_mode(src, "op.Keq1", "N/m", "cantilever.k", modes, src.flag("op.CalcInputK"))
    src.maps("op.CalcInputK", "cantilever.k (one value: higher modes calculated)")
    c["Q"] = _per_mode(src, "op.Quality1", "", "cantilever.Q", modes, False)
    auto_f = src.flag("op.AutoCalcOmega") if (src.present("op.AutoCalcOmega")
                                             or "op.AutoCalcOmega" in _defaults(src)) else False
    c["f"] = _per_mode(src, "op.omega1", "kHz", "cantilever.f", modes, auto_f)
    src.maps("op.AutoCalcOmega", "cantilever.f (one value: higher modes calculated)")
    c["tip_mass_ratio"] = src.num("op.mtip")
    src.maps("op.mtip", "cantilever.tip_mass_ratio")
    _chi(src, c, modes)
    if src.present("op.gamma_drag") or "op.gamma_drag" in _defaults(src):
        drag = src.num("op.gamma_drag", "N*s/m")
        src.maps("op.gamma_drag", "cantilever.z_drag")
        if drag:
            c["z_drag"] = f"{fmt(drag)} N s/m"
    for flag, reason in (("op.want_Afluid", "fluid-borne loading (Afluid): vedapy's acoustic drive "
                          "moves the base only"),
                         ("op.WantSampleExc", "sample excitation: vedapy drives the cantilever, not the sample"),
                         ("op.want_Abase_direct", "a base amplitude or magnetic forces given directly: "
                          "vedapy calibrates the drive to the free amplitude (excitation.free_amplitude)"),
                         ("op.want_custom_B", "non-ideal magnetic force ratios (B): vedapy's magnetic "
                          "drive has the ideal modal forces"),
                         ("op.want_hydrodynamic_function", "the hydrodynamic function (added mass and "
                          "damping changing with frequency) is not in vedapy yet")):
        if src.present(flag) and src.flag(flag):
            src.cannot(flag, reason)
        else:
            src.inactive(flag)
    if src.present("op.AutoCalcAlpha") and not src.flag("op.AutoCalcAlpha"):
        src.cannot("op.alpha", "eigenvalues alpha_i entered by hand: vedapy computes them from the "
                   "tip mass ratio (cantilever.tip_mass_ratio)")
    config["cantilever"] = c
    return modes


def _defaults(src):
    from .defaults import DEFAULTS
    return DEFAULTS.get(src.veda_tool, {})


def _chi(src: Source, c: dict, modes: int) -> None:
    """VEDA's photodiode calibration: output_type 1 calculated chi (eq. 102), 2 the chi
    list Chi2_n (whose first value is chi_1, docs/veda-algorithms.md 4.6), 3 the true
    deflection (interferometer); the basic tools' AutoCalcChi."""
    if src.present("op.output_type") or "op.output_type" in _defaults(src):
        kind = src.choice("op.output_type")
        src.maps("op.output_type", "cantilever.observed / chi")
        if kind == "1":
            src.inactive("op.Chi2_n")
        elif kind == "2":
            chi = src.numlist("op.Chi2_n")[:modes]
            c["chi"] = chi
            src.maps("op.Chi2_n", "cantilever.chi")
        elif kind == "3":
            c["observed"] = "deflection"
        else:
            src.cannot("op.output_type", f"VEDA's output type {kind} is not one of 1-3")
        return
    auto = src.flag("op.AutoCalcChi") if (src.present("op.AutoCalcChi")
                                         or "op.AutoCalcChi" in _defaults(src)) else True
    src.inactive("op.InputChi")
    if auto:
        src.maps("op.AutoCalcChi", "cantilever.chi (calculated, eq. 102)")
        src.inactive("op.Chi2_n")
    else:
        c["chi"] = src.numlist("op.Chi2_n")[:modes]
        src.maps("op.Chi2_n", "cantilever.chi")


_SOURCES = {"1": "acoustic", "2": "magnetic-lorentz", "7": "magnetic-torque"}


def _excitation(src: Source, config: dict, *, bimodal_allowed: bool, sweep: bool = False) -> int:
    """fexcite, freqchoice, omegad_string, Ainitial(2) (6.1); returns the number of drives."""
    e = {}
    code = src.choice("op.fexcite")
    if code not in _SOURCES:
        src.cannot("op.fexcite", f"VEDA's excitation source {code} has no vedapy counterpart "
                   "(acoustic 1, magnetic 2 (Lorentz) and 7 (torque) do)")
    else:
        e["source"] = _SOURCES[code]
        src.maps("op.fexcite", "excitation.source")
    if src.present("op.modulation_type") or "op.modulation_type" in _defaults(src):
        if src.choice("op.modulation_type") != "1":
            src.cannot("op.modulation_type", "frequency modulation: this vedapy tool is amplitude "
                       "modulation (FM tools are not in vedapy yet)")
        else:
            src.maps("op.modulation_type", f"tool = '{config['tool']}' (amplitude modulation)")
    drives = 1
    if not sweep:
        scheme = src.choice("op.freqchoice")
        if scheme == "2" and bimodal_allowed:
            drives = 2
        elif scheme == "2":
            src.cannot("op.freqchoice", "bimodal drive in a VEDA basic tool: use the advanced tool")
        elif scheme == "3":
            src.cannot("op.freqchoice", "self-excitation: vedapy drives at fixed frequencies")
        elif scheme != "1":
            src.cannot("op.freqchoice", f"VEDA's frequency scheme {scheme} is not single (1) or bimodal (2)")
        src.maps("op.freqchoice", "excitation.frequency (one value, or two: bimodal)")
        freqs = src.numlist("op.omegad_string", "kHz")
        src.maps("op.omegad_string", "excitation.frequency")
        if len(freqs) < drives:
            raise VedaFileError(f"{src.raw.path}: VEDA's omegad_string = {src.text('op.omegad_string')!r}: "
                                "a bimodal drive needs two frequencies")
        shown = [f"{fmt(f)} kHz" for f in freqs[:drives]]
        e["frequency"] = shown[0] if drives == 1 else shown
    amps = [src.num("op.Ainitial", "nm")]
    src.maps("op.Ainitial", "excitation.free_amplitude")
    if drives == 2:
        amps.append(src.num("op.Ainitial2", "nm"))
        src.maps("op.Ainitial2", "excitation.free_amplitude[1]")
    shown = [f"{fmt(a)} nm" for a in amps]
    e["free_amplitude"] = shown[0] if drives == 1 else shown
    config["excitation"] = e
    return drives


def _numincycle(src: Source) -> int:
    """VEDA's integration steps per drive cycle: the speed/accuracy choice, or the
    expert integer when the choice is 0."""
    choice = src.choice("sim.numincycle", "choice") if (
        src.present("sim.numincycle:choice") or "sim.numincycle:choice" in _defaults(src)) else "0"
    if choice == "0":
        return src.integer("sim.numincycle", "integer")
    return int(choice)


def _approach(src: Source, config: dict) -> None:
    """Zrange, Z0, Zf, AprchS (2.7): auto is Z0 = A0 + 5 nm, Zf = 0."""
    mode = src.choice("op.operating_mode")
    if mode != "1":
        names = {"6": "approach and retract", "7": "discrete approach"}
        src.cannot("op.operating_mode", f"VEDA's operating mode {mode} ({names.get(mode, 'not approach')}): "
                   "vedapy's approach tools run one approach (or retract) from z_start to z_end")
    else:
        src.maps("op.operating_mode", "tool (approach)")
    rng = src.choice("op.Zrange")
    a = {}
    if rng == "1":
        a["z_start"] = "auto"
        a["z_end"] = "0 nm"
        src.maps("op.Zrange", "approach.z_start = 'auto' (A0 + 5 nm), z_end = 0")
        src.inactive("op.Z0", "op.Zf")
    elif rng == "2":
        a["z_start"] = _quantity(src, "op.Z0", "nm", "approach.z_start")
        a["z_end"] = _quantity(src, "op.Zf", "nm", "approach.z_end")
        src.maps("op.Zrange", "approach.z_start, z_end")
    else:
        src.cannot("op.Zrange", f"VEDA's Z range option {rng} (approach to a setpoint, Asp_f): "
                   "vedapy's approach ends at approach.z_end")
        a["z_start"] = "auto"
    a["velocity"] = _quantity(src, "op.AprchS", "nm/s", "approach.velocity")
    config["approach"] = a


def _lockin(src: Source, drive_khz: float):
    """(order, time constant [us] or 'auto') of VEDA's lock-in, None when it is off."""
    order = src.integer("op.LockInOrder")
    if order == 0:
        src.maps("op.LockInOrder", "(no lock-in)")
        src.inactive("op.Want_AutoCalcTC", "op.LockInTC")
        return None
    src.maps("op.LockInOrder", "lock-in order")
    if src.flag("op.Want_AutoCalcTC"):
        src.maps("op.Want_AutoCalcTC", "lock-in time constant 'auto'")
        src.inactive("op.LockInTC")
        return order, "auto"
    src.maps("op.Want_AutoCalcTC", "lock-in time constant")
    return order, src.num("op.LockInTC", "us")


def _time_histories(src: Source, by: str):
    """Wanthist, Ahist1 (A/A0 values or X positions), numHist, Nhist (6.3)."""
    if not src.flag("sim.timehist.Wanthist"):
        src.maps("sim.timehist.Wanthist", "(no time histories)")
        src.inactive("sim.timehist.Ahist1", "sim.timehist.numHist", "sim.timehist.Nhist",
                     "sim.timehist.Wanthist_byA")
        return None
    src.maps("sim.timehist.Wanthist", "output.time_histories")
    if by == "ratio" and src.present("sim.timehist.Wanthist_byA") and not src.flag("sim.timehist.Wanthist_byA"):
        src.cannot("sim.timehist.Wanthist_byA", "time histories at Z distances: vedapy records "
                   "them at amplitude ratios (output.time_histories.amplitude_ratios)")
        return None
    values = src.numlist("sim.timehist.Ahist1", "" if by == "ratio" else "nm")
    n = src.integer("sim.timehist.numHist")
    src.maps("sim.timehist.numHist", "output.time_histories")
    values = values[:n]
    cycles = src.integer("sim.timehist.Nhist")
    src.maps("sim.timehist.Nhist", "output.time_histories.cycles")
    if by == "ratio":
        src.maps("sim.timehist.Ahist1", "output.time_histories.amplitude_ratios")
        return {"amplitude_ratios": values, "cycles": cycles}
    src.maps("sim.timehist.Ahist1", "output.time_histories.x")
    return {"x": [f"{fmt(v)} nm" for v in values], "cycles": cycles}


def _tip_sample(src: Source, config: dict) -> None:
    """The [sample] table from VEDA's tip-sample tab (ts.), where it maps to one."""
    sample = map_sample(src, "ts.", "sample")
    if sample is not None:
        config["sample"] = sample


def _points(src: Source, s: dict) -> None:
    s["points"] = src.integer("sim.plotpnts")
    src.maps("sim.plotpnts", "simulation.points")


def _display_only(src: Source) -> None:
    """VEDA's plot selections choose which of its curves it draws; vedapy records them all."""
    for n in src.raw.order:
        if n.startswith(("sim.plots.", "sim.timehist.Want_TH", "sim.timehist.do_fft")) or n in (
                "sim.openmp_num_threads", "sim.Want_ContTrans"):
            src.inactive(n)


# ---- the tools ----------------------------------------------------------------------------

def _map_approach(src: Source, config: dict, advanced: bool) -> None:
    modes = _cantilever(src, config)
    drives = _excitation(src, config, bimodal_allowed=advanced)
    _approach(src, config)
    _tip_sample(src, config)
    sim = {}
    _points(src, sim)
    out = {}
    x = src.choice("sim.xchoice")
    axes = {"1": "amplitude_ratio", "2": "z", "3": "min_gap", "4": "amplitude_ratio_2"}
    if x in axes:
        out["x_axis"] = axes[x]
        src.maps("sim.xchoice", "output.x_axis")
    else:
        src.cannot("sim.xchoice", f"VEDA's x-axis choice {x} is not one of 1-4 (A/A0, Z, minimum gap, "
                   "A_2/A_0,2)")
    th = _time_histories(src, "ratio")
    if th is not None:
        out["time_histories"] = th
        sim["points_per_cycle"] = _numincycle(src)
        src.maps("sim.numincycle", "simulation.points_per_cycle (time-history samples)")
    else:
        src.inactive("sim.numincycle")     # vedapy's integrator is adaptive: no fixed step
    if src.flag("sim.WantHH"):
        n = src.integer("sim.numHH")
        harmonics = [int(h) for h in src.numlist("sim.NHH1")[:n]]
        out["harmonics"] = harmonics
        src.maps("sim.NHH1", "output.harmonics")
        src.maps("sim.WantHH", "output.harmonics")
    else:
        src.inactive("sim.WantHH", "sim.numHH", "sim.NHH1")
    lock = _lockin(src, 0.0)
    if lock is not None:
        order, tc = lock
        out["lockin_order"] = order
        if tc == "auto":     # VEDA's automatic time constant: 10 drive periods
            f = src.numlist("op.omegad_string", "kHz")[0] * 1e3
            out["lockin_time_constant"] = f"{fmt(10 / f * 1e6)} us"
        else:
            out["lockin_time_constant"] = f"{fmt(tc)} us"
    if (src.present("sim.poinc.Want_Strob") and src.flag("sim.poinc.Want_Strob")) or (
            src.present("sim.poinc.Want_Impact") and src.flag("sim.poinc.Want_Impact")):
        out["poincare"] = True
        src.maps("sim.poinc.Want_Strob", "output.poincare")
    _display_only(src)
    src.inactive("op.Asp_f", "op.AutoCalcAlpha", "op.alpha", "op.Abase_direct", "op.Afluid_real",
                 "op.Afluid_imag", "op.mstar_div_m", "op.B_input", "op.selfexc.selfexc_gain",
                 "op.selfexc.selfexc_sat", "op.selfexc.selfexc_phase", "sim.poinc.numpoinc",
                 "sim.poinc.Npoinc_X1", "sim.poinc.Npoinc_Y1", "sim.poinc.Want_Impact")
    config["simulation"] = sim
    config["output"] = out


def _feature(src: Source, config: dict) -> None:
    shapes = {"1": "step", "2": "trapezoid", "3": "sinusoid", "4": "cylinder"}
    code = src.choice("feature.FeatureType")
    f = {}
    if code not in shapes:
        src.cannot("feature.FeatureType", f"VEDA's feature type {code} is not one vedapy knows "
                   "(step 1, trapezoid 2, sinusoid 3, cylinder 4)")
        return
    f["shape"] = shapes[code]
    src.maps("feature.FeatureType", "feature.shape")
    if code != "4":
        f["height"] = _quantity(src, "feature.HF", "nm", "feature.height")
    else:
        src.inactive("feature.HF")      # a cylinder's height is its radius, width / 2
    f["width"] = _quantity(src, "feature.LF", "nm", "feature.width")
    if code == "2":
        f["top_width"] = _quantity(src, "feature.LF2", "nm", "feature.top_width")
    else:
        src.inactive("feature.LF2")
    f["convolution"] = src.flag("feature.WantTSCON")
    src.maps("feature.WantTSCON", "feature.convolution")
    if src.flag("feature.WantFprop"):
        src.maps("feature.WantFprop", "feature.sample")
        material = map_sample(src, "feature.fp.", "feature.sample")
        if material is not None:
            f["sample"] = material
    else:
        src.maps("feature.WantFprop", "(the feature is of the sample's material)")
    config["feature"] = f


def _scan_common(src: Source, config: dict, *, contact: bool) -> None:
    config["scan"] = {"size": _quantity(src, "sim.LS", "nm", "scan.size"),
                      "lines_per_second": src.num("op.LineSpeed")}
    src.maps("op.LineSpeed", "scan.lines_per_second")
    fb = src.choice("op.Z_feedback_choice")
    want = "4" if contact else "1"
    if fb != want:
        src.cannot("op.Z_feedback_choice", f"VEDA's Z feedback on signal {fb}: vedapy's "
                   f"{config['tool']} feeds back on the {'deflection (4)' if contact else 'amplitude (1)'}")
    else:
        src.maps("op.Z_feedback_choice", "controller (the tool's feedback signal)")
    ctl = {"setpoint": (_quantity(src, "op.Asp", "nm", "controller.setpoint") if contact
                        else src.num("op.Asp"))}
    if not contact:
        src.maps("op.Asp", "controller.setpoint")
    ctl["proportional_gain"] = src.num("op.KP")
    src.maps("op.KP", "controller.proportional_gain")
    ctl["integral_gain"] = src.num("op.KI")
    src.maps("op.KI", "controller.integral_gain")
    ctl["sampling_frequency"] = _quantity(src, "op.sample_freq", "MHz", "controller.sampling_frequency")
    if src.flag("op.ConstZ"):
        src.cannot("op.ConstZ", "constant-Z mode (the controller off): vedapy's scans are closed-loop")
    config["controller"] = ctl
    _feature(src, config)
    _tip_sample(src, config)
    sim = {}
    _points(src, sim)
    th = _time_histories(src, "x")
    config["simulation"] = sim
    if th is not None:
        config["output"] = {"time_histories": th}


def _steps_per_cycle(src: Source, drive_khz: float) -> int:
    """VEDA's integration steps per drive cycle in a scan, rounded so a controller sample
    is a whole number of steps (docs/veda-algorithms.md 3.12: pad = ceil(numincycle f_d /
    f_s), numincycle = nint(pad f_s / f_d)); VEDA draws one noise value per step."""
    n = _numincycle(src)
    fs = src.num("op.sample_freq", "MHz") * 1e6
    fd = drive_khz * 1e3
    pad = math.ceil(n * fd / fs - 1e-9)
    return int(round(pad * fs / fd))


def _map_am_scan(src: Source, config: dict, advanced: bool) -> None:
    _cantilever(src, config)
    _excitation(src, config, bimodal_allowed=advanced)
    _scan_common(src, config, contact=False)
    f1 = src.numlist("op.omegad_string", "kHz")[0]
    lock = _lockin(src, f1)
    if lock is None:
        src.cannot("op.LockInOrder", "an AM scan without a lock-in: vedapy's controller reads the "
                   "lock-in amplitude (lockin.order 1, 2 or 4)")
    else:
        order, tc = lock
        config["lockin"] = {"order": order, "time_constant": tc if tc == "auto" else f"{fmt(tc)} us"}
    steps = _steps_per_cycle(src, f1)
    src.maps("sim.numincycle", "noise.samples_per_cycle (VEDA draws one noise value per step)")
    snr = src.num("op.SNratio")
    src.maps("op.SNratio", "noise.signal_to_noise")
    config["noise"] = {"signal_to_noise": snr, "seed": 0, "samples_per_cycle": steps}
    src.notes.append("noise: VEDA's gfortran RAND is never seeded; vedapy's noise has its own "
                     "generator (noise.seed), so a scan's noise differs from VEDA's realisation")
    if "output" in config:
        config["simulation"]["points_per_cycle"] = steps
    _display_only(src)
    _scan_inactive(src)


def _scan_inactive(src):
    src.inactive("op.operating_mode", "op.AprchS", "op.Zrange", "op.Z0", "op.Zf", "op.Asp_f",
                 "op.AutoCalcAlpha", "op.alpha", "op.Abase_direct", "op.Afluid_real", "op.Afluid_imag",
                 "op.mstar_div_m", "op.selfexc.selfexc_gain", "op.selfexc.selfexc_sat",
                 "op.selfexc.selfexc_phase", "sim.xchoice", "sim.WantHH", "sim.numHH", "sim.NHH1",
                 "sim.poinc.Want_Strob", "sim.poinc.Want_Impact", "sim.timehist.Wanthist_byA")


def _map_contact_scan(src: Source, config: dict) -> None:
    _cantilever(src, config)
    _scan_common(src, config, contact=True)
    # VEDA's contact mode has no drive (fexcite 3) and its controller reads the noise-free
    # deflection, so neither the drive nor the signal-to-noise reaches its outputs
    src.inactive("op.fexcite", "op.freqchoice", "op.omegad_string", "op.Ainitial", "op.Ainitial2",
                 "op.modulation_type", "op.SNratio", "op.LockInOrder", "op.LockInTC", "op.Want_AutoCalcTC",
                 "sim.numincycle")
    if "output" in config:
        config["simulation"]["points_per_cycle"] = _numincycle(src)
    _display_only(src)
    _scan_inactive(src)


def _map_force_distance(src: Source, config: dict) -> None:
    _cantilever(src, config)
    c = config["cantilever"]
    c.setdefault("observed", "photodiode")
    mode = src.choice("op.operating_mode")
    programs = {"1": ("approach", False), "6": ("triangle", False), "8": ("sine", False),
                "4": ("triangle", True)}
    curve = {}
    if mode not in programs:
        src.cannot("op.operating_mode", f"VEDA's FZ operating mode {mode} is not one of 1, 4, 6, 8")
        program, triggered = "triangle", False
    else:
        program, triggered = programs[mode]
        src.maps("op.operating_mode", "curve.program, curve.triggered")
    curve["program"] = program
    curve["triggered"] = triggered
    curve["z_start"] = _quantity(src, "op.Z0", "nm", "curve.z_start")
    zf = src.num("op.Zf", "nm")
    if triggered:
        trigger = src.num("op.jumpDeflLim", "nm")
        src.maps("op.jumpDeflLim", "curve.trigger_deflection")
        curve["trigger_deflection"] = f"{fmt(trigger)} nm"
        curve["velocity"] = _quantity(src, "op.AprchS", "nm/s", "curve.velocity")
        # VEDA's triggered curve runs until the trigger fires, past Zf if it must; vedapy's
        # z_end is a limit of the approach: beyond Zf and beyond the trigger deflection (on a
        # rigid sample the trigger fires at Z = -trigger) by twice the trigger deflection
        limit = min(zf, -trigger) - 2 * trigger
        curve["z_end"] = f"{fmt(limit)} nm"
        src.maps("op.Zf", "curve.z_end (a limit: min(Zf, -trigger) - 2 trigger)")
        src.notes.append(f"curve.z_end = {fmt(limit)} nm: VEDA's triggered curve has no lower limit "
                         f"(Zf = {fmt(zf)} nm is passed until the trigger fires); vedapy's is a limit, "
                         "set a trigger deflection below Zf")
        src.inactive("op.CurveRate")
    else:
        curve["z_end"] = f"{fmt(zf)} nm"
        src.maps("op.Zf", "curve.z_end")
        curve["curve_rate"] = src.num("op.CurveRate", "Hz")
        src.maps("op.CurveRate", "curve.curve_rate")
        src.inactive("op.AprchS", "op.jumpDeflLim")
    if program == "triangle":
        rounded = src.choice("op.fzshape") == "2"
        src.maps("op.fzshape", "curve.rounding")
        curve["rounding"] = src.num("op.PiezoReverseTime_pct") if rounded else 0
        if rounded:
            src.maps("op.PiezoReverseTime_pct", "curve.rounding")
        else:
            src.inactive("op.PiezoReverseTime_pct")
    else:
        src.inactive("op.fzshape", "op.PiezoReverseTime_pct")
    config["curve"] = curve
    _tip_sample(src, config)
    sim = {}
    _points(src, sim)
    config["simulation"] = sim
    # no drive (fexcite 3: VEDA overwrites the drive frequency with f_1; Ainitial is disabled)
    src.inactive("op.fexcite", "op.freqchoice", "op.omegad_string", "op.Ainitial", "op.Ainitial2",
                 "op.modulation_type", "op.Zrange", "op.LockInOrder", "op.Want_AutoCalcTC",
                 "sim.numincycle", "sim.xchoice", "sim.WantHH", "sim.numHH", "sim.NHH1",
                 "sim.timehist.Wanthist", "sim.poinc.Want_Strob", "sim.poinc.Want_Impact",
                 "sim.poinc.numpoinc", "sim.poinc.Npoinc_X1", "sim.poinc.Npoinc_Y1", "op.AutoCalcAlpha",
                 "op.alpha", "op.Abase_direct", "op.Afluid_real", "op.Afluid_imag", "op.mstar_div_m",
                 "op.Asp_f")
    _display_only(src)


def _map_force_viewer(src: Source, config: dict) -> None:
    programs = {"1": "quasi-static", "2": "triangle", "3": "sine", "4": "rounded-triangle"}
    code = src.choice("op.vel_model")
    m = {}
    if code not in programs:
        src.cannot("op.vel_model", f"VEDA's velocity option {code} is not one of 1-4")
        code = "1"
    m["program"] = programs[code]
    src.maps("op.vel_model", "motion.program")
    m["gap_start"] = _quantity(src, "op.Z0", "nm", "motion.gap_start")
    m["gap_end"] = _quantity(src, "op.Zf", "nm", "motion.gap_end")
    if code != "1":
        t = src.num("op.t", "s")
        m["duration"] = f"{fmt(t)} s"
        src.maps("op.t", "motion.duration")
    else:
        src.inactive("op.t")
    if code == "4":
        m["rounding"] = src.num("op.moving_avg_len")
        src.maps("op.moving_avg_len", "motion.rounding")
    else:
        src.inactive("op.moving_avg_len")
    m["points"] = src.integer("op.plotpnts")
    src.maps("op.plotpnts", "motion.points")
    config["motion"] = m
    _tip_sample(src, config)


def _map_frequency_sweep(src: Source, config: dict) -> None:
    _cantilever(src, config)
    _excitation(src, config, bimodal_allowed=False, sweep=True)
    sweep = {"start": _quantity(src, "op.omegad_start", "kHz", "frequency_sweep.start"),
             "stop": _quantity(src, "op.omegad_stop", "kHz", "frequency_sweep.stop"),
             "duration": _quantity(src, "op.sweep_time", "s", "frequency_sweep.duration")}
    scheme = src.choice("op.freqchoice")
    if scheme in ("3", "4"):
        sweep["program"] = "ramp" if scheme == "3" else "stair"
        src.maps("op.freqchoice", "frequency_sweep.program")
    else:
        src.cannot("op.freqchoice", f"VEDA's sweep scheme {scheme} is not a linear ramp (3) or stair (4)")
    if src.flag("op.WantSetPt"):
        src.cannot("op.WantSetPt", "a sweep started at a setpoint (VEDA's 'Use setpoint'): vedapy's "
                   "sweep holds frequency_sweep.z; set it to the Z of that setpoint")
        src.inactive("op.Asp", "op.Z0")
    else:
        sweep["z"] = _quantity(src, "op.Z0", "nm", "frequency_sweep.z")
        src.maps("op.WantSetPt", "frequency_sweep.z")
        src.inactive("op.Asp")
    config["frequency_sweep"] = sweep
    if src.flag("sim.timehist.Wanthist"):
        src.cannot("sim.timehist.Wanthist", "time histories at chosen drive frequencies: vedapy's "
                   "frequency sweep records none yet")
    lock = _lockin(src, 0.0)
    if lock is not None:
        order, tc = lock
        config["lockin"] = {"order": order, "time_constant": tc if tc == "auto" else f"{fmt(tc)} us"}
    _tip_sample(src, config)
    sim = {}
    _points(src, sim)
    config["simulation"] = sim
    src.inactive("op.operating_mode", "op.omegad_string", "op.Ainitial2", "op.fluid_rho", "op.fluid_eta",
                 "op.cant_width", "op.cant_len", "sim.numincycle", "sim.xchoice", "sim.WantHH",
                 "sim.numHH", "sim.NHH1", "sim.timehist.Wanthist_byA",
                 "sim.timehist.numHist", "sim.timehist.Ahist1", "sim.timehist.Nhist",
                 "sim.poinc.Want_Strob", "sim.poinc.Want_Impact", "op.AutoCalcAlpha", "op.Abase_direct")
    _display_only(src)


_MAPPERS = {
    "dac": lambda s, c: _map_approach(s, c, advanced=False),
    "adac": lambda s, c: _map_approach(s, c, advanced=True),
    "scanbasic": lambda s, c: _map_am_scan(s, c, advanced=False),
    "scanning": lambda s, c: _map_am_scan(s, c, advanced=True),
    "scan_contact": _map_contact_scan,
    "fzcurves_new": _map_force_distance,
    "forceViewer": _map_force_viewer,
    "freqsweep": _map_frequency_sweep,
    "amp_red_avg": map_steady_state,
}
