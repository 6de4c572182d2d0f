"""Speed of the scanning examples against VEDA, as ratios to the machine yardstick.

For each scanning example (am-scan-basic, am-scan-advanced, contact-scan): vedapy's warm
in-process time (best of --repeat after a warm-up), VEDA's CPU time on this machine
(timing.json user_s scaled by the yardstick timed in the same run:
../shared/benchmarks/yardstick.py, before and after the examples; their mean is used) and
the speed-up, with the integrator's counters per drive cycle (contact-scan: per
controller sample).

    python benchmarks/bench_scan.py [--repeat 3] [--only am-scan-basic/4] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
SHARED = HERE.parent.parent / "shared"
FOLDERS = {"am-scan-basic/1": "AMS_Ex1", "am-scan-basic/2": "AMS_Ex2", "am-scan-basic/3": "AMS_Ex3",
           "am-scan-basic/4": "AMS_Ex4", "am-scan-basic/5": "AMS_Ex5", "am-scan-advanced/1": "AMS_adv_Ex1",
           "contact-scan/1": "scancontact_ex1"}
COUNTERS = ("rhs_evaluations", "steps", "rejected_steps", "events")


def main(argv=None, folders=None, doc=None) -> int:
    """Time the examples of `folders` (example -> VEDA's reference folder; default the
    scanning examples) against VEDA, with the yardstick before and after."""
    folders = FOLDERS if folders is None else folders
    ap = argparse.ArgumentParser(description=doc or __doc__)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--only", action="append", help="an example (repeatable); default: all")
    ap.add_argument("--set", action="append", default=[], help="a config override for every example, "
                    "e.g. simulation.rtol=1e-7 (repeatable)")
    ap.add_argument("--json", help="write the rows here")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(SHARED / "benchmarks"))
    from yardstick import REFERENCE_WARM_S, warm_seconds
    import vedapy
    names = args.only or [n for n in folders if n in vedapy.examples.names()]
    yard_before = warm_seconds()
    rows = []
    for name in names:
        cfg = vedapy.parse(vedapy.examples.load(name), args.set)
        ds = vedapy.run(cfg)                                   # compile and warm up
        best = min(_timed(vedapy.run, cfg) for _ in range(args.repeat))
        cycles = ds.attrs.get("drive_cycles", 0) + ds.attrs.get("engage_cycles", 0)
        cycles += ds.attrs.get("transient_cycles", 0) if "frequency" in ds.dims else 0
        rows.append(dict(example=name, folder=folders[name], vedapy_s=best, cycles=cycles,
                         samples=ds.attrs.get("controller_samples"),
                         **{c: ds.attrs.get(f"integrator_{c}") for c in COUNTERS}))
    yard_after = warm_seconds()
    yard = 0.5 * (yard_before + yard_after)
    print(f"yardstick warm: {yard_before:.3f} s before, {yard_after:.3f} s after (reference "
          f"{REFERENCE_WARM_S} s); {' '.join(args.set)}")
    print(f"{'example':20s} {'vedapy s':>9s} {'/yardstick':>10s} {'VEDA s (here)':>14s} {'speed-up':>9s}"
          f" {'RHS/cycle':>9s} {'steps/cycle':>11s} {'events/cycle':>12s}")
    for r in rows:
        veda = json.loads((SHARED / "veda-reference" / r["folder"] / "timing.json").read_text())["user_s"]
        r["veda_here_s"] = veda * yard / REFERENCE_WARM_S
        r["speed_up"] = r["veda_here_s"] / r["vedapy_s"]
        r["per_yardstick"] = r["vedapy_s"] / yard
        per = r["cycles"] or r["samples"] or 1
        print(f"{r['example']:20s} {r['vedapy_s']:9.3f} {r['per_yardstick']:10.3f} {r['veda_here_s']:14.2f} "
              f"{r['speed_up']:9.1f} {r['rhs_evaluations'] / per:9.0f} {r['steps'] / per:11.1f} "
              f"{r['events'] / per:12.2f}")
    if args.json:
        Path(args.json).write_text(json.dumps(dict(yardstick_s=[yard_before, yard_after], rows=rows,
                                                   overrides=args.set), indent=1))
    return 0


def _timed(fn, cfg) -> float:
    t = time.perf_counter()
    fn(cfg)
    return time.perf_counter() - t


if __name__ == "__main__":
    sys.exit(main())
