"""Bad input gives one clear error naming the parameter, its value and the allowed range."""
import pytest

import vedapy
from tests.conftest import example_config
from vedapy import ConfigError, SimulationError


def ex1(**sections):
    return example_config("am-approach-basic/1", **sections)


@pytest.mark.parametrize("section,key,value,needle", [
    ("cantilever", "k", "-40 N/m", "cantilever.k"),
    ("cantilever", "k", 0, "allowed > 0 N/m"),
    ("cantilever", "Q", 0, "cantilever.Q"),
    ("cantilever", "f", "-350 kHz", "allowed > 0 kHz"),
    ("excitation", "frequency", 0, "excitation.frequency"),
    ("excitation", "free_amplitude", "-3 nm", "excitation.free_amplitude"),
    ("sample", "tip_radius", "0 nm", "sample.tip_radius"),
    ("sample", "youngs_modulus", "-1 GPa", "allowed > 0 GPa"),
    ("sample", "model", "dmtt", "did you mean 'dmt'"),
    ("sample", "tip_radus", "20 nm", "did you mean 'tip_radius'"),
    ("cantilever", "kk", 3, "did you mean 'k'"),
    ("approach", "z_start", "-5 nm", "inside the sample"),
    ("approach", "velocity", "0 nm/s", "approach.velocity"),
    ("cantilever", "f", "3 nm", "expected a frequency in kHz"),
])
def test_bad_value_names_the_parameter(section, key, value, needle):
    with pytest.raises(ConfigError) as err:
        vedapy.parse(ex1(**{section: {key: value}}))
    assert needle in str(err.value)


@pytest.mark.parametrize("ratio", [0, 1.2, -0.5])
def test_amplitude_ratio_outside_0_1(ratio):
    with pytest.raises(ConfigError, match="amplitude ratio .* allowed 0 < A/A0 <= 1"):
        vedapy.parse(ex1(output={"time_histories": {"amplitude_ratios": [ratio], "cycles": 5}}))


def test_unknown_tool_and_section():
    with pytest.raises(ConfigError, match="did you mean 'am-approach-basic'"):
        vedapy.parse(dict(ex1(), tool="am-aproach-basic"))
    with pytest.raises(ConfigError, match="unknown section"):
        vedapy.parse(dict(ex1(), aproach={}))


def test_empty_z_range():
    with pytest.raises(ConfigError, match="Z range is empty"):
        vedapy.parse(ex1(approach={"z_start": "10 nm", "z_end": "10 nm"}))


def test_tip_through_a_sample_that_cannot_hold_it():
    """A base driven into a 1e-6 N/m linear sample: the soft sample cannot stop the tip and
    the run stops with TIP_THROUGH_SAMPLE instead of integrating a tip deep in the sample."""
    import math

    from vedapy.cantilever import modal_forcing, modal_properties
    from vedapy.config.sample import build_sample
    from vedapy.engine.build import ZProgram, build_engine
    from vedapy.engine.run import Integrator

    modes = modal_properties(1, 40.0, 350e3, 100.0)
    forcing = modal_forcing("acoustic", modes, 350e3, 30e-9)
    sample = build_sample({"model": "linear", "stiffness": "1e-6 N/m"})
    setup = build_engine(modes, forcing, sample, ZProgram(40e-9, -0.5), time_scale=2 * math.pi * 350e3,
                         length_scale=30e-9)
    with pytest.raises(SimulationError, match="passed through the sample"):
        Integrator(setup, 2 * math.pi).advance(2000)


def test_non_finite_parameters_are_rejected():
    with pytest.raises(ConfigError, match="not a finite number"):
        vedapy.parse(ex1(sample={"youngs_modulus": float("nan")}))


# --- bare numbers outside any physical range (units.DIMENSIONS) -------------------------

def _set(cfg, dotted, value):
    node = cfg
    *path, leaf = dotted.split(".")
    for part in path:
        node = node.setdefault(part, {})
    node[leaf] = value
    return cfg


