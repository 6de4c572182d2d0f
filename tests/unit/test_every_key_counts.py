"""Every key a tool's schema accepts is used: for each tool and each key of its sections
(nested tables flattened), a non-default value either changes the result, or is rejected
at parsing (a key the tool never uses: ConfigError naming it), or, where it has no
effect with the other settings, draws an UnusedSettingWarning naming it and changes the
result in a setting where it applies. The table below must list every key of every
tool, so a new key cannot be added without saying what it does."""
import atexit
import copy
import shutil
import tempfile
import warnings
from pathlib import Path

import numpy as np

import pytest

import vedapy
from vedapy.config.errors import ConfigError
from vedapy.docs_gen import field_rows
from vedapy.notices import UnusedSettingWarning
from vedapy.numerics.status import SimulationError
from vedapy.tools import TOOLS

CANTILEVER = {"k": "40 N/m", "Q": 400, "f": "350 kHz"}
EXCITATION = {"source": "acoustic", "frequency": "350 kHz", "free_amplitude": "30 nm"}
DMT = {"model": "dmt"}
UNSET = object()        # in a context: remove the key from the base
BASES = {
    # 175 drive cycles in 10 windows, through the attractive regime into light tapping
    "am-approach-basic": {"cantilever": CANTILEVER, "excitation": EXCITATION, "sample": DMT,
                          "approach": {"z_start": "30 nm", "z_end": "20 nm", "velocity": "20000 nm/s"},
                          "simulation": {"points": 10, "transient_cycles": 50}},
    "single-point": {"cantilever": CANTILEVER, "excitation": EXCITATION, "sample": DMT,
                     "point": {"z": "22 nm", "cycles": 5, "history_cycles": 2},
                     "simulation": {"transient_cycles": 50}},
    # a 44-kHz cantilever on a 10 to -5 nm triangle in 1/200 s: 220 cycles, 50 samples
    "force-distance": {"cantilever": {"k": "0.87 N/m", "Q": 33, "f": "44 kHz"}, "sample": DMT,
                       "curve": {"z_start": "10 nm", "z_end": "-5 nm", "curve_rate": 200},
                       "simulation": {"points": 50, "transient_cycles": 20}},
    "force-viewer": {"sample": DMT, "motion": {"gap_start": "3 nm", "gap_end": "-1 nm", "points": 100}},
}
BASES["am-approach-advanced"] = BASES["am-approach-basic"]
# a 3 nm scan line of 450 drive cycles after the engage, over a 1 nm step, 20 points
BASES["am-scan-basic"] = {
    "cantilever": {"k": "0.3 N/m", "Q": 100, "f": "150 kHz"},
    "excitation": {"frequency": "150 kHz", "free_amplitude": "10 nm"},
    "scan": {"size": "3 nm", "lines_per_second": 333}, "controller": {"setpoint": 0.85},
    "lockin": {"time_constant": "50 us"}, "feature": {"height": "1 nm", "width": "1 nm"},
    "sample": {"model": "dmt", "youngs_modulus": "60 GPa"}, "simulation": {"points": 20}}
NOISY = {"noise": {"signal_to_noise": 30}}
LOOSE = {"simulation": {"rtol": 1e-3}}
# a 3 nm contact-mode line in 10 ms (1e4 controller samples) over a 1 nm step, 20 points
BASES["contact-scan"] = {
    "cantilever": {"k": "0.6 N/m", "Q": 5, "f": "10 kHz"},
    "scan": {"size": "3 nm", "lines_per_second": 100}, "feature": {"height": "1 nm", "width": "1 nm"},
    "sample": {"model": "hertz"}, "simulation": {"points": 20}}
