"""Parameter studies: ``vedapy.sweep(config, vary={...})`` and ``vedapy sweep``.

Many runs of one config with some keys varied, on a local process pool (the default, all
cores) or a Dask cluster, into one labelled Dataset: the sweep axes as dimensions beside
each run's own, written run by run into a Zarr store that a later call with the same
arguments resumes (it runs only the missing runs). See values.py for the value syntax,
plan.py for designs and run keys, store.py for the store's layout, execute.py for how
runs are handed out.
"""
from __future__ import annotations

import sys
import tempfile
import warnings
from pathlib import Path

from .plan import DESIGNS, Plan, plan_sweep
from .store import STATUS_FAILED, STATUS_MISSING, SweepStore, is_sweep_store, load_store

__all__ = ["sweep", "sweep_into", "plan_sweep", "run_config", "DESIGNS", "Plan", "is_sweep_store", "load_store"]


class _Bar:
    """Progress of a sweep in runs: done, failed, remaining and the ETA (tqdm), or the
    calls of a tools.Progress given by the caller."""

    def __init__(self, progress, total: int, done: int, failed: int, auto: bool = True, **options):
        self.sink, self.bar = None, None
        self.failed, self.done = failed, done
        if progress is True:
            if auto:
                from tqdm.auto import tqdm
            else:
                from tqdm import tqdm
            tqdm.monitor_interval = 0      # (no monitor thread: the pool's workers are forked)
            self.bar = tqdm(total=total, initial=done + failed, desc="sweep", unit="run",
                            bar_format="{l_bar}{bar}| {n_fmt}/{total_fmt} runs [{elapsed}<{remaining}"
                                       "{postfix}]", **options)
            self._postfix()
        elif progress not in (None, False):
            from ..api import progress_sink
            self.sink = progress_sink(progress)
            self.sink.start(total, "sweep")
            if done + failed:
                self.sink.update(done + failed)

    def _postfix(self):
        if self.bar is not None:
            self.bar.set_postfix_str(f"done {self.done}, failed {self.failed}, "
                                     f"remaining {self.bar.total - self.done - self.failed}", refresh=False)

    def update(self, status: str):
        if status == "done":
            self.done += 1
        else:
            self.failed += 1
        if self.bar is not None:
            self._postfix()
            self.bar.update(1)
        elif self.sink is not None:
            self.sink.update(1)

    def close(self):
        if self.bar is not None:
            self.bar.close()
        elif self.sink is not None:
            self.sink.close()


def sweep(config, vary: dict, *, zip=(), design: str = "grid", samples: int | None = None,
          seed: int = 0, overrides=(), store=None, workers: int | None = None, scheduler=None,
          batch: int | None = None, retry_failed: bool = False, overwrite: bool = False,
          progress=None, allow_long_run: bool = False):
    """Run a parameter study and return its results as one Dataset.

    Parameters
    ----------
    config : str | Path | dict | ParsedConfig
        The base config, as for vedapy.run.
    vary : dict
        ``{"section.key": values}``; values as a string (``"1,5,10 GPa"``, ``"100:500:5"``
        linear, ``"1:100:3:log"`` log; ``"start:stop"`` for random/LHS designs) or a list
        (numbers in the key's GUI unit, or strings with units).
    zip : sequence of key groups
        Keys that step together along one dimension (``[("sample.youngs_modulus",
        "sample.poisson")]``); the others are crossed.
    design : 'grid' | 'random' | 'lhs'
        'grid' crosses (and zips) the value lists; 'random' and 'lhs' (Latin hypercube)
        draw `samples` points in the keys' ranges with `seed`.
    seed : int
        Seed of a drawn design and of the runs' noise (each run's noise.seed is derived
        from it and the run's config, and stored in ``noise_seed``).
    overrides : str or sequence of str
        ``"section.key=value"`` changes of the base config.
    store : str | Path, optional
        The Zarr store (a folder ``.zarr``) written run by run; calling again with the same
        arguments resumes it (only the missing runs run). None: a temporary store.
    workers : int, optional
        Local worker processes (default: every core this process may use; 1 runs serially
        in this process).
    scheduler : str or distributed.Client, optional
        A Dask scheduler address (``"tcp://host:8786"``) or client: runs go to its workers.
    batch : int, optional
        Runs per task (default: about 2 s of runs per task, from the tool's estimate).
    retry_failed : bool
        Run again the runs a previous call recorded as failed.
    overwrite : bool
        Replace an existing store (also one written by another sweep).
    progress : bool or Progress
        True: a bar with done / failed / remaining runs and the ETA.
    allow_long_run : bool
        Allow runs estimated to be long or large (as vedapy.run's).

    Returns
    -------
    xarray.Dataset
        Sweep axes as dimensions before each run's own; ``run_status`` (1 done, 2 failed,
        0 not run), ``run_message``, ``run_key``, ``run_seconds``; the base config and the
        design in the attributes ``config`` and ``sweep``.

    Raises
    ------
    ConfigError
        Before any run: an unknown key, a value of the wrong unit or out of range, an
        empty range, zipped lists of different lengths, a store written by another sweep.
    """
    plan = plan_sweep(config, vary, zip=zip, design=design, samples=samples, seed=seed,
                      overrides=overrides, allow_long_run=allow_long_run)
    for w in plan.warnings:
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    if store is None:
        with tempfile.TemporaryDirectory(prefix="vedapy-sweep-") as tmp:
            return sweep_into(plan, Path(tmp) / "sweep.zarr", workers=workers, scheduler=scheduler,
                              batch=batch, progress=progress)
    return sweep_into(plan, store, workers=workers, scheduler=scheduler, batch=batch,
                      retry_failed=retry_failed, overwrite=overwrite, progress=progress)


