"""am-approach-steady-state against VEDA's own steady-state runs (Amp_Red_Avg_*), side by
side with the machine yardstick.

For each case: VEDA's CPU time (``user_s`` of veda-reference/<folder>/timing.json) scaled to
this machine by the yardstick timed in the same run (../shared/benchmarks/yardstick.py:
veda_now = user_s x yardstick_warm_now / 1.15), and vedapy's warm in-process time (best of
``--repeat`` after one warm-up run that compiles or loads the kernels): ``vedapy.run`` as a
whole (config parsing and the Dataset included) and the tool's solve alone. The cases are
the manual's examples (am-approach-steady-state/1-6 = VEDA's example files Amp_Red_Avg_Ex1A,
Ex4, Ex5C, Ex6D, Ex9, Ex11) and VEDA's test cases imported from their driver.xml with
``vedapy import-veda`` (the same physics with VEDA's older numerical settings: forward Euler,
up to 58,000 samples per cycle); VEDA's iteration method and ODE solver are not
reproduced (vedapy: Brent's method, adaptive Dormand-Prince for Attard's surface).

Usage::

    python benchmarks/bench_steady_state.py             # every case (~10 min on 2 loaded cores)
    python benchmarks/bench_steady_state.py --quick     # the conservative cases only
    python benchmarks/bench_steady_state.py --only Ex5A --json out.json
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
REFERENCE = REPO.parent / "shared" / "veda-reference"
YARDSTICK = REPO.parent / "shared" / "benchmarks"
YARDSTICK_REFERENCE_S = 1.15

# (label, example name or None, VEDA folder); an example None imports the folder's driver
CASES = [
    ("ex1", "am-approach-steady-state/1", "Amp_Red_Avg_Ex1A"),
    ("ex2", "am-approach-steady-state/2", "Amp_Red_Avg_Ex4"),
    ("ex3", "am-approach-steady-state/3", "Amp_Red_Avg_Ex5C"),
    ("ex4", "am-approach-steady-state/4", "Amp_Red_Avg_Ex6D"),
    ("ex5", "am-approach-steady-state/5", "Amp_Red_Avg_Ex9"),
    ("ex6", "am-approach-steady-state/6", "Amp_Red_Avg_Ex11"),
    ("Ex1", None, "Amp_Red_Avg_Ex1"),
    ("Ex2", None, "Amp_Red_Avg_Ex2"),
    ("Ex3", None, "Amp_Red_Avg_Ex3"),
    ("Ex10", None, "Amp_Red_Avg_Ex10"),
    ("Ex5A", None, "Amp_Red_Avg_Ex5A"),
    ("Ex6B", None, "Amp_Red_Avg_Ex6B"),
]
SLOW = {"ex3", "ex4", "ex6", "Ex5A", "Ex6B"}     # Attard's model


def config_of(example, folder):
    import vedapy
    if example:
        return vedapy.examples.load(example)
    from vedapy.veda_files import import_inputs
    return import_inputs(REFERENCE / folder / "driver.xml").config


def timed(cfg, repeat):
    """(best vedapy.run [s], best solve alone [s], result) after a warm-up run."""
    import vedapy
    from vedapy.tools.base import TOOLS
    tool = TOOLS.get(cfg["tool"])
    ds = vedapy.run(cfg)
    best_run = best_solve = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        ds = vedapy.run(cfg)
        best_run = min(best_run, time.perf_counter() - t)
        parsed = tool.parse(dict(cfg))
        t = time.perf_counter()
        tool.run(parsed)
        best_solve = min(best_solve, time.perf_counter() - t)
    return best_run, best_solve, ds


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", action="append", default=[], help="a case label (repeatable)")
    ap.add_argument("--quick", action="store_true", help="skip the Attard cases")
    ap.add_argument("--repeat", type=int, default=3, help="warm runs of the fast cases (best of)")
    ap.add_argument("--json", help="write the numbers here")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(YARDSTICK))
    import yardstick
    ys = yardstick.warm_seconds()
    factor = ys / YARDSTICK_REFERENCE_S
    print(f"yardstick warm {ys:.3f} s: this machine takes {factor:.2f}x the reference machine's time "
          "(timed again at the end: a loaded machine changes it)")
    rows = []
    for label, example, folder in CASES:
        if args.only and label not in args.only:
            continue
        if args.quick and label in SLOW:
            continue
        timing = json.loads((REFERENCE / folder / "timing.json").read_text())
        veda_now = timing["user_s"] * factor
        cfg = config_of(example, folder)
        run_s, solve_s, ds = timed(cfg, 1 if label in SLOW else args.repeat)
        row = {"case": label, "example": example, "folder": folder, "veda_user_s": timing["user_s"],
               "veda_now_s": veda_now, "vedapy_run_s": run_s, "vedapy_solve_s": solve_s,
               "ratio_run": veda_now / run_s, "ratio_solve": veda_now / solve_s,
               "setpoints": int(ds.sizes["amplitude_ratio"]),
               "cycle_evaluations": int(ds.iterations.values.sum()),
               "samples_per_period": int(ds.attrs["samples_per_period"])}
        rows.append(row)
        print(f"{label:5s} {folder:18s} VEDA {timing['user_s']:8.2f} s (here {veda_now:8.2f} s)  "
              f"vedapy run {run_s:8.3f} s  solve {solve_s:8.3f} s  "
              f"VEDA/vedapy {row['ratio_run']:7.1f}x (solve {row['ratio_solve']:7.1f}x)  "
              f"{row['cycle_evaluations']} cycles of {row['samples_per_period']} samples", flush=True)
    ys_end = yardstick.warm_seconds()
    print(f"yardstick warm at the end {ys_end:.3f} s ({ys_end / YARDSTICK_REFERENCE_S:.2f}x); the ratios "
          f"above use the start's, scale them by {ys_end / ys:.2f} for the end's")
    if args.json:
        Path(args.json).write_text(json.dumps({"yardstick_warm_s": ys, "yardstick_warm_end_s": ys_end,
                                               "cases": rows}, indent=1))


if __name__ == "__main__":
    main()
