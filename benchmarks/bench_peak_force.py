"""Speed of the peak-force examples against VEDA, as ratios to the machine yardstick
(the method of bench_scan.py: vedapy's warm in-process time, best of --repeat after a
warm-up; VEDA's CPU time on this machine, timing.json user_s scaled by
../shared/benchmarks/yardstick.py timed in the same run; the integrator's counters per
Z cycle, the engage's included).

    python benchmarks/bench_peak_force.py [--repeat 3] [--only peak-force/1] [--json out.json]
"""
from __future__ import annotations

import sys

from bench_scan import main

FOLDERS = {"peak-force/1": "PeakForce_ex3", "peak-force/2": "PeakForceAttard_ex4"}

if __name__ == "__main__":
    sys.exit(main(folders=FOLDERS, doc=__doc__))