# an image of a 3 nm x 0.4 nm map (30 x 4 pixels, a 1 nm ridge across x = 1-2 nm) in 2 lines
_RIDGE = np.tile(np.where(np.abs(np.arange(30) - 14.5) < 5, 1.0, 0.0), (4, 1))
_MAPS = Path(tempfile.mkdtemp(prefix="vedapy-every-key-"))
atexit.register(shutil.rmtree, _MAPS, ignore_errors=True)
np.save(_MAPS / "ridge.npy", _RIDGE)
np.save(_MAPS / "half.npy", 0.5 * _RIDGE)
np.save(_MAPS / "right.npy", _RIDGE * (np.arange(30) >= 12))
np.save(_MAPS / "rolled.npy", np.roll(_RIDGE, 3, axis=1))
IMAGE = {"scan": {"lines": 2}}
NO_FEATURE = {"feature": {"height": UNSET, "width": UNSET}}
MAP = {**IMAGE, **NO_FEATURE, "height_map": {"heights": _RIDGE, "pixel_size": "0.1 nm"}}
MAP_FILE = {**IMAGE, **NO_FEATURE, "height_map": {"file": str(_MAPS / "ridge.npy"), "pixel_size": "0.1 nm"}}
MAP_SIZE = {**IMAGE, **NO_FEATURE, "height_map": {"heights": _RIDGE, "size": "3 nm"}}
SOFT = {"model": "dmt", "youngs_modulus": "1 GPa"}
MAP_MATERIAL = {**IMAGE, **NO_FEATURE, "height_map": {"heights": _RIDGE, "pixel_size": "0.1 nm",
                                                      "material": _RIDGE > 0, "sample": SOFT}}
MAP_MATERIAL_FILE = {**IMAGE, **NO_FEATURE, "height_map": {
    "heights": _RIDGE, "pixel_size": "0.1 nm", "material_file": str(_MAPS / "ridge.npy"), "sample": SOFT}}

# the image keys of the scanning tools (tools.raster): a 2-line image, a height map
IMAGE_CASES = {
    "scan.lines": [(2, {}, "changes")],
    "scan.size_y": [("2 nm", IMAGE, "changes"), ("2 nm", {}, "rejected")],
    "scan.retrace": [(True, {}, "changes"), (True, IMAGE, "changes")],
    "height_map.file": [(str(_MAPS / "half.npy"), MAP_FILE, "changes")],
    "height_map.heights": [(0.5 * _RIDGE, MAP, "changes")],
    "height_map.pixel_size": [("0.09 nm", MAP, "changes")],
    "height_map.size": [("2.8 nm", MAP_SIZE, "changes")],
    "height_map.height_scale": [("0.5 nm", MAP, "changes")],
    "height_map.material_file": [(str(_MAPS / "right.npy"), MAP_MATERIAL_FILE, "changes")],
    "height_map.material": [(_RIDGE.T[:4].T > 0, MAP_MATERIAL, "rejected"),
                            (np.roll(_RIDGE > 0, 3, axis=1), MAP_MATERIAL, "changes")],
    "height_map.sample": [({"model": "dmt", "youngs_modulus": "5 GPa"}, MAP_MATERIAL, "changes")],
    "height_map.convolution": [(True, MAP, "changes")],
}

TRIGGERED = {"curve": {"triggered": True, "trigger_deflection": "2 nm", "velocity": "3000 nm/s",
                       "curve_rate": UNSET}}
HISTORY = {"output": {"time_histories": {"amplitude_ratios": [0.9]}}}
SCAN_HISTORY = {"output": {"time_histories": {"x": ["1.5 nm"]}}}
SCAN_HISTORY_IMAGE = {**SCAN_HISTORY, **IMAGE}
LOCKIN = {"output": {"lockin_time_constant": "50 us"}}
CHI = {"cantilever": {"chi": [2.0]}}

