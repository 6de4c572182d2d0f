"""Accuracy of the scanning examples against a tight-tolerance run of the same example.

For each example: one run at rtol = --tight (default 1e-11, atol rtol/1000), then one at
each --rtol; the largest differences of the topography [nm], amplitude [nm] and phase
[deg] (contact-scan: topography and deflection [nm]) over the whole line, and the
integrator's right-hand-side evaluations. The noise is seeded, so both runs see the same
noise: the differences are the integration's.

    python benchmarks/scan_accuracy.py [--only am-scan-basic/4] [--rtol 1e-8 --rtol 1e-7] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

NM = 1e9
EXAMPLES = ("am-scan-basic/1", "am-scan-basic/2", "am-scan-basic/3", "am-scan-basic/4", "am-scan-basic/5",
            "am-scan-advanced/1", "contact-scan/1")
QUANTITIES = {"topography": NM, "amplitude": NM, "phase": 1.0, "deflection": NM, "amplitude_2": NM,
              "phase_2": 1.0}


def differences(a, b) -> dict:
    """Largest |a - b| of each quantity both hold (nm or deg)."""
    return {q: float(np.nanmax(np.abs(a[q].values - b[q].values)) * s)
            for q, s in QUANTITIES.items() if q in a and q in b}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--only", action="append")
    ap.add_argument("--rtol", action="append", type=float)
    ap.add_argument("--tight", type=float, default=1e-11)
    ap.add_argument("--json")
    args = ap.parse_args(argv)
    import vedapy
    rtols = args.rtol or [1e-8, 1e-7, 1e-6]
    out = []
    for name in args.only or [n for n in EXAMPLES if n in vedapy.examples.names()]:
        cfg = vedapy.examples.load(name)
        tight = vedapy.run(vedapy.parse(cfg, [f"simulation.rtol={args.tight}"]))
        for rtol in rtols:
            ds = vedapy.run(vedapy.parse(cfg, [f"simulation.rtol={rtol}"]))
            d = differences(ds, tight)
            row = dict(example=name, rtol=rtol, rhs=ds.attrs["integrator_rhs_evaluations"],
                       rhs_tight=tight.attrs["integrator_rhs_evaluations"], **d)
            out.append(row)
            print(f"{name:20s} rtol {rtol:7.0e}: " + ", ".join(f"{q} {v:.2e}" for q, v in d.items())
                  + f"; RHS {row['rhs']:,} (tight {row['rhs_tight']:,})", flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
