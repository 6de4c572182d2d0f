"""The unrolled DOP853 stage sums are the tableau's, and the committed file is current."""
from __future__ import annotations

import numba as nb
import numpy as np
import pytest

from vedapy.numerics import dop853 as D
from vedapy.numerics import gen_dop853


def test_generated_file_is_what_the_generator_writes():
    assert gen_dop853.TARGET.read_text() == gen_dop853.source(), (
        "run python src/vedapy/numerics/gen_dop853.py")


@nb.njit
def _rhs(t, y, sys, d):
    # nonlinear, time-dependent, with one write-only quadrature component (y[2]), whose
    # integrand is written only when d holds it (the rhs contract, numerics.integrate)
    d[0] = y[1]
    d[1] = -np.sin(y[0]) + 0.3 * np.cos(1.7 * t)
    if d.shape[0] > 2:
        d[2] = y[0] * y[0]


def _reference_stages(t, y, h):
    """The 16 stages, y_new, dense coefficients and error norm from the full tables."""
    n = y.size
    K = np.zeros((16, n))
    tmp = np.zeros(n)

    def f(tt, yy):
        out = np.zeros(n)
        _rhs(tt, yy, (), out)
        return out

    K[0] = f(t, y)
    for s in range(1, 12):
        tmp[:2] = y[:2] + h * (D.A[s, :s] @ K[:s, :2])
        K[s] = f(t + D.C[s] * h, tmp)
    y_new = y + h * (D.B @ K[:12])
    K[12] = f(t + h, y_new)
    for s in range(13, 16):
        tmp[:2] = y[:2] + h * (D.A[s, :s] @ K[:s, :2])
        K[s] = f(t + D.C[s] * h, tmp)
    return K, y_new


@pytest.mark.parametrize("h", [0.05, 0.4])
def test_unrolled_step_matches_the_tableau(h):
    """Stages, solution and dense output agree with the plain-table sums to rounding;
    the error norm (a sum of stages that cancels to about 1e-9 of their size at the
    small step) to 1e-4, far below what matters to the step-size controller. Stages 2-5
    leave the quadrature's integrand out (zero weight in the solution and the dense
    output): those entries are never written, and the quadrature still matches."""
    t, y = 0.3, np.array([0.7, -0.2, 0.0])
    K_ref, y_ref = _reference_stages(t, y, h)
    K = np.zeros((16, 3))
    y_new, f_new, tmp = np.zeros(3), np.zeros(3), np.zeros(3)
    f0 = K_ref[0].copy()
    D.rk_step(_rhs, t, y, f0, h, (), K, y_new, f_new, tmp, 2)
    np.testing.assert_allclose(y_new, y_ref, rtol=1e-14, atol=1e-16)
    skipped = np.zeros((16, 3), dtype=bool)
    skipped[1:5, 2] = True
    assert np.all(K[skipped] == 0.0) and np.all(K_ref[skipped] != 0.0)
    np.testing.assert_allclose(K[:13][~skipped[:13]], K_ref[:13][~skipped[:13]], rtol=1e-13, atol=1e-15)
    F = np.zeros((7, 3))
    D.dense_coefficients(_rhs, t, y, y_new, f_new, h, (), K, F, tmp, 2, 3)
    np.testing.assert_allclose(K[13:16], K_ref[13:16], rtol=1e-13, atol=1e-15)
    F_ref = np.zeros((7, 3))
    dy = y_ref - y
    F_ref[0], F_ref[1], F_ref[2] = dy, h * K_ref[0] - dy, 2 * dy - h * (K_ref[12] + K_ref[0])
    F_ref[3:] = h * (D.D @ K_ref)
    # (the dense coefficients are sums of terms ~100x larger: compare to 1e-13 absolute)
    np.testing.assert_allclose(F, F_ref, rtol=1e-12, atol=1e-13)
    sc = 1e-12 + 1e-9 * np.maximum(np.abs(y[:2]), np.abs(y_ref[:2]))
    e5 = (D.E5 @ K_ref[:13, :2]) / sc
    e3 = (D.E3 @ K_ref[:13, :2]) / sc
    err5, err3 = np.sum(e5**2), np.sum(e3**2)
    err_ref = h * err5 / np.sqrt((err5 + 0.01 * err3) * 2)
    assert D.error_norm(K, h, y, y_new, 2, 1e-9, np.full(2, 1e-12)) == pytest.approx(err_ref, rel=1e-4)
