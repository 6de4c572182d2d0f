"""Speed and accuracy of vedapy on the manual's worked examples, against VEDA.

For every example of ``vedapy.examples.names()`` whose tool is registered:

* VEDA wall time: ``<repo>/../shared/veda-reference/<folder>/timing.json`` (VEDA 2.2
  built and run on a 2-core machine of the CI kind);
* first run: ``vedapy.run`` in a fresh subprocess with an empty ``NUMBA_CACHE_DIR``,
  so numba compilation is included (the process's interpreter start and ``import
  vedapy`` are reported separately);
* warm: best of ``--repeat`` runs in this process after one warm-up run;
* speed-up: VEDA wall / warm wall;
* RHS evaluations per drive cycle: ``integrator_rhs_evaluations`` /
  (``drive_cycles`` + ``transient_cycles``);
* accuracy: max |amplitude difference| [nm] and max |phase difference| [deg] against a
  run with 1000x tighter tolerance (``simulation.rtol=1e-11`` for the default 1e-8),
  over all output points except those within 2 points of a regime jump (a |phase|
  change > 5 deg between neighbouring points in either run), where bistability makes
  the comparison meaningless; the number excluded is reported.

Then a slice of am-approach-basic/1 is integrated by vedapy and by the plain scipy
reference (benchmarks/scipy_reference.py) from the same state, and the wall-time ratio
and the agreement of their per-cycle amplitudes and phases are printed, and
am-approach-basic/1's times scaled by the machine yardstick
(``REFERENCE_SCIPY_S_PER_CYCLE`` below).

Usage::

    python benchmarks/bench_examples.py                  # everything, full fidelity
    python benchmarks/bench_examples.py --quick          # short approach ranges
    python benchmarks/bench_examples.py --only am-approach-basic/1 --json out.json

Timings on a shared 2-core machine are indicative only.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import time
import traceback
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
DEFAULT_REFERENCE = REPO.parent / "shared" / "veda-reference"

# example name -> VEDA reference folder (the manual's examples; see the reference README)
_FOLDER_RULES = [
    (r"am-approach-basic/(\d+)", "AMAC_EX{}"),
    (r"am-approach-advanced/(\d+)", "AMAC_adv_Ex{}"),
    (r"force-distance/(\d+)", "FZ_Ex{}"),
    (r"force-viewer/(\d+)", "ForceViewer_Ex{}"),
    (r"am-scan-basic/(\d+)", "AMS_Ex{}"),
    (r"am-scan-advanced/(\d+)", "AMS_adv_Ex{}"),
    (r"frequency-sweep/(\d+)", "FreqSweep_Ex{}"),
    (r"fm-approach/(\d+)", "FMAC_Ex{}"),
]
TIGHT_FACTOR = 1000.0
JUMP_DEG = 5.0
JUMP_MARGIN = 2
QUICK_SPAN = 2e-9          # [m] Z range of an approach in --quick mode
# The machine yardstick: scipy's time per cycle on the default slice (Z = 20 nm after a
# 1200-cycle settle) on the machine of sessions 1-2, 3.8-4.4 ms. DESIGN.md gives 4-5 ms
# per cycle for the same problem on the machine of its prototype and of VEDA's timings,
# where the targets were set. The scipy reference is pure Python and NumPy, so
# its time follows the machine's speed, as numba's compiler (also Python) and, roughly,
# vedapy's compiled code do: a yardstick, not an exact conversion (vedapy's warm time
# on am-approach-basic/1 was 300-440 slice-cycles of scipy in sessions 2-7).
REFERENCE_SCIPY_S_PER_CYCLE = 4.1e-3


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


# ---------------------------------------------------------------------------------------
# VEDA reference timings
# ---------------------------------------------------------------------------------------
def veda_folder(name: str, reference: Path) -> str | None:
    """VEDA reference folder of an example: the name rules, else the example's
    provenance comment ("veda-reference/<folder>")."""
    if name.startswith("single-point/"):
        return None
    for pattern, fmt in _FOLDER_RULES:
        m = re.fullmatch(pattern, name)
        if m and (reference / fmt.format(m.group(1))).is_dir():
            return fmt.format(m.group(1))
    try:
        import vedapy
        m = re.search(r"veda-reference/([A-Za-z0-9_.+-]+)", vedapy.examples.text(name))
        if m and (reference / m.group(1)).is_dir():
            return m.group(1)
    except Exception:
        pass
    return None


def veda_wall(folder: str | None, reference: Path) -> float | None:
    if folder is None:
        return None
    f = reference / folder / "timing.json"
    if not f.is_file():
        return None
    try:
        return float(json.loads(f.read_text())["wall_s"])
    except (KeyError, ValueError, json.JSONDecodeError):
        return None


# ---------------------------------------------------------------------------------------
# overrides
# ---------------------------------------------------------------------------------------
def quick_overrides(name: str) -> list[str]:
    """Shorten an approach-type example to QUICK_SPAN of Z travel."""
    import vedapy
    from vedapy.api import parse
    raw = vedapy.examples.load(name)
    if "approach" not in raw:
        return []
    try:
        from vedapy.tools.approach import z_range
        z0, zf = z_range(parse(raw))
    except Exception:
        return []
    span = min(QUICK_SPAN, abs(zf - z0))
    z_end = z0 + math.copysign(span, zf - z0)
    return [f"approach.z_start={z0 * 1e9:.6g} nm", f"approach.z_end={z_end * 1e9:.6g} nm"]


def tight_overrides(name: str, base: list[str]) -> list[str] | None:
    """Overrides of the 1000x tighter run, or None if the tool has no rtol setting."""
    import vedapy
    from vedapy.api import parse
    raw = vedapy.examples.load(name)
    try:
        cfg = parse(raw, base)
        sim = cfg.simulation
    except Exception:
        return None
    out = list(base) + [f"simulation.rtol={sim.rtol / TIGHT_FACTOR:.3g}"]
    if sim.atol is not None and "atol" in raw.get("simulation", {}):
        out.append(f"simulation.atol={sim.atol / TIGHT_FACTOR:.3g}")
    return out


# ---------------------------------------------------------------------------------------
# runs
# ---------------------------------------------------------------------------------------
def child_main(name: str, overrides: list[str]) -> None:
    """--child: one run in this (fresh) process; prints a JSON line."""
    t0 = time.perf_counter()
    import vedapy
    t1 = time.perf_counter()
    ds = vedapy.run(vedapy.examples.load(name), overrides=overrides)
    t2 = time.perf_counter()
    print("BENCH_CHILD " + json.dumps({"import_s": t1 - t0, "run_s": t2 - t1,
                                       "rhs": ds.attrs.get("integrator_rhs_evaluations")}))


def cold_run(name: str, overrides: list[str], timeout: float) -> dict:
    """vedapy.run in a fresh subprocess with an empty numba cache."""
    with tempfile.TemporaryDirectory(prefix="vedapy-bench-numba-") as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONHASHSEED="0")
        cmd = [sys.executable, str(Path(__file__).resolve()), "--child", name]
        for o in overrides:
            cmd += ["--set", o]
        t0 = time.perf_counter()
        try:
            proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            raise TimeoutError(f"no result within --timeout {timeout:g} s") from None
        total = time.perf_counter() - t0
    for line in proc.stdout.splitlines():
        if line.startswith("BENCH_CHILD "):
            out = json.loads(line[len("BENCH_CHILD "):])
            out["process_s"] = total
            return out
    raise RuntimeError(f"cold run failed (exit {proc.returncode}):\n{proc.stderr[-2000:]}")


def timed_run(name: str, overrides: list[str]):
    import vedapy
    cfg = vedapy.examples.load(name)
    t0 = time.perf_counter()
    ds = vedapy.run(cfg, overrides=overrides)
    return ds, time.perf_counter() - t0


def rhs_per_cycle(ds) -> float | None:
    a = ds.attrs
    if "integrator_rhs_evaluations" not in a or "drive_cycles" not in a:
        return None
    cycles = int(a["drive_cycles"]) + int(a.get("transient_cycles", 0))
    return float(a["integrator_rhs_evaluations"]) / cycles if cycles else None


def jump_mask(phase: np.ndarray, margin: int = JUMP_MARGIN, threshold: float = JUMP_DEG):
    """True for points within `margin` points of a jump |phase[i+1] - phase[i]| > threshold."""
    n = phase.size
    mask = np.zeros(n, dtype=bool)
    for j in np.flatnonzero(np.abs(np.diff(phase)) > threshold):
        mask[max(0, j - margin):min(n, j + 2 + margin)] = True
    return mask


def compare(ds, ref) -> dict | None:
    """Max amplitude [nm] / phase [deg] differences of ds against ref, jumps excluded."""
    if "amplitude" not in ds or "phase" not in ds or "amplitude" not in ref:
        if "deflection" in ds and "deflection" in ref:      # force-distance curves
            a = np.asarray(ds["deflection"].values, dtype=float).ravel() * 1e9
            b = np.asarray(ref["deflection"].values, dtype=float).ravel() * 1e9
            if a.shape != b.shape:
                return {"error": f"point counts differ ({a.size} vs {b.size})"}
            return {"max_deflection_diff_nm": float(np.nanmax(np.abs(a - b))), "points": int(a.size)}
        return None
    a = np.asarray(ds["amplitude"].values, dtype=float).ravel() * 1e9
    b = np.asarray(ref["amplitude"].values, dtype=float).ravel() * 1e9
    pa = np.asarray(ds["phase"].values, dtype=float).ravel()
    pb = np.asarray(ref["phase"].values, dtype=float).ravel()
    if a.shape != b.shape:
        return {"error": f"point counts differ ({a.size} vs {b.size})"}
    excl = jump_mask(pa) | jump_mask(pb)
    keep = ~excl
    da = np.abs(a - b)
    dp = np.abs((pa - pb + 180.0) % 360.0 - 180.0)
    return {
        "max_amp_diff_nm": float(da[keep].max()) if keep.any() else float("nan"),
        "max_phase_diff_deg": float(dp[keep].max()) if keep.any() else float("nan"),
        "excluded_points": int(excl.sum()),
        "points": int(a.size),
        "max_amp_diff_all_nm": float(da.max()),
        "max_phase_diff_all_deg": float(dp.max()),
    }


def bench_example(name: str, args, reference: Path) -> dict:
    import vedapy  # noqa: F401
    from vedapy.tools import TOOLS
    raw = vedapy.examples.load(name)
    tool = raw.get("tool")
    row = {"example": name, "tool": tool}
    if tool not in TOOLS:
        row["skipped"] = f"tool {tool!r} is not registered"
        return row
    folder = veda_folder(name, reference)
    row["veda_folder"] = folder
    row["veda_s"] = veda_wall(folder, reference)
    over = quick_overrides(name) if args.quick else []
    row["overrides"] = over

    if not args.no_cold:
        log(f"[{name}] first run in a fresh process, empty numba cache ...")
        try:
            c = cold_run(name, over, args.timeout)
            row.update(first_run_s=c["run_s"], first_import_s=c["import_s"],
                       first_process_s=c["process_s"])
        except TimeoutError as exc:
            # an example that runs this long would stall the in-process runs too
            row["skipped"] = f"first run gave no result: {exc}"
            log(f"  {row['skipped']}")
            return row
        except Exception as exc:  # noqa: BLE001
            row["first_run_error"] = str(exc)
            log(f"  failed: {exc}")

    log(f"[{name}] warm-up run ...")
    ds, t_warmup = timed_run(name, over)
    row["warmup_s"] = t_warmup
    walls = []
    for r in range(args.repeat):
        log(f"[{name}] warm run {r + 1}/{args.repeat} ...")
        ds, t = timed_run(name, over)
        walls.append(t)
    row["warm_s"] = min(walls)
    row["warm_s_each"] = walls
    if row.get("veda_s") and not args.quick:      # VEDA's time is for the full example
        row["speedup"] = row["veda_s"] / row["warm_s"]
    row["rhs_per_cycle"] = rhs_per_cycle(ds)
    for k in ("drive_cycles", "transient_cycles", "integrator_rhs_evaluations", "integrator_events"):
        if k in ds.attrs:
            row[k] = int(ds.attrs[k])

    if not args.no_accuracy:
        tight = tight_overrides(name, over)
        if tight is None:
            row["accuracy"] = "n/a (no simulation.rtol)"
        else:
            log(f"[{name}] tight-tolerance run ({tight[-1]}) ...")
            try:
                ref, t_ref = timed_run(name, tight)
                row["tight_s"] = t_ref
                cmp_ = compare(ds, ref)
                row["accuracy"] = cmp_ if cmp_ is not None else "n/a (no amplitude/phase)"
            except Exception as exc:  # noqa: BLE001
                row["accuracy"] = f"failed: {exc}"
    return row


# ---------------------------------------------------------------------------------------
# vedapy vs scipy on a slice of am-approach-basic/1
# ---------------------------------------------------------------------------------------
def vedapy_slice_setup(z_start_nm: float, n_settle: int):
    """vedapy engine for am-approach-basic/1 with Z held at z_start for n_settle cycles,
    then ramping at the example's velocity; returns (integrator, setup, period)."""
    import vedapy
    from vedapy.api import parse
    from vedapy.engine.build import ZProgram, build_engine
    from vedapy.engine.run import Integrator
    from vedapy.tools.common import cantilever_and_drive
    cfg = parse(vedapy.examples.load("am-approach-basic/1"))
    modes, forcing = cantilever_and_drive(cfg.cantilever, cfg.excitation)
    fd = float(cfg.excitation.frequency[0])
    a0 = float(cfg.excitation.free_amplitude[0])
    z_program = ZProgram(z_start_nm * 1e-9, -float(cfg.approach.velocity), n_settle / fd)
    setup = build_engine(modes, forcing, cfg.sample, z_program, time_scale=2.0 * math.pi * fd,
                         length_scale=a0, harmonic_frequencies=[fd], z_drag=cfg.cantilever.z_drag)
    period = 2.0 * math.pi
    integ = Integrator(setup, period, rtol=cfg.simulation.rtol, atol=cfg.simulation.atol,
                       max_steps=cfg.simulation.max_steps)
    return integ, setup, period