# key -> [(value, context, expected)]: expected "changes" (the result, or the run fails
# where the value cannot work), "rejected" (ConfigError naming the key), "warned", or
# "unblocks" (the context is a run the size guard refuses, naming the key; with the key
# the run starts: here it stops at once on its step budget)
CANTILEVER_CASES = {
    "cantilever.modes": [(2, {}, "changes")],
    "cantilever.k": [("20 N/m", {}, "changes")],
    "cantilever.Q": [(200, {}, "changes")],
    "cantilever.f": [("300 kHz", {}, "changes")],
    "cantilever.tip_mass_ratio": [(0.5, {}, "changes")],
    "cantilever.chi": [([2.0], {}, "changes")],
    "cantilever.observed": [("deflection", CHI, "changes")],
    "cantilever.z_drag": [(1e-6, {}, "changes")],
}
DYNAMIC_CASES = {
    **CANTILEVER_CASES,
    "excitation.source": [("magnetic-lorentz", {}, "changes")],
    "excitation.frequency": [("340 kHz", {}, "changes")],
    "excitation.free_amplitude": [("25 nm", {}, "changes")],
    "simulation.rtol": [(1e-9, {}, "changes")],
    "simulation.atol": [(1e-13, {}, "changes")],
    "simulation.method": [("radau", {}, "changes")],
    "simulation.transient_cycles": [(10, {}, "changes")],
    "simulation.max_steps": [(100, {}, "changes")],
    "simulation.allow_long_run": [(True, {"simulation": {"max_steps": 100}}, "unblocks")],
    "output.harmonics": [([2], {}, "changes")],
    "output.lockin_time_constant": [("50 us", {}, "changes")],
    "output.lockin_order": [(4, LOCKIN, "changes"), (4, {}, "warned")],
    "output.poincare": [(True, {}, "changes")],
}
APPROACH_CASES = {
    **DYNAMIC_CASES,
    "approach.z_start": [("29 nm", {}, "changes")],
    "approach.z_end": [("21 nm", {}, "changes")],
    "approach.velocity": [("10000 nm/s", {}, "changes")],
    "simulation.points": [(5, {}, "changes")],
    "simulation.points_per_cycle": [(200, HISTORY, "changes"), (200, {}, "warned")],
    "output.x_axis": [("amplitude_ratio", {}, "changes")],       # the figure's x axis (attribute)
    "output.time_histories.amplitude_ratios": [([0.9], {}, "changes")],
    "output.time_histories.cycles": [(2, HISTORY, "changes"), (2, {}, "warned")],
}
LONG_APPROACH = {"approach": {"z_start": "3500 um"}, "simulation": {"max_steps": 100}}
APPROACH_CASES["simulation.allow_long_run"] = [(True, LONG_APPROACH, "unblocks")]
CASES = {
    "am-approach-basic": {**APPROACH_CASES, "cantilever.modes": [(2, {}, "rejected")]},
    "am-approach-advanced": APPROACH_CASES,
    "single-point": {
        **DYNAMIC_CASES,
        "point.z": [("21 nm", {}, "changes")],
        "point.cycles": [(4, {}, "changes")],
        "point.history_cycles": [(3, {}, "changes"), (9, {}, "rejected")],
        "cantilever.z_drag": [(1e-6, {}, "warned")],              # Z does not move
        "simulation.points": [(5, {}, "rejected")],
        "simulation.points_per_cycle": [(200, {}, "changes"),
                                        (200, {"point": {"history_cycles": 0}}, "warned")],
        "output.x_axis": [("amplitude_ratio", {}, "rejected")],
        "output.time_histories": [({"amplitude_ratios": [0.9]}, {}, "rejected")],
        "simulation.allow_long_run": [(True, {"point": {"cycles": 10**7},
                                               "simulation": {"max_steps": 100}}, "unblocks")],
    },
    "force-distance": {
        **CANTILEVER_CASES,
        # one mode given by k and f, no Z drag: the tip mass has nothing left to change (it
        # shapes the higher modes, their photodiode factors and the Z-drag coupling)
        "cantilever.tip_mass_ratio": [(0.5, {"cantilever": {"modes": 2}}, "changes")],
        "curve.program": [("sine", {}, "changes")],
        "curve.triggered": [(True, {"curve": {"z_end": "-12 nm"}}, "changes")],   # at 10 nm
        "curve.z_start": [("9 nm", {}, "changes")],
        "curve.z_end": [("-4 nm", {}, "changes")],
        "curve.trigger_deflection": [("1.5 nm", TRIGGERED, "changes"), ("1.5 nm", {}, "warned")],
        "curve.velocity": [("4000 nm/s", TRIGGERED, "changes"), ("4000 nm/s", {}, "warned")],
        "curve.curve_rate": [(100, {}, "changes"), (100, TRIGGERED, "warned")],
        "curve.rounding": [(5, {}, "changes")],
        "simulation.points": [(40, {}, "changes")],
        "simulation.points_per_cycle": [(200, {}, "rejected")],
        "simulation.rtol": [(1e-9, {}, "changes")],
        "simulation.atol": [(1e-13, {}, "changes")],
        "simulation.method": [("radau", {}, "changes")],
        "simulation.transient_cycles": [(5, {}, "changes")],
        "simulation.max_steps": [(100, {}, "changes")],
        "simulation.allow_long_run": [(True, {"curve": {"curve_rate": 0.001},
                                               "simulation": {"max_steps": 100}}, "unblocks")],
    },
    "am-scan-basic": {
        **CANTILEVER_CASES,
        "cantilever.modes": [(2, {}, "rejected")],
        "cantilever.z_drag": [(1e-6, {}, "warned")],            # Z moves in steps (VEDA: none)
        "excitation.source": [("magnetic-lorentz", {}, "changes")],
        "excitation.frequency": [("149 kHz", {}, "changes")],
        "excitation.free_amplitude": [("11 nm", {}, "changes")],
        "scan.size": [("2.5 nm", {}, "changes")],
        "scan.lines_per_second": [(300, {}, "changes")],
        **IMAGE_CASES,
        "controller.setpoint": [(0.8, {}, "changes")],
        "controller.proportional_gain": [(0.004, {}, "changes")],
        "controller.integral_gain": [(0.003, {}, "changes")],
        "controller.sampling_frequency": [("2 MHz", {}, "changes")],
        "lockin.order": [(4, {}, "changes")],
        "lockin.time_constant": [("40 us", {}, "changes")],
        "noise.signal_to_noise": [(30, {}, "changes")],
        "noise.seed": [(1, NOISY, "changes"), (1, {}, "warned")],
        "noise.distribution": [("gaussian", NOISY, "changes"), ("gaussian", {}, "warned")],
        "noise.samples_per_cycle": [(500, NOISY, "changes"), (500, {}, "warned")],
        "feature.shape": [("sinusoid", {}, "changes")],
        "feature.height": [("0.5 nm", {}, "changes")],
        "feature.width": [("2 nm", {}, "changes")],
        "feature.position": [("1 nm", {}, "changes")],
        "feature.top_width": [("0.5 nm", {"feature": {"shape": "trapezoid", "top_width": "0.2 nm"}}, "changes")],
        "feature.periods": [(2, {"feature": {"shape": "sinusoid"}}, "changes")],
        "feature.convolution": [(True, {}, "changes")],
        "feature.sample": [({"model": "dmt", "youngs_modulus": "1 GPa"}, {}, "changes")],
        "simulation.points": [(15, {}, "changes")],
        "simulation.points_per_cycle": [(200, SCAN_HISTORY, "changes"), (200, {}, "warned")],
        "simulation.rtol": [(1e-9, {}, "changes")],
        "simulation.atol": [(1e-13, {}, "changes")],
        # (Radau at the loosest tolerance: at the default one a 2-mode engage takes 25 s)
        "simulation.method": [("radau", LOOSE, "changes")],
        "simulation.transient_cycles": [(10, {}, "rejected")],
        "simulation.max_steps": [(100, {}, "changes")],
        "output.time_histories.x": [(["1.5 nm"], {}, "changes"), (["3.5 nm"], {}, "rejected")],
        "output.time_histories.cycles": [(3, SCAN_HISTORY, "changes"), (3, {}, "warned"),
                                         (500, SCAN_HISTORY, "rejected")],
        "output.time_histories.lines": [([1], SCAN_HISTORY_IMAGE, "changes"), ([0], {}, "warned"),
                                        ([1], SCAN_HISTORY, "rejected")],
        # (15 million cycles: guarded by its time; the controller's table kept small)
        "simulation.allow_long_run": [(True, {"scan": {"lines_per_second": 0.01},
                                               "controller": {"sampling_frequency": "0.15 MHz"},
                                               "simulation": {"max_steps": 100}}, "unblocks")],
    },
    "contact-scan": {
        **CANTILEVER_CASES,
        # one mode given by k and f, no Z drag: the tip mass shapes only the higher modes
        "cantilever.tip_mass_ratio": [(0.5, {"cantilever": {"modes": 2}}, "changes")],
        "cantilever.z_drag": [(1e-6, {}, "warned")],            # Z moves in steps (VEDA: none)
        "scan.size": [("2.5 nm", {}, "changes")],
        "scan.lines_per_second": [(90, {}, "changes")],
        **IMAGE_CASES,
        "controller.setpoint": [("1.5 nm", {}, "changes")],
        "controller.proportional_gain": [(0.03, {}, "changes")],
        "controller.integral_gain": [(0.03, {}, "changes")],
        "controller.sampling_frequency": [("2 MHz", {}, "changes")],
        "feature.shape": [("sinusoid", {}, "changes")],
        "feature.height": [("0.5 nm", {}, "changes")],
        "feature.width": [("2 nm", {}, "changes")],
        "feature.position": [("1 nm", {}, "changes")],
        "feature.top_width": [("0.5 nm", {"feature": {"shape": "trapezoid", "top_width": "0.2 nm"}}, "changes")],
        "feature.periods": [(2, {"feature": {"shape": "sinusoid"}}, "changes")],
        "feature.convolution": [(True, {}, "changes")],
        "feature.sample": [({"model": "hertz", "youngs_modulus": "0.5 GPa"}, {}, "changes")],
        "simulation.points": [(15, {}, "changes")],
        "simulation.points_per_cycle": [(200, SCAN_HISTORY, "changes"), (200, {}, "warned")],
        "simulation.rtol": [(1e-9, {}, "changes")],
        "simulation.atol": [(1e-13, {}, "changes")],
        "simulation.method": [("radau", {}, "changes")],
        "simulation.transient_cycles": [(10, {}, "rejected")],
        "simulation.max_steps": [(100, {}, "changes")],
        "output.time_histories.x": [(["1.5 nm"], {}, "changes"), (["3.5 nm"], {}, "rejected")],
        "output.time_histories.cycles": [(3, SCAN_HISTORY, "changes"), (3, {}, "warned"),
                                         (200, SCAN_HISTORY, "rejected")],
        "output.time_histories.lines": [([1], SCAN_HISTORY_IMAGE, "changes"), ([0], {}, "warned"),
                                        ([1], SCAN_HISTORY, "rejected")],
        # (1.5e7 periods of a 10 MHz cantilever: guarded by its time; the controller's table
        # kept small)
        "simulation.allow_long_run": [(True, {"cantilever": {"f": "10 MHz", "Q": 500},
                                               "scan": {"lines_per_second": 1},
                                               "controller": {"sampling_frequency": "0.05 MHz"},
                                               "simulation": {"max_steps": 100}}, "unblocks")],
    },
    "force-viewer": {
        "motion.program": [("triangle", {}, "changes")],
        "motion.gap_start": [("2.5 nm", {}, "changes")],
        "motion.gap_end": [("-0.5 nm", {}, "changes")],
        "motion.duration": [("5 us", {"motion": {"program": "triangle"}}, "changes"),
                            ("5 us", {}, "warned")],
        "motion.points": [(50, {}, "changes")],
        "motion.rounding": [(5, {"motion": {"program": "rounded-triangle"}}, "changes"),
                            (5, {}, "warned")],
    },
}


