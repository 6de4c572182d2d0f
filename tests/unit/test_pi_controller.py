"""The sampled PI Z controller (vedapy.instruments.pi; manual eq. 116-117) against the
closed forms of the discrete-time loop, and its config.

Static linear plant (a hard sample: the amplitude follows the gap): between samples the
Z correction dZ_(n-1) holds, and the amplitude ratio the controller reads at t_n is
    r_n = Asp + d + g dZ_(n-1) / A0
(d: the error the plant would show at dZ = 0, e.g. after a step of the sample; g = dA/dZ).
With e_n = r_n - Asp and eq. 117 the error obeys
    e_n = d - g (KP e_(n-1) + KI T S_(n-1)),  S_n = S_(n-1) + e_n,
i.e. E(z) = D(z) / (1 + g z^-1 (KP + KI T / (1 - z^-1))). For a step d:
    P only: e_n = d (1 - (-g KP)^(n+1)) / (1 + g KP)            -> d / (1 + g KP) != 0
    PI:     e_n = d (p1^(n+1) - p2^(n+1)) / (p1 - p2)            -> 0
with p1, p2 the roots of z^2 + (g (KP + KI T) - 1) z - g KP, stable (Jury) iff
g (2 KP + KI T) < 2.
"""
import math

import numpy as np
import pytest
from pydantic import ValidationError
from scipy.signal import cont2discrete

from vedapy.config.errors import ConfigError, from_validation_error
from vedapy.config.instruments import ContactControllerConfig, ControllerConfig
from vedapy.instruments.pi import (
    PI_DIRECTION, PI_ERROR, PI_INDEX, PI_INTEGRAL, PI_OUTPUT, PI_PERIOD, PI_SCALE, PI_STATE_SIZE,
    am_pi_params, contact_pi_params, pi_params, pi_reset, pi_state, pi_update)

A0 = 10e-9
ASP = 0.85


def run_static(params, d, g, n):
    """Errors e_0..e_(n-1) and outputs dZ_0.. of the loop on the static plant."""
    state, dz, errors, outputs = pi_state(), 0.0, [], []
    for _ in range(n):
        pi_update(state, ASP + d + g * dz / A0, params)
        dz = state[PI_OUTPUT]
        errors.append(state[PI_ERROR])
        outputs.append(dz)
    return np.array(errors), np.array(outputs)


def generic(kp, ki, t=0.5):
    return pi_params(proportional_gain=kp, integral_gain=ki, sample_period=t, setpoint=ASP,
                     direction=1.0, scale=A0)


@pytest.mark.parametrize("kp", [0.3, 0.9, 1.6])
def test_p_only_matches_closed_form_and_keeps_an_offset(kp):
    g, d = 0.9, 0.05
    e, dz = run_static(generic(kp, 0.0), d, g, 200)
    n = np.arange(200)
    closed = d * (1 - (-g * kp) ** (n + 1)) / (1 + g * kp)
    np.testing.assert_allclose(e, closed, rtol=1e-10, atol=1e-15)
    if g * kp < 1:     # converges to the P controller's steady-state error
        assert e[-1] == pytest.approx(d / (1 + g * kp), rel=1e-6)


@pytest.mark.parametrize("kp, ki", [(0.2, 0.4),    # real poles
                                    (0.2, 2.5),    # complex poles: ringing
                                    (0.0, 0.8)])   # pure integral
def test_pi_matches_closed_form_and_drives_the_error_to_zero(kp, ki):
    g, d, t = 0.9, 0.05, 0.5
    e, dz = run_static(generic(kp, ki, t), d, g, 400)
    p1, p2 = np.roots([1.0, g * (kp + ki * t) - 1.0, -g * kp])
    n = np.arange(400)
    closed = (d * (p1 ** (n + 1) - p2 ** (n + 1)) / (p1 - p2)).real
    np.testing.assert_allclose(e, closed, rtol=0, atol=1e-14)
    assert abs(e[-1]) < 1e-10
    # Z settles where the amplitude is back at the setpoint: dZ = -A0 d / g
    assert dz[-1] == pytest.approx(-A0 * d / g, rel=1e-9)


