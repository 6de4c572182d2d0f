"""The engine's lock-in (engine.system.lowpass_rhs / lockin_rhs; manual IV D) against the
analog Butterworth filter of scipy.signal.

The filter ODEs are integrated with scipy's DOP853 at rtol 1e-11 (the compiled right-hand
sides are called from Python), in the engine's nondimensional time with the drive at
omega = 1 and the RC constant tau (= 1 / cutoff). Facts checked:
  - order n: the transfer function is butter(n, 1/tau, analog=True), DC gain 1;
  - the signal A cos(omega t + phi) mixed with 2 cos / 2 sin of the drive phase settles
    at X = A cos(phi), Y = -A sin(phi) (so a lag phi, A cos(omega t - phi), gives +A sin phi),
    with a ripple at 2 omega of complex amplitude A e^(i phi) H(2 i omega) on X and
    -i A e^(i phi) H(2 i omega) on Y.
"""
import math

import numpy as np
import pytest
from scipy import signal
from scipy.integrate import solve_ivp

from vedapy.engine.system import (FP_LTAU, IP_LOFF, IP_LORDER, IP_NLOCKIN, lockin_rhs,
                                  lowpass_rhs)

ORDERS = (1, 2, 4)
RTOL, ATOL = 1e-11, 1e-13


def integrate(rhs, n_states, t_end, t_eval):
    sol = solve_ivp(rhs, (0.0, t_end), np.zeros(n_states), method="DOP853", rtol=RTOL, atol=ATOL,
                    t_eval=t_eval)
    assert sol.success
    return sol.y


@pytest.mark.parametrize("order", ORDERS)
@pytest.mark.parametrize("tau", [0.3, 5.0])
def test_step_response_is_scipys_butterworth(order, tau):
    def rhs(t, y):
        dydt = np.zeros_like(y)
        lowpass_rhs(y, dydt, 0, 1.0, order, tau)
        return dydt

    t = np.linspace(0.0, 60.0 * tau, 601)    # order 4 settles as exp(-0.38 t / tau)
    out = integrate(rhs, order, t[-1], t)[0]            # the output is the first state
    _, reference = signal.step(signal.butter(order, 1.0 / tau, analog=True), T=t)
    np.testing.assert_allclose(out, reference, rtol=0, atol=1e-8)
    assert out[-1] == pytest.approx(1.0, abs=1e-6)       # DC gain 1


def lockin_system(order, tau, n_channels=1):
    fp = np.zeros(FP_LTAU + 1)
    fp[FP_LTAU] = tau
    ip = np.zeros(max(IP_LOFF, IP_LORDER, IP_NLOCKIN) + 1, dtype=np.int64)
    ip[IP_LORDER], ip[IP_LOFF], ip[IP_NLOCKIN] = order, 0, n_channels
    return fp, ip


def settled_fit(t, x, omega2):
    """Least squares of x on [1, cos(omega2 t), sin(omega2 t)]: (mean, complex ripple c)
    with x = mean + Re(c exp(i omega2 t))."""
    basis = np.column_stack([np.ones_like(t), np.cos(omega2 * t), np.sin(omega2 * t)])
    (mean, a, b), *_ = np.linalg.lstsq(basis, x, rcond=None)
    return mean, complex(a, -b)


@pytest.mark.parametrize("order", ORDERS)
@pytest.mark.parametrize("tau", [2.0, 10.0])     # 10/omega: VEDA's automatic RC constant
def test_lockin_recovers_amplitude_and_phase_and_ripple(order, tau):
    amp, phi, omega = 0.8, 0.7, 1.0
    fp, ip = lockin_system(order, tau)

    def rhs(t, y):
        dydt = np.zeros_like(y)
        u = amp * math.cos(omega * t + phi)
        lockin_rhs(y, dydt, u, math.cos(omega * t), math.sin(omega * t), 0.0, 0.0, fp, ip)
        return dydt

    # settle: the slowest pole decays as exp(-0.38 t / tau) (order 4); then 4 ripple periods
    t_settle = 60.0 * tau
    t = np.linspace(t_settle, t_settle + 4 * math.pi, 401)
    y = integrate(rhs, 2 * order, t[-1], t)
    x_mean, x_ripple = settled_fit(t, y[0], 2 * omega)
    y_mean, y_ripple = settled_fit(t, y[order], 2 * omega)
    h2 = complex(signal.freqs(*signal.butter(order, 1.0 / tau, analog=True), worN=[2 * omega])[1][0])
    assert x_mean == pytest.approx(amp * math.cos(phi), abs=1e-8)
    assert y_mean == pytest.approx(-amp * math.sin(phi), abs=1e-8)
    assert abs(x_ripple) == pytest.approx(amp * abs(h2), rel=1e-6, abs=1e-10)
    assert abs(x_ripple - amp * np.exp(1j * phi) * h2) < 1e-8
    assert abs(y_ripple - (-1j) * amp * np.exp(1j * phi) * h2) < 1e-8
    # the amplitude the engine reports (EngineSetup.lockin: hypot of the first states)
    r = np.hypot(y[0], y[order])
    assert np.max(np.abs(r - amp)) <= amp * abs(h2) * 1.0001 + 1e-8


