"""The two ways vedapy compiles numerical code with numba (one place for the options).

``kernel``: compiled once and cached on disk; IEEE error semantics (a division by zero
gives inf/nan that the loop reports as a non-finite state, instead of raising);
numba's reference counting off (``_nrt=False``) — the kernels never allocate, and
counting references on every array passed between the engine's functions cost more
than the arithmetic. ``kernel(inline=True)`` is inlined into its callers.

``generic``: functions that take other jitted functions as arguments (the integrator).
They cannot be cached on their own (numba cannot cache a specialisation on a function
argument across processes); a ``kernel`` that names the concrete functions as globals
(engine.loop) calls them, and its cached machine code carries them along.
"""
from __future__ import annotations

import numba as nb

__all__ = ["kernel", "generic"]

_OPTIONS = dict(cache=True, error_model="numpy", _nrt=False)


def kernel(fn=None, *, inline: bool = False):
    """Decorator: a cached, non-allocating numba kernel (optionally always inlined)."""
    opts = dict(_OPTIONS, inline="always") if inline else dict(_OPTIONS)
    if fn is None:
        return lambda f: nb.njit(**opts)(f)
    return nb.njit(**opts)(fn)


def generic(fn=None, *, inline: bool = False):
    """Decorator: a function over function arguments, never cached itself (optionally
    always inlined)."""
    opts = dict(error_model="numpy", _nrt=False)
    if inline:
        opts["inline"] = "always"
    if fn is None:
        return lambda f: nb.njit(**opts)(f)
    return nb.njit(**opts)(fn)
