"""Contact laws shared by several tip-sample models, written once.

Coefficient functions (Python, at pack time, SI) and the compiled force laws the
kernels call (numba, SI). A force law takes an indentation ``delta`` [m] and clamps it
at zero, so a kernel may evaluate it a rounding error outside its branch.

References
----------
Manual IV A 3 (eq. 4, Hertz sphere), IV A 4 (eq. 7, Sneddon cone), IV A 5 (eq. 8,
saturated van der Waals).
"""
from __future__ import annotations

import math
from ..numerics.jit import kernel


__all__ = ["hertz_sphere_coefficient", "sneddon_cone_coefficient", "power_15", "power_2",
           "vdw_saturated"]


def hertz_sphere_coefficient(e_star: float, radius: float) -> float:
    """K = 4/3 E* sqrt(R) [N/m^1.5] of F = K delta^(3/2) (manual eq. 4)."""
    return 4.0 / 3.0 * e_star * math.sqrt(radius)


def sneddon_cone_coefficient(e_star: float, half_angle: float) -> float:
    """K = 2 E* tan(theta) / pi [N/m^2] of F = K delta^2 (manual eq. 7)."""
    return 2.0 * e_star * math.tan(half_angle) / math.pi


@kernel(inline=True)
def power_15(delta):
    """max(delta, 0)^(3/2)."""
    if delta <= 0.0:
        return 0.0
    return delta * math.sqrt(delta)


@kernel(inline=True)
def power_2(delta):
    """max(delta, 0)^2."""
    if delta <= 0.0:
        return 0.0
    return delta * delta


@kernel(inline=True)
def vdw_continued(hr6, gap, a0):
    """Van der Waals force -H R / (6 gap^2) [N] of the non-contact branch, continued
    analytically below a0 (down to a0/2, then held): a step that overshoots the contact
    point integrates a smooth force, so it is accepted and the crossing is located on
    its dense output instead of the step being rejected at an artificial kink."""
    if hr6 == 0.0:
        return 0.0
    d = gap if gap > 0.5 * a0 else 0.5 * a0
    return -hr6 / (d * d)


@kernel(inline=True)
def vdw_saturated(hr6, gap, a0):
    """Van der Waals force -H R / (6 max(gap, a0)^2) [N] (manual eq. 8); 0 if H R = 0."""
    if hr6 == 0.0:
        return 0.0
    d = gap if gap > a0 else a0
    return -hr6 / (d * d)
