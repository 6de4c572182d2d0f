"""Kelvin-Voigt samples under a prescribed sinusoidal indentation: the energy dissipated
per cycle against closed forms (linear contact in permanent and in half-cycle contact,
Hertz contact), integrated along the path with the model's own branch switches."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate

from vedapy.config.sample import build_sample
from vedapy.interactions.prescribed import integrate_prescribed

W = 2 * math.pi * 350e3           # drive frequency of a stiff tapping lever
T = 2 * math.pi / W


def _work(sample, gap, rate, periods=1):
    """-oint F dd over `periods` cycles of the prescribed gap, exact along the path."""
    comp = build_sample(sample).components()[0]
    t = np.linspace(0.0, periods * T, 801)
    path = integrate_prescribed(comp, gap, rate, t, rtol=1e-12, max_step=T / 400,
                                weights=(lambda tt, d, r: r,))
    return -path.integrals[0], path


def test_linear_permanent_contact():
    """delta = delta0 + A sin(w t), always in contact (k delta0 > A (k + w eta)):
    W = pi eta w A^2."""
    k, eta, amp, delta0 = 20.0, 2e-6, 1e-9, 3e-9
    work, path = _work({"model": "linear", "stiffness": f"{k} N/m",
                        "viscoelastic": {"model": "kelvin-voigt", "damping": f"{eta} N s/m"}},
                       lambda t: -(delta0 + amp * math.sin(W * t)),
                       lambda t: -amp * W * math.cos(W * t))
    assert np.all(path.force > 0)
    assert work == pytest.approx(math.pi * eta * W * amp**2, rel=1e-8)


def test_linear_half_cycle_contact():
    """delta = A sin(w t): contact from delta = 0 until the force k delta + eta delta'
    reaches zero at theta_d = pi - atan(w tau), then free (VEDA's corrected model, no
    memory). The elastic energy k delta_d^2 / 2 left at the release is lost too:
    W = k A^2 sin^2(theta_d) / 2 + eta w A^2 (theta_d / 2 + sin(2 theta_d) / 4)."""
    k, eta, amp = 20.0, 5e-6, 1e-9
    tau = eta / k
    work, _ = _work({"model": "linear", "stiffness": f"{k} N/m",
                     "viscoelastic": {"model": "kelvin-voigt", "damping": f"{eta} N s/m"}},
                    lambda t: -amp * math.sin(W * t) + 1e-15,
                    lambda t: -amp * W * math.cos(W * t))
    th = math.pi - math.atan(W * tau)
    want = 0.5 * k * amp**2 * math.sin(th) ** 2 + eta * W * amp**2 * (th / 2 + math.sin(2 * th) / 4)
    assert work == pytest.approx(want, rel=1e-5)


def test_hertz_permanent_contact():
    """Hertz Kelvin-Voigt (VEDA's corrected model, manual IV B 2) in permanent contact,
    delta = delta0 + A sin(w t): to first order in w tau both the loading viscous term and
    the delayed unloading give W = D oint sqrt(delta) delta'^2 dt, D = 2 eta sqrt(R) /
    (1 - nu); with w tau = 3e-4 the second-order rest is below 1e-3 (measured 1e-5)."""
    R, nu, eta, e = 10e-9, 0.3, 0.1, 1e9
    amp, delta0 = 0.5e-9, 1.5e-9
    work, path = _work({"model": "hertz", "tip_radius": "10 nm", "youngs_modulus": "1 GPa",
                        "poisson": nu, "viscoelastic": {"model": "kelvin-voigt",
                                                         "viscosity": f"{eta} Pa s"}},
                       lambda t: -(delta0 + amp * math.sin(W * t)),
                       lambda t: -amp * W * math.cos(W * t))
    tau = eta / (2 * e / (2 * (1 + nu)))
    assert W * tau < 5e-4 and np.all(path.force > 0)
    d_coef = 2 * eta * math.sqrt(R) / (1 - nu)
    want = integrate.quad(lambda t: d_coef * math.sqrt(delta0 + amp * math.sin(W * t))
                          * (amp * W * math.cos(W * t)) ** 2, 0.0, T, epsrel=1e-12)[0]
    assert work == pytest.approx(want, rel=1e-3)


def test_ad_hoc_hertz_half_cycle_closed_form():
    """VEDA's ad-hoc Kelvin-Voigt (manual eq. 31) under delta = A sin(w t), one half cycle
    of contact: the elastic part returns what it took, the viscous term -eta sqrt(R delta)
    d' dissipates W = eta sqrt(R) w A^(5/2) B(3/4, 3/2) (int_0^pi sin^(1/2) cos^2 =
    B(3/4, 3/2) = Gamma(3/4) Gamma(3/2) / Gamma(9/4)); the force pulls before the tip leaves
    (the corrected model lets go instead)."""
    R, eta, amp = 10e-9, 200.0, 1e-9
    work, path = _work({"model": "hertz", "tip_radius": "10 nm", "youngs_modulus": "1 GPa",
                        "poisson": 0.3, "viscoelastic": {"model": "kelvin-voigt", "form": "ad-hoc",
                                                         "viscosity": f"{eta} Pa s"}},
                       lambda t: -amp * math.sin(W * t) + 1e-15,
                       lambda t: -amp * W * math.cos(W * t))
    beta = math.gamma(0.75) * math.gamma(1.5) / math.gamma(2.25)
    assert work == pytest.approx(eta * math.sqrt(R) * W * amp**2.5 * beta, rel=1e-5)
    assert path.force.min() < 0.0


def test_ad_hoc_linear_half_cycle_closed_form():
    """Eq. 26 under delta = A sin(w t) for half a cycle: W = pi eta w A^2 / 2 (the manual's
    eq. 28 integral over the contact), the spring returning its energy."""
    k, eta, amp = 20.0, 5e-6, 1e-9
    work, path = _work({"model": "linear", "stiffness": f"{k} N/m",
                        "viscoelastic": {"model": "kelvin-voigt", "form": "ad-hoc",
                                         "damping": f"{eta} N s/m"}},
                       lambda t: -amp * math.sin(W * t) + 1e-15,
                       lambda t: -amp * W * math.cos(W * t))
    assert work == pytest.approx(math.pi * eta * W * amp**2 / 2, rel=1e-5)
    assert path.force.min() < 0.0
