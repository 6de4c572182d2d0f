"""VEDA's material presets (config.presets) in VEDA's own runs: each preset in AM approach
with VEDA's basic-tool defaults for everything else (veda-reference si_mica_air,
si_mica_dei_water, siN_air_mica), and the preset's rules (override, unknown, wrong model)."""
import numpy as np
import pytest

import vedapy
from vedapy.config.errors import ConfigError
from tests.conftest import interp_on, veda_curve

NM = 1e9
RUNS = [("si-mica-air", "si_mica_air"), ("si-mica-water", "si_mica_dei_water"),
        ("sin-mica-air", "siN_air_mica")]


def veda_defaults(sample):
    """VEDA's AM approach (basic) with its tool defaults: 0.6 N/m, Q 100, 100 kHz, A0 10 nm,
    200 nm/s from the automatic Z range to 0, 1000 points."""
    return {"tool": "am-approach-basic",
            "cantilever": {"modes": 1, "k": "0.6 N/m", "Q": 100, "f": "100 kHz"},
            "excitation": {"source": "acoustic", "frequency": "100 kHz", "free_amplitude": "10 nm"},
            "approach": {"z_start": "auto", "z_end": "0 nm", "velocity": "200 nm/s"},
            "sample": sample, "simulation": {"points": 1000}}


@pytest.mark.parametrize("preset,folder", RUNS)
def test_preset_reproduces_veda_run(preset, folder):
    ds = vedapy.run(veda_defaults({"preset": preset}))
    z = ds.z.values * NM
    x_amp, _ = veda_curve(folder, "Amp")
    assert len(z) == len(x_amp)                       # the same windows (937 of 8 cycles)
    stable = z > 2.0          # (below, the soft lever's jump to contact: bistable, not compared)
    # measured: amplitude 5e-4 nm, phase 0.004 deg, mean force 2e-7 nN at most
    for curve, var, scale, tol in [("Amp", "amplitude", NM, 2e-3), ("Phase", "phase", 1.0, 0.02),
                                   ("MeanForce", "mean_force", NM, 1e-6)]:
        x, y = veda_curve(folder, curve)
        ref = interp_on(z, x + 0.5 * (x[0] - x[1]), y)   # (VEDA's Z: a window's end)
        assert np.abs(ds[var].values * scale - ref)[stable].max() < tol, (preset, curve)


def test_keys_beside_a_preset_override_it():
    raw = {"preset": "si-mica-air", "youngs_modulus": "30 GPa"}
    cfg = vedapy.parse(veda_defaults(raw))
    params = cfg.sample.params
    assert params.youngs_modulus == pytest.approx(30e9)
    assert params.adhesion_force == pytest.approx(1.4167e-9) and params.hamaker == pytest.approx(12.63e-20)
    water = vedapy.parse(veda_defaults({"preset": "si-mica-water"})).sample
    assert water.model == "dmt-dlvo" and water.params.hamaker == pytest.approx(3.48e-20)


def test_unknown_preset_and_a_model_that_is_not_the_presets_are_errors():
    with pytest.raises(ConfigError, match=r"sample.preset = .*si-mica-ar.*did you mean.*si-mica-air"):
        vedapy.parse(veda_defaults({"preset": "si-mica-ar"}))
    with pytest.raises(ConfigError, match=r"sample.model = .*hertz.*'dmt' sample"):
        vedapy.parse(veda_defaults({"preset": "si-mica-air", "model": "hertz"}))
