"""Running a sweep's runs: in this process, on a local process pool, on a Dask cluster.

Runs go out in batches (several runs per task), so that a one-second run is not dominated
by handing it out; a batch is sized from the tool's run estimate to take about
``BATCH_SECONDS``, and the batches shrink towards the end of the sweep (guided
scheduling, batch_sizes), so that the workers finish together.
The driver alone writes the store, a batch's runs together as soon as the batch is back.

Before the fan-out the driver loads the compiled numba kernels once (warm_up): it sets up
the first missing run and stops it where the tool starts integrating (every tool compiles
or loads its kernels when it builds its engine, before its progress starts). That fills
the cache (~/.cache/vedapy/numba) once, so that the workers load the kernels instead of
compiling the same ones at the same moment (parallel first compiles race on the cache and
each costs a minute), and it costs next to nothing when the kernels are already loaded.
The local pool's workers are forked from the driver after that (on Linux), so they start
with the compiled code in memory; spawned workers (macOS, Windows) warm up themselves, from
the cache, as they start.

A worker that dies (killed, out of memory) loses its batch only: the pool is made anew
and the batch's runs go out again; a run whose worker died ``MAX_LOSSES`` times is
recorded as failed. On a Dask cluster the scheduler re-runs a lost task itself (up to its
``allowed-failures``), then the batch's runs are recorded as failed.
"""
from __future__ import annotations

import math
import multiprocessing
import os
import sys
import time
import warnings
from dataclasses import dataclass

__all__ = ["Outcome", "run_one", "run_batch", "warm_up", "execute", "BATCH_SECONDS", "MAX_LOSSES"]

BATCH_SECONDS = 2.0      # aimed duration of one task (estimated)
MAX_LOSSES = 3           # times a run's worker may die before the run counts as failed


@dataclass
class Outcome:
    """What one run gave: 'done' with its Dataset, or 'failed' with the reason."""

    index: int
    status: str
    message: str = ""
    seconds: float = 0.0
    dataset: object = None


def run_one(index: int, raw: dict) -> Outcome:
    """Run one resolved config; any failure becomes a 'failed' outcome with its message."""
    from ..api import run
    from ..config.errors import ConfigError
    from ..numerics.status import SimulationError
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")      # (shown once, when the sweep was validated)
            ds = run(raw, allow_long_run=True)   # (sizes were checked for the whole sweep)
    except (ConfigError, SimulationError) as exc:
        return Outcome(index, "failed", str(exc), time.perf_counter() - t0)
    except Exception as exc:  # noqa: BLE001 - a run's failure must not stop the sweep
        return Outcome(index, "failed", f"{type(exc).__name__}: {exc}", time.perf_counter() - t0)
    return Outcome(index, "done", "", time.perf_counter() - t0, ds)


def run_batch(batch: list) -> list:
    """Run a batch of (index, raw config) pairs; their outcomes in order."""
    return [run_one(i, raw) for i, raw in batch]


class _Warmed(BaseException):
    """Raised where a run's engine is built and its integration would start (a
    BaseException, as KeyboardInterrupt: no tool's ``except Exception`` may catch it)."""


class _StopAtStart:
    """A tools.Progress that stops the run when the tool starts its progress."""

    def start(self, total, description=""):
        raise _Warmed

    def update(self, n=1):
        pass

    def close(self):
        pass

    def note(self, text):
        pass


def warm_up(index: int, raw: dict) -> Outcome | None:
    """Compile (or load) the kernels of run `raw` in this process without running it: None.
    A tool that runs without starting its progress has run whole: its Outcome; a run that
    fails while it is set up: its failed Outcome (run_one's)."""
    from ..api import run
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds = run(raw, progress=_StopAtStart(), allow_long_run=True)
    except _Warmed:
        _warm_results()
        return None
    except Exception:  # noqa: BLE001 - run_one records the failure with its message
        return run_one(index, raw)
    return Outcome(index, "done", "", time.perf_counter() - t0, ds)


def _warm_results() -> None:
    """What building a result does once per process: xarray looks up its duck-array
    modules (importing dask.array where dask is installed: ~0.7 s) the first time it wraps
    an array; done here, before the fork, and not in each worker."""
    import numpy as np
    import xarray as xr
    xr.Variable(("x",), np.zeros(1))


def _warm_worker(raw: dict) -> None:
    """Pool initializer of a spawned worker: imports and kernels loaded once, at its start."""
    warm_up(-1, raw)


