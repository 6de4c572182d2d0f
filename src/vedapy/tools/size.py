"""How big a run is, before it starts: drive cycles, samples, memory, an estimated time.

A config can ask for far more than a machine can give without any single value being
wrong: ``z_start = "35 um"`` at 200 nm/s and 350 kHz is 61 million drive cycles (about an
hour), ``points_per_cycle = 100000`` with 10,000 recorded cycles is 10^9 samples (tens
of GB). Each tool estimates its run (``Tool.estimate``); :func:`check_run_size` refuses a
run whose memory cannot fit, and one that is long or large unless the user confirmed it
(``simulation.allow_long_run = true``, or ``vedapy run --yes``).
"""
from __future__ import annotations

import os
from dataclasses import dataclass

from ..config.errors import ConfigError

__all__ = ["RunSize", "check_run_size", "SECONDS_PER_CYCLE_PER_MODE", "LONG_RUN_SECONDS",
           "LARGE_RUN_BYTES"]

# A drive cycle costs 20-80 us per eigenmode on the machines vedapy has been measured on
# (am-approach-basic/1: 62,450 cycles in 1.6-5 s warm); the estimate takes the slow end.
SECONDS_PER_CYCLE_PER_MODE = 80e-6
LONG_RUN_SECONDS = 600.0                 # above this, a run needs confirmation
LARGE_RUN_BYTES = 2 * 2**30              # so does one whose arrays exceed this
MEMORY_FRACTION = 0.8                    # of the physical memory: never attempted beyond


@dataclass(frozen=True)
class RunSize:
    """The size of a run, as its tool estimates it before integrating."""

    cycles: float              # drive cycles integrated (transient included)
    modes: int                 # eigenmodes integrated
    output_points: int         # points of the result's main dimension
    history_samples: float     # time-history samples (points_per_cycle x cycles x histories)
    bytes: float               # memory of the arrays the run allocates and returns
    stiff: bool = False        # the implicit method (several times the cost per cycle)

    @property
    def seconds(self) -> float:
        """Estimated wall time [s] (an order of magnitude: the machine and the contact
        regime change it by several times)."""
        return self.cycles * self.modes * SECONDS_PER_CYCLE_PER_MODE * (5.0 if self.stiff else 1.0)

    def describe(self) -> str:
        return (f"{self.cycles:,.0f} drive cycles ({self.modes} mode{'s' * (self.modes > 1)}), "
                f"{self.output_points:,} output points, {self.history_samples:,.0f} time-history "
                f"samples, {_bytes(self.bytes)} of memory, about {_duration(self.seconds)}")


def physical_memory() -> float:
    """The machine's physical memory [bytes] (inf where the system does not say)."""
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):   # pragma: no cover - non-POSIX
        return float("inf")


def check_run_size(size: RunSize, confirmed: bool) -> None:
    """Refuse a run that cannot fit in memory; refuse a long or large one unless
    `confirmed`."""
    limit = MEMORY_FRACTION * physical_memory()
    if size.bytes > limit:
        raise ConfigError(
            f"this run would need {_bytes(size.bytes)} of memory, more than this machine can give "
            f"({_bytes(limit)}): {size.describe()}; check the Z range and speed, the recorded "
            f"cycles, the time histories (output.time_histories, simulation.points_per_cycle) "
            f"and the points")
    if confirmed:
        return
    if size.seconds > LONG_RUN_SECONDS or size.bytes > LARGE_RUN_BYTES:
        raise ConfigError(
            f"this is a large run: {size.describe()}. If that is what you want, set "
            f"simulation.allow_long_run = true (command line: vedapy run --yes); otherwise check "
            f"the Z range, the speeds and the recorded cycles")


def _bytes(n: float) -> str:
    for unit, scale in (("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if n >= scale:
            return f"{n / scale:,.1f} {unit}"
    return f"{n:.0f} B"


def _duration(seconds: float) -> str:
    if seconds >= 2 * 86400:
        return f"{seconds / 86400:,.0f} days"
    if seconds >= 2 * 3600:
        return f"{seconds / 3600:,.1f} hours"
    if seconds >= 120:
        return f"{seconds / 60:,.0f} minutes"
    return f"{seconds:.0f} s"
