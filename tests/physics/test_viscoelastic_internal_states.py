"""Viscoelastic samples with internal states (three-element / Maxwell on linear contact,
manual IV B 1, eq. 29-30): the kernels against the closed-form complex stiffness, the
engine's integration of the internal state, its limits and its contact rule."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import vedapy
from vedapy.interactions.viscoelastic.linear_sls import (
    linear_sls_aux_rhs, linear_sls_force, linear_sls_switch, pack_linear_sls)

F = 350e3
W = 2 * math.pi * F


def _loop_energy(k1, k2, eta, amp, delta0=20e-9, periods=60):
    """Energy per cycle of a prescribed indentation delta0 + amp sin(w t) in permanent
    contact, from the kernels: d2 integrated with solve_ivp, W = oint F d(delta). (A
    Maxwell sample creeps until the preload is gone, so for k2 = 0 this is the bonded
    linear response: the contact condition is checked only for k2 > 0.)"""
    p = pack_linear_sls(k1, k2, eta)
    aux, daux = np.zeros(1), np.zeros(1)

    def rhs(t, s):
        delta = delta0 + amp * math.sin(W * t)
        aux[0] = s[0]
        linear_sls_aux_rhs(1, -delta, -amp * W * math.cos(W * t), aux, p, daux)
        f = linear_sls_force(1, -delta, 0.0, aux, p)
        assert k2 == 0 or linear_sls_switch(1, -delta, 0.0, aux, p) > 0   # stays in contact
        return [daux[0], f * amp * W * math.cos(W * t)]           # d2', F delta'

    tp = 1.0 / F
    d2_0 = k1 * delta0 / (k1 + k2) if k2 > 0 else delta0 * 0.5
    sol = solve_ivp(rhs, (0, periods * tp), [d2_0, 0.0], rtol=1e-11, atol=[1e-22, 1e-30],
                    t_eval=[(periods - 1) * tp, periods * tp], method="Radau")
    return sol.y[1, 1] - sol.y[1, 0]


@pytest.mark.parametrize("k1, k2, eta", [(20.0, 10.0, 5e-6), (20.0, 10.0, 5e-5), (20.0, 0.0, 2e-5)])
def test_kernels_give_the_closed_form_loss_per_cycle(k1, k2, eta):
    """W = pi A^2 k1^2 w eta / ((k1 + k2)^2 + w^2 eta^2) (the complex stiffness
    k1 (k2 + i w eta)/(k1 + k2 + i w eta)); k2 = 0 is the Maxwell sample."""
    amp = 1e-9
    want = math.pi * amp**2 * k1**2 * W * eta / ((k1 + k2) ** 2 + W**2 * eta**2)
    assert _loop_energy(k1, k2, eta, amp) == pytest.approx(want, rel=1e-6)


def _tap(viscoelastic=None, stiffness="20 N/m", method="dop853"):
    sample = {"model": "linear", "stiffness": stiffness}
    if viscoelastic:
        sample["viscoelastic"] = viscoelastic
    return vedapy.run({
        "tool": "single-point",
        "cantilever": {"k": "40 N/m", "Q": 100, "f": "350 kHz"},
        "excitation": {"source": "acoustic", "frequency": "350 kHz", "free_amplitude": "5 nm"},
        "point": {"z": "1 nm", "cycles": 20},
        "sample": sample,
        "simulation": {"transient_cycles": 2000, "rtol": 1e-10, "method": method}})


def test_fast_relaxation_limit_is_the_series_spring():
    """eta -> 0 (relaxation time 3e-14 s, a stiff internal state: Radau): the sample is
    the spring k1 k2/(k1 + k2) (measured: 3e-8 nm, 1e-5 deg)."""
    ve = _tap({"model": "three-element", "stiffness2": "10 N/m", "damping": "1e-12 N s/m"},
              method="radau")
    el = _tap(stiffness=f"{20.0 * 10.0 / 30.0!r} N/m")
    assert abs(float(ve.amplitude - el.amplitude)) < 1e-6 * 1e-9
    assert abs(float(ve.phase - el.phase)) < 1e-3


def test_tapping_a_relaxing_sample():
    """The surface relaxes behind the retracting tip: the force is never attractive,
    contact begins and ends once per cycle, the sample dissipates, and the energy
    balance E_med + E_ts + E_bs = E_drive holds per cycle."""
    ds = _tap({"model": "three-element", "stiffness2": "10 N/m", "damping": "5e-6 N s/m"})
    assert float(ds.force.min()) >= 0.0
    assert float(ds.impacts) == 1.0
    e_ts = float(ds.dissipated_energy)
    e_drive = float(ds.energy_drive.sum())
    assert e_ts > 1e-3 * e_drive
    assert float(ds.energy_medium.sum()) + e_ts + float(ds.energy_base) == pytest.approx(e_drive, rel=1e-5)


def test_bad_viscoelastic_options():
    from vedapy.config.errors import ConfigError
    with pytest.raises(ConfigError) as exc:
        _tap({"model": "three-element", "stiffness2": "10 N/m", "damping": "-1 N s/m"})
    assert "damping" in str(exc.value) and "N s/m" in str(exc.value)
    with pytest.raises(ConfigError) as exc:
        vedapy.parse({"tool": "single-point", "sample": {
            "model": "hertz", "viscoelastic": {"model": "maxwell", "damping": "1e-6 N s/m"}}})
    assert "linear contact" in str(exc.value)
