"""Throughput of ``vedapy sweep`` on the local process pool against the same sweep serial.

A sweep of short am-approach-basic/1 runs (a 14 nm approach at 200 nm/s with its
transient: about 1 s a run warm) over sample.youngs_modulus, run serially in this process
(workers=1) and on the pool (workers = every core), each after a warm-up run that loads the
compiled kernels, so both time the same steady state. Prints runs per second of each and
their ratio (the issue's target on a 2-core machine: >= 1.8). The two Datasets must be
equal bit for bit (checked).

It also prints the sweep machinery's own cost, measured serially (less sensitive to a
loaded machine than the ratio): a sweep's wall time less the sum of its runs' wall times,
for a sweep of 2 runs and one of `--runs`, split into a fixed cost per sweep (planning,
making the store, loading the results) and a cost per run (its config, its store writes);
and the pool's: its wall time less its runs' wall times over the workers (what the
machinery, the fork and an uneven end cost; a loaded machine slows the runs, not this).

    python benchmarks/bench_parameter_sweep.py [--runs 24] [--workers N] [--repeat 1] [--json out.json]

Timings need an otherwise idle machine: check the load averages printed (before and after).
"""
from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

import vedapy


def config() -> dict:
    cfg = vedapy.examples.load("am-approach-basic/1")
    cfg["approach"].update(z_start="30 nm", z_end="16 nm", velocity="200 nm/s")
    cfg["simulation"]["points"] = 50
    cfg["simulation"].pop("points_per_cycle")
    cfg.pop("output", None)
    return cfg


def timed_sweep(runs: int, workers: int):
    vary = {"sample.youngs_modulus": f"1:10:{runs} GPa"}
    t = time.perf_counter()
    ds = vedapy.sweep(config(), vary, workers=workers)
    return time.perf_counter() - t, ds


def overhead(seconds: float, ds) -> float:
    """The sweep's wall time not spent in its runs."""
    return seconds - float(ds.run_seconds.sum())


def assert_same(serial, pooled) -> None:
    for name in serial.data_vars:
        if name != "run_seconds":
            assert np.array_equal(serial[name].values, pooled[name].values) if serial[name].dtype.kind not in "fc" \
                else serial[name].values.tobytes() == pooled[name].values.tobytes(), name


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=24)
    p.add_argument("--workers", type=int, default=None)
    p.add_argument("--repeat", type=int, default=1, help="time each sweep this many times (the best counts)")
    p.add_argument("--json", help="write the numbers here")
    a = p.parse_args()
    from vedapy.sweep.execute import default_workers
    workers = a.workers or default_workers()
    load_before = os.getloadavg()
    print(f"load average {load_before}, {workers} workers, {a.runs} runs")
    vedapy.run(config())                                    # warm: kernels loaded in this process
    small = min(timed_sweep(2, 1) for _ in range(a.repeat))
    t_serial, t_pool, o_pool = float("inf"), float("inf"), float("inf")
    for _ in range(a.repeat):                               # interleaved: the same load for both
        t, serial = timed_sweep(a.runs, 1)
        t_serial = min(t_serial, t)
        t, pooled = timed_sweep(a.runs, workers)
        t_pool = min(t_pool, t)
        o_pool = min(o_pool, t - float(pooled.run_seconds.sum()) / workers)
        assert_same(serial, pooled)
    per_run = float(serial.run_seconds.mean())
    o_small, o_big = overhead(small[0], small[1]), overhead(t_serial, serial)
    o_run = (o_big - o_small) / (a.runs - 2)
    o_fixed = o_small - 2 * o_run
    load_after = os.getloadavg()
    out = {"runs": a.runs, "workers": workers, "seconds_per_run": per_run, "serial_s": t_serial,
           "pool_s": t_pool, "serial_runs_per_s": a.runs / t_serial, "pool_runs_per_s": a.runs / t_pool,
           "ratio": t_serial / t_pool, "overhead_serial_s": o_big, "overhead_per_sweep_s": o_fixed,
           "overhead_per_run_s": o_run, "overhead_pool_s": o_pool, "load_average_before": load_before,
           "load_average_after": load_after}
    print(f"a run: {per_run:.2f} s; serial {t_serial:.1f} s ({a.runs / t_serial:.2f} runs/s), pool "
          f"{t_pool:.1f} s ({a.runs / t_pool:.2f} runs/s): ratio {t_serial / t_pool:.2f}")
    print(f"sweep overhead (serial, outside the runs): {o_big:.2f} s for {a.runs} runs = "
          f"{o_fixed:.2f} s per sweep + {1e3 * o_run:.0f} ms per run")
    print(f"pool overhead (wall time less the runs' over {workers} workers): {o_pool:.2f} s; a pool run: "
          f"{float(pooled.run_seconds.mean()):.2f} s")
    print(f"load average after: {load_after}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(out, f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