def bench_slice(z_start_nm: float, n_cycles: int, n_settle: int, repeat: int) -> dict:
    from vedapy.observables import window_observables
    sys.path.insert(0, str(HERE))
    from scipy_reference import problem_from_example, run_scipy_slice

    integ, setup, period = vedapy_slice_setup(z_start_nm, n_settle)
    if n_settle:
        log(f"[slice] vedapy settles {n_settle} cycles at Z = {z_start_nm} nm ...")
        integ.advance(n_settle)
    # (the work array holds the step memory: restored too, so that every repeat takes
    # the same steps)
    snap = (integ.t, integ.y.copy(), setup.branches.copy(), integ.h, integ.mon.copy(), integ.work.copy())
    state = (float(integ.y[0]), float(integ.y[1]))
    tau0 = float(integ.t)

    def restore():
        integ.t, integ.h = snap[0], snap[3]
        integ.y[:] = snap[1]
        setup.branches[:] = snap[2]
        integ.mon[:] = snap[4]
        integ.work[:] = snap[5]

    v_walls = []
    rec = None
    rhs_v = 0
    for r in range(max(repeat, 1)):
        restore()
        before = integ.counters()["rhs_evaluations"]
        t0 = time.perf_counter()
        rec = integ.advance(n_cycles)
        v_walls.append(time.perf_counter() - t0)
        rhs_v = integ.counters()["rhs_evaluations"] - before
    amp_v = np.empty(n_cycles)
    ph_v = np.empty(n_cycles)
    for k in range(n_cycles):
        obs = window_observables(setup, rec.quad[k:k + 1], rec.mon[k:k + 1], period)
        amp_v[k] = obs["harmonics"][0][0] * 1e9
        ph_v[k] = obs["harmonics"][0][1]

    pb = problem_from_example("am-approach-basic/1")
    s_walls = []
    res = None
    for r in range(max(1, min(repeat, 2))):
        log(f"[slice] scipy solve_ivp, {n_cycles} cycles (try {r + 1}) ...")
        # the same tolerances as vedapy's run (its config's rtol, atol = rtol/1000)
        res = run_scipy_slice(z_start_nm, n_cycles, state=state, tau_start=tau0, problem=pb,
                              rtol=integ.rtol, atol=integ.atol)
        s_walls.append(res["wall_s"])
    da = np.abs(amp_v - res["amplitude_nm"])
    dp = np.abs((ph_v - res["phase_deg"] + 180.0) % 360.0 - 180.0)
    out = {
        "z_start_nm": z_start_nm, "cycles": n_cycles, "settle_cycles": n_settle,
        "vedapy_s": min(v_walls), "scipy_s": min(s_walls),
        "ratio": min(s_walls) / min(v_walls),
        "vedapy_rhs_per_cycle": rhs_v / n_cycles,
        "scipy_rhs_per_cycle": res["rhs_evaluations"] / n_cycles,
        "scipy_events": res["events"],
        "max_amp_diff_nm": float(da.max()), "max_phase_diff_deg": float(dp.max()),
        "mean_amplitude_nm": float(amp_v.mean()), "mean_phase_deg": float(ph_v.mean()),
        "amp_first_last_nm": [float(amp_v[0]), float(amp_v[-1])],
    }
    return out


