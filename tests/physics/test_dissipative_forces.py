"""Viscous and molecular-recognition forces (manual IV A 15, 17, 19): formulas and the
energy they take from the cantilever, against closed forms."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import iv

import vedapy
from vedapy.interactions.dissipative import SqueezeFilmParams
from vedapy.interactions.kernels import (KERNEL_IDS, kernel_force, kernel_initial_branch,
                                         kernel_next_branch)
from vedapy.interactions.molecular import WLCParams, wlc_tension
from vedapy.constants import K_B

AUX = np.zeros(0)
NM = 1e-9


def _point(z, sample, cycles=40, q=100, rtol=1e-9):
    return {
        "tool": "single-point",
        "cantilever": {"k": "40 N/m", "Q": q, "f": "350 kHz"},
        "excitation": {"source": "acoustic", "frequency": "350 kHz", "free_amplitude": "10 nm"},
        "point": {"z": z, "cycles": cycles, "history_cycles": 1},
        "sample": sample,
        "simulation": {"transient_cycles": 800, "rtol": rtol},
    }


def test_squeeze_film_formula_and_continuity():
    p = SqueezeFilmParams(viscosity="1 mPa s", tip_radius="20 nm", cutoff="0.3 nm")
    pk = p.pack(0.0)
    kid = KERNEL_IDS["squeeze-film"]
    gamma = 6 * math.pi * 1e-3 * (20 * NM) ** 2
    rate = -0.01
    for d in (5 * NM, 0.3 * NM, 0.1 * NM, -0.1 * NM):
        b = kernel_initial_branch(kid, d, rate, AUX, pk)
        want = (-gamma / d * rate if d >= 0.3 * NM else
                (-gamma * d / (0.3 * NM) ** 2 * rate if d > 0 else 0.0))
        assert kernel_force(kid, b, d, rate, AUX, pk) == pytest.approx(want, rel=1e-12, abs=1e-30)
    # continuous at a0 and at 0, and it opposes the motion (repulsive while approaching)
    a0 = 0.3 * NM
    assert kernel_force(kid, 0, a0, rate, AUX, pk) == pytest.approx(kernel_force(kid, 1, a0, rate, AUX, pk))
    assert kernel_force(kid, 1, 0.0, rate, AUX, pk) == 0.0
    assert kernel_force(kid, 0, 2 * NM, -0.01, AUX, pk) > 0 > kernel_force(kid, 0, 2 * NM, 0.01, AUX, pk)


def test_squeeze_film_dissipates_the_closed_form_energy_per_cycle():
    """Tip far from contact, damped only by the squeeze film: for d = d_m + A cos(wt),
    W = 6 pi eta R^2 A^2 w int cos^2/(d_m + A sin) = 12 pi^2 eta R^2 w (d_m - sqrt(d_m^2 - A^2)).
    The simulated dissipated energy per cycle (an exact quadrature of F d_dot) matches it
    with the recorded mean gap and first-harmonic gap amplitude (measured 3e-8; the
    motion far from the sample is sinusoidal)."""
    eta, r = 1e-3, 20 * NM
    sample = {"model": "hertz", "tip_radius": "20 nm", "youngs_modulus": "1 GPa",
              "squeeze-film": {"viscosity": f"{eta} Pa s", "tip_radius": "20 nm", "cutoff": "0.3 nm"}}
    ds = vedapy.run(_point("13 nm", sample))
    d_m, a = _gap_motion(ds)
    w = 2 * math.pi * 350e3
    want = 12 * math.pi**2 * eta * r**2 * w * (d_m - math.sqrt(d_m**2 - a**2))
    assert float(ds.dissipated_energy) == pytest.approx(want, rel=1e-5)


def test_solvation_damping_dissipates_the_closed_form_energy_per_cycle():
    """W = c A^2 w e^(-s_m/lambda) 2 pi I1(A/lambda)/(A/lambda) for s = s_m + A sin(wt) > 0
    (measured 6e-5: the damping slightly distorts the motion near the sample)."""
    c, lam = 1e-5, 1 * NM
    sample = {"model": "hertz", "tip_radius": "20 nm", "youngs_modulus": "1 GPa",
              "solvation-damping": {"scale": f"{c} kg/s", "decay_length": "1 nm"}}
    ds = vedapy.run(_point("12 nm", sample))
    s_m, a = _gap_motion(ds)
    w = 2 * math.pi * 350e3
    k = a / lam
    want = c * a**2 * w * math.exp(-s_m / lam) * 2 * math.pi * iv(1, k) / k
    assert float(ds.dissipated_energy) == pytest.approx(want, rel=1e-3)


def _gap_motion(ds):
    """Mean gap and first-harmonic amplitude of the recorded gap (one whole cycle)."""
    gap, t = ds.gap.values, ds.time.values
    w = 2 * math.pi * 350e3
    return float(gap.mean()), float(2 * abs(np.mean(gap * np.exp(-1j * w * t))))


def test_wlc_tension_and_rupture_point():
    p = WLCParams()
    lr = p.rupture_extension()
    assert 0 < lr < p.contour_length
    assert wlc_tension(lr / p.contour_length) * K_B * 300 / p.persistence_length == pytest.approx(
        p.rupture_force, rel=1e-9)
    pk = p.pack(0.0)
    kid = KERNEL_IDS["wlc"]
    x = 0.5
    f = kernel_force(kid, 1, x * p.contour_length, 0.0, AUX, pk)
    assert f == pytest.approx(-K_B * 300 / p.persistence_length * wlc_tension(x), rel=1e-12)
    assert kernel_force(kid, 1, 0.0, 0.0, AUX, pk) == 0.0          # continuous where it binds
    assert kernel_force(kid, 0, 0.5 * NM, 0.0, AUX, pk) == 0.0      # unbound


def test_wlc_binds_and_ruptures_once_per_cycle_and_takes_its_work():
    """Tapping a Hertz sample with a chain (L0 = 3 nm, rupture at 0.5 nN): every cycle the
    chain binds at contact and ruptures at L_r on the way up; the contact model is
    conservative, so the dissipated energy per cycle is the chain's rupture work
    (measured 2e-5)."""
    chain = {"contour_length": "3 nm", "persistence_length": "0.4 nm", "rupture_force": "0.5 nN"}
    w = WLCParams(**chain).rupture_work()
    sample = {"model": "hertz", "tip_radius": "20 nm", "youngs_modulus": "1 GPa", "wlc": chain}
    ds = vedapy.run(_point("9 nm", sample))
    assert float(ds.impacts) == 1.0
    assert float(ds.dissipated_energy) == pytest.approx(w, rel=2e-4)


SEH_SAMPLE = {"model": "dmt-seh", "tip_radius": "10 nm", "youngs_modulus": "1 GPa",
              "hamaker": "3.4e-20 J", "intermolecular_distance": "0.2 nm",
              "surface_energy_change": "0.02 J/m^2", "transition_length": "0.1 nm"}


def _seh_params():
    from vedapy.interactions.surface_energy_hysteresis import DMTSurfaceEnergyHysteresisParams
    return DMTSurfaceEnergyHysteresisParams(**{k: v for k, v in SEH_SAMPLE.items() if k != "model"})


def test_surface_energy_hysteresis_force_is_continuous_at_any_reversal():
    """Reversals at arbitrary gaps (also a second one before the transition has decayed,
    as in bimodal AFM): the force is the same just before and just after each."""
    prm = _seh_params()
    p = prm.pack()
    kid = KERNEL_IDS["dmt-seh"]
    b = kernel_initial_branch(kid, 2 * NM, -0.1, AUX, p)           # approaching
    for gap in (0.1 * NM, 0.12 * NM, 0.5 * NM, 0.45 * NM, 0.15 * NM):
        b = 0 if gap > prm.a0() else 1
        before = kernel_force(kid, b, gap, 0.0, AUX, p)
        assert kernel_next_branch(kid, b, gap, 0.0, AUX, p) == b   # a reversal keeps the branch
        assert kernel_force(kid, b, gap, 0.0, AUX, p) == pytest.approx(before, rel=1e-12, abs=1e-24)
    # far from the last reversal the force is the plain law of the current direction:
    # five reversals from an approach end in a retraction, F_ret = F_app - 4 pi R gamma a0^2/d^2
    far = kernel_force(kid, 0, 5 * NM, 0.0, AUX, p)
    retract = (-prm.hr6() / (5 * NM) ** 2
               - 4 * math.pi * prm.tip_radius * prm.surface_energy_change * (prm.a0() / (5 * NM)) ** 2)
    assert far == pytest.approx(retract, rel=1e-6)


def test_surface_energy_hysteresis_dissipates_its_stated_energy_per_cycle():
    """Tapping 1.3 nm into the sample: E_ts per cycle equals
    4 pi R gamma [(a0 - d_min) - lambda (1 - e^-(a0-d_min)/lambda) + a0 (1 - a0/d_max)]
    with the run's own d_min and d_max (measured 8e-6)."""
    from vedapy.interactions.surface_energy_hysteresis import seh_work
    ds = vedapy.run({
        "tool": "single-point",
        "cantilever": {"k": "40 N/m", "Q": 100, "f": "350 kHz"},
        "excitation": {"source": "acoustic", "frequency": "350 kHz", "free_amplitude": "10 nm"},
        "point": {"z": "8 nm", "cycles": 20},
        "sample": SEH_SAMPLE, "simulation": {"transient_cycles": 1500, "rtol": 1e-10}})
    want = seh_work(_seh_params(), float(ds.min_gap), float(ds.gap.max()))
    assert float(ds.dissipated_energy) == pytest.approx(want, rel=1e-4)
    assert ds.attrs["integrator_events"] == pytest.approx(4 * 1520, rel=0.01)  # 2 contact, 2 reversals
