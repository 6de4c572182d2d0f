"""Throughput of ``vedapy sweep`` on the local process pool against the same sweep serial.

A sweep of short am-approach-basic/1 runs (a 14 nm approach at 200 nm/s with its
transient: about 1 s a run warm) over sample.youngs_modulus, run serially in this process
(workers=1) and on the pool (workers = every core), each after a warm-up run that loads the
compiled kernels, so both time the same steady state. Prints runs per second of each and
their ratio (the issue's target on a 2-core machine: >= 1.8). The two Datasets must be
equal bit for bit (checked).

    python benchmarks/bench_parameter_sweep.py [--runs 24] [--workers N] [--json out.json]

Timings need an otherwise idle machine: check the load average printed first.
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


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=24)
    p.add_argument("--workers", type=int, default=None)
    p.add_argument("--json", help="write the numbers here")
    a = p.parse_args()
    from vedapy.sweep.execute import default_workers
    workers = a.workers or default_workers()
    print(f"load average {os.getloadavg()}, {workers} workers, {a.runs} runs")
    vary = {"sample.youngs_modulus": f"1:10:{a.runs} GPa"}
    vedapy.run(config())                                    # warm: kernels loaded in this process
    t = time.perf_counter()
    serial = vedapy.sweep(config(), vary, workers=1)
    t_serial = time.perf_counter() - t
    t = time.perf_counter()
    pooled = vedapy.sweep(config(), vary, workers=workers)
    t_pool = time.perf_counter() - t
    for name in serial.data_vars:
        if name != "run_seconds":
            assert np.array_equal(serial[name].values, pooled[name].values) if serial[name].dtype.kind not in "fc" \
                else serial[name].values.tobytes() == pooled[name].values.tobytes(), name
    per_run = float(serial.run_seconds.mean())
    out = {"runs": a.runs, "workers": workers, "seconds_per_run": per_run, "serial_s": t_serial,
           "pool_s": t_pool, "serial_runs_per_s": a.runs / t_serial, "pool_runs_per_s": a.runs / t_pool,
           "ratio": t_serial / t_pool, "load_average": os.getloadavg()}
    print(f"a run: {per_run:.2f} s; serial {t_serial:.1f} s ({a.runs / t_serial:.2f} runs/s), pool "
          f"{t_pool:.1f} s ({a.runs / t_pool:.2f} runs/s): ratio {t_serial / t_pool:.2f}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(out, f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