# ---------------------------------------------------------------------------------------
# output
# ---------------------------------------------------------------------------------------
def _f(x, fmt="{:.2f}", none="-"):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return none
    return fmt.format(x)


def print_table(rows: list[dict]) -> None:
    head = ["example", "VEDA s", "first run s", "warm s", "speed-up", "RHS/cycle",
            "max|dA| nm", "max|dphi| deg", "excluded"]
    lines = []
    for r in rows:
        if "skipped" in r:
            continue
        acc = r.get("accuracy")
        if isinstance(acc, dict) and "max_amp_diff_nm" in acc:
            da = f"{acc['max_amp_diff_nm']:.1e}"
            dp = f"{acc['max_phase_diff_deg']:.1e}"
            ex = f"{acc['excluded_points']}/{acc['points']}"
        else:
            da = dp = ex = "n/a"
        first = _f(r.get("first_run_s"), "{:.1f}") if "first_run_error" not in r else "failed"
        lines.append([r["example"], _f(r.get("veda_s"), "{:.2f}"), first,
                      _f(r.get("warm_s"), "{:.3f}"), _f(r.get("speedup"), "{:.0f}x"),
                      _f(r.get("rhs_per_cycle"), "{:.0f}"), da, dp, ex])
    widths = [max(len(h), *(len(l[i]) for l in lines)) if lines else len(h) for i, h in enumerate(head)]
    fmt = "  ".join("{:<%d}" % w if i == 0 else "{:>%d}" % w for i, w in enumerate(widths))
    print(fmt.format(*head))
    print(fmt.format(*["-" * w for w in widths]))
    for l in lines:
        print(fmt.format(*l))
    for r in rows:
        if "skipped" in r:
            print(f"skipped {r['example']}: {r['skipped']}")
        elif "first_run_error" in r:
            print(f"{r['example']}: first run failed: {r['first_run_error'].splitlines()[0]}")
        elif isinstance(r.get("accuracy"), str):
            print(f"{r['example']}: accuracy {r['accuracy']}")
        elif isinstance(r.get("accuracy"), dict) and "max_amp_diff_nm" not in r["accuracy"]:
            acc = r["accuracy"]
            if "max_deflection_diff_nm" in acc:
                print(f"{r['example']}: no amplitude/phase; max |deflection difference| against "
                      f"the tight run {acc['max_deflection_diff_nm']:.1e} nm over {acc['points']} points")
            else:
                print(f"{r['example']}: accuracy {acc}")
        if "first_import_s" in r:
            print(f"  {r['example']}: first process {r['first_process_s']:.1f} s in all "
                  f"(import vedapy {r['first_import_s']:.1f} s); warm-up run in this process "
                  f"{r['warmup_s']:.2f} s")