def batch_sizes(plan, pending: list, workers: int, given: int | None) -> list:
    """The sizes of the batches `pending` goes out in: `given` each, or (default) about
    BATCH_SECONDS of estimated runs each, shrinking to one run as the end nears (at most
    1/(2 workers) of what is left: guided scheduling, so no worker is left with a long
    batch while the others idle)."""
    n = len(pending)
    if given is not None:
        size = max(1, int(given))
        return [min(size, n - j) for j in range(0, n, size)]
    est = [plan.runs[i].seconds for i in pending]
    est = [s for s in est if math.isfinite(s) and s > 0]
    per_run = sum(est) / len(est) if est else 1.0
    by_time = max(1, int(BATCH_SECONDS / per_run))
    sizes, left = [], n
    while left:
        size = max(1, min(by_time, left // (2 * max(workers, 1))))
        sizes.append(size)
        left -= size
    return sizes


def _batches(plan, pending: list, sizes: list) -> list:
    out, j = [], 0
    for size in sizes:
        out.append([(i, plan.runs[i].raw) for i in pending[j:j + size]])
        j += size
    return out


def default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):      # pragma: no cover - not Linux
        return os.cpu_count() or 1


def execute(plan, pending: list, record, *, workers: int | None = None, scheduler=None,
            batch: int | None = None, started=None) -> None:
    """Run the `pending` runs (indices into plan.runs), calling ``record(outcomes)`` in the
    driver with the outcomes of each batch as it comes back, and ``started()`` before any
    outcome: serially before the first run, on a pool or cluster once the runs are out, so
    that the driver makes the store while the first batches run (called again where a pool
    is made anew: it must do its work once)."""
    started = started or (lambda: None)
    if not pending:
        started()
        return
    workers = default_workers() if workers is None else int(workers)
    if scheduler is None and workers <= 1:
        started()
        for i in pending:
            record([run_one(i, plan.runs[i].raw)])
        return
    # warm-up: the kernels compiled (or loaded) here once for everyone
    first = warm_up(pending[0], plan.runs[pending[0]].raw)
    rest = pending
    if first is not None:
        started()
        record([first])
        rest = pending[1:]
    if not rest:
        started()
        return
    if scheduler is not None:
        _on_dask(plan, rest, record, scheduler, batch, started)
    else:
        _on_pool(plan, rest, record, workers, batch, started)


def _context():
    # fork: the workers start with the driver's compiled kernels; elsewhere (macOS,
    # Windows) they load them from the cache the warm-up filled
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("fork" if "fork" in methods and sys.platform == "linux" else "spawn")


def _on_pool(plan, pending: list, record, workers: int, batch: int | None, started) -> None:
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool
    todo = _batches(plan, pending, batch_sizes(plan, pending, workers, batch))
    losses: dict = {}
    context = _context()
    init = {} if context.get_start_method() == "fork" else {
        "initializer": _warm_worker, "initargs": (plan.runs[pending[0]].raw,)}
    while todo:
        with ProcessPoolExecutor(max_workers=min(workers, len(todo)), mp_context=context, **init) as pool:
            futures = {pool.submit(run_batch, b): b for b in todo}
            todo = []
            started()
            for f in as_completed(futures):
                try:
                    outcomes = f.result()
                except BrokenProcessPool:       # a worker died: every unfinished batch comes here
                    todo += _lost(futures[f], losses, record)
                    continue
                record(outcomes)


def _lost(b: list, losses: dict, record) -> list:
    """The runs of a batch whose worker died: out again one by one, or failed."""
    again = []
    for i, raw in b:
        losses[i] = losses.get(i, 0) + 1
        if losses[i] >= MAX_LOSSES:
            record([Outcome(i, "failed", f"the worker process running it died {losses[i]} times "
                            "(killed, or out of memory)")])
        else:
            again.append([(i, raw)])
    return again


def _on_dask(plan, pending: list, record, scheduler, batch: int | None, started) -> None:
    from distributed import Client, as_completed
    own = not isinstance(scheduler, Client)
    client = Client(scheduler) if own else scheduler
    try:
        workers = max(1, sum(w.get("nthreads", 1) for w in client.scheduler_info()["workers"].values()))
        batches = _batches(plan, pending, batch_sizes(plan, pending, workers, batch))
        futures = {client.submit(run_batch, b, pure=False): b for b in batches}
        started()
        for f in as_completed(list(futures)):
            b = futures[f]
            try:
                outcomes = f.result()
            except Exception as exc:  # noqa: BLE001 - KilledWorker and kin: the task was lost
                outcomes = [Outcome(i, "failed", f"the Dask task running it was lost: "
                                    f"{type(exc).__name__}: {exc}") for i, _ in b]
            record(outcomes)
    finally:
        if own:
            client.close()
