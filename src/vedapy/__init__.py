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

from . import cantilever, examples  # noqa: E402,F401
from .api import parse, run  # noqa: E402,F401
from .config.errors import ConfigError  # noqa: E402,F401
from .numerics.status import SimulationError  # noqa: E402,F401
from .notices import VedapyWarning  # noqa: E402,F401

__all__ = ["run", "parse", "examples", "cantilever", "ConfigError", "SimulationError",
           "VedapyWarning", "__version__"]
