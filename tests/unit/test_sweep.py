"""vedapy sweep: designs, validation, the store, pool / Dask / serial equality, resume after
SIGKILL, failed runs (short am-approach-basic/1 runs: 0.1 s each once compiled)."""
from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import tomli_w

import vedapy
from vedapy.config.errors import ConfigError
from vedapy.sweep import plan_sweep, run_config
from vedapy.sweep.plan import derived_seed
from vedapy.sweep.values import Range, parse_spec

REPO = Path(__file__).resolve().parents[2]
VARY = {"sample.youngs_modulus": "1,5 GPa", "cantilever.Q": "100:300:3"}
TIMING = ("run_seconds",)      # the only values that differ between equal sweeps


def short_config() -> dict:
    cfg = vedapy.examples.load("am-approach-basic/1")
    cfg["approach"].update(z_start="30 nm", z_end="29 nm", velocity="2000 nm/s")
    cfg["simulation"]["points"] = 5
    cfg["simulation"].pop("points_per_cycle")
    cfg.pop("output", None)
    return cfg


def assert_same(a, b):
    """Two sweep Datasets equal bit for bit (wall times aside)."""
    assert set(a.variables) == set(b.variables)
    for name in a.variables:
        if name in TIMING:
            continue
        x, y = a[name].values, b[name].values
        if x.dtype.kind in "fc":
            assert np.array_equal(x, y, equal_nan=True), name
            assert x.tobytes() == y.tobytes(), name
        else:
            assert (x == y).all(), name
    assert {k: v for k, v in a.attrs.items()} == {k: v for k, v in b.attrs.items()}


@pytest.fixture(scope="module")
def pooled(tmp_path_factory):
    """The 2 x 3 crossed sweep on the local pool (2 workers, one run per task)."""
    store = tmp_path_factory.mktemp("sweep") / "pool.zarr"
    return vedapy.sweep(short_config(), VARY, store=store, workers=2, batch=1), store


# -- values and designs -------------------------------------------------------------------

def test_value_syntax():
    assert parse_spec("k", "1,5,10 GPa").items == ("1 GPa", "5 GPa", "10 GPa")
    assert parse_spec("k", "1 GPa, 500 MPa").items == ("1 GPa", "500 MPa")
    assert parse_spec("k", "dmt,hertz").items == ("dmt", "hertz")
    assert parse_spec("k", "100:500:5").range == Range(100, 500, 5, False)
    assert parse_spec("k", "1:100:3:log GPa").range == Range("1 GPa", "100 GPa", 3, True)
    assert parse_spec("k", "1 GPa:2 GPa").range == Range("1 GPa", "2 GPa", None, False)
    assert parse_spec("k", [1, "2 nm"]).items == (1, "2 nm")


def test_ranges_and_zip_resolve_to_si_coordinates():
    plan = plan_sweep(short_config(), {"cantilever.Q": "100:500:5", "sample.youngs_modulus": "1:100:3:log GPa",
                                       "sample.poisson": "0.2,0.3,0.4"},
                      zip=[("sample.youngs_modulus", "sample.poisson")])
    assert plan.dims == ("Q", "youngs_modulus") and plan.shape == (5, 3)
    assert np.array_equal(plan.coords["cantilever.Q"], [100, 200, 300, 400, 500])
    np.testing.assert_allclose(plan.coords["sample.youngs_modulus"], [1e9, 1e10, 1e11], rtol=1e-14)
    assert plan.units == {"cantilever.Q": "1", "sample.youngs_modulus": "Pa", "sample.poisson": "1"}
    assert len(plan.runs) == 15 and len({r.key for r in plan.runs}) == 15
    # the same group as the command line gives it (--zip KEY1,KEY2), and as its bare keys
    for zip in (["sample.youngs_modulus,sample.poisson"], ("sample.youngs_modulus", "sample.poisson"),
                "sample.youngs_modulus, sample.poisson"):
        again = plan_sweep(short_config(), {"cantilever.Q": "100:500:5", "sample.youngs_modulus":
                                            "1:100:3:log GPa", "sample.poisson": "0.2,0.3,0.4"}, zip=zip)
        assert again.dims == plan.dims and [r.key for r in again.runs] == [r.key for r in plan.runs]


