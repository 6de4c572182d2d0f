"""Where numba keeps vedapy's compiled kernels.

numba invalidates a cached function only when its own source file changes, not when a
function it inlines (in another module) does. vedapy's engine inlines the models and
the system into one cached loop, so the cache lives in a folder named after a hash of
every source file of the package: any change to any kernel starts a fresh cache.
Set NUMBA_CACHE_DIR to override the location.
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path


def configure() -> None:
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    pkg = Path(__file__).resolve().parent
    h = hashlib.sha1()
    for f in sorted(pkg.rglob("*.py")):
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
