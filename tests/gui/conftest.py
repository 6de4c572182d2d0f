"""Shared fixtures of the GUI tests."""
from __future__ import annotations

import pytest

import vedapy


@pytest.fixture(scope="session")
def sweep_nc(tmp_path_factory):
    """A sweep's NetCDF export (as `vedapy sweep -o s.nc`): am-approach-basic/1 cut to 5
    points, youngs_modulus x Q (2 x 2), the run at (5 GPa, 300) failed."""
    from vedapy.results.io import write_netcdf
    from vedapy.sweep import execute
    cfg = vedapy.examples.load("am-approach-basic/1")
    cfg["approach"].update(z_start="30 nm", z_end="29 nm", velocity="2000 nm/s")
    cfg["simulation"]["points"] = 5
    cfg["simulation"].pop("points_per_cycle")
    cfg.pop("output", None)
    real = execute.run_one

    def flaky(index, raw):
        if raw["cantilever"]["Q"] == 300.0 and raw["sample"]["youngs_modulus"].startswith("5"):
            return execute.Outcome(index, "failed", "simulated failure")
        return real(index, raw)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(execute, "run_one", flaky)
        ds = vedapy.sweep(cfg, {"sample.youngs_modulus": "1,5 GPa", "cantilever.Q": "100,300"}, workers=1)
    path = tmp_path_factory.mktemp("sweep") / "study.nc"
    write_netcdf(ds, path, ds.attrs["config"], status=ds.attrs["status"])
    return path, cfg, ds
