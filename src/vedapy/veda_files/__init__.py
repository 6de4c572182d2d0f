"""Import of VEDA's own files (Rappture ``driver.xml`` / ``run.xml``): its inputs as a
vedapy config, its output curves as an xarray Dataset with vedapy's variable names.

* :func:`import_inputs` -> :class:`Imported`: the config (a dict, the TOML structure),
  what each VEDA parameter became, and the parameters that could not be mapped, each
  with its reason (``vedapy import-veda driver.xml -o mine.toml``).
* :func:`import_results` -> ``xarray.Dataset`` of a ``run.xml``'s curves
  (``vedapy import-veda run.xml --results -o veda.nc``).

XML is parsed with defusedxml: documents with a DTD, entity declarations or external
references are refused (billion laughs, external entities).
"""
from .inputs import VedaFileError, read_inputs  # noqa: F401
from .mapping import Imported, import_inputs  # noqa: F401
from .results import import_results  # noqa: F401

__all__ = ["import_inputs", "import_results", "Imported", "VedaFileError", "read_inputs"]
