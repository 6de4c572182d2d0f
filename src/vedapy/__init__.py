"""vedapy: Virtual Environment for Dynamic AFM, in Python.

>>> import vedapy
>>> ds = vedapy.run(vedapy.examples.load("am-approach-basic/1"))   # doctest: +SKIP
"""
__version__ = "0.1.0"

import os as _os

# vedapy's work is single-threaded compiled loops; idle OpenBLAS worker threads spin and
# steal a core from them (effective only if numpy is not imported yet; parameter studies
# parallelise over processes instead)
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    _os.environ.setdefault(_var, "1")

from ._numba_cache import configure as _configure_numba_cache  # noqa: E402

_configure_numba_cache()

# The public names are loaded on first use, so that ``import vedapy`` (and the command
# line, which starts with it) costs milliseconds and a Ctrl-C at start-up reaches the
# CLI's handler instead of interrupting an import.
_LAZY = {"run": ("api", "run"), "parse": ("api", "parse"), "sweep": ("sweep", None), "examples": ("examples", None),
         "cantilever": ("cantilever", None), "ConfigError": ("config.errors", "ConfigError"),
         "SimulationError": ("numerics.status", "SimulationError"),
         "VedapyWarning": ("notices", "VedapyWarning")}

__all__ = ["run", "parse", "sweep", "examples", "cantilever", "ConfigError", "SimulationError",
           "VedapyWarning", "__version__"]


def __getattr__(name):
    if name not in _LAZY:
        raise AttributeError(f"module 'vedapy' has no attribute {name!r}")
    import importlib
    module, attr = _LAZY[name]
    value = importlib.import_module(f".{module}", __name__)
    value = value if attr is None else getattr(value, attr)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
