"""The Z stage's program: segments between knots (hold, ramp, parabolic turnaround,
sine), continuous in Z and in speed where the protocol is, and reversed at a trigger."""
import math

import numpy as np
import pytest

from vedapy.engine import zstage as Z


def program(zp, lam=1e-9, om=1.0):
    fp = np.zeros(Z.Z_END)
    Z.pack_program(fp, zp.segments(lam, om), None if zp.trigger is None else zp.trigger / lam)
    return fp


def z_at(fp, t):
    """Z and dZ/dtau at tau t, moving through the knots as the engine's events would."""
    Z.pack_program(fp, [Z.segment(fp, k) for k in range(Z.last_segment(fp) + 1)])
    while Z.current_segment(fp) < Z.last_segment(fp) and Z.segment(fp, Z.current_segment(fp) + 1)[0] <= t:
        fp[Z.Z_CUR] += 1
    return Z.z_position(t, fp)


def test_triangle_with_rounded_turnaround():
    # 10 nm at -2 nm per unit time from tau 5, reversing at tau 8 through a turnaround of 1
    fp = program(Z.ZProgram(10e-9, -2e-9, 5.0, kind="triangle", reverse_at=8.0, rounding=1.0))
    assert z_at(fp, 3.0) == (10.0, 0.0)                          # held before the start
    assert z_at(fp, 6.0) == pytest.approx((8.0, -2.0))           # the ramp
    z_rev = 10.0 - 2.0 * 3.0
    # the turnaround: the speed goes linearly from -2 to +2 over one unit, Z a parabola
    for s in (0.25, 0.5, 0.75):
        z, v = z_at(fp, 8.0 + s)
        assert v == pytest.approx(-2.0 + 4.0 * s)
        assert z == pytest.approx(z_rev - 2.0 * s + 2.0 * s * s)
    # continuous at every knot, in Z and in speed
    for knot in (8.0, 9.0):
        before, after = z_at(fp, knot - 1e-9), z_at(fp, knot + 1e-9)
        assert after[0] == pytest.approx(before[0], abs=1e-8)
        assert after[1] == pytest.approx(before[1], abs=1e-7)
    assert z_at(fp, 8.5)[0] == pytest.approx(z_rev - 0.5)               # the apex, halfway
    assert z_at(fp, 11.0) == pytest.approx((z_rev + 2.0 * 2.0, 2.0))   # back at +2 from z_rev


def test_sine_program():
    fp = program(Z.ZProgram(6e-9, 0.0, 1.0, kind="sine", amplitude=-4e-9, rate=0.5), om=2.0)
    w = math.pi * 0.5 / 2.0                  # (tau = 2 t: the sine starts at tau 2)
    z, v = z_at(fp, 2.0 + 1.3)
    assert z == pytest.approx(6.0 - 4.0 * math.sin(w * 1.3))
    assert v == pytest.approx(-4.0 * w * math.cos(w * 1.3))


def test_trigger_fires_before_a_later_knot_and_reverses_there():
    fp = program(Z.ZProgram(6e-9, -1e-9, 0.0, kind="triangle", trigger=1e-9, rounding=0.5))
    fp[Z.Z_CUR] = 1                                          # on the ramp
    assert Z.z_switch(2.0, 0.0, fp) == 1.0                   # disarmed: no knot ahead
    Z.arm_trigger(fp)
    assert Z.z_switch(2.0, 0.25, fp) == pytest.approx(0.75)  # 1 nm - 0.25 nm of deflection
    assert Z.z_on_event(2.0, 1.0, fp) is True                # the trigger (disarmed now)
    assert fp[Z.Z_ARMED] == 0.0
    tau, z_rev = Z.reverse_at(fp, 2.0, 0.5)
    assert (tau, z_rev) == pytest.approx((2.0, 4.0))
    assert Z.current_segment(fp) == 2                        # the turnaround, from now
    z, v = Z.z_position(2.25, fp)
    assert v == pytest.approx(-1.0 + 2.0 * 0.5)              # halfway through: speed 0
    assert Z.z_on_event(2.5, 0.0, fp) is False               # the turnaround's end knot
    # the parabola ends where it began (its apex, 4 - 1/8, lies halfway), then back at +1
    assert Z.z_position(3.0, fp) == pytest.approx((z_rev + 0.5, 1.0))


def test_program_size_is_checked():
    with pytest.raises(ValueError, match="1 to 8 segments"):
        Z.pack_program(np.zeros(Z.Z_END), [(0.0, 0, 0.0, 0.0, 0.0)] * 9)
