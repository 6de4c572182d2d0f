"""am-approach-steady-state (manual III E): AM approach curves from the single-harmonic
steady state: config sections, the rounding of a second drive frequency (winding number),
the compiled cycle integrals and Z solve, the tool."""
from . import tool  # noqa: F401  (registration)
