"""Start-up and first-run times of the command line, as ratios to the machine yardstick.

Every figure is a whole process timed from outside (wall time, median of --repeat runs
after one warm-up run), divided by ../shared/benchmarks/yardstick.py timed in the same run:

| figure | what runs | divided by | issue 18 target |
|---|---|---|---|
| import | ``python -c "import vedapy"`` | yardstick warm | <= 0.3 |
| force-viewer | ``vedapy run --example force-viewer/1 -o tmp.nc`` (warm cache) | yardstick warm | <= 0.8 |
| floor | the libraries a force-viewer run needs, imported, and a small result written, without vedapy (``FLOOR``) | yardstick warm | |
| first run | the README's first command, ``vedapy run --example am-approach-basic/1 -o ex1.nc --plot ex1.png``, on an empty cache (new NUMBA_CACHE_DIR and XDG_CACHE_HOME) | yardstick cold process | <= 2 |
| after warmup | the same command after ``vedapy warmup`` into another empty cache (``--warmup``) | yardstick cold process | |
| reinstalled | the same command from a second copy of the package installed elsewhere (``pip install --target``), on the cache the first copy filled (``--reinstall``) | yardstick cold process | warm: no compile |

The yardstick's warm time is the minimum of 3 in-process runs (``warm_seconds``); its cold
process is a fresh interpreter that compiles and runs it on an empty cache
(``cold_seconds``), here the median of --cold-repeat such processes.

    python benchmarks/bench_startup.py [--repeat 5] [--cold-repeat 1] [--no-first-run]
                                       [--warmup] [--reinstall] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
SHARED = Path(os.environ.get("VEDAPY_SHARED", REPO.parent / "shared"))
# The floor of a force-viewer process: the libraries it cannot do without, imported and
# used as little as possible, with no vedapy code: numba loading one cached compiled
# function (the model's force; numba's first load from its cache sets up its lowering
# registries, ~0.4 s), scipy.optimize (the branch switches), pydantic and pint (the config
# and its units; pint's registry from its disk cache, as vedapy loads it), xarray with
# h5netcdf (the result file). xarray's to_netcdf imports dask.distributed when dask is
# installed (the test extra here), and pint imports dask.base.
FLOOR = """
import numpy as np, numba, scipy.optimize, pydantic, pint, xarray as xr, sys

@numba.njit(cache=True)
def force(d):
    return -1e-19 / (6.0 * d * d)

force(1e-9)
pint.UnitRegistry(cache_folder=sys.argv[1])
xr.Dataset({"force": ("gap", np.zeros(1000))}).to_netcdf(sys.argv[2], engine="h5netcdf")
"""
README_COMMAND = ["run", "--example", "am-approach-basic/1", "-o", "ex1.nc", "--plot", "ex1.png"]


def _vedapy(*args) -> list[str]:
    return [sys.executable, "-m", "vedapy.cli", *args]


def _time(cmd, env=None, cwd=None) -> tuple[float, str]:
    """Wall time of one process (it must succeed) and what it printed."""
    t = time.perf_counter()
    done = subprocess.run(cmd, env=env, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          text=True)
    seconds = time.perf_counter() - t
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd))} failed ({done.returncode}): {done.stdout[-2000:]}")
    return seconds, done.stdout


def _median(cmd, repeat, env=None, cwd=None, warmup=1) -> dict:
    for _ in range(warmup):
        _time(cmd, env, cwd)
    times = [_time(cmd, env, cwd)[0] for _ in range(repeat)]
    out = {"median_s": statistics.median(times), "min_s": min(times), "max_s": max(times)}
    print(f"  {' '.join(map(str, cmd))[-70:]}: {out['median_s']:.3f} s", file=sys.stderr)
    return out


def _empty_cache_env(root: Path, base=None) -> dict:
    """An environment whose vedapy/numba cache is the new empty folder ``root``."""
    env = dict(base or os.environ)
    env["NUMBA_CACHE_DIR"] = str(root / "numba")
    env["XDG_CACHE_HOME"] = str(root / "xdg")
    return env


def _compiled_kernels(stderr: str) -> int:
    """How many functions numba compiled and saved (NUMBA_DEBUG_CACHE=1 lines)."""
    return sum(1 for line in stderr.splitlines() if line.startswith("[cache] data saved"))


def first_run(env: dict, cwd: Path) -> dict:
    """The README's first command in a fresh process on the cache of ``env``."""
    env = dict(env, NUMBA_DEBUG_CACHE="1")
    seconds, err = _time(_vedapy(*README_COMMAND, "--overwrite"), env, cwd)
    out = {"s": seconds, "compiled": _compiled_kernels(err),
           "messages": [line for line in err.splitlines() if line.startswith("vedapy:")]}
    print(f"  first command: {seconds:.1f} s, {out['compiled']} functions compiled", file=sys.stderr)
    return out