def _message(dotted, value):
    with pytest.raises(ConfigError) as err:
        vedapy.parse(_set(ex1(), dotted, value))
    return str(err.value)


@pytest.mark.parametrize("key, value, readings", [
    # a modulus meant in Pa, read in GPa: both readings and the string to write
    ("sample.youngs_modulus", 5e9, ["sample.youngs_modulus = 5e9", "5e9 GPa = 5e18 Pa",
                                    "(0.001 Pa to 1e13 Pa)", 'if you meant 5e9 Pa write "5 GPa"']),
    # a length meant in m, read in nm
    ("sample.tip_radius", 25e-9, ["2.5e-8 nm = 2.5e-17 m", 'if you meant 2.5e-8 m write "25 nm"']),
    # a bare number in a string is a bare number too
    ("excitation.free_amplitude", "3e-8", ["3e-8 nm = 3e-17 m", 'write "30 nm"']),
    # a speed meant in m/s, read in nm/s
    ("approach.velocity", 2e-7, ["2e-7 nm/s = 2e-16 m/s", 'write "200 nm/s"']),
    # an SI unit (N/m): one reading, no suggestion
    ("cantilever.k", 1e12, ["1e12 N/m, outside any physical range", "(1e-9 N/m to 1e9 N/m)"]),
])
def test_bare_number_outside_any_physical_range_shows_both_readings(key, value, readings):
    msg = _message(key, value)
    for text in readings:
        assert text in msg
    if key == "cantilever.k":
        assert "if you meant" not in msg


def test_a_value_with_its_unit_is_taken_as_given():
    """The escape hatch: the same numbers written with a unit are not range-checked (the
    field's own bounds still are)."""
    parsed = vedapy.parse(_set(ex1(), "sample.youngs_modulus", "5e9 GPa"))
    assert parsed.sample.params.youngs_modulus == pytest.approx(5e18, rel=1e-12)
    with pytest.raises(ConfigError, match="allowed > 0 GPa"):
        vedapy.parse(_set(ex1(), "sample.youngs_modulus", "-5e9 GPa"))


@pytest.mark.parametrize("key, value, si", [
    ("sample.youngs_modulus", 1e-6, 1e3),        # a 1 kPa gel
    ("sample.youngs_modulus", 1200, 1.2e12),     # diamond
    ("sample.tip_radius", 0.5, 0.5e-9),
    ("sample.tip_radius", 1e5, 1e-4),            # a 100 um colloidal probe
    ("cantilever.k", 0.001, 0.001),
    ("cantilever.Q", 1e6, 1e6),                  # dimensionless: never range-checked
    ("cantilever.Q", 0.5, 0.5),
    ("cantilever.tip_mass_ratio", 0.0, 0.0),     # zero is never implausible
    ("approach.velocity", 0.01, 1e-11),
    ("approach.z_end", 1e4, 1e-5),
])
def test_plausible_bare_numbers_are_read_in_the_gui_unit(key, value, si):
    parsed = vedapy.parse(_set(ex1(), key, value))
    section, name = key.split(".")
    obj = parsed.sample.params if section == "sample" else parsed.sections[section]
    got = getattr(obj, name)
    assert (got[0] if isinstance(got, tuple) else got) == pytest.approx(si, rel=1e-12, abs=0)


def test_signs_are_ignored_and_units_outside_the_table_are_not_checked():
    from vedapy.units import to_si
    assert to_si(-5, "V", name="bias") == -5.0
    assert to_si(-0.032, "C/m^2") == -0.032
    with pytest.raises(ValueError, match=r"bias = -1e9: read in V .* \(1e-9 V to 100000 V\)"):
        to_si(-1e9, "V", name="bias")
    assert to_si(1e30, "") == 1e30 and to_si(1e30, "deg") == pytest.approx(1e30 * 3.141592653589793 / 180)
    assert to_si(1e30, "mol") == 1e30                   # a dimension units.DIMENSIONS does not list


