"""Result files: NetCDF with the config inside (rerunnable), atomic writes, CSV export, CLI."""
import tomllib

import numpy as np
import pytest

import vedapy
from vedapy.cli import main
from vedapy.results.io import read_config_from_result, read_result, write_csv, write_netcdf


def point_config(**point):
    return {"tool": "single-point", "cantilever": {"k": 40, "Q": 100, "f": 350},
            "excitation": {"frequency": 350, "free_amplitude": 30},
            "point": {"z": 25, "cycles": 20, "history_cycles": 2, **point},
            "sample": {"model": "dmt", "tip_radius": 20, "youngs_modulus": 1.2,
                       "intermolecular_distance": 0.164},
            "simulation": {"transient_cycles": 50}}


def test_netcdf_round_trip_and_rerun(tmp_path):
    ds = vedapy.run(point_config())
    path = write_netcdf(ds, tmp_path / "p.nc", ds.attrs["config"])
    back = read_result(path)
    assert back.attrs["status"] == "complete" and back.attrs["vedapy_version"] == vedapy.__version__
    for name in ("amplitude", "phase", "mean_force", "force"):
        assert back[name].attrs["units"] == ds[name].attrs["units"]
        np.testing.assert_array_equal(back[name].values, ds[name].values)
    cfg = read_config_from_result(path)
    assert cfg["point"]["z"] == 25
    again = vedapy.run(path)                      # rerun from the stored config: identical
    assert float(again.amplitude) == float(ds.amplitude)
    assert not list(tmp_path.glob("*.part"))      # no temporary left behind


def test_failed_write_keeps_the_old_file(tmp_path):
    ds = vedapy.run(point_config())
    target = tmp_path / "keep.nc"
    target.write_bytes(b"user data")
    bad = ds.copy()
    bad.attrs["unserialisable"] = {"a": 1}        # netCDF cannot store a dict attribute
    with pytest.raises(Exception):
        write_netcdf(bad, target, ds.attrs["config"])
    assert target.read_bytes() == b"user data"    # nothing the user saved is lost
    assert not list(tmp_path.glob("*.part"))


def test_written_files_get_the_usual_permissions(tmp_path):
    """Result, CSV and figure files are readable as any file the user creates (0666 less
    the umask), not owner-only like the temporary file they are written to."""
    import os
    import stat
    from vedapy.results.atomic import atomic_path
    old = os.umask(0o022)
    try:
        with atomic_path(tmp_path / "f.png", suffix=".png") as tmp:
            tmp.write_bytes(b"png")
        assert stat.S_IMODE((tmp_path / "f.png").stat().st_mode) == 0o644
        os.umask(0o077)
        with atomic_path(tmp_path / "g.nc") as tmp:
            tmp.write_bytes(b"nc")
        assert stat.S_IMODE((tmp_path / "g.nc").stat().st_mode) == 0o600
    finally:
        os.umask(old)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.png", "g.nc"]


def test_csv_export_of_scalars_and_histories(tmp_path):
    ds = vedapy.run(point_config())
    files = write_csv(ds, tmp_path / "p.csv")
    assert len(files) >= 2
    text = {f.name: f.read_text() for f in files}
    assert any("amplitude [m]" in t for t in text.values())
    assert any("force [N]" in t for t in text.values())


def test_cli_run_set_plot_and_examples(tmp_path, capsys):
    cfg = tmp_path / "p.toml"
    assert main(["examples", "show", "am-approach-basic/1"]) == 0
    text = capsys.readouterr().out
    assert tomllib.loads(text)["tool"] == "am-approach-basic"
    import tomli_w
    cfg.write_text(tomli_w.dumps(point_config()))
    out = tmp_path / "r.nc"
    assert main(["run", str(cfg), "--set", "sample.youngs_modulus=\"5 GPa\"", "-o", str(out),
                 "--plot", str(tmp_path / "r.png"), "-q"]) == 0
    assert tomllib.loads(read_result(out).attrs["config"])["sample"]["youngs_modulus"] == "5 GPa"
    assert (tmp_path / "r.png").stat().st_size > 1000
    assert main(["run", str(cfg), "--set", "sample.youngs_modulus=-5", "-q"]) == 2
    assert "sample.youngs_modulus" in capsys.readouterr().err
    assert main(["models"]) == 0
    assert "dmt" in capsys.readouterr().out
