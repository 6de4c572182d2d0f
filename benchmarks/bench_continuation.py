"""Speed of a continuation of am-approach-basic/1's amplitude curve against the
time-integrated approach, as ratios to the machine yardstick.

The continuation covers the example's whole Z range (35 nm to 0 nm), stable and unstable
branches, folds and Floquet multipliers (vedapy continue with the default [continuation]
settings); the time-integrated run is the example itself (61,250 drive cycles at
200 nm/s). Both are warm in-process times (best of --repeat after a warm-up); the
yardstick (../shared/benchmarks/yardstick.py) is timed before and after and their mean
used. The table gives the drive periods each integrated and, for the continuation, the
points and folds of its branch.

    python benchmarks/bench_continuation.py [--repeat 3] [--set continuation.step="0.5 nm"] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from pathlib import Path

HERE = Path(__file__).resolve().parent
SHARED = HERE.parent.parent / "shared"
EXAMPLE = "am-approach-basic/1"


def _best(fn, repeat: int):
    out = fn()                       # compile and warm up
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--set", action="append", default=[], help="a config override of the "
                    "continuation, e.g. continuation.step=\"0.5 nm\" (repeatable)")
    ap.add_argument("--json", help="write the numbers here")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(SHARED / "benchmarks"))
    from yardstick import REFERENCE_WARM_S, warm_seconds
    import vedapy
    from vedapy.continuation import run_continuation
    warnings.simplefilter("ignore")
    raw = vedapy.examples.load(EXAMPLE)
    raw["output"]["time_histories"] = {"amplitude_ratios": []}
    del raw["simulation"]["points_per_cycle"]
    yard_before = warm_seconds()
    t_cont, ds = _best(lambda: run_continuation(raw, args.set), args.repeat)
    t_time, run = _best(lambda: vedapy.run(raw), args.repeat)
    yard_after = warm_seconds()
    yard = 0.5 * (yard_before + yard_after)
    rows = {
        "continuation": dict(seconds=t_cont, periods=ds.attrs["periods_integrated"], points=ds.sizes["point"],
                             folds=ds.attrs["folds_text"], status=ds.attrs["continuation_status"]),
        "time-integrated": dict(seconds=t_time, periods=run.attrs["drive_cycles"] + run.attrs["transient_cycles"],
                                points=run.sizes["z"], folds="(one jump: 27.49 nm)", status="complete"),
    }
    print(f"yardstick warm: {yard_before:.3f} s before, {yard_after:.3f} s after (reference {REFERENCE_WARM_S} s)")
    print(f"{'run':16s} {'s':>7s} {'/yardstick':>10s} {'periods':>8s} {'points':>7s}  folds")
    for name, r in rows.items():
        r["per_yardstick"] = r["seconds"] / yard
        print(f"{name:16s} {r['seconds']:7.3f} {r['per_yardstick']:10.3f} {r['periods']:8d} {r['points']:7d}  {r['folds']}")
    print(f"continuation / time-integrated: {t_cont / t_time:.2f}; status: {ds.attrs['continuation_status']}")
    if args.json:
        Path(args.json).write_text(json.dumps(dict(yardstick_s=[yard_before, yard_after], rows=rows,
                                                   overrides=args.set), indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