def test_latin_hypercube_is_seeded_and_stratified():
    vary = {"sample.youngs_modulus": "1:10 GPa", "cantilever.Q": "100:1000:log"}
    a = plan_sweep(short_config(), vary, design="lhs", samples=8, seed=3)
    b = plan_sweep(short_config(), vary, design="lhs", samples=8, seed=3)
    c = plan_sweep(short_config(), vary, design="lhs", samples=8, seed=4)
    assert a.dims == ("design_point",)
    e, q = a.coords["sample.youngs_modulus"], a.coords["cantilever.Q"]
    assert np.array_equal(e, b.coords["sample.youngs_modulus"]) and not np.array_equal(
        e, c.coords["sample.youngs_modulus"])
    # one point in each eighth of each range (Q's in log)
    assert sorted(np.floor((e - 1e9) / 9e9 * 8).astype(int)) == list(range(8))
    assert sorted(np.floor(np.log10(q / 100) * 8).astype(int)) == list(range(8))


def test_noise_seeds_are_derived_per_run():
    cfg = vedapy.examples.load("am-scan-basic/1")
    plan = plan_sweep(cfg, {"sample.youngs_modulus": "1,2 GPa"}, seed=7)
    seeds = [r.noise_seed for r in plan.runs]
    assert None not in seeds and len(set(seeds)) == 2
    for r in plan.runs:          # the run's config carries it; the same sweep seed gives it again
        assert r.raw["noise"]["seed"] == r.noise_seed
        rest = {k: v for k, v in r.raw["noise"].items() if k != "seed"}
        from vedapy.config.load import dumps_toml
        assert r.noise_seed == derived_seed(7, dumps_toml({**r.raw, "noise": rest}))
    other = plan_sweep(cfg, {"sample.youngs_modulus": "1,2 GPa"}, seed=8)
    assert not set(seeds) & {r.noise_seed for r in other.runs}


# -- bad input: one clear error before any run ----------------------------------------------

@pytest.mark.parametrize("vary, kw, match", [
    ({"cantilever.QQ": "1,2"}, {}, r"cantilever\.QQ: unknown key \(did you mean 'Q'\?\)"),
    ({"sample.youngs_modulus": "1,5 nm"}, {}, r"sample\.youngs_modulus = '1 nm' .*is a length, expected a "
                                              r"modulus or pressure in GPa"),
    ({"sample.youngs_modulus": "1,-5 GPa"}, {}, r"value 2 of 2\): sample\.youngs_modulus = -5 GPa is out of "
                                                r"range: allowed > 0 GPa"),
    ({"cantilever.Q": "100:300:0"}, {}, r"cantilever\.Q=100:300:0: the range is empty \(n = 0\)"),
    ({"cantilever.Q": "100:100:3"}, {}, r"the range is empty \(start = stop\)"),
    ({"sample.poisson": "0:0.3:3:log"}, {}, r"a log range needs start and stop of the same sign"),
    ({"cantilever.Q": "100:300"}, {}, r"a range on a grid needs the number of values"),
    ({"cantilever.Q": "1,2", "sample.poisson": "0.1,0.2,0.3"}, {"zip": [("cantilever.Q", "sample.poisson")]},
     r"cantilever\.Q has 2, sample\.poisson has 3"),
    ({"cantilever.Q": "1,2"}, {"design": "lhs", "samples": 4}, r"a lhs design draws from ranges"),
    ({"cantilever.Q": "1:2"}, {"design": "random"}, r"samples = None: a random design needs"),
    ({"cantilever.Q": "1,2"}, {"zip": [("cantilever.Q", "cantilever.k")]}, r"'cantilever\.k' is not a varied key"),
])
def test_bad_input_is_one_clear_error(vary, kw, match):
    with pytest.raises(ConfigError, match=match):
        plan_sweep(short_config(), vary, **kw)


def test_a_store_of_another_sweep_is_refused_before_any_run(pooled, tmp_path):
    ds, store = pooled
    before = (store / "run_status" / "zarr.json").stat().st_mtime_ns
    other = short_config()
    other["cantilever"]["k"] = "41 N/m"
    with pytest.raises(ConfigError, match=r"written by another config \(another base config\).*--overwrite"):
        vedapy.sweep(other, VARY, store=store, workers=1)
    with pytest.raises(ConfigError, match=r"another design"):
        vedapy.sweep(short_config(), {**VARY, "cantilever.Q": "100:300:4"}, store=store, workers=1)
    assert (store / "run_status" / "zarr.json").stat().st_mtime_ns == before
    assert (ds.run_status == 1).all()