def print_slice(s: dict) -> None:
    start = (f"after a {s['settle_cycles']}-cycle settle by vedapy at Z held"
             if s["settle_cycles"] else "from the linear steady state")
    print(f"\nvedapy vs scipy solve_ivp (DOP853, the same rtol and atol), am-approach-basic/1: "
          f"{s['cycles']} drive cycles from Z = {s['z_start_nm']} nm approaching at 200 nm/s, "
          f"{start}")
    print(f"  vedapy {s['vedapy_s'] * 1e3:9.2f} ms  ({s['vedapy_s'] / s['cycles'] * 1e6:8.1f} us/cycle,"
          f" {s['vedapy_rhs_per_cycle']:.0f} RHS/cycle)")
    print(f"  scipy  {s['scipy_s'] * 1e3:9.2f} ms  ({s['scipy_s'] / s['cycles'] * 1e6:8.1f} us/cycle,"
          f" {s['scipy_rhs_per_cycle']:.0f} RHS/cycle, {s['scipy_events']} contact events)")
    print(f"  ratio scipy / vedapy: {s['ratio']:.0f}x (measured in this run)")
    print(f"  per-cycle agreement: max |dA| = {s['max_amp_diff_nm']:.2e} nm, "
          f"max |dphi| = {s['max_phase_diff_deg']:.2e} deg "
          f"(mean A = {s['mean_amplitude_nm']:.4f} nm, mean phase = {s['mean_phase_deg']:.3f} deg)")


