"""Continuation of periodic orbits (issue 16, "beyond VEDA: the whole bifurcation diagram").

Periodic orbits are fixed points of the engine's period map (period_map), found by
shooting (shooting: Newton, finite-difference monodromy matrix) and continued in Z or in
the drive frequency by pseudo-arclength continuation around folds (arclength); their
Floquet multipliers give the stability and the bifurcations (stability). run holds
`vedapy continue`; harmonic_balance a single-harmonic check of the shooting solution.
"""
from __future__ import annotations

__all__ = ["run_continuation"]


def run_continuation(config, overrides=(), on_point=None):
    """See :func:`vedapy.continuation.run.run_continuation`."""
    from .run import run_continuation as _run
    return _run(config, overrides, on_point)
