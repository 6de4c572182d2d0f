"""Where numba keeps vedapy's compiled kernels.

numba invalidates a cached function only when its own source file changes, not when a
function it inlines (in another module) does. vedapy's engine inlines the models and
the system into one cached loop, so the cache lives in a folder named after a hash of
the source files of the compiled layers (numerics, engine, interactions): any change to
any kernel starts a fresh cache, while edits elsewhere (CLI, tools, docs) keep it.
Set NUMBA_CACHE_DIR to override the location.
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path


COMPILED_PACKAGES = ("numerics", "engine", "interactions")
COMPILED_MODULES = ("constants.py",)   # read by kernels as compile-time constants


def configure() -> None:
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    pkg = Path(__file__).resolve().parent
    h = hashlib.sha1()
    files = [f for sub in COMPILED_PACKAGES for f in (pkg / sub).rglob("*.py")]
    files += [pkg / name for name in COMPILED_MODULES if (pkg / name).exists()]
    for f in sorted(files):
        h.update(f.relative_to(pkg).as_posix().encode())
        h.update(f.read_bytes())
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "vedapy" / "numba"
    target = base / h.hexdigest()[:16]
    try:
        target.mkdir(parents=True, exist_ok=True)
    except OSError:
        return   # fall back to numba's default (next to the sources)
    import numba
    numba.config.CACHE_DIR = str(target)