# a 5 ms sweep 43.5 -> 44.5 kHz (220 cycles in 10 windows) of example 1's cantilever, its
# orbit reaching into the van der Waals force and the DMT contact at the top
BASES["frequency-sweep"] = {
    "cantilever": {"k": "0.87 N/m", "Q": 33.3, "f": "44 kHz"},
    "excitation": {"free_amplitude": "90 nm"},
    "frequency_sweep": {"start": "43.5 kHz", "stop": "44.5 kHz", "duration": "5 ms", "z": "90 nm"},
    "lockin": {"time_constant": "200 us"},
    "sample": {"model": "dmt", "tip_radius": "10 nm", "intermolecular_distance": "0.38 nm",
               "hamaker": "2.96e-19 J", "youngs_modulus": "10 GPa"},
    "simulation": {"points": 10}}
STAIR = {"frequency_sweep": {"program": "stair"}}
CASES["frequency-sweep"] = {
    **CANTILEVER_CASES,
    "cantilever.f": [("44.2 kHz", {}, "changes")],
    "cantilever.z_drag": [(1e-6, {}, "warned")],                 # Z does not move
    "excitation.source": [("magnetic-lorentz", {}, "changes")],
    "excitation.frequency": [("44 kHz", {}, "rejected")],       # the sweep sets it
    "excitation.free_amplitude": [("89.5 nm", {}, "changes")],
    "frequency_sweep.start": [("43.6 kHz", {}, "changes")],
    "frequency_sweep.stop": [("44.4 kHz", {}, "changes")],
    "frequency_sweep.duration": [("4 ms", {}, "changes")],
    "frequency_sweep.program": [("stair", {}, "changes")],
    "frequency_sweep.z": [("90.5 nm", {}, "changes")],
    "frequency_sweep.settle": [(0.5, STAIR, "changes"), (0.5, {}, "warned")],
    "lockin.order": [(4, {}, "changes")],
    "lockin.time_constant": [("100 us", {}, "changes")],
    "simulation.points": [(5, {}, "changes")],
    "simulation.points_per_cycle": [(200, {}, "rejected")],     # no time histories
    "simulation.rtol": [(1e-9, {}, "changes")],
    "simulation.atol": [(1e-13, {}, "changes")],
    "simulation.method": [("radau", {}, "changes")],
    "simulation.transient_cycles": [(10, {}, "changes")],
    "simulation.max_steps": [(100, {}, "changes")],
    # (44 million cycles: guarded by its time)
    "simulation.allow_long_run": [(True, {"frequency_sweep": {"duration": "1000 s"},
                                          "simulation": {"points": 1000, "max_steps": 100}}, "unblocks")],
}


