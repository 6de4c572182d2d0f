"""Where numba keeps vedapy's compiled kernels.

numba invalidates a cached function only when its own source file changes, not when a
function it inlines (in another module) does. vedapy's engine inlines the models and
the system into one cached loop, so the cache lives in a folder named after a hash of
the source files of the compiled layers (numerics, engine, interactions, instruments): any change to
any kernel starts a fresh cache, while edits elsewhere (CLI, tools, docs) keep it.
Set NUMBA_CACHE_DIR to override the location.

The folder is handed to numba through NUMBA_CACHE_DIR, which numba reads when it is
imported, so that ``import vedapy`` does not import numba (and the rest of the compiled
layers) before a command needs them; if numba is already imported, its config is set too.
"""
from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path


COMPILED_PACKAGES = ("numerics", "engine", "interactions", "instruments")
COMPILED_MODULES = ("constants.py",)   # read by kernels as compile-time constants


def configure() -> None:
    """Point numba's cache at vedapy's folder for the current sources."""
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
    os.environ["NUMBA_CACHE_DIR"] = str(target)
    numba = sys.modules.get("numba")
    if numba is not None:
        numba.config.CACHE_DIR = str(target)