def sweep_into(plan, path, *, workers=None, scheduler=None, batch=None, retry_failed=False,
               overwrite=False, progress=None, bar_options=None):
    """Run a validated plan (plan_sweep) into the store at `path`; the loaded results.

    A new store is made while the first batches run (execute's `started`), not before."""
    from .execute import execute
    path = Path(path)
    st = SweepStore.existing(path, plan, overwrite=overwrite)
    if st is None:
        pending, done, failed = [r.index for r in plan.runs], 0, 0
    else:
        status = st.status()
        pending = [r.index for r in plan.runs if status[r.position] == STATUS_MISSING
                   or (retry_failed and status[r.position] == STATUS_FAILED)]
        done = int((status == 1).sum())
        failed = 0 if retry_failed else int((status == STATUS_FAILED).sum())
    bar = _Bar(progress, len(plan.runs), done, failed, **(bar_options or {}))

    expecting = False

    def started():
        nonlocal st, expecting
        if st is None:
            st = SweepStore.create(path, plan)
        if not expecting:
            st.expect(pending)
            expecting = True

    def record(outcomes):
        started()
        for word in st.write_many(outcomes):
            bar.update(word)
    try:
        execute(plan, pending, record, workers=workers, scheduler=scheduler, batch=batch,
                started=started)
    finally:
        bar.close()
    started()
    st.finish()
    return st.load()


def run_config(results, **point) -> dict:
    """The resolved config of one run of a sweep (to rerun it alone with vedapy.run):
    ``run_config(ds, youngs_modulus=5e9, Q=200)`` or ``run_config(ds, design_point=3)``
    picks the run by its coordinates (exact values, SI)."""
    import tomllib
    import json
    from .plan import set_key
    ds = results
    info = json.loads(ds.attrs["sweep"])
    sel = ds.sel(point) if point else ds
    if sel["run_key"].ndim:
        raise ValueError(f"run_config: give a value for every sweep dimension ({', '.join(info['dims'])}) "
                         "to pick one run")
    raw = tomllib.loads(ds.attrs["config"])
    by_name = {name: key for key, name in info["keys"].items()}
    for name, key in by_name.items():
        value = sel[name].item()
        unit = ds[name].attrs.get("units")
        set_key(raw, key, f"{value!r} {unit}" if unit and unit != "1" and isinstance(value, float)
                else value)
    if "noise_seed" in ds and int(sel["noise_seed"]) >= 0:
        set_key(raw, "noise.seed", int(sel["noise_seed"]))
    return raw


class _CallableModule(type(sys.modules[__name__])):
    """``vedapy.sweep`` is this package and the function at once: ``vedapy.sweep(config,
    vary=...)`` runs a sweep, ``vedapy.sweep.run_config`` etc. are its helpers (the
    import system binds the package to the name ``vedapy.sweep`` whenever it is imported,
    so the package itself must be the callable)."""

    def __call__(self, *args, **kwargs):
        return sweep(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