# -- the results ---------------------------------------------------------------------------

def test_crossed_sweep_equals_the_individual_runs(pooled):
    ds, _ = pooled
    assert ds.amplitude.dims == ("youngs_modulus", "Q", "z")
    assert ds.youngs_modulus.attrs["key"] == "sample.youngs_modulus" and ds.youngs_modulus.attrs["units"] == "Pa"
    assert all("units" in ds[v].attrs for v in ds.variables if ds[v].dtype.kind in "fiu")
    assert json.loads(ds.attrs["sweep"])["vary"] == VARY and "[cantilever]" in ds.attrs["config"]
    for e, e_text in ((1e9, "1 GPa"), (5e9, "5 GPa")):
        for q in (100.0, 200.0, 300.0):
            # as a user reruns one point: the base config with the point's values set
            one = vedapy.run(short_config(), overrides=[f"sample.youngs_modulus={e_text}", f"cantilever.Q={q}"])
            point = ds.sel(youngs_modulus=e, Q=q)
            for name in one.data_vars:
                assert one[name].values.tobytes() == point[name].values.tobytes(), name
            # each run's own Z (the coordinate z is the first run's; they differ in the last bits)
            own = point["run_z"] if "run_z" in ds else ds.z
            assert one.z.values.tobytes() == own.values.tobytes()
    again = vedapy.run(run_config(ds, youngs_modulus=5e9, Q=200.0))
    assert again.amplitude.values.tobytes() == ds.amplitude.sel(youngs_modulus=5e9, Q=200.0).values.tobytes()


def test_the_store_opens_with_xarray_as_the_returned_dataset(pooled):
    import xarray as xr
    ds, store = pooled
    with xr.open_zarr(store, consolidated=False) as opened:
        assert set(ds.coords) <= set(opened.coords) and set(ds.data_vars) <= set(opened.data_vars)
        for name in ds.variables:
            x, y = ds[name], opened[name].load()
            assert x.dims == y.dims and x.attrs == y.attrs, name
            if x.dtype.kind in "fc":
                assert x.values.tobytes() == y.values.tobytes(), name
            else:
                assert [str(v) for v in x.values.ravel()] == [str(v) for v in y.values.ravel()], name
            if name not in ds.indexes:       # one chunk per run: the sweep dims in ones
                sweep_dims = [d for d in x.dims if d in ("youngs_modulus", "Q")]
                assert opened[name].encoding["chunks"][:len(sweep_dims)] == (1,) * len(sweep_dims), name
        assert {k: v for k, v in opened.attrs.items() if k not in ("template", "has_template")} == ds.attrs


def test_a_new_store_holds_the_plan_before_any_run(tmp_path):
    import xarray as xr
    from vedapy.sweep.store import SweepStore
    plan = plan_sweep(vedapy.examples.load("am-scan-basic/1"), {"sample.youngs_modulus": "1:10 GPa"},
                      design="lhs", samples=3, seed=5)
    SweepStore.open(tmp_path / "s.zarr", plan)
    with xr.open_zarr(tmp_path / "s.zarr", consolidated=False) as st:
        assert st.run_status.dims == ("design_point",) and (st.run_status == 0).all()
        assert st.design_point.dtype == np.int64 and list(st.design_point.values) == [0, 1, 2]
        assert list(st.noise_seed.values) == [r.noise_seed for r in plan.runs]
        assert [str(k) for k in st.run_key.values] == [r.key for r in plan.runs]
        np.testing.assert_array_equal(st.youngs_modulus.values, plan.coords["sample.youngs_modulus"])
        assert st.youngs_modulus.attrs["units"] == "Pa" and np.isnan(st.run_seconds.values).all()
        assert st.attrs["status"] == "incomplete"