def schema_keys(tool) -> set:
    """Dotted keys of a tool's sections (a nested table's keys, or the table itself where
    the tool rejects it); [sample] is the models' own schema (test_model_contract)."""
    keys = set()
    for section, cls in tool.sections.items():
        for row in field_rows(cls):
            top = row["key"].split(".")[0]
            nested = any(r["key"].startswith(row["key"] + ".") for r in field_rows(cls))
            if not tool.accepts(section, top):
                if "." not in row["key"]:
                    keys.add(f"{section}.{row['key']}")
            elif not nested:
                keys.add(f"{section}.{row['key']}")
    return keys


def merged(*parts) -> dict:
    out = {}
    for part in parts:
        for section, table in part.items():
            node = out.setdefault(section, {})
            for k, v in table.items():
                if v is UNSET:
                    node.pop(k, None)
                elif isinstance(v, dict) and isinstance(node.get(k), dict):
                    node[k] = {**node[k], **v}
                else:
                    node[k] = copy.deepcopy(v)
    return out


STICKY = {"model": "dmt", "youngs_modulus": "1 GPa", "hamaker": "4e-19 J"}


def with_sample(context, sample):
    """`context` with its height map's second material replaced by `sample`."""
    return {**context, "height_map": {**context["height_map"], "sample": sample}}


