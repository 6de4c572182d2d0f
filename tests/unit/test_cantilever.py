"""Physics tests for vedapy.cantilever (VEDA manual section IV C, eqs. 70-115).

Reference numbers quoted from VEDA's own output are taken from
``veda-reference/<example>/output_string_Misc.txt`` (VEDA prints 5 significant
digits; its integrals use a 1000-point midpoint rule and its roots a Newton
iteration with |residual| < 1e-4, hence the 1e-4 relative tolerances).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad, solve_ivp

from vedapy.cantilever import (
    Eigenmodes,
    ModalForcing,
    dispersion_residual,
    eigenmodes,
    linear_response,
    modal_amplitudes,
    modal_forcing,
    modal_forcing_from_drive,
    modal_properties,
    modal_transfer_function,
    mode_shape,
    mode_slope,
    steady_state_initial_conditions,
    transfer_function,
    z_drag_force,
)

CLASSIC_ALPHA = [1.87510407, 4.69409113, 7.85475744, 10.99554073, 14.13716839]
CLASSIC_BETA = [0.3915, -0.2170, 0.1272, -0.0909]


# --------------------------------------------------------------- eigenmodes
def test_classic_roots_without_tip_mass():
    e = eigenmodes(9)
    assert isinstance(e, Eigenmodes) and e.n_modes == 9
    np.testing.assert_allclose(e.alpha[:5], CLASSIC_ALPHA, atol=1e-4)
    # higher roots approach (i - 1/2) pi
    np.testing.assert_allclose(e.alpha[5:], (np.arange(6, 10) - 0.5) * np.pi, atol=1e-6)
    assert np.max(np.abs(dispersion_residual(e.alpha, 0.0))) < 1e-10
    np.testing.assert_allclose(e.frequency_ratio, (e.alpha / e.alpha[0]) ** 2, rtol=1e-14)
    np.testing.assert_allclose(e.frequency_ratio[1], 6.2669, atol=1e-4)


@pytest.mark.parametrize("m", [0.0, 0.02, 0.1, 1.0, 3.0, 10.0, 100.0])
def test_roots_with_tip_mass_are_the_first_n_roots(m):
    e = eigenmodes(9, m)
    # residual of eq. 89 (divided by cosh alpha, see dispersion_residual)
    assert np.max(np.abs(dispersion_residual(e.alpha, m))) < 1e-10 * max(1.0, m)
    assert np.all(np.diff(e.alpha) > 0) and e.alpha[0] > 0
    # no root was skipped: count sign changes on an independent fine grid
    grid = np.linspace(1e-9, e.alpha[-1] + 0.01, 400_001)
    vals = dispersion_residual(grid, m)
    assert np.count_nonzero(np.sign(vals[1:]) != np.sign(vals[:-1])) == 9


def test_roots_with_tip_mass_match_veda():
    # AMS_adv_Ex1: mtip = 0.02 -> alpha 1.8393 4.6100, mu .24886 .28637, beta .39021 -.26253
    e = eigenmodes(2, 0.02)
    np.testing.assert_allclose(e.alpha, [1.8393, 4.6100], atol=1e-4)
    np.testing.assert_allclose(e.mu, [0.24886, 0.28637], atol=2e-5)
    np.testing.assert_allclose(e.beta, [0.39021, -0.26253], atol=2e-5)
    np.testing.assert_allclose(e.chi, [1.0, 3.7059], atol=1e-4)


def test_tip_mass_lowers_every_eigenvalue():
    a = np.array([eigenmodes(5, m).alpha for m in (0.0, 0.05, 0.5, 5.0)])
    assert np.all(np.diff(a, axis=0) < 0)
    # infinite tip mass: higher modes tend to roots of tan a = tanh a
    np.testing.assert_allclose(eigenmodes(3, 1000.0).alpha[1:], [3.9266, 7.0686], atol=2e-3)


def test_mu_beta_without_tip_mass():
    e = eigenmodes(9)
    np.testing.assert_allclose(e.mu, 0.25, atol=1e-12)
    np.testing.assert_allclose(e.beta[:4], CLASSIC_BETA, atol=1e-4)
    np.testing.assert_allclose(e.mass_ratio, 0.25, atol=1e-12)


@pytest.mark.parametrize("m", [0.0, 0.1, 2.0])
def test_orthogonality_of_mode_shapes(m):
    """Eq. 91: int Phi_i Phi_j = -m_tip (i != j), mu_i (i == j); strain energy diagonal."""
    e = eigenmodes(4, m)
    for i in range(4):
        for j in range(4):
            mass = quad(lambda x: mode_shape(x, e.alpha[i]) * mode_shape(x, e.alpha[j]),
                        0, 1, epsabs=1e-12, epsrel=1e-10, limit=200)[0]
            stiff = quad(lambda x: mode_shape(x, e.alpha[i], derivative=2)
                         * mode_shape(x, e.alpha[j], derivative=2),
                         0, 1, epsabs=1e-8, epsrel=1e-10, limit=200)[0]
            if i == j:
                assert mass == pytest.approx(e.mu[i], abs=1e-10)
                # eq. 73 with eq. 89: int Phi''^2 = alpha^4 (mu + m)
                assert stiff == pytest.approx(e.alpha[i] ** 4 * (e.mu[i] + m), rel=1e-9)
            else:
                assert mass == pytest.approx(-m, abs=1e-10)
                assert abs(stiff) < 1e-8 * e.alpha[max(i, j)] ** 4


@pytest.mark.parametrize("m", [0.0, 0.3, 10.0])
def test_mode_shape_boundary_conditions(m):
    """Eq. 87: Phi(0) = Phi'(0) = Phi''(1) = 0, Phi'''(1) = -alpha^4 m Phi(1)."""
    for a in eigenmodes(9, m).alpha:
        assert mode_shape(1.0, a, m) == pytest.approx(1.0, abs=1e-12)
        assert abs(mode_shape(0.0, a)) < 1e-12 and abs(mode_slope(0.0, a)) < 1e-12
        assert abs(mode_shape(1.0, a, derivative=2)) < 1e-9 * a**2
        assert mode_shape(1.0, a, derivative=3) == pytest.approx(-(a**4) * m, abs=1e-9 * a**4)
    a = eigenmodes(1, m).alpha[0]
    x = np.linspace(0.1, 0.9, 5)
    h = 1e-6
    fd = (mode_shape(x + h, a) - mode_shape(x - h, a)) / (2 * h)
    np.testing.assert_allclose(mode_slope(x, a), fd, rtol=1e-7)


def test_chi_values():
    e = eigenmodes(4)
    assert e.chi[0] == 1.0
    np.testing.assert_allclose(e.tip_slope[:2], [1.3765, 4.7810], atol=1e-3)
    np.testing.assert_allclose(e.chi[1], 3.4731, atol=1e-4)  # VEDA: "Chi: 1.0 3.4731"
    np.testing.assert_allclose(e.chi, mode_slope(1.0, e.alpha) / mode_slope(1.0, e.alpha[0]))
    # manual IV C 6: "chi_1 ~ 1.09 chi_s" with the static tip-load shape (3x^2 - x^3)/2,
    # whose tip slope is 3/2 (per L); the 1.09 is the ratio of the slopes 1.5 / 1.3765.
    assert 1.5 / e.tip_slope[0] == pytest.approx(1.09, abs=0.005)


def test_stiffness_ratio_matches_veda_calcinputk():
    for m in (0.0, 0.02, 0.5):
        e = eigenmodes(5, m)
        expect = (e.alpha / e.alpha[0]) ** 4 * (e.mu + m) / (e.mu[0] + m)
        np.testing.assert_allclose(e.stiffness_ratio, expect, rtol=1e-10)
    # VEDA Keq: AMAC_adv_Ex5 (k1 = 0.9, m = 0) and AMS_adv_Ex1 (k1 = 3, m = 0.02)
    assert modal_properties(2, 0.9, [48.9e3, 306.6e3], [225, 1000]).stiffness[1] == \
        pytest.approx(35.347, rel=1e-4)
    assert modal_properties(2, 3.0, [50e3, 320e3], [100, 300], 0.02).stiffness[1] == \
        pytest.approx(134.91, rel=1e-4)


@settings(max_examples=25, deadline=None)
@given(m=st.floats(0.0, 10.0), n=st.integers(1, 9))
def test_eigenmodes_property(m, n):
    e = eigenmodes(n, m)
    assert e.alpha.shape == (n,) and np.all(np.diff(e.alpha) > 0)
    assert np.max(np.abs(dispersion_residual(e.alpha, m))) < 1e-10
    assert np.all(e.mu > 0) and np.all(e.stiffness_ratio >= 1.0)


def test_eigenmodes_is_frozen():
    e = eigenmodes(3)
    with pytest.raises(dataclasses.FrozenInstanceError):
        e.alpha = np.zeros(3)
    with pytest.raises(ValueError):
        e.alpha[0] = 1.0


@pytest.mark.parametrize("bad", [0, 10, -1, 2.5, True, "3", None])
def test_bad_n_modes(bad):
    with pytest.raises(ValueError, match=r"n_modes.*1 to 9.*" + repr(bad).replace(".", r"\.")):
        eigenmodes(bad)


@pytest.mark.parametrize("bad", [-0.1, float("nan"), float("inf"), 1e4, "x"])
def test_bad_tip_mass(bad):
    with pytest.raises(ValueError, match="tip_mass_ratio"):
        eigenmodes(2, bad)


def test_mode_shape_rejects_non_root():
    with pytest.raises(ValueError, match="alpha"):
        mode_shape(0.5, 1.9, tip_mass_ratio=0.0)
    with pytest.raises(ValueError, match="derivative"):
        mode_shape(0.5, 1.875, derivative=4)


# ------------------------------------------------------- modal properties
def test_modal_properties_autocalc():
    p = modal_properties(3, 40.0, 350e3, 400.0)
    e = eigenmodes(3)
    np.testing.assert_allclose(p.stiffness, 40.0 * e.stiffness_ratio)
    np.testing.assert_allclose(p.natural_frequency, 350e3 * e.frequency_ratio)
    np.testing.assert_allclose(p.quality_factor, 400.0)
    np.testing.assert_allclose(p.modal_mass, p.stiffness / p.angular_frequency**2)
    explicit = modal_properties(2, [30, 1200], [350e3, 2450e3], [400, 1200], chi=[1, 3.47])
    np.testing.assert_allclose(explicit.stiffness, [30, 1200])
    np.testing.assert_allclose(explicit.chi, [1, 3.47])


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(stiffness=[1, 2, 3, 4]), "stiffness"),
        (dict(stiffness=-1.0), "stiffness"),
        (dict(natural_frequency=[1e5, 0.0, 3e5]), "natural_frequency"),
        (dict(quality_factor=[100, 200]), "quality_factor"),
        (dict(quality_factor=float("nan")), "quality_factor"),
        (dict(chi=[1, 2]), "chi"),
        (dict(n_modes=12), "n_modes"),
    ],
)
def test_modal_properties_bad_input(kwargs, name):
    args = dict(n_modes=3, stiffness=40.0, natural_frequency=3.5e5, quality_factor=400.0)
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        modal_properties(**args)


# ---------------------------------------------------- VEDA reference values
def test_veda_amac_ex1_abase_f1_phid():
    """AMAC_EX1: Abase 0.47893E-01 nm, F1 0.30000E-08 N, phid1 -0.250E-02 rad,
    fm_initial_phase -0.14324 deg (acoustic, 1 mode, k 40, Q 400, 350 kHz, A0 30 nm)."""
    p = modal_properties(1, 40.0, 350e3, 400.0)
    fo = modal_forcing("acoustic", p, 350e3, 30e-9)
    assert float(f"{fo.base_amplitude[0] * 1e9:.4g}") == 0.04789
    assert fo.base_amplitude[0] * 1e9 == pytest.approx(0.047893, rel=2e-5)
    assert fo.amplitude[0, 0] == pytest.approx(3.0000e-9, rel=1e-4)
    assert fo.phase[0, 0] == pytest.approx(-0.0025, rel=1e-3)
    phase = np.degrees(np.angle(linear_response(fo)[0])) + 90.0
    assert phase == pytest.approx(-0.14324, abs=1e-5)
    np.testing.assert_allclose(fo.magnetic_force, 0.0)


@pytest.mark.parametrize(
    "case",
    [
        # AMAC_adv_Ex2: Lorentz, bimodal, k .036/1.4, Q 1.2/2, f 9.3/72 kHz, A0 10/1 nm
        dict(source="magnetic-lorentz", k=[0.036, 1.4], f=[9.3e3, 72e3], q=[1.2, 2.0], m=0.0,
             fd=[9.3e3, 72e3], a0=[10e-9, 1e-9], abase=None,
             F=[[0.30056e-9, 0.365e-9], [-0.16657e-9, -0.202e-9]], phid=[[0, 0], [0, 0]],
             fm_phase=189.79),
        # AMAC_adv_Ex3: Lorentz, single drive, k 30/1200, Q 400/1200, 350/2450 kHz, 20 nm
        dict(source="magnetic-lorentz", k=[30, 1200], f=[350e3, 2450e3], q=[400, 1200], m=0.0,
             fd=[350e3], a0=[20e-9], abase=None, F=[[0.15e-8], [-0.8313e-9]], phid=[[0], [0]],
             fm_phase=-0.0070376),
        # AMAC_adv_Ex5: acoustic, bimodal, k1 .9 (k2 auto), Q 225/1000, 48.9/306.6 kHz
        dict(source="acoustic", k=0.9, f=[48.9e3, 306.6e3], q=[225, 1000], m=0.0,
             fd=[48.9e3, 306.6e3], a0=[17e-9, 0.56e-9], abase=[0.048248e-9, 0.18579e-12],
             F=[[0.68e-10, 0.103e-10], [0.3765e-10, 0.570e-11]],
             phid=[[-0.444e-2, -0.709e-3], [3.14, 3.14]], fm_phase=179.97),
        # AMS_adv_Ex1: acoustic, bimodal, tip mass 0.02, k1 3, Q 100/300, 50/320 kHz
        dict(source="acoustic", k=3.0, f=[50e3, 320e3], q=[100, 300], m=0.02,
             fd=[50e3, 320e3], a0=[30e-9, 3e-9], abase=[0.19662e-9, 0.34087e-11],
             F=[[0.90001e-9, 0.639e-9], [0.51281e-9, 0.364e-9]],
             phid=[[-0.103e-1, -0.161e-2], [3.12, 3.14]], fm_phase=179.88),
    ],
)
def test_veda_multimode_references(case):
    p = modal_properties(2, case["k"], case["f"], case["q"], case["m"])
    fo = modal_forcing(case["source"], p, case["fd"], case["a0"])
    if case["abase"] is not None:
        np.testing.assert_allclose(fo.base_amplitude, case["abase"], rtol=1e-4)
    np.testing.assert_allclose(fo.amplitude, case["F"], rtol=2e-3)  # F2 printed to 3 digits
    np.testing.assert_allclose(fo.phase, case["phid"], atol=6e-3, rtol=2e-3)
    phase = np.degrees(np.angle(linear_response(fo)[-1])) + 90.0
    assert phase == pytest.approx(case["fm_phase"], abs=1e-2, rel=1e-4)


# ------------------------------------------- calibration by time integration
def _integrate_linear(fo: ModalForcing, n_cycles: int):
    """Integrate the documented modal equation (F_ts = 0) from the steady-state ICs."""
    p = fo.modes
    w, k, q = p.angular_frequency, p.stiffness, p.quality_factor
    w_ref = fo.drive_angular_frequency.min()
    scale = fo.free_amplitude.max()
    n = p.n_modes

    def rhs(tau, y):  # tau = w_ref t, x = q / scale
        x, v = y[:n], y[n:]
        t = tau / w_ref
        acc = (w**2 / k) * fo.force(t) / scale - (w / q) * v * w_ref - w**2 * x  # d2x/dt2
        return np.concatenate((v, acc / w_ref**2))

    q0, v0 = steady_state_initial_conditions(fo)
    y0 = np.concatenate((q0 / scale, v0 / (scale * w_ref)))
    tau_end = 2 * np.pi * n_cycles
    sol = solve_ivp(rhs, (0.0, tau_end), y0, method="DOP853", rtol=1e-8, atol=1e-10,
                    dense_output=True)
    assert sol.success
    tau = np.linspace(tau_end - 2 * np.pi * 20, tau_end, 4001)
    x = sol.sol(tau)
    weights = p.chi if fo.observed == "photodiode" else np.ones(n)
    u = weights @ x[:n] * scale
    t = tau / w_ref
    cols = [np.ones_like(t)]
    for wd in fo.drive_angular_frequency:
        cols += [np.cos(wd * t), np.sin(wd * t)]
    coef = np.linalg.lstsq(np.array(cols).T, u, rcond=None)[0]
    phasors = coef[1::2] - 1j * coef[2::2]  # u = Re sum U exp(i w t)
    q_end, v_end = steady_state_initial_conditions(fo, t0=tau_end / w_ref)
    return phasors, x[:, -1], np.concatenate((q_end / scale, v_end / (scale * w_ref)))


CALIBRATION_CASES = [
    (source, n_modes, n_drives, observed)
    for source in ("acoustic", "magnetic-lorentz", "magnetic-torque")
    for n_modes in (1, 3)
    for n_drives in (1, 2)
    for observed in ("photodiode",)
] + [("acoustic", 3, 2, "deflection"), ("magnetic-lorentz", 3, 1, "deflection")]


@pytest.mark.parametrize("source, n_modes, n_drives, observed", CALIBRATION_CASES)
def test_calibration_reproduces_free_amplitude(source, n_modes, n_drives, observed):
    p = modal_properties(n_modes, 2.0, 60e3, [80.0, 200.0, 300.0][:n_modes], 0.05)
    e = p.modes
    fd = [60e3 * 1.002, 60e3 * eigenmodes(2, 0.05).frequency_ratio[1]][:n_drives]
    a0 = [20e-9, 2e-9][:n_drives]
    fo = modal_forcing(source, p, fd, a0, observed=observed)
    assert fo.amplitude.shape == (n_modes, n_drives) and e.n_modes == n_modes
    np.testing.assert_allclose(np.abs(linear_response(fo)), a0, rtol=1e-12)
    # 60 cycles: a wrong initial state would still ring there (decay time Q / pi cycles)
    phasors, y_end, y_expect = _integrate_linear(fo, n_cycles=60)
    np.testing.assert_allclose(np.abs(phasors), a0, rtol=1e-4)
    np.testing.assert_allclose(np.angle(phasors), np.angle(linear_response(fo)), atol=1e-4)
    # still exactly on the steady state after 60 cycles (initial conditions are right)
    np.testing.assert_allclose(y_end, y_expect, atol=1e-5 * np.abs(y_expect).max())


def test_magnetic_torque_same_force_on_every_mode():
    p = modal_properties(3, 2.0, 60e3, 100.0)
    fo = modal_forcing("magnetic-torque", p, 60e3, 10e-9)
    np.testing.assert_allclose(fo.amplitude[:, 0], fo.magnetic_force[0])
    lor = modal_forcing("magnetic-lorentz", p, 60e3, 10e-9)
    np.testing.assert_allclose(lor.amplitude[:, 0], p.beta * lor.magnetic_force[0])
    np.testing.assert_allclose(fo.phase, 0.0)
    np.testing.assert_allclose(fo.base_amplitude, 0.0)
    np.testing.assert_allclose(fo.base_displacement(np.linspace(0, 1e-4, 7)), 0.0)


def test_transfer_functions_and_direct_drive():
    p = modal_properties(2, 40.0, 350e3, [400, 600])
    fo = modal_forcing("acoustic", p, 351e3, 30e-9)
    h = transfer_function("acoustic", p, 351e3)
    assert abs(h[0]) * fo.base_amplitude[0] == pytest.approx(30e-9, rel=1e-12)
    direct = modal_forcing_from_drive("acoustic", p, 351e3, fo.base_amplitude)
    np.testing.assert_allclose(direct.free_amplitude, 30e-9, rtol=1e-12)
    np.testing.assert_allclose(direct.amplitude, fo.amplitude, rtol=1e-12)
    # modal phasors: q_i = G^AC_i A_base
    np.testing.assert_allclose(modal_amplitudes(fo)[:, 0],
                               fo.base_amplitude[0] * modal_transfer_function("acoustic", p, 351e3)[:, 0],
                               rtol=1e-12)
    # base motion y = A_base cos(w t)
    t = np.linspace(0, 3e-6, 11)
    np.testing.assert_allclose(fo.base_displacement(t),
                               fo.base_amplitude[0] * np.cos(fo.drive_angular_frequency[0] * t))
    dt = 1e-12
    np.testing.assert_allclose(fo.base_velocity(t),
                               (fo.base_displacement(t + dt) - fo.base_displacement(t - dt))
                               / (2 * dt), rtol=1e-5, atol=1e-9)


def test_initial_conditions_are_consistent_in_time():
    p = modal_properties(3, 2.0, 60e3, [80, 200, 300])
    fo = modal_forcing("magnetic-lorentz", p, [60e3, 376e3], [20e-9, 2e-9])
    t0, dt = 3.3e-5, 1e-11
    q0, v0 = steady_state_initial_conditions(fo, t0)
    qp, _ = steady_state_initial_conditions(fo, t0 + dt)
    qm, _ = steady_state_initial_conditions(fo, t0 - dt)
    np.testing.assert_allclose(v0, (qp - qm) / (2 * dt), rtol=1e-5, atol=1e-9)
    qa = np.real(modal_amplitudes(fo) @ np.exp(1j * fo.drive_angular_frequency * t0))
    np.testing.assert_allclose(q0, qa, rtol=1e-12, atol=1e-25)


def test_z_drag_force():
    p = modal_properties(2, 2.0, 60e3, 10.0)
    f = z_drag_force(p, 1e-6, 2e-6)
    np.testing.assert_allclose(f, p.beta * 2e-12)
    assert f[0] > 0  # approaching: drag pushes the lever away from the sample
    with pytest.raises(ValueError, match="drag_coefficient"):
        z_drag_force(p, -1.0, 1.0)


# ----------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "kwargs, pattern",
    [
        (dict(source="piezo"), r"source.*acoustic.*'piezo'"),
        (dict(observed="laser"), r"observed.*'laser'"),
        (dict(drive_frequencies=[1e5, 2e5, 3e5], free_amplitudes=[1e-9] * 3),
         "drive_frequencies"),
        (dict(drive_frequencies=-1e5), "drive_frequencies"),
        (dict(free_amplitudes=[1e-9, 2e-9]), "free_amplitudes"),
        (dict(free_amplitudes=-1e-9), "free_amplitudes"),
        (dict(modes="cantilever"), "modes"),
    ],
)
def test_modal_forcing_bad_input(kwargs, pattern):
    args = dict(source="acoustic", modes=modal_properties(1, 40.0, 3.5e5, 400.0),
                drive_frequencies=3.5e5, free_amplitudes=30e-9, observed="photodiode")
    args.update(kwargs)
    with pytest.raises(ValueError, match=pattern):
        modal_forcing(**args)


def test_steady_state_bad_input():
    with pytest.raises(ValueError, match="forcing"):
        steady_state_initial_conditions(object())
    fo = modal_forcing("acoustic", modal_properties(1, 40.0, 3.5e5, 400.0), 3.5e5, 30e-9)
    with pytest.raises(ValueError, match="t0"):
        steady_state_initial_conditions(fo, math.nan)
