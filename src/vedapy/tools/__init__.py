"""The VEDA tools: one module per tool family; importing registers them in TOOLS."""
from .base import TOOLS, ParsedConfig, Progress, Tool, plot_defaults  # noqa: F401
from . import approach, single_point  # noqa: F401  (registration)
from . import force_viewer  # noqa: F401  (registration)
from . import force_distance  # noqa: F401  (registration)
from . import scan  # noqa: F401  (registration)
from . import contact_scan  # noqa: F401  (registration)
from . import frequency_sweep  # noqa: F401  (registration)
from . import peak_force  # noqa: F401  (registration)
from . import fm_approach  # noqa: F401  (registration)
from . import steady_state  # noqa: F401  (registration)
