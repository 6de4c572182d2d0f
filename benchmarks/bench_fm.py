"""Speed of the FM approach examples against VEDA, as ratios to the machine yardstick
(the method of bench_scan.py: vedapy's warm in-process time, best of --repeat after a
warm-up; VEDA's CPU time on this machine, timing.json user_s (FMAC_Ex1: 146 s wall)
scaled by ../shared/benchmarks/yardstick.py timed in the same run).

    python benchmarks/bench_fm.py [--repeat 3] [--only fm-approach/1] [--json out.json]
"""
from __future__ import annotations

import sys

from bench_scan import main

FOLDERS = {"fm-approach/1": "FMAC_Ex1", "fm-approach/2": "FMAC_Ex2"}

if __name__ == "__main__":
    sys.exit(main(folders=FOLDERS, doc=__doc__))
