"""Running a sweep's runs: in this process, on a local process pool, on a Dask cluster.

Runs go out in batches (several runs per task), so that a one-second run is not dominated
by handing it out; a batch is sized from the tool's run estimate to take about
``BATCH_SECONDS`` (and at most a quarter of each worker's share, so the work stays
balanced). The driver alone writes the store, a batch's runs as soon as the batch is back.

Before the fan-out the driver runs the first missing run itself: that compiles (or loads)
the numba kernels once, into the cache (~/.cache/vedapy/numba), so that the workers load
them instead of compiling the same kernels at the same moment (parallel first compiles
race on the cache and each costs a minute). The local pool's workers are forked from the
driver after that run (on Linux), so they start with the compiled code in memory.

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

__all__ = ["Outcome", "run_batch", "execute", "BATCH_SECONDS", "MAX_LOSSES"]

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


def batch_size(plan, pending: list, workers: int, given: int | None) -> int:
    if given is not None:
        return max(1, int(given))
    est = [plan.runs[i].seconds for i in pending]
    est = [s for s in est if math.isfinite(s) and s > 0]
    per_run = sum(est) / len(est) if est else 1.0
    by_time = max(1, int(BATCH_SECONDS / per_run))
    by_balance = max(1, math.ceil(len(pending) / (4 * max(workers, 1))))
    return min(by_time, by_balance)


def _batches(plan, pending: list, size: int) -> list:
    return [[(i, plan.runs[i].raw) for i in pending[j:j + size]] for j in range(0, len(pending), size)]


def default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):      # pragma: no cover - not Linux
        return os.cpu_count() or 1


def execute(plan, pending: list, record, *, workers: int | None = None, scheduler=None,
            batch: int | None = None) -> None:
    """Run the `pending` runs (indices into plan.runs), calling ``record(outcome)`` in the
    driver for each as it comes back."""
    if not pending:
        return
    workers = default_workers() if workers is None else int(workers)
    if scheduler is None and workers <= 1:
        for i in pending:
            record(run_one(i, plan.runs[i].raw))
        return
    # warm-up: the first run here compiles (or loads) the kernels once for everyone
    first = run_one(pending[0], plan.runs[pending[0]].raw)
    record(first)
    rest = pending[1:]
    if not rest:
        return
    if scheduler is not None:
        _on_dask(plan, rest, record, scheduler, batch)
    else:
        _on_pool(plan, rest, record, workers, batch)


def _context():
    # fork: the workers start with the driver's compiled kernels; elsewhere (macOS,
    # Windows) they load them from the cache the warm-up filled
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("fork" if "fork" in methods and sys.platform == "linux" else "spawn")


def _on_pool(plan, pending: list, record, workers: int, batch: int | None) -> None:
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool
    todo = _batches(plan, pending, batch_size(plan, pending, workers, batch))
    losses: dict = {}
    while todo:
        with ProcessPoolExecutor(max_workers=min(workers, len(todo)), mp_context=_context()) as pool:
            futures = {pool.submit(run_batch, b): b for b in todo}
            todo = []
            for f in as_completed(futures):
                try:
                    outcomes = f.result()
                except BrokenProcessPool:       # a worker died: every unfinished batch comes here
                    todo += _lost(futures[f], losses, record)
                    continue
                for o in outcomes:
                    record(o)


def _lost(b: list, losses: dict, record) -> list:
    """The runs of a batch whose worker died: out again one by one, or failed."""
    again = []
    for i, raw in b:
        losses[i] = losses.get(i, 0) + 1
        if losses[i] >= MAX_LOSSES:
            record(Outcome(i, "failed", f"the worker process running it died {losses[i]} times "
                           "(killed, or out of memory)"))
        else:
            again.append([(i, raw)])
    return again


def _on_dask(plan, pending: list, record, scheduler, batch: int | None) -> None:
    from distributed import Client, as_completed
    own = not isinstance(scheduler, Client)
    client = Client(scheduler) if own else scheduler
    try:
        workers = max(1, sum(w.get("nthreads", 1) for w in client.scheduler_info()["workers"].values()))
        batches = _batches(plan, pending, batch_size(plan, pending, workers, batch))
        futures = {client.submit(run_batch, b, pure=False): b for b in batches}
        for f in as_completed(list(futures)):
            b = futures[f]
            try:
                outcomes = f.result()
            except Exception as exc:  # noqa: BLE001 - KilledWorker and kin: the task was lost
                outcomes = [Outcome(i, "failed", f"the Dask task running it was lost: "
                                    f"{type(exc).__name__}: {exc}") for i, _ in b]
            for o in outcomes:
                record(o)
    finally:
        if own:
            client.close()