# bimodal on two modes (the second's frequency and stiffness calculated), the same line:
# windows of 30 cycles (f2/f1 = 94/15)
BASES["am-scan-advanced"] = merged(BASES["am-scan-basic"], {
    "cantilever": {"modes": 2},
    "excitation": {"frequency": ["150 kHz", "940 kHz"], "free_amplitude": ["10 nm", "1 nm"]}})
CHI_2 = {"cantilever": {"chi": [2.0, 3.0]}}
CASES["am-scan-advanced"] = {
    **CASES["am-scan-basic"],
    "cantilever.modes": [(3, {}, "changes")],
    "cantilever.chi": [([2.0, 3.0], {}, "changes")],
    "cantilever.observed": [("deflection", CHI_2, "changes")],
    "excitation.frequency": [(["150 kHz", "900 kHz"], {}, "changes")],
    "excitation.free_amplitude": [(["10 nm", "2 nm"], {}, "changes")],
    # the bimodal base stays in the attractive regime (it never touches): the second
    # material differs in its van der Waals force there
    "height_map.material_file": [(str(_MAPS / "right.npy"), with_sample(MAP_MATERIAL_FILE, STICKY),
                                  "changes")],
    "height_map.material": [(_RIDGE.T[:4].T > 0, MAP_MATERIAL, "rejected"),
                            (np.roll(_RIDGE > 0, 3, axis=1), with_sample(MAP_MATERIAL, STICKY), "changes")],
    "height_map.sample": [(STICKY, MAP_MATERIAL, "changes")],
}


