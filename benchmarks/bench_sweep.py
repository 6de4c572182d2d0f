"""Speed of the frequency-sweep examples against VEDA, as ratios to the machine yardstick
(the method of bench_scan.py: vedapy's warm in-process time, best of --repeat after a
warm-up; VEDA's CPU time on this machine, timing.json user_s scaled by
../shared/benchmarks/yardstick.py timed in the same run; the integrator's counters per
drive cycle, the transient's included).

    python benchmarks/bench_sweep.py [--repeat 3] [--only frequency-sweep/1] [--json out.json]
"""
from __future__ import annotations

import sys

from bench_scan import main

FOLDERS = {"frequency-sweep/1": "FreqSweep_Ex1", "frequency-sweep/2": "FreqSweep_Ex2_E5",
           "frequency-sweep/3": "FreqSweep_Ex3_down"}

if __name__ == "__main__":
    sys.exit(main(folders=FOLDERS, doc=__doc__))
