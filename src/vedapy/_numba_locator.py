"""numba's cache locator for vedapy's kernels (see vedapy._numba_cache for the why).

numba imports this module by the name in ``NUMBA_CACHE_LOCATOR_CLASSES`` the first time
it caches a function; for a function whose file does not import vedapy the locator
declines and numba's own locators take it.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

from numba.core.caching import _CacheLocator

from ._numba_cache import cache_folder, cache_root, closure_hash


_ENSURED: set = set()


class ClosureCacheLocator(_CacheLocator):
    """Caches a vedapy function under ``<root>/<its folder>/<closure hash>``; the
    closure hash is also its source stamp, so any edit to a file the function can
    inline makes the cached code stale."""

    def __init__(self, py_func, path: Path, folder: str, root: Path):
        self._lineno = py_func.__code__.co_firstlineno
        self._py_file = str(path)          # (numba's warnings name it)
        self._stamp = closure_hash(path)
        self._cache_path = str(root / folder / self._stamp)

    @classmethod
    def from_function(cls, py_func, py_file):
        folder = cache_folder(py_file)
        if folder is None:
            return None
        path = Path(py_file).resolve()
        # a read-only home (a cluster node): the temporary folder, still keyed by closure
        uid = getattr(os, "getuid", lambda: 0)()
        for root in (cache_root(), Path(tempfile.gettempdir()) / f"vedapy-numba-{uid}"):
            self = cls(py_func, path, folder, root)
            try:
                self.ensure_cache_path()
            except OSError:
                continue
            return self
        return None

    def ensure_cache_path(self):
        # (numba's makes the folder and writes a test file: once per folder and process
        # is enough, for a few hundred kernels in a handful of folders)
        if self._cache_path not in _ENSURED:
            super().ensure_cache_path()
            _ENSURED.add(self._cache_path)

    def get_cache_path(self):
        return self._cache_path

    def get_source_stamp(self):
        return self._stamp

    def get_disambiguator(self):
        return str(self._lineno)
