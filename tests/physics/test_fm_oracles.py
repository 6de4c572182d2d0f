"""FM approach curves against the closed forms of the frequency shift (slow approaches,
conservative forces, the loop locked):

* Giessibl's integral for any amplitude (Giessibl, Phys. Rev. B 56, 16010 (1997)):
  df = -(f0 / (pi k A)) int_{-1}^{1} F(z_c + A (1 + u)) u / sqrt(1 - u^2) du, z_c the
  closest approach (our min_gap);
* its sphere-plane van der Waals case, F = -H R / (6 d^2):
  df = -f0 H R / (6 k [z_c (z_c + 2 A)]^{3/2});
* the small-amplitude limit df = -(f0 / 2k) dF/dz at the mean gap.

Tolerance 1% of the shift (0.5% where it is large): the approach moves Z by 0.007 nm per
output point, and the shift of a finite approach speed (the PLL's lag) is ~0.3% here.
"""
import math

import numpy as np
import pytest

import vedapy

K, F0, A0, R, H = 30.0, 150e3, 7e-9, 5e-9, 1.865e-19
RC, LAM, U0 = 0.2357e-9, 0.12e-9, 3.641e-19


def morse_force(d, depth=U0):
    e = np.exp((RC - d) / LAM)
    return -H * R / (6 * d**2) + 2 * depth / LAM * e * (e - 1)


def fm(sample, amplitude="7 nm", z=("9.5 nm", "7.3 nm"), velocity="20 nm/s", points=300):
    cfg = vedapy.examples.load("fm-approach/1")
    cfg["sample"].update(sample)
    cfg["excitation"]["free_amplitude"] = amplitude
    cfg["approach"].update(z_start=z[0], z_end=z[1], velocity=velocity)
    cfg["simulation"]["points"] = points
    return vedapy.run(cfg)


def closest_approach(ds):
    """z_c at each point's middle: the minimum gap over the point is reached at its end."""
    mg = ds.min_gap.values
    return 0.5 * (mg[1:] + mg[:-1]), ds.frequency_shift.values[1:]


def giessibl(force, zc, a, n=400):
    u, w = np.polynomial.chebyshev.chebgauss(n)      # int f(u) / sqrt(1 - u^2) du
    return np.array([-F0 / (math.pi * K * a) * np.sum(w * force(z + a * (1 + u)) * u) for z in zc])


@pytest.fixture(scope="module")
def vdw():
    return fm({"depth": "0 J"})


@pytest.fixture(scope="module")
def morse():
    return fm({}, z=("8.5 nm", "7.25 nm"), velocity="10 nm/s")


def test_sphere_plane_van_der_waals(vdw):
    zc, df = closest_approach(vdw)
    exact = -F0 * H * R / (6 * K * (zc * (zc + 2 * A0)) ** 1.5)
    np.testing.assert_allclose(df, exact, rtol=0.01)
    # and Giessibl's integral of the same force gives the same closed form
    np.testing.assert_allclose(giessibl(lambda d: -H * R / (6 * d**2), zc[::20], A0), exact[::20], rtol=1e-6)


def test_giessibl_integral_morse(morse):
    """The whole attractive branch of the Morse well (to z_c = 0.26 nm: the shift at its
    steepest, -1.3e-3 f0) and the rise beyond."""
    zc, df = closest_approach(morse)
    keep = zc > 0.26e-9
    exact = giessibl(morse_force, zc[keep], A0)
    assert np.max(np.abs(df[keep] - exact)) < 0.01 * np.max(np.abs(exact))
    big = np.abs(exact) > 0.2 * np.max(np.abs(exact))
    np.testing.assert_allclose(df[keep][big], exact[big], rtol=0.01)


def test_small_amplitude_force_gradient():
    """A = 0.05 nm at 3 nm from the sample: df = -(f0/2k) dF/dz (van der Waals: dF/dz =
    H R / (3 d^3)), to the O(A^2/d^2) of the expansion."""
    ds = fm({"depth": "0 J"}, amplitude="0.05 nm", z=("3.2 nm", "2.9 nm"), velocity="20 nm/s", points=40)
    d = ds.z.values[1:]            # the mean gap: Z (the static deflection is 1e-4 nm)
    df = ds.frequency_shift.values[1:]
    exact = -F0 / (2 * K) * H * R / (3 * d**3)
    np.testing.assert_allclose(df, exact, rtol=0.01)