@pytest.mark.parametrize("kp, t", [(0.0, 0.5), (0.4, 0.5), (0.4, 0.05)])
def test_stability_limit_is_jurys(kp, t):
    g, d = 0.9, 0.05
    ki_limit = (2.0 / g - 2.0 * kp) / t          # g (2 KP + KI T) = 2
    inside, _ = run_static(generic(kp, 0.97 * ki_limit, t), d, g, 3000)
    outside, _ = run_static(generic(kp, 1.03 * ki_limit, t), d, g, 3000)
    assert abs(inside[-1]) < 1e-6 * d
    assert abs(outside[-1]) > 1e3 * d


def test_sign_convention_of_eq_117():
    """AM: amplitude above the setpoint (tip too far) -> Z moves down; contact:
    deflection above the setpoint (pushing too hard) -> Z moves up."""
    am = am_pi_params(ControllerConfig(setpoint=0.9, proportional_gain=0.002, integral_gain=0.001,
                                       sampling_frequency="1 MHz"),
                      free_amplitude=A0, drive_frequency=350e3)
    t = 2 * math.pi * 350e3 / 1e6                 # VEDA's integral runs in omega_d t
    assert am[PI_PERIOD] == pytest.approx(t) and am[PI_SCALE] == A0 and am[PI_DIRECTION] == 1
    state = pi_state()
    dz = pi_update(state, 0.95, am)
    assert dz == pytest.approx(A0 * (-0.002 * 0.05 - 0.001 * 0.05 * t), rel=1e-12) and dz < 0
    assert state[PI_INDEX] == 1 and state[PI_INTEGRAL] == pytest.approx(0.05 * t)
    contact = contact_pi_params(ContactControllerConfig(setpoint="2 nm", proportional_gain=0.1,
                                                        integral_gain=0.01,
                                                        sampling_frequency="0.5 MHz"),
                                natural_frequency=40e3)
    state = pi_state()
    dz = pi_update(state, 3e-9, contact)           # 1 nm too much deflection
    tc = 2 * math.pi * 40e3 / 0.5e6
    assert dz == pytest.approx(0.1 * 1e-9 + 0.01 * 1e-9 * tc, rel=1e-12) and dz > 0
    pi_reset(state)
    assert np.all(state == 0) and state.size == PI_STATE_SIZE


def test_integral_removes_the_offset_of_a_lagging_plant():
    """A plant with a lag (the cantilever's amplitude time constant): P only leaves the
    offset d / (1 + g KP), PI none."""
    g, d, lag = 0.9, 0.05, 0.9                     # r relaxes to its static value by 10 % per sample
    for ki, expected in ((0.0, d / (1 + g * 0.3)), (0.05, 0.0)):
        params, state, r, dz = generic(0.3, ki, 1.0), pi_state(), ASP, 0.0
        for _ in range(3000):
            r = lag * r + (1 - lag) * (ASP + d + g * dz / A0)
            dz = pi_update(state, r, params)
        assert state[PI_ERROR] == pytest.approx(expected, abs=1e-9)


def example4_topography(ki):
    """Topography after a 1 nm step under the tip, AMS example 4 (Table II: A0 = 10 nm,
    f = fd = 150 kHz, Q = 100, setpoint 0.85, KP = 0.001, fs = 1 MHz, 2nd-order lock-in,
    TC = 50 us) on a linearised plant:
      amplitude: dr/dt = (r_static - r) / tau_a, tau_a = 2 Q / omega_0 (the free
        cantilever's amplitude time constant), r_static = Asp + g (Z - h - Z_eq) / A0
        with g = dA/dZ = 0.88 (slope at A/A0 = 0.85 of vedapy's am-approach-basic curve
        for these parameters, measured once: 0.876);
      lock-in: R = 2nd-order Butterworth of r, RC = TC / (2 pi) (vedapy's lock-in);
      Z held between samples (exact zero-order-hold discretisation).
    Returns the Z correction [nm] at each sample (1 us) over 4 ms."""
    f0, q, g, tc, fs = 150e3, 100.0, 0.88, 50e-6, 1e6
    tau_a, wc = 2 * q / (2 * math.pi * f0), 2 * math.pi / tc
    a = np.array([[-1 / tau_a, 0, 0], [0, 0, 1], [wc**2, -wc**2, -math.sqrt(2) * wc]])
    b = np.array([[g / (tau_a * A0)], [0], [0]])
    ad, bd, *_ = cont2discrete((a, b, np.eye(3), np.zeros((3, 1))), 1 / fs, "zoh")
    params = am_pi_params(ControllerConfig(setpoint=ASP, proportional_gain=0.001, integral_gain=ki,
                                           sampling_frequency="1 MHz"),
                          free_amplitude=A0, drive_frequency=150e3)
    state, x, dz, out = pi_state(), np.zeros(3), 0.0, np.empty(4000)
    for n in range(out.size):
        x = ad @ x + bd[:, 0] * (dz - 1e-9)     # deviations from the engaged state; h = 1 nm
        dz = pi_update(state, ASP + x[1], params)
        out[n] = dz * 1e9
    return out