def test_the_first_run_in_plan_order_makes_the_run_variables_whatever_order_runs_finish(tmp_path):
    import xarray as xr
    from vedapy.sweep.execute import Outcome
    from vedapy.sweep.store import SweepStore
    plan = plan_sweep(short_config(), {"cantilever.Q": "100:400:4"})

    def result(i):            # each run's own z differs (in the last bits, in real runs)
        return xr.Dataset({"a": ("z", np.arange(3.0) + i, {"units": "m"}),
                           "label": ("z", np.array(["p", "q", "r"], dtype=object))},
                          coords={"z": ("z", np.array([1.0, 2.0, 3.0]) + i / 10, {"units": "m"})})
    st = SweepStore.open(tmp_path / "s.zarr", plan)
    st.expect([0, 1, 2, 3])
    assert st.write_many([Outcome(2, "done", "", 1.0, result(2))]) == []            # held back
    assert st.write_many([Outcome(0, "failed", "no")]) == ["failed"]
    assert st.write_many([Outcome(3, "done", "", 1.0, result(3))]) == []
    assert sorted(st.write_many([Outcome(1, "done", "", 1.0, result(1))])) == ["done"] * 3
    ds = st.load()
    assert list(ds.run_status.values) == [2, 1, 1, 1]
    np.testing.assert_array_equal(ds.z.values, result(1).z.values)       # run 1's: the first done
    np.testing.assert_array_equal(ds.run_z.values[3], result(3).z.values)
    assert ds.label.values[2].tolist() == ["p", "q", "r"] and np.isnan(ds.a.values[0]).all()


def test_warm_up_sets_up_a_run_without_running_it_and_batches_shrink(monkeypatch):
    from vedapy.engine.loop import afm_integrate_explicit
    from vedapy.sweep import execute
    from vedapy.sweep.execute import batch_sizes, warm_up
    cfg = short_config()
    plan = plan_sweep(cfg, {"cantilever.Q": "100:300:3"})
    raw = plan.runs[0].raw
    cannot_run = {**raw, "simulation": {**raw["simulation"], "max_steps": 1}}
    assert execute.run_one(0, cannot_run).status == "failed"      # a step budget of 1 stops it
    calls = []
    real = execute.run_one
    monkeypatch.setattr(execute, "run_one", lambda i, raw: calls.append(i) or real(i, raw))
    assert warm_up(0, raw) is None and warm_up(0, cannot_run) is None and calls == []   # nothing integrated
    assert afm_integrate_explicit.signatures
    sizes = batch_sizes(plan, list(range(3)), 2, None)
    assert sum(sizes) == 3
    many = plan_sweep(cfg, {"cantilever.Q": "100:300:40"})
    sizes = batch_sizes(many, list(range(40)), 2, None)
    assert sum(sizes) == 40 and sizes == sorted(sizes, reverse=True) and sizes[-1] == 1 and sizes[0] > 1
    assert batch_sizes(many, list(range(40)), 2, 7) == [7] * 5 + [5]


def test_dask_local_cluster_equals_the_pool(pooled, tmp_path):
    distributed = pytest.importorskip("distributed")
    ds, _ = pooled
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        dask_ds = vedapy.sweep(short_config(), VARY, store=tmp_path / "dask.zarr", scheduler=client, batch=2)
    serial = vedapy.sweep(short_config(), VARY, workers=1)
    assert_same(dask_ds, serial)
    assert_same(serial, ds)


def test_failed_runs_are_recorded_and_not_rerun(tmp_path, monkeypatch):
    from vedapy.sweep import execute
    real = execute.run_one

    def flaky(index, raw):
        if raw["cantilever"]["Q"] == 200.0:
            return execute.Outcome(index, "failed", "simulated failure")
        return real(index, raw)
    monkeypatch.setattr(execute, "run_one", flaky)
    vary = {"cantilever.Q": "100:300:3"}
    ds = vedapy.sweep(short_config(), vary, store=tmp_path / "f.zarr", workers=1)
    assert list(ds.run_status.values) == [1, 2, 1]
    assert ds.run_message.values[1] == "simulated failure" and np.isnan(ds.amplitude.values[1]).all()
    assert ds.attrs["status"] == "complete (1 of 3 runs failed)"
    calls = []
    monkeypatch.setattr(execute, "run_one", lambda i, raw: calls.append(i) or real(i, raw))
    vedapy.sweep(short_config(), vary, store=tmp_path / "f.zarr", workers=1)
    assert calls == []                      # nothing missing: nothing run
    fixed = vedapy.sweep(short_config(), vary, store=tmp_path / "f.zarr", workers=1, retry_failed=True)
    assert calls == [1] and (fixed.run_status == 1).all() and fixed.run_message.values[1] == ""