def _config_models():
    from vedapy.config.errors import _models_in
    from vedapy.interactions import ADDITIVE_FORCES, MODELS
    from vedapy.tools import TOOLS
    todo = [r.get(n).params for r in (MODELS, ADDITIVE_FORCES) for n in r.names()]
    todo += [c for t in TOOLS.names() for c in TOOLS.get(t).sections.values()]
    seen = []
    while todo:
        cls = todo.pop()
        if cls not in seen:
            seen.append(cls)
            todo += [m for f in cls.model_fields.values() for m in _models_in(f.annotation)]
    return seen


def test_every_quantity_unit_has_a_range_and_every_default_lies_in_it():
    """The ranges cannot reject the project's own defaults, and no dimensional field is
    left unchecked because its dimension is missing from units.DIMENSIONS."""
    from pydantic_core import PydanticUndefined

    from vedapy.units import plausible_range, to_si, ureg
    checked = 0
    for cls in _config_models():
        for name, field in cls.model_fields.items():
            extra = field.json_schema_extra
            unit = extra.get("unit") if isinstance(extra, dict) else None
            if unit is None:
                continue
            row = plausible_range(unit)
            if not ureg().Quantity(1.0, unit or "dimensionless").dimensionality:
                assert row is None
                continue
            assert row is not None, f"{cls.__name__}.{name}: unit {unit} has no plausible range"
            default = field.default
            values = default if isinstance(default, (list, tuple)) else [default]
            for v in values:
                if v is None or v is PydanticUndefined or isinstance(v, bool) or v == "auto":
                    continue
                x = abs(to_si(v, unit, plausible=False) / to_si(f"1 {row[0]}", row[0]))
                assert x == 0 or row[2] <= x <= row[3], f"{cls.__name__}.{name} default {v!r}"
                checked += 1
    assert checked > 50


def test_every_example_parses():
    for name in vedapy.examples.names():
        vedapy.parse(vedapy.examples.load(name))


# --- messages in the config's terms, never pydantic's -----------------------------------

PYDANTIC_PHRASES = ("Input should be", "Unable to extract", "discriminator", "validation error for",
                    "type=", "pydantic", "function-before", "literal[", "Field required",
                    "Value error")