def setting(key, value) -> dict:
    *path, last = key.split(".")
    node = {last: value}
    for p in reversed(path[1:]):
        node = {p: node}
    return {path[0]: node}


def outcome(tool, cfg):
    """(the result, or the exception the run raised; the UnusedSettingWarnings' messages)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            result = vedapy.run({"tool": tool, **cfg})
        except (ConfigError, SimulationError) as exc:
            result = exc
    return result, [str(w.message) for w in caught if issubclass(w.category, UnusedSettingWarning)]


def same(a, b) -> bool:
    if isinstance(a, Exception) or isinstance(b, Exception):
        return type(a) is type(b) and str(a) == str(b)
    drop = ("config",)
    a, b = a.copy(), b.copy()
    for ds in (a, b):
        for k in drop:
            ds.attrs.pop(k, None)
    return a.identical(b)


# the scanning tools' half runs from a file of its own (test_every_key_counts_scans), so
# that the two halves go to different test workers
SCAN_TOOLS = sorted(t for t in CASES if "scan" in t)
OTHER_TOOLS = sorted(t for t in CASES if t not in SCAN_TOOLS)


@pytest.mark.parametrize("tool", OTHER_TOOLS)
def test_the_table_lists_every_key(tool):
    check_table(tool)


@pytest.mark.parametrize("tool", OTHER_TOOLS)
def test_every_key_is_used_rejected_or_warned(tool):
    check_every_key(tool)


def check_table(tool):
    assert set(CASES[tool]) == schema_keys(TOOLS.get(tool))


def check_every_key(tool):
    """Each key of `tool`'s table, changed, changes the result, is refused or is warned
    about, as the table says."""
    cache = {}
    failures = []
    for key, cases in CASES[tool].items():
        for value, context, expected in cases:
            base_cfg = merged(BASES[tool], context)
            ref = repr(sorted(base_cfg.items()))
            if ref not in cache:
                cache[ref] = outcome(tool, base_cfg)
            base, base_warned = cache[ref]
            if expected == "unblocks":
                assert isinstance(base, ConfigError) and key in str(base), (tool, context, base)
            else:
                assert not isinstance(base, Exception), (tool, context, base)
            assert not base_warned, (tool, context, base_warned)
            result, warned = outcome(tool, merged(base_cfg, setting(key, value)))
            if expected == "unblocks":
                ok = isinstance(result, SimulationError)
            elif expected == "rejected":
                ok = isinstance(result, ConfigError) and key in str(result)
            elif expected == "warned":
                ok = same(result, base) and any(m.startswith(f"{key} = ") for m in warned)
            else:
                ok = not same(result, base) and not any(m.startswith(f"{key} = ") for m in warned)
            if not ok:
                failures.append(f"{key} = {value!r} ({context}): expected {expected}, got "
                                f"{type(result).__name__} {str(result)[:200] if isinstance(result, Exception) else ''}"
                                f" warnings {warned}")
    assert not failures, "\n".join(failures)
