"""VEDA's "Misc internal values" (output_string_Misc.txt) as result attributes
(tools.common.internal_values): the calibration's base amplitude, modal force and phase,
a0, E*, the eigenmode constants, against VEDA's own printout of the same runs."""
import re

import numpy as np
import pytest

import vedapy
from tests.conftest import REFERENCE

SHORT = ['approach.z_start="31 nm"', 'approach.z_end="30.5 nm"', "simulation.points=2",
         "output.time_histories.amplitude_ratios=[]"]


def veda_misc(folder: str) -> dict:
    path = REFERENCE / folder / "output_string_Misc.txt"
    if not path.exists():
        pytest.skip(f"VEDA reference data not found at {path}")
    text = path.read_text()

    def first(label):
        return float(re.search(re.escape(label) + r"\s*([-+0-9.E]+)", text).group(1))
    return {"Abase": first("Abase (nm):") * 1e-9, "F1": first("F1:"), "phid1": first("phid1:"),
            "aDMT": first("aDMT:") * 1e-9, "alpha": first("alpha:"), "mu": first("mu:"),
            "beta": first("beta:"), "Chi": first("Chi:"), "Keq": first("Keq:"),
            "Estar": first("Estar (subs):"), "omega_scale": first("omega_scale")}


@pytest.mark.parametrize("example,folder,overrides", [
    ("am-approach-basic/1", "AMAC_EX1", SHORT),
    ("am-approach-basic/3", "AMAC_EX3", ['approach.z_start="60 nm"', 'approach.z_end="59.8 nm"',
                                         "simulation.points=2"]),
    ("am-approach-basic/3", "AMAC_EX3_noVE", ['approach.z_start="60 nm"', 'approach.z_end="59.8 nm"',
                                              "simulation.points=2"])])
def test_internal_values_are_vedas(example, folder, overrides):
    veda = veda_misc(folder)
    cfg = vedapy.examples.load(example)
    if folder.endswith("_noVE"):           # (VEDA's run of the example without viscoelasticity)
        del cfg["sample"]["viscoelastic"]
    a = vedapy.run(cfg, overrides=overrides).attrs
    # VEDA prints 5 significant digits
    assert a["base_amplitudes_m"][0] == pytest.approx(veda["Abase"], rel=2e-5)
    assert a["modal_forces_n"][0] == pytest.approx(veda["F1"], rel=2e-5)
    assert a["modal_force_phases_rad"][0] == pytest.approx(veda["phid1"], rel=2e-3)
    assert a["contact_gap_m"] == pytest.approx(veda["aDMT"], rel=2e-3, abs=1e-15)
    assert a["effective_modulus_pa"] == pytest.approx(veda["Estar"], rel=2e-4)
    assert a["eigenmode_alpha"][0] == pytest.approx(veda["alpha"], rel=1e-4)
    assert a["eigenmode_mu"][0] == pytest.approx(veda["mu"], rel=1e-4)
    assert a["eigenmode_beta"][0] == pytest.approx(veda["beta"], rel=1e-4)
    assert a["chi"][0] == pytest.approx(veda["Chi"]) and a["stiffnesses_n_per_m"][0] == pytest.approx(veda["Keq"])
    assert 2 * np.pi * a["scaling_frequency_hz"] == pytest.approx(veda["omega_scale"], rel=1e-12)


def test_every_engine_tool_reports_them(tmp_path):
    """The attributes survive the result file (netCDF attributes of lists of floats)."""
    ds = vedapy.run(vedapy.examples.load("am-approach-basic/1"), overrides=SHORT)
    path = tmp_path / "r.nc"
    ds.to_netcdf(path)
    import xarray as xr
    back = xr.open_dataset(path)
    assert np.allclose(back.attrs["modal_forces_n"], ds.attrs["modal_forces_n"])
    for name in ("force-distance/1", "contact-scan/1"):
        cfg = vedapy.parse(vedapy.examples.load(name))
        from vedapy.tools.common import internal_values, undriven_cantilever
        modes, forcing = undriven_cantilever(cfg.cantilever)
        assert internal_values(modes, forcing, cfg.sample)["modal_forces_n"] == [0.0]
