"""Example custom force laws (``sample.model = "custom"``, docs/user-guide.md).

``dmt`` is the DMT law of am-approach-basic/1's sample (manual eq. 8) written out:
R = 20 nm, H = 7.1e-20 J, a0 = 0.164 nm, E_tip = 130 GPa, E_sample = 1.2 GPa, both
Poisson ratios 0.3. ``sample = { model = "custom", force = "vedapy.examples.forces:dmt",
switching_gaps = ["0.164 nm"] }`` reproduces ``model = "dmt"`` with those parameters.
"""
import math

A0 = 0.164e-9
HR6 = 7.1e-20 * 20e-9 / 6.0
E_STAR = 1.0 / ((1.0 - 0.3**2) / 130e9 + (1.0 - 0.3**2) / 1.2e9)
K_HERTZ = 4.0 / 3.0 * E_STAR * math.sqrt(20e-9)


def dmt(gap, rate):
    """DMT force [N] at gap [m] (the rate is not used)."""
    if gap > A0:
        return -HR6 / (gap * gap)
    d = A0 - gap
    return -HR6 / (A0 * A0) + K_HERTZ * d * math.sqrt(d)


HAMAKER, R0 = 3.4e-20, 0.3e-9       # force-viewer/3's pressure law, written out


def lennard_jones_pressure(h):
    """Attard's default plate-plate pressure [Pa] at separation h [m] (the example for
    ``sample.pressure`` of model attard): A / (6 pi h^3) [(r0 / h)^6 - 1]."""
    return HAMAKER / (6.0 * math.pi * h**3) * ((R0 / h) ** 6 - 1.0)
