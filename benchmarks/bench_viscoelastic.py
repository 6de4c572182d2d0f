"""am-approach-basic/3 in full with each viscoelastic sample: wall time and integrator work.

The example's Kelvin-Voigt sample (VEDA's model; VEDA 19.8 s on this machine kind) and
two relaxing samples for any contact history (method of dimensionality reduction), each
run once warm (after a short compile-and-cache run).

    python benchmarks/bench_viscoelastic.py
"""
from __future__ import annotations

import time

import vedapy

SAMPLES = {
    "kelvin-voigt (the example)": None,
    "three-element, E_inf 0.5 GPa, T 1 us": {"model": "three-element", "relaxed_modulus": "0.5 GPa",
                                              "relaxation_time": "1 us"},
    "prony, 3 terms 0.1-10 us": {"model": "prony", "moduli": ["0.5 GPa", "0.3 GPa", "0.2 GPa"],
                                 "relaxation_times": ["0.1 us", "1 us", "10 us"]},
}


def main() -> None:
    for name, ve in SAMPLES.items():
        cfg = vedapy.examples.load("am-approach-basic/3")
        if ve is not None:
            cfg["sample"]["viscoelastic"] = ve
        vedapy.run(dict(cfg, approach=dict(cfg["approach"], z_end="60 nm")))   # compile, cache
        t0 = time.perf_counter()
        ds = vedapy.run(cfg)
        wall = time.perf_counter() - t0
        work = {k.removeprefix("integrator_"): int(v) for k, v in ds.attrs.items()
                if k.startswith("integrator_")}
        print(f"{name:40s} {wall:7.2f} s  {work}")


if __name__ == "__main__":
    main()