def reinstall_check(cwd: Path) -> dict:
    """Two copies of the package under different paths (``pip install --target``): the
    first fills an empty cache, the second must find everything there (no compile)."""
    with tempfile.TemporaryDirectory(prefix="vedapy-reinstall-") as tmp:
        tmp = Path(tmp)
        for name in ("site-a", "site-b"):
            subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
                            "--target", str(tmp / name), str(REPO)],
                           check=True, stdout=subprocess.DEVNULL)
        env = _empty_cache_env(tmp / "cache")
        out = {}
        for name in ("site-a", "site-b"):
            e = dict(env, PYTHONPATH=str(tmp / name))
            out[name] = first_run(e, cwd)
        return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="counted runs of each process (median)")
    ap.add_argument("--cold-repeat", type=int, default=1, help="yardstick cold processes (median)")
    ap.add_argument("--no-first-run", action="store_true", help="skip the empty-cache run")
    ap.add_argument("--warmup", action="store_true", help="also: vedapy warmup, then the first command")
    ap.add_argument("--reinstall", action="store_true", help="also: the cache across two install paths")
    ap.add_argument("--json", help="write the figures to this file")
    args = ap.parse_args(argv)

    sys.path.insert(0, str(SHARED / "benchmarks"))
    from yardstick import cold_seconds, warm_seconds

    work = Path(tempfile.mkdtemp(prefix="vedapy-bench-startup-"))
    rows, extra = [], {}
    try:
        print("yardstick ...", file=sys.stderr)
        warm = warm_seconds()
        cold = statistics.median(cold_seconds() for _ in range(args.cold_repeat))
        print(f"yardstick warm {warm:.3f} s, cold process {cold:.2f} s", file=sys.stderr)

        r = _median([sys.executable, "-c", "import vedapy"], args.repeat, cwd=work)
        rows.append(("import vedapy", r, warm, "warm", 0.3))
        r = _median(_vedapy("run", "--example", "force-viewer/1", "-o", "tmp.nc", "--overwrite"),
                    args.repeat, cwd=work)
        rows.append(("vedapy run --example force-viewer/1", r, warm, "warm", 0.8))
        (work / "floor.py").write_text(FLOOR)      # (a file: numba caches what a file defines)
        r = _median([sys.executable, str(work / "floor.py"), str(work / "pint"), str(work / "floor.nc")],
                    args.repeat, cwd=work)
        rows.append(("floor: its libraries, no vedapy", r, warm, "warm", None))
        if not args.no_first_run:
            f = first_run(_empty_cache_env(work / "cache-first"), work)
            extra["first_run"] = f
            rows.append(("first command, empty cache", {"median_s": f["s"]}, cold, "cold", 2.0))
        if args.warmup:
            env = _empty_cache_env(work / "cache-warmup")
            seconds, _ = _time(_vedapy("warmup"), env, work)
            extra["warmup_s"] = seconds
            rows.append(("vedapy warmup, empty cache", {"median_s": seconds}, cold, "cold", None))
            f = first_run(env, work)
            extra["after_warmup"] = f
            rows.append(("first command after warmup", {"median_s": f["s"]}, cold, "cold", None))
        if args.reinstall:
            extra["reinstall"] = reinstall_check(work)
            for name, f in extra["reinstall"].items():
                rows.append((f"first command, install {name}", {"median_s": f["s"]}, cold, "cold", None))
    except (RuntimeError, subprocess.CalledProcessError) as exc:     # the figures so far are kept
        print(f"stopped: {exc}", file=sys.stderr)
    finally:
        shutil.rmtree(work, ignore_errors=True)

    print(f"\nyardstick: warm {warm:.3f} s, cold process {cold:.2f} s")
    print(f"{'process':40s} {'median s':>9s} {'range s':>13s} {'ratio':>7s} {'to':>5s} {'target':>7s}")
    for name, r, ref, which, target in rows:
        span = f"{r['min_s']:.2f}-{r['max_s']:.2f}" if "min_s" in r else ""
        print(f"{name:40s} {r['median_s']:9.3f} {span:>13s} {r['median_s'] / ref:7.2f} {which:>5s} "
              f"{'' if target is None else f'<= {target}':>7s}")
    for key in ("first_run", "after_warmup"):
        if key in extra:
            print(f"{key}: {extra[key]['compiled']} functions compiled; CLI said: "
                  f"{' | '.join(extra[key]['messages']) or '(nothing)'}")
    if "reinstall" in extra:
        for name, f in extra["reinstall"].items():
            print(f"reinstall {name}: {f['compiled']} functions compiled")
    if args.json:
        Path(args.json).write_text(json.dumps(dict(
            yardstick_warm_s=warm, yardstick_cold_s=cold,
            rows=[dict(name=n, **r, ratio=r["median_s"] / ref, to=w, target=t) for n, r, ref, w, t in rows],
            **extra), indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