HOSTILE = [   # (dotted key, value, what the message must say besides the key)
    ("cantilever.modes", "two", ["'two'", "whole number", ">= 1 and <= 9"]),
    ("cantilever.modes", 2.5, ["2.5", "whole number"]),
    ("cantilever.modes", True, ["= true", "not true/false"]),
    ("cantilever.modes", 0, ["allowed >= 1 and <= 9"]),
    ("cantilever.k", [40, 40], ["2 values", "modes = 1"]),
    ("cantilever.k", True, ["N/m", "not true/false"]),
    ("cantilever.k", {"a": 1}, ["N/m"]),
    ("cantilever.Q", "3 nm", ["'3 nm' is a length", "plain number"]),
    ("cantilever.chi", [1, 2], ["2 values", "modes = 1"]),
    ("cantilever.observed", "photo", ["'photodiode' or 'deflection'", "did you mean 'photodiode'"]),
    ("cantilever.tip_mass_ratio", [1], ["plain number"]),
    ("excitation.source", "acoustc", ["did you mean 'acoustic'"]),
    ("excitation.frequency", [300, 310, 320], ["1 to 2 values", "got 3"]),
    ("approach.z_start", "autoo", ["'autoo'", "nm", "'auto'"]),
    ("approach.z_start", [1], ["nm", "'auto'"]),
    ("approach.z_start", True, ["not true/false"]),
    ("approach.velocity", "3 kHz", ["'3 kHz' is a frequency", "a speed in nm/s"]),
    ("simulation.points", "many", ["whole number", ">= 2 and <= 100000"]),
    ("simulation.points", 1, ["allowed >= 2 and <= 100000"]),
    ("simulation.rtol", "x", ["a number", "<= 0.001"]),
    ("simulation.method", "rk4", ["'dop853' or 'radau'"]),
    ("simulation.transient_cycles", 2.5, ["whole number", "'auto'"]),
    ("simulation.transient_cycles", "aut", ["whole number", "'auto'"]),
    ("output.x_axis", "zz", ["'z', 'amplitude_ratio', 'min_gap' or 'amplitude_ratio_2'"]),
    ("output.harmonics", "2", ["a list"]),
    ("output.harmonics", [2.5], ["output.harmonics[0] = 2.5", "whole number"]),
    ("output.harmonics", [2, True], ["not true/false"]),
    ("output.lockin_order", 3, ["1, 2 or 4"]),
    ("output.poincare", "yes", ["true or false"]),
    ("output.time_histories", 5, ["a table"]),
    ("output.time_histories", {"amplitude_ratios": ["half"]}, ["'half' is not a number", "0 < A/A0 <= 1"]),
    ("output.lockin_time_constant", "1 nm", ["a length", "a time in us"]),
    ("sample.youngs_modulus", "5 nm", ["a length", "a modulus or pressure in GPa"]),
    ("sample.youngs_modulus", [1, 2], ["GPa"]),
    ("sample.poisson", "x", ["'x' is not a quantity", "plain number"]),
    ("sample.model", "dmtt", ["did you mean 'dmt'"]),
    ("sample.model", ["dmt"], ["is not a known model", "known: "]),
    ("tool", ["am-approach-basic"], ["is not a known tool"]),
    ("cantilever.z_drag", 1e9, ["1e9 N*s/m, outside any physical range of a damping coefficient"]),
    ("sample.viscoelastic", {"viscosity": "500 Pa s"}, ["names no model", "kelvin-voigt, three-element"]),
    ("sample.viscoelastic", {"model": "maxwel", "viscosity": "1 Pa s"},
     ["sample.viscoelastic.model = 'maxwel'", "did you mean 'maxwell'"]),
    ("sample.viscoelastic", {"model": 5}, ["model = 5", "implemented: kelvin-voigt"]),
    ("sample.viscoelastic", "kelvin-voigt", ["expected a table such as"]),
    ("sample.viscoelastic", True, ["expected a table such as"]),
    ("sample.viscoelastic", {"model": "kelvin-voigt", "viscosity": "5 nm"},
     ["sample.viscoelastic.viscosity = '5 nm'", "a viscosity in Pa s"]),
    ("sample.viscoelastic", {"model": "kelvin-voigt", "viscsity": "5 Pa s"},
     ["sample.viscoelastic.viscsity", "did you mean 'viscosity'", "allowed keys: model, viscosity, damping, form"]),
    ("sample.viscoelastic", {"model": "prony", "moduli": ["1 GPa"]},
     ["sample.viscoelastic.relaxation_times is missing", "(in s)"]),
    ("sample.viscoelastic", {"model": "prony", "moduli": ["1 GPa", "2 GPa"], "relaxation_times": ["1 s"]},
     ["2 moduli but 1 relaxation_times"]),
    ("sample.viscoelastic", {"model": "prony", "moduli": ["1 GPa"] * 51, "relaxation_times": ["1 s"] * 51},
     ["sample.viscoelastic.moduli", "1 to 50 values", "got 51"]),
    ("sample.viscoelastic", {"model": "maxwell"}, ["maxwell on model 'dmt' takes viscosity (in Pa s)"]),
    ("sample.viscoelastic", {"model": "maxwell", "viscosity": "1 Pa s", "elements": 2},
     ["sample.viscoelastic.elements = 2", "allowed >= 4 and <= 4000"]),
    ("sample.capillary", "yes", ["expected a table", "false"]),
    ("sample.capillary", {"energy": "x"}, ["sample.capillary.energy = 'x'", "eV"]),
    ("sample.capillary", {"foo": 1}, ["sample.capillary.foo", "allowed keys: critical_gap, energy"]),
]


