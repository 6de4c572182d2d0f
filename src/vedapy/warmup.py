"""``vedapy warmup``: compile every kernel a user needs into the cache, in parallel processes.

A first run compiles what it uses (the engine's loop alone takes most of a minute) and
caches it (vedapy._numba_cache); ``vedapy warmup`` does that for everything at once, after
an install, so that no later run compiles. Each job below is one family of kernels and
runs in its own process of a pool; the jobs write into the one shared cache.

Why the engine's loops are one job, not one each: numba writes each cached file
atomically (a temporary file, then a rename), but it updates a function's index of
compiled versions by read-modify-write, without a lock. Two processes adding *different*
versions of one function at the same moment can leave an index that names a file the
other one rewrote. The loops share their helper functions (the system, the integrator's
pieces) and each may add versions of them, so they are compiled one after another in one
process; the model entries are each a function of their own (their kernels are inlined
into them) and compile beside the loops, several at a time. (One entry compiled by two
processes at once, as the force viewer's runs do for DMT, is one version written twice:
the same index, whole files.)
"""
from __future__ import annotations

import os
import time

__all__ = ["jobs", "warmup"]


def _engine() -> None:
    """The engine's loops: explicit (dop853) and implicit (radau) for the driven-cantilever
    tools, and the prescribed-path loop of the force viewer's history-dependent samples;
    each through a short run of the public API, so exactly what a run compiles."""
    import vedapy
    base = vedapy.examples.load("am-approach-basic/1")
    for method in ("dop853", "radau"):
        cfg = {k: v for k, v in base.items() if k not in ("tool", "approach", "output")}
        cfg.update(tool="single-point", point={"z": "20 nm", "cycles": 2, "history_cycles": 1},
                   simulation={"method": method, "transient_cycles": 0})
        vedapy.run(cfg)
    for name in vedapy.examples.names():
        if name.startswith("force-viewer/"):
            vedapy.run(vedapy.examples.load(name))


def _entry(kid: int) -> None:
    """One tip-sample kernel's entry (and its derivative entry, if it has internal states)."""
    from .interactions.kernels import AUX_ENTRIES, aux_entry_address, entry_address
    entry_address(kid)
    if kid in AUX_ENTRIES:
        aux_entry_address(kid)


def jobs() -> dict:
    """Name -> (function, argument) of every warmup job, the longest first."""
    from .interactions.kernel_table import KERNEL_IDS    # (every library kernel; no numba here)
    out = {"engine": (_engine, None)}
    for name, kid in sorted(KERNEL_IDS.items(), key=lambda item: item[1]):
        out[f"model {name}"] = (_entry, kid)
    return out


def _run_job(name: str) -> tuple[str, float]:
    fn, arg = jobs()[name]
    start = time.perf_counter()
    fn() if arg is None else fn(arg)
    return name, time.perf_counter() - start


def warmup(workers: int | None = None, only=None, report=print) -> float:
    """Run the warmup jobs (``only``: those named so, or a family: "model") in
    ``workers`` processes (default: the machine's cores); returns the seconds taken.
    ``report(text)`` receives a line per finished job."""
    import multiprocessing
    import sys
    from concurrent.futures import ProcessPoolExecutor, as_completed

    names = [n for n in jobs() if not only or any(n == o or n.startswith(o + " ") for o in only)]
    if not names:
        raise ValueError(f"warmup --only {' '.join(only)}: no such job; jobs: {', '.join(jobs())}")
    # at most a process per core: each compiling process holds a few hundred MB
    cores = os.cpu_count() or 1
    workers = max(1, min(workers or cores, cores, len(names)))
    # fork where it is safe (Linux; this process has not started numba): no re-import per job
    methods = multiprocessing.get_all_start_methods()
    context = multiprocessing.get_context("fork" if sys.platform == "linux" and "fork" in methods
                                          and "numba" not in sys.modules else "spawn")
    start = time.perf_counter()
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=context)
    try:
        futures = [pool.submit(_run_job, n) for n in names]
        for done, future in enumerate(as_completed(futures), 1):
            name, seconds = future.result()
            report(f"vedapy: warmup {done}/{len(names)}: {name} ({seconds:.0f} s, "
                   f"{time.perf_counter() - start:.0f} s so far)")
    except BaseException:
        # Ctrl-C (which the workers receive too) or a failed job: the jobs not started are
        # dropped; what finished stays cached (numba writes each file whole)
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown()
    return time.perf_counter() - start
