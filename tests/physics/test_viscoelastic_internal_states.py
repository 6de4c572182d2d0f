"""Relaxing samples on linear contact (three-element / Maxwell, manual IV B 1, eq. 29-30)
in the engine: the fast-relaxation limit, the contact rule and the energy balance
(the kernel itself against closed forms: test_viscoelastic_mdr.py)."""
from __future__ import annotations

import pytest

import vedapy


def _tap(viscoelastic=None, stiffness="20 N/m", method="dop853"):
    sample = {"model": "linear", "stiffness": stiffness}
    if viscoelastic:
        sample["viscoelastic"] = viscoelastic
    return vedapy.run({
        "tool": "single-point",
        "cantilever": {"k": "40 N/m", "Q": 100, "f": "350 kHz"},
        "excitation": {"source": "acoustic", "frequency": "350 kHz", "free_amplitude": "5 nm"},
        "point": {"z": "1 nm", "cycles": 20},
        "sample": sample,
        "simulation": {"transient_cycles": 2000, "rtol": 1e-10, "method": method}})


def test_fast_relaxation_limit_is_the_series_spring():
    """eta -> 0 (relaxation time 3e-14 s, a stiff internal state: Radau): the sample is
    the spring k1 k2/(k1 + k2) (measured: 3e-8 nm, 1e-5 deg)."""
    ve = _tap({"model": "three-element", "stiffness2": "10 N/m", "damping": "1e-12 N s/m"},
              method="radau")
    el = _tap(stiffness=f"{20.0 * 10.0 / 30.0!r} N/m")
    assert abs(float(ve.amplitude - el.amplitude)) < 1e-6 * 1e-9
    assert abs(float(ve.phase - el.phase)) < 1e-3


def test_tapping_a_relaxing_sample():
    """The surface relaxes behind the retracting tip: the force is never attractive,
    contact begins and ends once per cycle, the sample dissipates, and the energy
    balance E_med + E_ts + E_bs = E_drive holds per cycle."""
    ds = _tap({"model": "three-element", "stiffness2": "10 N/m", "damping": "5e-6 N s/m"})
    assert float(ds.force.min()) >= 0.0
    assert float(ds.impacts) == 1.0
    e_ts = float(ds.dissipated_energy)
    e_drive = float(ds.energy_drive.sum())
    assert e_ts > 1e-3 * e_drive
    assert float(ds.energy_medium.sum()) + e_ts + float(ds.energy_base) == pytest.approx(e_drive, rel=1e-5)


def test_bad_viscoelastic_options():
    from vedapy.config.errors import ConfigError
    with pytest.raises(ConfigError) as exc:
        _tap({"model": "three-element", "stiffness2": "10 N/m", "damping": "-1 N s/m"})
    assert "damping" in str(exc.value) and "N s/m" in str(exc.value)
    with pytest.raises(ConfigError) as exc:
        vedapy.parse({"tool": "single-point", "sample": {
            "model": "hertz", "viscoelastic": {"model": "maxwell", "damping": "1e-6 N s/m"}}})
    assert "takes viscosity (in Pa s)" in str(exc.value) and "got damping" in str(exc.value)