@pytest.mark.parametrize("key, value, needles", HOSTILE, ids=[f"{k}={v!r}"[:60] for k, v, _ in HOSTILE])
def test_hostile_input_gets_a_message_in_the_configs_terms(key, value, needles):
    msg = _message(key, value)
    assert key in msg
    for text in needles:
        assert text in msg
    for phrase in PYDANTIC_PHRASES:
        assert phrase not in msg


FUZZ_VALUES = [None, True, "x", [], {}, [1, 2, 3], -1, 1e300, "1e999", "3 kHz", {"model": "x"}]


@pytest.mark.parametrize("example", ["am-approach-basic/3", "am-approach-advanced/2", "am-scan-advanced/1",
                                     "force-distance/3",
                                     "force-viewer/2", "force-viewer/3", "frequency-sweep/1"])
def test_any_wrong_value_of_any_key_is_a_config_error_in_the_configs_terms(example):
    """Every key of an example (each tool, sample models with viscoelastic options) given
    each of a set of wrong values: parse accepts it or raises ConfigError naming the
    section, never another exception, never in pydantic's words."""
    import copy
    base = vedapy.examples.load(example)
    tried = 0
    for section, table in base.items():
        if not isinstance(table, dict):
            continue
        for key in table:
            for value in FUZZ_VALUES:
                cfg = copy.deepcopy(base)
                cfg[section][key] = value
                try:
                    vedapy.parse(cfg)
                except ConfigError as err:
                    msg = str(err)
                    assert section in msg, (key, value, msg)
                    assert not [p for p in PYDANTIC_PHRASES if p in msg], (key, value, msg)
                tried += 1
    assert tried > 100


# --- frequency sweeps --------------------------------------------------------------------

def sweep_cfg(**sections):
    return example_config("frequency-sweep/1", **sections)


@pytest.mark.parametrize("sweep, needles", [
    ({"start": "44 kHz", "stop": "44 kHz"},
     ["frequency_sweep.start = frequency_sweep.stop = 44 kHz", "the sweep range is empty"]),
    ({"start": "-43.5 kHz"}, ["frequency_sweep.start", "allowed > 0 kHz"]),      # across zero
    ({"stop": "-44.5 kHz"}, ["frequency_sweep.stop", "allowed > 0 kHz"]),
    ({"stop": 0}, ["frequency_sweep.stop", "allowed > 0 kHz"]),
    ({"duration": "100 us"}, ["frequency_sweep.duration = 100 us is out of range", "allowed >= 227",
                              "10 cycles of the mean drive frequency 44 kHz"]),
    ({"duration": "0 s"}, ["frequency_sweep.duration", "allowed > 0 s"]),
    ({"duration": "10 ms", "program": "stair"},
     ["frequency_sweep.duration = 10 ms is out of range for a stair of simulation.points = 1000",
      "allowed >= 22.99 ms", "0.435 cycles per step"]),
    ({"program": "chirp"}, ["frequency_sweep.program", "'ramp' or 'stair'"]),
    ({"settle": 1}, ["frequency_sweep.settle", "allowed >= 0 and < 1"]),
    ({"z": "-1 nm"}, ["frequency_sweep.z", "allowed >= 0 nm"]),
])
def test_bad_sweep_names_the_parameter_value_range_and_unit(sweep, needles):
    with pytest.raises(ConfigError) as err:
        vedapy.parse(sweep_cfg(frequency_sweep=sweep))
    msg = str(err.value)
    for text in needles:
        assert text in msg, msg
    for phrase in PYDANTIC_PHRASES:
        assert phrase not in msg


def test_sweep_refuses_keys_it_does_not_use():
    with pytest.raises(ConfigError, match="excitation.frequency: not used by tool 'frequency-sweep'"):
        vedapy.parse(sweep_cfg(excitation={"frequency": "44 kHz"}))
    with pytest.raises(ConfigError, match="excitation.free_amplitude: give one amplitude"):
        vedapy.parse(sweep_cfg(excitation={"free_amplitude": ["89 nm", "1 nm"]}))
