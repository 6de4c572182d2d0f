"""Speed of the scanning examples against VEDA, as ratios to the machine yardstick.

For each am-scan-basic example: vedapy's warm in-process time (best of --repeat after a
warm-up), VEDA's CPU time on this machine (timing.json user_s scaled by the yardstick
timed in the same run: ../shared/benchmarks/yardstick.py), and the speed-up.

    python benchmarks/bench_scan.py [--repeat 3]
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
SHARED = HERE.parent.parent / "shared"
FOLDERS = {"am-scan-basic/1": "AMS_Ex1", "am-scan-basic/4": "AMS_Ex4"}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    sys.path.insert(0, str(SHARED / "benchmarks"))
    from yardstick import REFERENCE_WARM_S, warm_seconds
    import vedapy
    rows = []
    for name, folder in FOLDERS.items():
        cfg = vedapy.examples.load(name)
        vedapy.run(cfg)                                   # compile and warm up
        best = min(_timed(vedapy.run, cfg) for _ in range(args.repeat))
        rows.append((name, folder, best))
    yard = warm_seconds()
    print(f"yardstick warm: {yard:.3f} s (reference {REFERENCE_WARM_S} s)")
    print(f"{'example':18s} {'vedapy s':>9s} {'/yardstick':>10s} {'VEDA s (here)':>14s} {'speed-up':>9s}")
    for name, folder, best in rows:
        veda = json.loads((SHARED / "veda-reference" / folder / "timing.json").read_text())["user_s"]
        veda_here = veda * yard / REFERENCE_WARM_S
        print(f"{name:18s} {best:9.3f} {best / yard:10.3f} {veda_here:14.2f} {veda_here / best:9.1f}")
    return 0


def _timed(fn, cfg) -> float:
    t = time.perf_counter()
    fn(cfg)
    return time.perf_counter() - t


if __name__ == "__main__":
    sys.exit(main())