def _status(store: Path) -> np.ndarray | None:
    import zarr
    try:
        return np.asarray(zarr.open_group(str(store), mode="r")["run_status"][...])
    except Exception:  # noqa: BLE001 - not created yet
        return None


def _children(pid: int) -> list:
    try:
        return [int(c) for c in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]
    except OSError:
        return []


def test_sigkill_of_a_worker_and_of_the_driver_then_resume_equals_an_uninterrupted_sweep(tmp_path):
    # runs long enough (0.1 to 0.3 s each) that the kills land while runs are missing
    slow = short_config()
    slow["approach"]["velocity"] = "100 nm/s"
    cfg = tmp_path / "short.toml"
    cfg.write_text(tomli_w.dumps(slow))
    vary = VARY
    args = [str(cfg)] + [a for k, v in vary.items() for a in ("--vary", f"{k}={v}")] + [
        "-o", str(tmp_path / "k.zarr"), "--workers", "2", "--batch", "1", "-q"]
    env = {**os.environ, "PYTHONPATH": str(REPO / "src")}
    proc = subprocess.Popen([sys.executable, "-m", "vedapy.cli", "sweep", *args], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    store, killed_worker, deadline = tmp_path / "k.zarr", False, time.monotonic() + 120
    rng = random.Random()
    try:
        while proc.poll() is None and time.monotonic() < deadline:
            st = _status(store)
            done = 0 if st is None else int((st != 0).sum())
            if done >= 1 and not killed_worker and _children(proc.pid):
                os.kill(rng.choice(_children(proc.pid)), signal.SIGKILL)     # a worker
                killed_worker, mark = True, done
            elif killed_worker and done >= mark + 1:
                time.sleep(rng.uniform(0, 0.05))                             # a random moment
                break
            time.sleep(0.01)
    finally:
        children = _children(proc.pid)
        proc.kill()                                                          # the driver: SIGKILL
        proc.wait()
        for c in children:
            try:
                os.kill(c, signal.SIGKILL)
            except ProcessLookupError:
                pass
    st = _status(store)
    assert st is not None, proc.stderr.read().decode()
    assert killed_worker and (st == 0).any()             # killed while runs were missing
    from vedapy.cli import main
    assert main(["sweep", *args]) == 0                   # the same command finishes it
    resumed = vedapy.sweep.load_store(store)
    assert_same(resumed, vedapy.sweep(slow, vary, workers=1))
    assert (resumed.run_status == 1).all()


def test_cli_sweep_to_netcdf_and_plot(tmp_path, monkeypatch, capsys):
    from vedapy.cli import main
    monkeypatch.chdir(tmp_path)
    Path("short.toml").write_text(tomli_w.dumps(short_config()))
    assert main(["sweep", "short.toml", "--vary", "sample.youngs_modulus=1,5 GPa", "-o", "s.nc",
                 "--workers", "1", "-q"]) == 0
    assert "2 runs: 2 done, 0 failed" in capsys.readouterr().out
    assert Path("s.nc").is_file() and not Path("s.nc.zarr").exists()
    from vedapy.results.io import read_result
    res = read_result("s.nc")
    assert res.amplitude.dims == ("youngs_modulus", "z") and res.attrs["status"] == "complete"
    assert main(["plot", "s.nc", "-o", "s.png"]) == 0 and Path("s.png").stat().st_size > 0
    # a Zarr store read as a result writes as NetCDF too (its boolean bookkeeping as 0/1)
    assert main(["sweep", "short.toml", "--vary", "sample.youngs_modulus=1,5 GPa", "-o", "s.zarr",
                 "--workers", "1", "-q"]) == 0
    from vedapy.results.io import write_netcdf
    store = read_result("s.zarr")
    write_netcdf(store, "again.nc", store.attrs["config"])
    again = read_result("again.nc")
    assert np.array_equal(again.amplitude.values, res.amplitude.values)
    assert np.array_equal(store.amplitude.values, res.amplitude.values)
    assert main(["sweep", "short.toml", "--vary", "sample.youngs_modulus", "-o", "t.nc"]) == 2
    assert "expected KEY=VALUES" in capsys.readouterr().err
    assert main(["sweep", "short.toml", "--vary", "cantilever.Q=1,2", "-o", "short.toml"]) == 2
    assert "a Zarr store (.zarr, a folder) or a NetCDF file (.nc)" in capsys.readouterr().err