def test_example4_integral_gain_series_orders_under_and_overshoot():
    """Manual III B 4 (Fig. 36): KI = 0.001 is slow, 0.002 better, 0.004 quicker with some
    overshoot, 0.008 rings."""
    gains = (0.001, 0.002, 0.004, 0.008)
    topo = {ki: example4_topography(ki) for ki in gains}
    rise = {ki: int(np.argmax(z > 0.9)) if np.any(z > 0.9) else len(z) for ki, z in topo.items()}
    over = {ki: z.max() - 1.0 for ki, z in topo.items()}
    assert rise[0.001] > rise[0.002] > rise[0.004] > rise[0.008]       # faster with KI
    assert over[0.001] < 0.0                      # creeps up: no overshoot in 4 ms
    assert 0.0 <= over[0.002] < 0.03              # "a little better"
    assert 0.05 < over[0.004] < over[0.008]       # "some overshoot", then more
    # ringing: after its peak the KI = 0.008 response swings back below the step
    z = topo[0.008]
    assert z[np.argmax(z):].min() < 0.95
    for ki in gains[1:]:
        assert topo[ki][-1] == pytest.approx(1.0, abs=2e-3)   # all settle on the step


def test_controller_config_bounds():
    cfg = ControllerConfig()
    assert (cfg.setpoint, cfg.sampling_frequency) == (0.9, 1e6)
    assert ControllerConfig(proportional_gain=0).proportional_gain == 0   # pure integral
    cases = (({"setpoint": 1.0}, r"controller.setpoint = 1 is out of range: allowed > 0 and < 1"),
             ({"setpoint": 0}, r"controller.setpoint = 0 is out of range"),
             ({"setpoint": "0.5 nm"}, r"controller.setpoint .* plain number"),
             ({"proportional_gain": -0.001}, r"controller.proportional_gain = -0.001 .* allowed >= 0"),
             ({"integral_gain": 0}, r"controller.integral_gain = 0 .* allowed > 0"),
             ({"sampling_frequency": 0}, r"controller.sampling_frequency = 0 MHz .* allowed > 0 MHz"),
             ({"sampling_frequency": "1 nm"}, r"expected a frequency in MHz"),
             ({"gain": 1}, r"controller.gain"))
    for bad, message in cases:
        with pytest.raises(ValidationError) as err:
            ControllerConfig(**bad)
        with pytest.raises(ConfigError, match=message):
            raise from_validation_error(err.value, "controller", ControllerConfig)
    assert ContactControllerConfig(setpoint="-0.5 nm").setpoint == pytest.approx(-0.5e-9)
    with pytest.raises(ValidationError, match="other than zero"):
        ContactControllerConfig(setpoint=0)


@pytest.mark.parametrize("kwargs, message", [
    ({"proportional_gain": -1}, "proportional_gain = -1"),
    ({"integral_gain": math.nan}, "integral_gain = nan is not a finite number"),
    ({"sample_period": 0}, "sample period = 0"),
    ({"direction": 0.5}, "direction = 0.5"),
    ({"scale": -1e-9}, "scale = -1e-09")])
def test_pi_params_refuse_bad_values(kwargs, message):
    base = dict(proportional_gain=0.1, integral_gain=0.1, sample_period=1.0, setpoint=0.9)
    with pytest.raises(ValueError, match=message):
        pi_params(**{**base, **kwargs})
