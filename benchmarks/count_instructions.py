"""Instructions executed by vedapy's engine, counted by valgrind's callgrind.

Wall time on a shared 2-core machine varies by up to 2x between minutes, so a change
of a few per cent cannot be seen in it. Instruction counts are repeatable: the same
code on the same inputs executes the same instructions whatever else the machine does.
This script counts them for slices of am-approach-basic/1 at fixed Z (the approach
tool's engine, as in bench_examples.py) and for the engine's parts on their own:

* ``loop Z=..``: ``--cycles`` drive cycles of the compiled loop at that Z, after
  ``--settle`` cycles at the same Z (steady state), with the integrator's counts;
* ``rhs``, ``switches``, ``monitor``: 10,000 calls of the system's right-hand side,
  switching functions and monitor on the settled state at Z = the first ``--z``;
* ``step``: 1,000 bare DOP853 steps (12 right-hand sides and the error norm).

How: the script runs itself under ``valgrind --tool=callgrind --instr-atstart=no``;
collection is switched on only around each phase (``callgrind_control -i on``) and
each phase is dumped to its own file (``callgrind_control -d NAME``), so the
interpreter's start, imports and set-up are not counted. A phase dumped with nothing in
it measures the cost of the control call itself, which is subtracted. Every compiled
function is called once before collection starts. valgrind's virtual CPU has fewer
features than the machine's, so numba compiles (and caches) a copy of its own: the
first run takes 10-20 minutes, later ones about 5.

Usage (valgrind is a Debian package)::

    python benchmarks/count_instructions.py
    python benchmarks/count_instructions.py --z 20 26 100 --cycles 20 --json out.json

Counts are for x86-64 machine code as numba generates it for this CPU; compare them
between revisions on one machine, not between machines.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
N_CALLS = 10_000      # calls per micro phase
N_STEPS = 1_000       # bare steps


def _child(args) -> None:
    """The measured process (under callgrind)."""
    sys.path.insert(0, str(HERE))
    import numpy as np
    from bench_examples import vedapy_slice_setup
    from parts_kernels import many_monitor, many_rhs, many_steps, many_switches

    pid = str(os.getpid())

    def control(*opts):
        subprocess.run(["callgrind_control", *opts, pid], capture_output=True, check=False)

    slices = []
    for z in args.z:
        integ, setup, _ = vedapy_slice_setup(z, 10**6)
        integ.advance(args.settle)
        slices.append((z, integ, setup))
    _, integ, setup = slices[0]
    y = integ.y.copy()
    ns = setup.n_switch_states
    d = np.zeros_like(y)
    g = np.zeros(setup.n_switches + 1)
    mon = integ.mon.copy()
    K = np.zeros((16, y.size))
    y_new, f_new, tmp = np.zeros_like(y), np.zeros_like(y), np.zeros_like(y)

    def micro(n_calls, n_steps):
        """The parts on their own, on the first slice's settled state; yields (phase, count)."""
        many_rhs(integ.t, y, integ.sys, d, n_calls)
        yield "rhs", n_calls
        many_switches(integ.t, y[:ns], integ.sys, g, n_calls)
        yield "switches", n_calls
        many_monitor(integ.t, y[:ns], integ.sys, mon, n_calls)
        yield "monitor", n_calls
        many_steps(integ.t, y, integ.sys, d, K, y_new, f_new, tmp, setup.quad_start, 1e-8,
                   integ.atol_states, n_steps)
        yield "step", n_steps

    for _ in micro(2, 2):     # compiles or loads them before anything is counted
        pass
    record = {}
    control("-i", "on")
    control("-d", "empty-a")
    control("-d", "empty-b")      # nothing between a and b: the control call's own cost
    cycles = args.cycles
    for z, integ_z, _ in slices:
        s0 = integ_z.stats.copy()
        integ_z.advance(cycles)
        control("-d", f"loop-z{z:g}")
        ds = integ_z.stats - s0
        record[f"loop-z{z:g}"] = {"cycles": cycles, "rhs": int(ds[0]), "accepted": int(ds[1]),
                                  "rejected": int(ds[2]), "events": int(ds[3])}
    for name, count in micro(N_CALLS, N_STEPS):
        control("-d", name)
        record[name] = {"calls": count}
    control("-i", "off")
    Path(args.record).write_text(json.dumps(record))


def _read_dumps(folder: Path) -> dict[str, int]:
    """{phase name: instructions} from callgrind's dump files."""
    out = {}
    for f in folder.glob("cg.out.*"):
        text = f.read_text(errors="replace")
        name = re.search(r"^desc: Trigger: dump (\S+)", text, re.MULTILINE)
        total = re.search(r"^summary: (\d+)", text, re.MULTILINE)
        if name and total:
            out[name.group(1)] = int(total.group(1))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--z", type=float, nargs="+", default=[20.0, 100.0],
                    help="Z [nm] of the loop slices (default 20 (contact) and 100 (free))")
    ap.add_argument("--cycles", type=int, default=20, help="cycles counted per slice (default 20)")
    ap.add_argument("--settle", type=int, default=300, help="cycles before counting (default 300)")
    ap.add_argument("--json", help="write the numbers to this JSON file")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--record", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        _child(args)
        return
    for tool in ("valgrind", "callgrind_control"):
        if shutil.which(tool) is None:
            sys.exit(f"count_instructions: '{tool}' not found (install Debian's valgrind package)")
    me = [sys.executable, str(Path(__file__).resolve())]
    zs = [f"{z:g}" for z in args.z]
    common = ["--z", *zs, "--cycles", str(args.cycles), "--settle", str(args.settle)]
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        record = folder / "record.json"
        print("counting under callgrind (5-20 minutes) ...", file=sys.stderr, flush=True)
        subprocess.run(["valgrind", "--tool=callgrind", "--instr-atstart=no",
                        f"--callgrind-out-file={folder / 'cg.out'}"]
                       + me + common + ["--child", "--record", str(record)],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        counts = _read_dumps(folder)
        rec = json.loads(record.read_text())
    overhead = counts.get("empty-b", 0)
    rows = {}
    print(f"{'phase':<14} {'instructions':>13} {'per cycle':>11} {'per trial':>10} "
          f"{'per call':>9} {'RHS/cycle':>10} {'trials/cycle':>13}")
    for name, info in rec.items():
        n_ir = counts.get(name, 0) - overhead
        row = {"instructions": n_ir, **info}
        if "cycles" in info:
            trials = info["accepted"] + info["rejected"]
            row.update(per_cycle=n_ir / info["cycles"], per_trial=n_ir / trials,
                       rhs_per_cycle=info["rhs"] / info["cycles"], trials_per_cycle=trials / info["cycles"])
            print(f"{name:<14} {n_ir:>13,} {row['per_cycle']:>11,.0f} {row['per_trial']:>10,.0f} "
                  f"{'':>9} {row['rhs_per_cycle']:>10.1f} {row['trials_per_cycle']:>13.2f}")
        else:
            row["per_call"] = n_ir / info["calls"]
            print(f"{name:<14} {n_ir:>13,} {'':>11} {'':>10} {row['per_call']:>9,.0f}")
        rows[name] = row
    print(f"(the control call's own {overhead:,} instructions are subtracted from each phase)")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2))


if __name__ == "__main__":
    main()
