"""Prescribed tip paths shared by the physics tests."""
import math


def half_sine(start, depth, duration):
    """One tap from gap `start` [m] to `depth` [m] below the surface and back in
    `duration` [s]: gap = start - (start + depth) sin(pi t / T), and its rate."""
    amp = start + depth

    def gap(t):
        return start - amp * math.sin(math.pi * t / duration)

    def rate(t):
        return -amp * math.pi / duration * math.cos(math.pi * t / duration)
    return gap, rate
