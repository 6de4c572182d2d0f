"""The VEDA tools: one module per tool family, each registering its tools in TOOLS.

Every tool is declared here by name with its module, imported on the first use of the
name (``TOOLS.get``), so a run imports only its own tool while ``TOOLS.names()`` lists all.
"""
from .base import TOOLS, ParsedConfig, Progress, Tool, plot_defaults  # noqa: F401

for _module, _names in {
        "approach": ("am-approach-basic", "am-approach-advanced"), "single_point": ("single-point",),
        "force_viewer": ("force-viewer",), "force_distance": ("force-distance",),
        "scan": ("am-scan-basic", "am-scan-advanced"), "contact_scan": ("contact-scan",),
        "frequency_sweep": ("frequency-sweep",), "peak_force": ("peak-force",),
        "fm_approach": ("fm-approach",), "steady_state": ("am-approach-steady-state",)}.items():
    TOOLS.declare(f"{__name__}.{_module}", *_names)
del _module, _names
