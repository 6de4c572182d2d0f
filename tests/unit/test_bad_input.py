"""Bad input gives one clear error naming the parameter, its value and the allowed range."""
import pytest

import vedapy
from vedapy import ConfigError, SimulationError


def ex1(**sections):
    cfg = vedapy.examples.load("am-approach-basic/1")
    for sec, values in sections.items():
        cfg.setdefault(sec, {}).update(values)
    return cfg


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
    ("cantilever", "f", "3 nm", "expected a quantity in kHz"),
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