def test_second_channel_uses_its_own_states_and_reference():
    """Bimodal: channel 2 (drive 2) mixes with c2, s2 into states [2 order, 4 order)."""
    order, tau, w1, w2 = 2, 15.0, 1.0, 6.3
    fp, ip = lockin_system(order, tau, n_channels=2)
    a1, p1, a2, p2 = 1.0, 0.3, 0.2, -1.1

    def rhs(t, y):
        dydt = np.zeros_like(y)
        u = a1 * math.cos(w1 * t + p1) + a2 * math.cos(w2 * t + p2)
        lockin_rhs(y, dydt, u, math.cos(w1 * t), math.sin(w1 * t), math.cos(w2 * t),
                   math.sin(w2 * t), fp, ip)
        return dydt

    t_end = 40.0 * tau
    y = integrate(rhs, 4 * order, t_end, np.linspace(t_end - 2 * math.pi, t_end, 101))
    # each channel keeps its own 2 omega ripple, and the other drive leaks through at
    # |w2 - w1| and w1 + w2: bounded by the filter's gains there
    def gain(w):
        return abs(signal.freqs(*signal.butter(order, 1.0 / tau, analog=True), worN=[w])[1][0])

    for k, (a, p, w, other) in ((0, (a1, p1, w1, a2)), (2 * order, (a2, p2, w2, a1))):
        bound = a * gain(2 * w) + other * (gain(w2 - w1) + gain(w1 + w2)) + 1e-9
        assert np.max(np.abs(y[k] - a * math.cos(p))) < bound
        assert np.max(np.abs(y[k + order] + a * math.sin(p))) < bound
        assert bound < 2e-3 * a1


def test_time_constant_is_vedas_rc_convention():
    """build_engine turns the user's TC into RC = TC / (2 pi) (VEDA: LockInTC =
    NonDimenTime(TC) / 2 pi), in the engine's time tau = omega_s t: the -3 dB cutoff
    of the filter is at f = 1 / TC."""
    from vedapy.cantilever import modal_forcing_from_drive, modal_properties
    from vedapy.engine.build import ZProgram, build_engine

    fd, tc = 150e3, 50e-6
    modes = modal_properties(1, 0.3, 150e3, 100.0)
    forcing = modal_forcing_from_drive("magnetic-torque", modes, fd, 1e-10)
    setup = build_engine(modes, forcing, None, ZProgram(100e-9), time_scale=2 * math.pi * fd,
                         length_scale=10e-9, lockin_time_constant=tc, lockin_order=2)
    rc = setup.fp[FP_LTAU] / setup.time_scale          # back to seconds
    assert rc == pytest.approx(tc / (2 * math.pi), rel=1e-14)
    h = signal.freqs(*signal.butter(2, 1.0 / rc, analog=True), worN=[2 * math.pi / tc])[1][0]
    assert abs(h) == pytest.approx(1 / math.sqrt(2), rel=1e-12)      # -3 dB at 1/TC Hz


def test_lockin_config_auto_is_ten_drive_periods():
    """VEDA's automatic time constant: RC = 10 / omega_d (no 2 pi), i.e. TC = 10 / f_d."""
    from vedapy.config.instruments import LockinConfig

    assert LockinConfig().seconds(150e3) == pytest.approx(10 / 150e3)
    assert LockinConfig(time_constant=50).seconds(150e3) == pytest.approx(50e-6)
