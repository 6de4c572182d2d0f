"""Physics of the contact models, Kelvin-Voigt viscoelasticity and the capillary force
(manual IV A 1-9, IV A 14, IV B 1-2).

Every expected force is written here from the manual's equation with the raw SI
parameters (E*, G, W, ... computed by hand), independent of the packers and kernels
under test; the kernels are called through the compiled dispatch table.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError
from scipy.optimize import brentq

from vedapy.interactions import ADDITIVE_FORCES, MODELS
from vedapy.interactions.viscoelastic.kelvin_voigt import DETACHED
from vedapy.interactions.kernels import (KERNEL_IDS, kernel_force, kernel_initial_branch,
                                         kernel_next_branch, kernel_switch)

AUX = np.zeros(0)
NM = 1e-9
EPS0 = 8.8541878128e-12
EV = 1.602176634e-19
RTOL = 1e-12          # force against the hand-computed formula
RTOL_CONT = 1e-12     # force from both sides of a branch boundary
GAPS_CONTACT = [-3.0 * NM, -1.0 * NM, -0.25 * NM, -0.01 * NM]

MINE = ["linear", "linear-attractive", "hertz", "hertz-cone", "dmt", "dmt-dlvo", "jkr",
        "chadwick", "hertz-bottom-effect", "cone-bottom-effect"]


def params(name, **kw):
    return MODELS.get(name).params(**kw)


class Kernels:
    """The four kernels of one parameter set, through the dispatch table."""

    def __init__(self, prm, contact_gap=None):
        self.kid = prm.kernel_id()
        self.p = prm.pack() if contact_gap is None else prm.pack(contact_gap)

    def force(self, branch, gap, rate=0.0):
        return kernel_force(self.kid, branch, gap, rate, AUX, self.p)

    def switch(self, branch, gap, rate=0.0):
        return kernel_switch(self.kid, branch, gap, rate, AUX, self.p)

    def next(self, branch, gap, rate=0.0):
        return kernel_next_branch(self.kid, branch, gap, rate, AUX, self.p)

    def initial(self, gap, rate=0.0):
        return kernel_initial_branch(self.kid, gap, rate, AUX, self.p)

    def f(self, gap, rate=0.0):
        """Force in the branch a state away from boundaries has."""
        return self.force(self.initial(gap, rate), gap, rate)


def e_star(E_tip=130e9, nu_tip=0.3, E=1e9, nu=0.3):
    """Manual eq. 5, by hand."""
    return 1.0 / ((1 - nu_tip**2) / E_tip + (1 - nu**2) / E)


def close(a, b, rtol=RTOL, scale=None):
    s = max(abs(a), abs(b)) if scale is None else scale
    return abs(a - b) <= rtol * s


def walk(k, gaps, rates, branch):
    """Walk the state through `gaps` (with gap rates `rates`), switching branch exactly
    where the current branch's switching function crosses zero (bisection on the
    segment, like the integrator's event location). Returns the branch sequence, the
    event gaps and the work integral of F dd (trapezoid, split at the events)."""
    seq, events, work = [branch], [], 0.0
    for i in range(len(gaps) - 1):
        g0, g1, r = gaps[i], gaps[i + 1], rates[i]
        while True:
            if k.switch(branch, g1, r) >= 0.0:
                work += 0.5 * (k.force(branch, g0, r) + k.force(branch, g1, r)) * (g1 - g0)
                break
            lo, hi = g0, g1      # switch(lo) >= 0 > switch(hi)
            for _ in range(200):
                mid = 0.5 * (lo + hi)
                if mid in (lo, hi):
                    break
                if k.switch(branch, mid, r) >= 0.0:
                    lo = mid
                else:
                    hi = mid
            work += 0.5 * (k.force(branch, g0, r) + k.force(branch, lo, r)) * (lo - g0)
            branch = k.next(branch, lo, r)
            seq.append(branch)
            events.append(lo)
            g0 = lo
    return seq, events, work


def approach_retract(top, bottom, n=2001, speed=1e-3):
    down = np.linspace(top, bottom, n)
    gaps = np.concatenate([down, down[-2::-1]])
    rates = np.concatenate([np.full(n - 1, -speed), np.full(n, speed)])
    return gaps, rates


# --- registration ------------------------------------------------------------------------

def test_registered_names_and_kernel_ids():
    for name in MINE:
        assert name in MODELS
    assert "capillary" in ADDITIVE_FORCES
    mine = MINE + ["linear-kv", "hertz-kv", "capillary"]
    ids = [KERNEL_IDS[n] for n in mine]
    assert all(0 <= i <= 49 for i in ids)
    assert len(set(ids)) == len(ids)


# --- linear (eq. 2) and linear attractive/repulsive (eq. 3) -----------------------------

def test_linear_force():
    k = Kernels(params("linear", stiffness="25 N/m"))
    for d in GAPS_CONTACT:
        assert close(k.f(d), -25.0 * d)
    assert k.f(0.5 * NM) == 0.0
    assert k.force(0, 0.0) == k.force(1, 0.0) == 0.0       # continuous at d = 0


def test_linear_attractive_force_and_continuity():
    prm = params("linear-attractive", stiffness=40, attractive_gradient=5, adhesion_force=2)
    kts, ka, fad = 40.0, 5.0, 2e-9
    l0 = fad / ka
    k = Kernels(prm)
    for d in GAPS_CONTACT:
        assert close(k.f(d), -fad - kts * d)
    for d in (0.1 * l0, 0.5 * l0, 0.9 * l0):
        assert close(k.f(d), ka * (d - l0))
    assert k.f(1.5 * l0) == 0.0 and k.f(5 * NM) == 0.0
    # continuous at both boundaries: d = 0 (contact / attractive), d = L0 (attractive / out)
    assert close(k.force(1, 0.0), k.force(0, 0.0), RTOL_CONT)
    assert close(k.force(1, 0.0), -fad)
    assert abs(k.force(0, l0) - k.force(-1, l0)) <= RTOL_CONT * fad
    # the minimum force is the adhesion force, at d = 0
    assert min(k.f(d) for d in np.linspace(-0.1 * NM, 2 * l0, 401)) >= -fad * (1 + 1e-12)


# --- Hertz (eq. 4-5), cone (eq. 7) ------------------------------------------------------

def test_hertz_force():
    prm = params("hertz", tip_radius=20, youngs_modulus=2, poisson=0.35)
    es = e_star(E=2e9, nu=0.35)
    k = Kernels(prm)
    for d in GAPS_CONTACT:
        assert close(k.f(d), 4.0 / 3.0 * es * math.sqrt(20 * NM) * (-d) ** 1.5)
    assert k.f(0.3 * NM) == 0.0
    assert k.force(0, 0.0) == k.force(1, 0.0) == 0.0


@pytest.mark.parametrize("angle", [45.0, 70.0, 20.0])
def test_hertz_cone_force(angle):
    prm = params("hertz-cone", tip_half_angle=angle)
    es = e_star()
    k = Kernels(prm)
    for d in GAPS_CONTACT:
        assert close(k.f(d), 2.0 * es * math.tan(math.radians(angle)) / math.pi * d * d)
    assert k.f(0.3 * NM) == 0.0
    assert k.force(0, 0.0) == k.force(1, 0.0) == 0.0


# --- DMT (eq. 8) and DMT + DLVO (eq. 9) -------------------------------------------------

def dmt_expected(d, H, R, a0, es):
    if d > a0:
        return -H * R / (6 * d * d)
    return -H * R / (6 * a0 * a0) + 4.0 / 3.0 * es * math.sqrt(R) * (a0 - d) ** 1.5


def test_dmt_force_and_continuity():
    H, R, a0 = 7.1e-20, 10 * NM, 0.2 * NM
    prm = params("dmt", hamaker=H, intermolecular_distance=0.2)
    k = Kernels(prm)
    for d in GAPS_CONTACT + [0.1 * NM, 0.3 * NM, 1 * NM, 5 * NM]:
        assert close(k.f(d), dmt_expected(d, H, R, a0, e_star()))
    assert close(k.force(0, a0), k.force(1, a0), RTOL_CONT)


def test_dmt_pull_off_and_adhesion_force_round_trip():
    H, R = 7.1e-20, 10 * NM
    fad = 2.5e-9
    prm = params("dmt", hamaker=H, adhesion_force=2.5)
    a0 = prm.a0()
    assert close(H * R / (6 * a0 * a0), fad)           # F_ad = H R / (6 a0^2)
    assert prm.contact_gap() == a0
    k = Kernels(prm)
    gaps = np.concatenate([np.linspace(-1 * NM, 3 * NM, 4001), [a0]])
    fmin = min(k.f(d) for d in gaps)
    assert close(fmin, -H * R / (6 * a0 * a0))
    assert close(k.f(a0), -fad)
    with pytest.raises(ValidationError, match="not both"):
        params("dmt", adhesion_force=1, intermolecular_distance=0.2)


def test_dmt_dlvo_force_and_continuity():
    H, R, a0 = 7.1e-20, 10 * NM, 0.2 * NM
    lam, eps, st, ss = 2 * NM, 80.0, -0.0025, -0.032
    prm = params("dmt-dlvo", hamaker=H, intermolecular_distance=0.2, debye_length="2 nm",
                 dielectric_constant=eps, tip_charge_density=st, sample_charge_density=ss)
    kd = 1.0 / lam
    c = 4 * math.pi * R / (eps * EPS0 * kd) * st * ss
    k = Kernels(prm)
    for d in GAPS_CONTACT + [0.1 * NM, 0.3 * NM, 1 * NM, 5 * NM]:
        dl = c * math.exp(-kd * max(d, a0))
        assert close(k.f(d), dmt_expected(d, H, R, a0, e_star()) + dl)
    assert close(k.force(0, a0), k.force(1, a0), RTOL_CONT)
    # Debye length: GUI unit um
    assert params("dmt-dlvo", debye_length=0.001).debye_length == pytest.approx(1e-9, rel=1e-12)


# --- JKR (eq. 10-11) ---------------------------------------------------------------------

def jkr_by_hand(prm, d):
    """Largest root a of eq. 11 by bracketing, force of eq. 10."""
    R, es = prm.tip_radius, e_star(E=prm.youngs_modulus)
    W = 2 * prm.adhesion_force / (3 * math.pi * R)
    ac = (math.pi * R * R * W / (8 * es)) ** (1 / 3)
    g = lambda a: -a * a / R + math.sqrt(2 * math.pi * W * a / es) - d     # noqa: E731
    a = brentq(g, ac, 1e-6, xtol=1e-30, rtol=1e-15, maxiter=500)
    return 4 * es * a**3 / (3 * R) - math.sqrt(8 * math.pi * W * es * a**3), W, ac


def test_jkr_force_against_eq_10_11():
    prm = params("jkr", adhesion_force=3.0, youngs_modulus=0.5)
    k = Kernels(prm)
    dc = prm.critical_gap()
    for d in GAPS_CONTACT + [0.0, 0.3 * dc, 0.9 * dc, 0.999 * dc]:
        expected, _, _ = jkr_by_hand(prm, d)
        assert close(k.force(1, d), expected, 1e-9)
    assert k.force(0, 0.5 * dc) == 0.0


def test_jkr_pull_off_and_jumps():
    prm = params("jkr", adhesion_force=3.0, youngs_modulus=0.5)
    R, es = prm.tip_radius, e_star(E=0.5e9)
    W = 2 * 3e-9 / (3 * math.pi * R)
    k = Kernels(prm)
    dc = prm.critical_gap()
    # a_crit, d_crit of the manual
    ac = (math.pi * R * R * W / (8 * es)) ** (1 / 3)
    assert close(dc, math.sqrt(2 * math.pi * W * ac / es) - ac * ac / R)
    # pull-off: the minimum force on the contact branch is -3/2 pi R W (= -F_ad)
    a_min = (9 * math.pi * W * R * R / (8 * es)) ** (1 / 3)
    d_min = -a_min**2 / R + math.sqrt(2 * math.pi * W * a_min / es)
    assert close(k.force(1, d_min), -1.5 * math.pi * R * W, 1e-9)
    assert close(-1.5 * math.pi * R * W, -3e-9)
    gaps = np.linspace(-2 * NM, dc, 20001)
    assert min(k.force(1, d) for d in gaps) >= -1.5 * math.pi * R * W * (1 + 1e-12)
    # the known discontinuities: contact forms at d = 0 with -4/3 pi R W,
    # the neck breaks at d_crit from -5/6 pi R W to 0
    assert k.force(0, 0.0) == 0.0
    assert close(k.force(1, 0.0), -4.0 / 3.0 * math.pi * R * W, 1e-9)
    assert close(k.force(1, dc), -5.0 / 6.0 * math.pi * R * W, 1e-7)
    assert k.force(0, dc) == 0.0


def test_jkr_hysteresis_by_walking_the_gap():
    prm = params("jkr", adhesion_force=3.0, youngs_modulus=0.5)
    k = Kernels(prm)
    dc = prm.critical_gap()
    gaps, rates = approach_retract(3 * dc, -1 * NM)
    seq, events, _ = walk(k, gaps, rates, k.initial(gaps[0]))
    assert seq == [0, 1, 0]
    assert abs(events[0]) <= 1e-22 and abs(events[1] - dc) <= 1e-12 * dc
    # approach and retract differ between d = 0 and d_crit: 0 vs. the necked contact
    d = 0.5 * dc
    assert k.initial(d) == 0 and k.force(0, d) == 0.0
    assert k.force(1, d) < -0.5 * prm.adhesion_force
    # hysteresis loop: the work of adhesion lost per cycle is positive
    _, _, work = walk(k, gaps, rates, 0)
    assert -work > 0.0


# --- Chadwick (eq. 12), bottom-effect corrections (eq. 13, 14) ----------------------------

def test_chadwick_force():
    prm = params("chadwick", thickness=4, tip_radius=30)
    k = Kernels(prm)
    for d in GAPS_CONTACT:
        assert close(k.f(d), 2 * math.pi * e_star() * 30 * NM * d * d / (3 * 4 * NM))
    assert k.f(0.2 * NM) == 0.0 and k.force(1, 0.0) == 0.0


def test_hertz_bottom_effect_force():
    R, E, h = 15 * NM, 0.02e9, 8 * NM
    prm = params("hertz-bottom-effect", tip_radius=15, youngs_modulus=0.02, thickness=8)
    k = Kernels(prm)
    for d in GAPS_CONTACT:
        delta = -d
        chi = math.sqrt(R * delta) / h
        corr = 1 + 0.884 * chi + 0.781 * chi**2 + 0.386 * chi**3 + 0.0048 * chi**4
        assert close(k.f(d), 16 * E / 9 * math.sqrt(R) * delta**1.5 * corr)
    assert k.f(0.2 * NM) == 0.0 and k.force(1, 0.0) == 0.0
    # thick sample: reduces to Hertz with E* = E / (1 - 0.5^2)
    thick = Kernels(params("hertz-bottom-effect", tip_radius=15, youngs_modulus=0.02,
                           thickness=1e9))
    d = -1 * NM
    assert close(thick.f(d), 4 / 3 * (E / 0.75) * math.sqrt(R) * (-d) ** 1.5, 1e-6)


def test_cone_bottom_effect_force():
    E, h, th = 0.05e9, 10 * NM, math.radians(35.0)
    prm = params("cone-bottom-effect", tip_half_angle=35, youngs_modulus=0.05, thickness=10)
    k = Kernels(prm)
    t = math.tan(th)
    for d in GAPS_CONTACT:
        delta = -d
        corr = (1 + 1.7795 * 2 * t / math.pi**2 * delta / h
                + 16 * 1.7795**2 * t * t * delta**2 / h**2)
        assert close(k.f(d), 8 * E * t * delta**2 / (3 * math.pi) * corr)
    assert k.f(0.2 * NM) == 0.0 and k.force(1, 0.0) == 0.0


# --- capillary (eq. 19) ---------------------------------------------------------------------

def capillary(**kw):
    return ADDITIVE_FORCES.get("capillary").params(**kw)


def test_capillary_force_by_branch():
    a0, D0, dE = 0.2 * NM, 1.0 * NM, 10 * EV
    k = Kernels(capillary(critical_gap=1.0, energy=10), contact_gap=a0)
    c = 2 * dE / D0**2
    assert k.force(0, 0.5 * NM) == 0.0
    for d in (a0, 0.5 * NM, 0.9 * NM):
        assert close(k.force(1, d), c * (d - D0))
    for d in (-1 * NM, 0.0, 0.1 * NM):
        assert close(k.force(2, d), c * (a0 - D0))          # F_ad,cap
    assert close(k.force(1, a0), k.force(2, a0), RTOL_CONT)  # continuous at a0
    assert k.force(1, D0) == 0.0 == k.force(0, D0)          # the neck breaks at F = 0
    assert k.initial(0.5 * NM) == 0 and k.initial(0.1 * NM) == 2
    with pytest.raises(ValueError, match="critical_gap"):
        capillary(critical_gap=0.1).pack(0.2 * NM)


@pytest.mark.parametrize("a0", [0.0, 0.164 * NM])
def test_capillary_loop_work(a0):
    dE, D0 = 10 * EV, 0.8 * NM
    k = Kernels(capillary(critical_gap=0.8, energy="10 eV"), contact_gap=a0)
    gaps, rates = approach_retract(1.5 * NM, -0.4 * NM, n=1001)
    seq, events, work = walk(k, gaps, rates, k.initial(gaps[0]))
    assert seq == [0, 2, 1, 0]
    assert events[0] == pytest.approx(a0, abs=1e-20) and events[2] == pytest.approx(D0, rel=1e-12)
    # dissipated energy -loop integral of F dd: Delta E (1 - a0/D0)^2, Delta E for a0 = 0
    assert abs(-work - dE * (1 - a0 / D0) ** 2) <= 1e-6 * dE


# --- Kelvin-Voigt (IV B 1 linear, IV B 2 Hertz) --------------------------------------------

def kv(eta=None, damping=None):
    opt = {"model": "kelvin-voigt"}
    if eta is not None:
        opt["viscosity"] = eta
    if damping is not None:
        opt["damping"] = damping
    return opt


HERTZ_KV = dict(tip_radius=20, youngs_modulus=0.5, poisson=0.4)


def hertz_kv_by_hand(d, rate, eta, a0=0.0, R=20 * NM, E=0.5e9, nu=0.4):
    """(loading, unloading) Hertz parts of the corrected Kelvin-Voigt force, rigid tip."""
    es = E / (1 - nu * nu)
    G = E / (2 * (1 + nu))
    delta = a0 - d
    load = 4 / 3 * es * math.sqrt(R) * delta**1.5 - 2 / (1 - nu) * eta * rate * math.sqrt(R * delta)
    x = delta - eta / (2 * G) * rate
    unload = 4 / 3 * es * math.sqrt(R) * x**1.5 if x > 0 else 0.0
    return load, unload


def test_hertz_kv_selects_kernel_and_matches_formula():
    eta = 300.0
    prm = params("hertz", viscoelastic=kv(eta="300 Pa s"), **HERTZ_KV)
    assert prm.kernel_id() == KERNEL_IDS["hertz-kv"]
    assert params("hertz").kernel_id() == KERNEL_IDS["hertz"]
    k = Kernels(prm)
    for d in GAPS_CONTACT:
        for rate in (-0.02, -1e-4):
            assert k.initial(d, rate) == 1
            assert close(k.force(1, d, rate), hertz_kv_by_hand(d, rate, eta)[0])
        for rate in (1e-4, 0.003):
            load, unload = hertz_kv_by_hand(d, rate, eta)
            if unload > 0:
                assert k.initial(d, rate) == 2
                assert close(k.force(2, d, rate), unload)
            else:
                assert k.initial(d, rate) == DETACHED and k.force(DETACHED, d, rate) == 0.0
    assert k.initial(0.1 * NM, -0.01) == 0 and k.force(0, 0.1 * NM, -0.01) == 0.0


def test_hertz_kv_loading_minus_elastic_is_viscous_term():
    eta, R, nu = 300.0, 20 * NM, 0.4
    k = Kernels(params("hertz", viscoelastic=kv(eta=eta), **HERTZ_KV))
    k0 = Kernels(params("hertz", viscoelastic=kv(eta=0.0), **HERTZ_KV))
    for d in GAPS_CONTACT:
        for rate in (-0.05, -0.001):
            viscous = -2 / (1 - nu) * eta * rate * math.sqrt(-R * d)
            assert close(k.force(1, d, rate) - k0.force(1, d, rate), viscous, 1e-9)


def test_hertz_kv_zero_viscosity_equals_elastic_rigid_tip():
    k0 = Kernels(params("hertz", viscoelastic=kv(eta=0.0), **HERTZ_KV))
    # the elastic Hertz kernel with the rigid-tip E* = E/(1 - nu^2) (VEDA's assumption)
    rigid = Kernels(params("hertz", tip_youngs_modulus="1e30 GPa", **HERTZ_KV))
    for d in GAPS_CONTACT:
        for b, rate in ((1, -0.01), (2, 0.01), (1, 0.0), (2, 0.0)):
            assert close(k0.force(b, d, rate), rigid.force(1, d), 1e-12)
    assert k0.force(0, 0.2 * NM, 0.0) == 0.0


def test_hertz_kv_continuity_at_branch_boundaries():
    eta = 300.0
    prm = params("hertz", viscoelastic=kv(eta=eta), **HERTZ_KV)
    k = Kernels(prm)
    tau = eta / (2 * 0.5e9 / (2 * 1.4))
    d = -1 * NM
    assert close(k.force(1, d, 0.0), k.force(2, d, 0.0), RTOL_CONT)   # loading <-> unloading
    r_sep = -d / tau                                                  # delta - tau d' = 0
    assert abs(k.force(2, d, r_sep) - k.force(DETACHED, d, r_sep)) <= 1e-30
    assert k.force(0, 0.0, -0.01) == k.force(1, 0.0, -0.01) == 0.0    # contact forms at 0
    assert k.force(DETACHED, 0.0, 0.01) == k.force(0, 0.0, 0.01) == 0.0
    # contact ends when -d - tau d' < 0: the switch of the unloading branch
    assert k.switch(2, d, 0.99 * r_sep) > 0 > k.switch(2, d, 1.01 * r_sep)
    assert k.next(2, d, r_sep) == DETACHED and k.next(DETACHED, d, r_sep) == 2
    assert k.next(1, d, 0.0) == 2 and k.next(2, d, 0.0) == 1
    assert k.next(0, 0.0, -0.01) == 1 and k.next(DETACHED, 0.0, 0.01) == 0



@pytest.mark.parametrize("model,a0", [("hertz", 0.0), ("dmt", 0.2 * NM)])
def test_hertz_kv_branch_after_a_jump_past_boundaries(model, a0):
    """The gap jumps at a controller sample: a state that lands inside another branch
    enters that branch, whatever the event's component was. (am-scan-basic/5: unloading,
    the gap jumped 5e-12 m above a0 while d' > 0; deciding by the smaller switching
    function alone sent it between loading and unloading until the run stopped.)"""
    eta, H = 10.0, 1e-19
    extra = dict(hamaker=H, intermolecular_distance=0.2) if model == "dmt" else {}
    k = Kernels(params(model, viscoelastic=kv(eta=eta), **HERTZ_KV, **extra))
    above, below = a0 + 5e-12, a0 - 1 * NM
    assert k.switch(2, above, 1e-5) < 0.0 and k.switch(1, above, 1e-5) < 0.0
    for branch in (1, 2, -1):
        assert k.next(branch, above, 1e-5) == 0          # above a0, withdrawing: no contact
        assert k.next(branch, above, -1e-5) == 0
    assert k.next(0, below, 1e-5) == 2 and k.next(-1, below, -0.01) == 1   # deep inside
    assert k.next(2, below, -0.01) == 1

def test_dmt_kv_is_hertz_kv_below_a0_plus_saturated_vdw():
    eta, H, a0 = 300.0, 7.1e-20, 0.2 * NM
    R = 20 * NM
    prm = params("dmt", viscoelastic=kv(eta=eta), hamaker=H, intermolecular_distance=0.2,
                 **HERTZ_KV)
    assert prm.kernel_id() == KERNEL_IDS["hertz-kv"]
    k = Kernels(prm)
    sat = -H * R / (6 * a0 * a0)
    for d in GAPS_CONTACT + [0.1 * NM]:
        load, unload = hertz_kv_by_hand(d, -0.01, eta, a0=a0)
        assert close(k.force(1, d, -0.01), sat + load)
        load, unload = hertz_kv_by_hand(d, 1e-4, eta, a0=a0)
        assert close(k.force(2, d, 1e-4), sat + unload)
        assert close(k.force(-1, d, 0.1), sat)
    assert close(k.force(0, 1 * NM), -H * R / (6 * NM**2))
    assert close(k.force(0, a0), k.force(1, a0, -0.01), RTOL_CONT)
    # zero viscosity: the elastic DMT model of a rigid tip
    k0 = Kernels(params("dmt", viscoelastic=kv(eta=0.0), hamaker=H, intermolecular_distance=0.2,
                        **HERTZ_KV))
    rigid = Kernels(params("dmt", hamaker=H, intermolecular_distance=0.2, tip_youngs_modulus="1e30 GPa",
                           **HERTZ_KV))
    for d in GAPS_CONTACT + [0.5 * NM, 2 * NM]:
        assert close(k0.f(d, -0.01), rigid.f(d), 1e-12)
        assert close(k0.f(d, 0.01), rigid.f(d), 1e-12)


def test_linear_kv_force_and_branches():
    kts, eta = 20.0, 2e-6
    prm = params("linear", stiffness=kts, viscoelastic=kv(damping="2e-6 N s/m"))
    assert prm.kernel_id() == KERNEL_IDS["linear-kv"]
    k = Kernels(prm)
    for d in GAPS_CONTACT:
        for rate in (-0.01, -1e-4):
            assert close(k.force(1, d, rate), -kts * d - eta * rate)     # loading minus elastic
            assert close(k.force(1, d, rate) - (-kts * d), -eta * rate)  # = viscous term
        rate = 0.5 * (-kts * d / eta)        # force still positive: unloading
        assert k.initial(d, rate) == 2 and close(k.force(2, d, rate), -kts * d - eta * rate)
        rate = 2.0 * (-kts * d / eta)        # force would be negative: detached (eq. 27)
        assert k.initial(d, rate) == DETACHED and k.force(DETACHED, d, rate) == 0.0
    # discontinuity on entering contact: the viscous force -eta d'
    assert k.force(0, 0.0, -0.01) == 0.0 and close(k.force(1, 0.0, -0.01), eta * 0.01)
    # continuous where the force reaches zero on unloading, and between load/unload
    d = -1 * NM
    r0 = -kts * d / eta
    assert abs(k.force(2, d, r0)) <= 1e-12 * kts * NM and k.force(-1, d, r0) == 0.0
    assert close(k.force(1, d, 0.0), k.force(2, d, 0.0), RTOL_CONT)
    # zero damping equals the elastic model
    k0 = Kernels(params("linear", stiffness=kts, viscoelastic=kv(damping=0.0)))
    el = Kernels(params("linear", stiffness=kts))
    for d in GAPS_CONTACT + [0.5 * NM]:
        for rate in (-0.01, 0.01):
            assert close(k0.f(d, rate), el.f(d))


@pytest.mark.parametrize("model,a0", [("hertz", 0.0), ("dmt", 0.2 * NM)])
def test_hertz_kv_ad_hoc_is_eq31_over_the_whole_contact(model, a0):
    """VEDA's ad-hoc Kelvin-Voigt (manual eq. 31; VEDA's VEchoice 4): the elastic Hertz
    force of the rigid tip plus -eta sqrt(R delta) d' while d <= a0, whatever the sign of
    d' and of the force (no 2/(1 - nu), no release); DMT adds the saturated attraction."""
    eta, H, R, E, nu = 300.0, 7.1e-20, 20 * NM, 0.5e9, 0.4
    extra = dict(hamaker=H, intermolecular_distance=0.2) if model == "dmt" else {}
    prm = params(model, viscoelastic={"model": "kelvin-voigt", "form": "ad-hoc",
                                      "viscosity": f"{eta} Pa s"}, **extra, **HERTZ_KV)
    assert prm.kernel_id() == KERNEL_IDS["hertz-kv"]
    k = Kernels(prm)
    sat = -H * R / (6 * a0 * a0) if a0 else 0.0
    es = E / (1 - nu * nu)
    for d in GAPS_CONTACT:
        delta = a0 - d
        for rate in (-0.02, -1e-4, 0.0, 1e-4, 0.02):
            want = sat + 4 / 3 * es * math.sqrt(R) * delta**1.5 - eta * math.sqrt(R * delta) * rate
            assert k.initial(d, rate) == 1
            assert close(k.force(1, d, rate), want)
            assert close(k.switch(1, d, rate), delta, 1e-12)      # left only above a0
    # it pulls on a fast withdrawing tip (the manual's objection), the corrected form never
    assert k.force(1, a0 - 0.01 * NM, 0.02) < sat
    # contact forms and ends at a0 with a continuous force; branches 0 <-> 1 only
    assert close(k.force(0, a0, -0.01), k.force(1, a0, -0.01), RTOL_CONT, scale=abs(sat) or 1e-9)
    assert k.next(0, a0, 0.01) == 1 and k.next(1, a0, 0.01) == 0 and k.next(0, a0, -0.01) == 1
    assert k.initial(a0 + 0.1 * NM, 0.01) == 0