def print_scaled(rows: list[dict], s: dict) -> None:
    """am-approach-basic/1's times scaled to the yardstick machine (an estimate, labelled)."""
    if s["z_start_nm"] != 20.0 or s["settle_cycles"] != 1200:
        return
    row = next((r for r in rows if r.get("example") == "am-approach-basic/1" and "warm_s" in r), None)
    if row is None:
        return
    factor = REFERENCE_SCIPY_S_PER_CYCLE / (s["scipy_s"] / s["cycles"])
    parts = [f"warm {row['warm_s'] * factor:.2f} s"]
    if row.get("first_process_s") is not None:
        parts.append(f"first process {row['first_process_s'] * factor:.1f} s")
    print(f"\nmachine yardstick: the scipy slice took {s['scipy_s'] / s['cycles'] * 1e3:.1f} ms/cycle "
          f"here, {REFERENCE_SCIPY_S_PER_CYCLE * 1e3:.1f} ms where the targets were set; "
          f"am-approach-basic/1 scaled by that factor ({factor:.2f}): {', '.join(parts)} "
          "(an estimate, not a measurement)")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Time vedapy's examples against VEDA and a scipy reference.")
    ap.add_argument("--only", action="append", metavar="NAME", help="run only this example (repeatable)")
    ap.add_argument("--quick", action="store_true",
                    help=f"shorten approach examples to {QUICK_SPAN * 1e9:g} nm of Z travel and the "
                         "scipy slice to 20 cycles (for development)")
    ap.add_argument("--json", metavar="OUT", help="write all numbers to this JSON file")
    ap.add_argument("--repeat", type=int, default=2, help="warm runs to take the best of (default 2)")
    ap.add_argument("--no-cold", action="store_true", help="skip the fresh-process first runs")
    ap.add_argument("--no-accuracy", action="store_true", help="skip the tight-tolerance runs")
    ap.add_argument("--no-slice", action="store_true", help="skip the vedapy vs scipy slice")
    ap.add_argument("--slice-z", type=float, default=20.0, help="Z [nm] of the slice (default 20)")
    ap.add_argument("--slice-cycles", type=int, default=None, help="cycles of the slice (default 100)")
    ap.add_argument("--slice-settle", type=int, default=1200,
                    help="cycles vedapy settles at Z held before the slice (0: both start from "
                         "the linear steady state; default 1200)")
    ap.add_argument("--reference-dir", type=Path, default=None,
                    help=f"VEDA reference folder (default {DEFAULT_REFERENCE})")
    ap.add_argument("--timeout", type=float, default=600.0,
                    help="time limit of a first run [s]; an example that exceeds it is skipped "
                         "(default 600)")
    ap.add_argument("--child", metavar="NAME", help=argparse.SUPPRESS)
    ap.add_argument("--set", action="append", default=[], help=argparse.SUPPRESS)
    args = ap.parse_args(argv)

    if args.child:
        child_main(args.child, args.set)
        return 0

    reference = args.reference_dir or Path(os.environ.get("VEDAPY_VEDA_REFERENCE", DEFAULT_REFERENCE))
    if not reference.is_dir():
        log(f"note: VEDA reference folder {reference} not found; VEDA times will be '-'")
    import vedapy
    names = vedapy.examples.names()
    if args.only:
        unknown = [n for n in args.only if n not in names]
        if unknown:
            log(f"unknown example(s): {', '.join(unknown)}; known: {', '.join(names)}")
            return 2
        names = [n for n in names if n in args.only]

    import platform
    meta = {"vedapy_version": getattr(vedapy, "__version__", "?"), "python": platform.python_version(),
            "machine": platform.machine(), "cpus": os.cpu_count(), "quick": args.quick,
            "date": time.strftime("%Y-%m-%d %H:%M:%S")}
    try:
        meta["load_average"] = os.getloadavg()
    except OSError:
        pass
    rows = []
    for name in names:
        try:
            rows.append(bench_example(name, args, reference))
        except Exception as exc:  # noqa: BLE001
            log(traceback.format_exc())
            rows.append({"example": name, "skipped": f"failed: {type(exc).__name__}: {exc}"})

    print(f"\nvedapy {meta['vedapy_version']} on {meta['cpus']} CPUs ({'quick' if args.quick else 'full'} "
          f"fidelity); timings on a shared machine are indicative\n")
    print_table(rows)

    slice_ = None
    if not args.no_slice and (not args.only or "am-approach-basic/1" in args.only):
        n = args.slice_cycles or (20 if args.quick else 100)
        try:
            slice_ = bench_slice(args.slice_z, n, args.slice_settle, args.repeat + 3)
            print_slice(slice_)
            if not args.quick:          # the quick runs are shorter than the example
                print_scaled(rows, slice_)
        except Exception as exc:  # noqa: BLE001
            log(traceback.format_exc())
            print(f"\nvedapy vs scipy slice failed: {type(exc).__name__}: {exc}")

    if args.json:
        Path(args.json).write_text(json.dumps({"meta": meta, "examples": rows, "scipy_slice": slice_},
                                              indent=1, default=float))
        log(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