def test_linear_kv_ad_hoc_is_eq26_over_the_whole_contact():
    kts, eta = 20.0, 2e-6
    k = Kernels(params("linear", stiffness=kts, viscoelastic={
        "model": "kelvin-voigt", "form": "ad-hoc", "damping": "2e-6 N s/m"}))
    for d in GAPS_CONTACT:
        for rate in (-0.01, 0.0, 0.01, 10 * (-kts * d / eta)):    # the last: a pulling force
            assert k.initial(d, rate) == 1 and close(k.force(1, d, rate), -kts * d - eta * rate)
    assert k.force(1, -1 * NM, 1.0) < 0.0
    assert k.next(1, 0.0, 0.01) == 0 and k.next(0, 0.0, -0.01) == 1


def test_kv_form_is_a_choice():
    with pytest.raises(ValidationError, match="form"):
        params("hertz", viscoelastic={"model": "kelvin-voigt", "form": "adhoc", "viscosity": 1})
    with pytest.raises(ValidationError, match="form"):
        params("hertz", viscoelastic={"model": "three-element", "form": "ad-hoc",
                                      "modulus_2": 1, "viscosity": 1})


def test_viscoelastic_option_errors():
    # the relaxing models name the parameterisations they accept on each contact
    with pytest.raises(ValidationError, match="prony on model 'hertz' takes moduli"):
        params("hertz", viscoelastic={"model": "prony", "stiffnesses": [1],
                                      "relaxation_times": ["1 us"]})
    with pytest.raises(ValidationError, match="modulus_2 .in GPa. \\+ viscosity .in Pa s. or "
                                              "relaxed_modulus .in GPa. \\+ relaxation_time"):
        params("hertz", viscoelastic={"model": "three-element", "damping": "1e-6 N s/m"})
    with pytest.raises(ValidationError, match="maxwell on model 'linear' takes damping"):
        params("linear", viscoelastic={"model": "maxwell", "viscosity": 10})
    with pytest.raises(ValidationError, match="2 moduli but 1 relaxation_times"):
        params("dmt", viscoelastic={"model": "prony", "moduli": [1, 2], "relaxation_times": [1e-6]})
    with pytest.raises(ValidationError, match=r"relaxation_times\[1\] = -1e-06 s is out of range: allowed > 0 s"):
        params("hertz", viscoelastic={"model": "prony", "moduli": [1, 2],
                                      "relaxation_times": ["1 us", "-1 us"]})
    with pytest.raises(ValidationError, match=r"moduli\[0\] = .* out of range: allowed > 0 GPa"):
        params("hertz", viscoelastic={"model": "prony", "moduli": [-1, 2],
                                      "relaxation_times": ["1 us", "1 us"]})
    with pytest.raises(ValidationError, match="relaxed_modulus must be below"):
        params("hertz", youngs_modulus=1, viscoelastic={
            "model": "three-element", "relaxed_modulus": "2 GPa", "relaxation_time": "1 us"})
    with pytest.raises(ValidationError, match="either as youngs_modulus or as modulus_relaxed"):
        params("hertz", youngs_modulus=1, viscoelastic={
            "model": "prony", "moduli": [1], "relaxation_times": [1e-6], "modulus_relaxed": 1})
    with pytest.raises(ValidationError, match="did you mean 'kelvin-voigt'"):
        params("hertz", viscoelastic={"model": "kelvin-voight", "viscosity": 1})
    with pytest.raises(ValidationError, match="needs viscosity"):
        params("dmt", viscoelastic={"model": "kelvin-voigt"})
    with pytest.raises(ValidationError, match="takes damping"):
        params("linear", viscoelastic={"model": "kelvin-voigt", "viscosity": 500})
    with pytest.raises(ValidationError, match="viscosity"):
        params("hertz", viscoelastic={"model": "kelvin-voigt", "viscosity": -1})
    with pytest.raises(ValidationError, match="kelvin-voigt is not available on model 'hertz-cone'"):
        params("hertz-cone", viscoelastic={"model": "kelvin-voigt", "viscosity": 1})
    # bare numbers are in the GUI unit (Pa s, nm, GPa)
    prm = params("hertz", tip_radius=20, youngs_modulus=2, viscoelastic=kv(eta=500))
    assert prm.viscoelastic.viscosity == 500.0
    assert prm.tip_radius == pytest.approx(20e-9, rel=1e-15)
    assert prm.youngs_modulus == pytest.approx(2e9, rel=1e-15)
