"""Relaxing samples (Maxwell, three-element, Prony) for any contact history
(viscoelastic/mdr.py): against Hertz/Sneddon, Lee-Radok and Ting's closed forms, the
storage and loss moduli of eq. 45-46 and 54-55, the manual's limits, a non-monotonic
(two-frequency) contact, and in the engine."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import vedapy
from vedapy.config.errors import ConfigError
from vedapy.config.sample import build_sample
from vedapy.notices import ResultWarning
from vedapy.interactions.prescribed import integrate_prescribed
from vedapy.numerics.status import SimulationError
from tests.physics.paths import half_sine

NU = 0.3
C = 1.0 / (1.0 - NU**2)         # contact modulus factor (rigid tip)
R = 10e-9


def _component(viscoelastic, model="hertz", **sample):
    table = {"model": model, "viscoelastic": viscoelastic}
    if model != "linear":
        table["poisson"] = NU
    if model in ("hertz", "dmt"):
        table["tip_radius"] = "10 nm"
    table.update(sample)
    return build_sample(table).components()[0]


def _tap(duration=1e-6, depth=2e-9, start=0.05e-9):
    """A half-sine tap: gap = start - (depth + start) sin(pi t / T)."""
    gap, rate = half_sine(start, depth, duration)
    t_contact = math.asin(start / (depth + start)) * duration / math.pi
    return gap, rate, t_contact


def lee_radok_ting(t_eval, delta, ddelta, t_c, e_inf, moduli, times, elastic, elastic_slope):
    """Force of one load-unload of a generalised Maxwell sample: Lee-Radok while the contact
    grows, F = int psi(t - s) dFe(delta(s))/ds ds, and Ting's solution after the maximum,
    F = int_0^t1 psi(t - s) dFe/ds ds with t1 < t_max from int_t1^t psi(t - s) delta'(s) ds
    = 0 (manual eq. 32, 34, 37). Fe is the elastic force per unit modulus. The
    convolutions with exponential kernels are integrated as ODEs (rtol 1e-12)."""
    e, tau = np.asarray(moduli, float), np.asarray(times, float)
    k = e.size
    t_end = float(t_eval[-1])

    def rhs(t, s):
        d, dd = delta(t), ddelta(t)
        fe_rate = elastic_slope(d) * dd if d > 0 else 0.0
        return np.concatenate([fe_rate - s[:k] / tau, dd - s[k:] / tau])

    sol = solve_ivp(rhs, (t_c, t_end), np.zeros(2 * k), rtol=1e-12, atol=1e-30,
                    dense_output=True, method="DOP853", max_step=(t_end - t_c) / 2000)
    t_max = brentq(ddelta, t_c + 1e-9 * t_end, t_end - 1e-9 * t_end)
    out = np.zeros_like(t_eval)
    for i, t in enumerate(t_eval):
        if t <= t_c:
            continue
        s = sol.sol(t)
        if t <= t_max:
            out[i] = e_inf * elastic(delta(t)) + e @ s[:k]
            continue

        def balance(t1, t=t, y=s[k:]):
            return e_inf * (delta(t) - delta(t1)) + e @ (y - np.exp(-(t - t1) / tau) * sol.sol(t1)[k:])
        if balance(t_c) <= 0.0:          # the contact is gone
            continue
        t1 = brentq(balance, t_c, t_max, xtol=1e-16 * t_end, rtol=1e-14)
        out[i] = e_inf * elastic(delta(t1)) + e @ (np.exp(-(t - t1) / tau) * sol.sol(t1)[:k])
    return out


def _sphere(d):
    return 4.0 / 3.0 * math.sqrt(R) * d**1.5


def _sphere_slope(d):
    return 2.0 * math.sqrt(R * d)


HALF_ANGLE = math.radians(35.0)


def _cone(d):
    return 2.0 * math.tan(HALF_ANGLE) / math.pi * d * d


def _cone_slope(d):
    return 4.0 * math.tan(HALF_ANGLE) / math.pi * d


CASES = {
    # three-element in its E0/Einf/tau form on a sphere, tau a fifth of the tap
    "sls-sphere": ("hertz", {"model": "three-element", "relaxed_modulus": "0.3 GPa",
                             "relaxation_time": "0.2 us"},
                   (0.3e9, [0.7e9], [0.2e-6]), _sphere, _sphere_slope, {"youngs_modulus": "1 GPa"}),
    # a three-term Prony series on a cone
    "prony-cone": ("hertz-cone", {"model": "prony", "moduli": ["0.4 GPa", "0.3 GPa", "0.2 GPa"],
                                  "relaxation_times": ["0.05 us", "0.3 us", "3 us"]},
                   (0.5e9, [0.4e9, 0.3e9, 0.2e9], [0.05e-6, 0.3e-6, 3e-6]), _cone, _cone_slope,
                   {"youngs_modulus": "0.5 GPa", "tip_half_angle": "35 deg"}),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_reduces_to_lee_radok_then_ting_and_converges(case):
    """A single tap: the MDR force equals Lee-Radok while the contact grows and Ting after
    the maximum, contact ends where Ting's t1 reaches first contact, and the error of the
    element discretisation falls as 1/M^2 (measured, sphere: 4.4e-3, 1.1e-3, 2.9e-4 of
    the peak force at 32, 64, 128 elements; cone: 5.3e-3, 1.5e-3, 3.7e-4)."""
    model, ve, (e_inf, arms, times), elastic, slope, extra = CASES[case]
    gap, rate, t_c = _tap()
    t = np.linspace(0.0, 1e-6, 801)
    ref = lee_radok_ting(t, lambda s: -gap(s), lambda s: -rate(s), t_c, e_inf * C,
                         [a * C for a in arms], times, elastic, slope)
    errors = []
    for elements in (32, 64, 128):
        comp = _component(dict(ve, elements=elements), model, **extra)
        path = integrate_prescribed(comp, gap, rate, t)
        errors.append(np.abs(path.force - ref).max() / ref.max())
        assert path.force.min() >= -1e-12 * ref.max()              # never attractive
    # release where Ting's t1 reaches first contact (the tiny force before it converges
    # with the mesh too: 9, 4, 2 samples of 1.25 ns early on the cone)
    contact = np.nonzero(path.force > 0.0)[0]
    want = np.nonzero(ref > 0.0)[0]
    assert 0 <= want[-1] - contact[-1] <= 2
    assert errors[1] < 2e-3
    assert errors[2] < errors[0] / 8.0                             # second order


def test_elastic_limits_equal_hertz_and_sneddon():
    """Relaxation far slower than the tap: the instantaneous modulus E0; far faster
    (zero viscosity; Radau for the stiff internal states): the relaxed one, for the
    three-element model and a Prony series; against Hertz / Sneddon within the
    discretisation (0.2 % at 64 elements)."""
    gap, rate, _ = _tap()
    t = np.linspace(0.0, 1e-6, 401)
    delta = np.clip(-np.array([gap(x) for x in t]), 0.0, None)
    for model, extra, elastic in (("hertz", {}, _sphere),
                                  ("hertz-cone", {"tip_half_angle": "35 deg"}, _cone)):
        for tau, modulus, method in (("1 s", 1.0e9, "DOP853"), ("1e-13 s", 0.4e9, "Radau")):
            comp = _component({"model": "three-element", "relaxed_modulus": "0.4 GPa",
                               "relaxation_time": tau}, model, youngs_modulus="1 GPa", **extra)
            path = integrate_prescribed(comp, gap, rate, t, method=method)
            want = modulus * C * np.array([elastic(d) for d in delta])
            assert np.abs(path.force - want).max() < 2e-3 * want.max(), (model, tau)
        # zero viscosity of every Prony arm: the relaxed modulus E_inf alone
        comp = _component({"model": "prony", "moduli": ["0.5 GPa", "0.3 GPa"],
                           "relaxation_times": ["1e-13 s", "3e-13 s"]}, model,
                          youngs_modulus="0.2 GPa", **extra)
        path = integrate_prescribed(comp, gap, rate, t, method="Radau")
        want = 0.2e9 * C * np.array([elastic(d) for d in delta])
        assert np.abs(path.force - want).max() < 2e-3 * want.max(), (model, "prony")


def _steady_loop(comp, freq, preload=2e-9, amp=0.1e-9, periods=40):
    """Fourier coefficients of the force over the last period of delta = preload +
    amp sin(w t) (linear contact, one element, always in contact): F ~ F0 + amp (k' sin
    + k'' cos), and the energy dissipated per cycle oint F d(delta)."""
    w = 2.0 * math.pi * freq

    def gap(t):
        return -(preload + amp * math.sin(w * t))

    def rate(t):
        return -amp * w * math.cos(w * t)
    period = 1.0 / freq
    t = np.linspace((periods - 1) * period, periods * period, 2001)
    # (Radau: the fastest arm relaxes 1e4 times faster than the slowest loading)
    path = integrate_prescribed(comp, gap, rate, np.concatenate([[0.0], t]), rtol=1e-11,
                                max_step=period / 200, method="Radau")
    f = path.force[1:]
    assert f.min() > 0.0                      # in contact throughout
    ph = w * t
    # least squares with the slow relaxation of the preload (arms slower than the run)
    # as a quadratic trend: F = a + b s + c s^2 + amp (k' sin + k'' cos)
    s = (t - t[0]) / period
    basis = np.column_stack([np.ones_like(s), s, s * s, amp * np.sin(ph), amp * np.cos(ph)])
    coef = np.linalg.lstsq(basis, f, rcond=None)[0]
    k_storage, k_loss = coef[3], coef[4]
    work = np.trapezoid(f * amp * w * np.cos(ph), t)
    return k_storage, k_loss, work


@pytest.mark.parametrize("freq", [1e4, 3e5, 1e7])
def test_storage_and_loss_versus_frequency(freq):
    """Linear contact is exact (one element): the storage and loss stiffness of the
    three-element model (eq. 45-46, from its G1/G2/eta form) and of a Prony series
    (eq. 54-55), and the loss per cycle pi A^2 k'' of their force-indentation loops."""
    amp = 0.1e-9
    w = 2 * math.pi * freq
    k1, k2, eta = 20.0, 10.0, 1e-6
    tau = eta / (k1 + k2)
    sls = _component({"model": "three-element", "stiffness2": f"{k2} N/m", "damping": f"{eta} N s/m"},
                     "linear", stiffness=f"{k1} N/m")
    want_s = k1 * k2 / (k1 + k2) + k1**2 / (k1 + k2) * (tau * w) ** 2 / (1 + (tau * w) ** 2)   # eq. 45
    want_l = k1**2 / (k1 + k2) * tau * w / (1 + (tau * w) ** 2)                                # eq. 46
    ks, kl, work = _steady_loop(sls, freq, amp=amp)
    assert ks == pytest.approx(want_s, rel=1e-5)
    assert kl == pytest.approx(want_l, rel=1e-5)
    assert work == pytest.approx(math.pi * amp**2 * want_l, rel=1e-5)

    arms, times, k_inf = [5.0, 8.0, 3.0], [1e-8, 3e-7, 1e-5], 4.0
    prony = _component({"model": "prony", "stiffnesses": arms,
                        "relaxation_times": [f"{x} s" for x in times]}, "linear", stiffness=k_inf)
    wt = w * np.array(times)
    want_s = k_inf + float(np.sum(np.array(arms) * wt**2 / (1 + wt**2)))      # eq. 54
    want_l = float(np.sum(np.array(arms) * wt / (1 + wt**2)))                 # eq. 55
    ks, kl, work = _steady_loop(prony, freq, amp=amp)
    assert ks == pytest.approx(want_s, rel=1e-5)
    assert kl == pytest.approx(want_l, rel=1e-5)


def test_three_element_limits_and_one_term_prony():
    """A single tap on linear contact: the three-element model is Kelvin-Voigt (k2, eta)
    when T_sigma is short (k1 >> k2) and Maxwell (k1, eta) when it is long (k2 -> 0), as
    the manual states after eq. 44; one Prony term with E_inf = k1 k2/(k1 + k2),
    E_1 = k1^2/(k1 + k2), tau = eta/(k1 + k2) is the three-element model."""
    gap, rate, _ = _tap(duration=2e-6, depth=3e-9)
    t = np.linspace(0.0, 2e-6, 801)
    eta = 2e-6

    def force(ve, stiffness, method="DOP853"):
        comp = _component(ve, "linear", stiffness=f"{stiffness!r} N/m")
        return integrate_prescribed(comp, gap, rate, t, method=method).force

    kv = force({"model": "kelvin-voigt", "damping": f"{eta} N s/m"}, 10.0)
    sls_stiff = force({"model": "three-element", "stiffness2": "10 N/m", "damping": f"{eta} N s/m"},
                      1e6, method="Radau")
    assert np.abs(sls_stiff - kv).max() < 1e-4 * kv.max()
    maxwell = force({"model": "maxwell", "damping": f"{eta} N s/m"}, 20.0)
    sls_soft = force({"model": "three-element", "stiffness2": "1e-7 N/m",
                      "damping": f"{eta} N s/m"}, 20.0)
    assert np.abs(sls_soft - maxwell).max() < 1e-6 * maxwell.max()
    k1, k2 = 20.0, 10.0
    sls = force({"model": "three-element", "stiffness2": f"{k2} N/m", "damping": f"{eta} N s/m"}, k1)
    one = force({"model": "prony", "stiffnesses": [k1**2 / (k1 + k2)],
                 "relaxation_times": [eta / (k1 + k2)]}, k1 * k2 / (k1 + k2))
    assert np.abs(one - sls).max() < 1e-9 * sls.max()


@pytest.mark.parametrize("history", ["continuous", "per-contact"])
def test_maxwell_keeps_its_deformation(history):
    """A Maxwell sample never recovers (E_inf = 0): with the continuous history the
    surface stays indented after a tap, so a second identical tap meets it later and
    pushes less; with VEDA's per-contact history the second tap meets an undeformed
    surface again and repeats the first."""
    gap1, rate1, _ = _tap(duration=1e-6, depth=2e-9)
    comp = _component({"model": "maxwell", "viscosity": "100 Pa s", "history": history},
                      "hertz", youngs_modulus="1 GPa")

    def gap(t):
        return gap1(t % 1e-6)

    def rate(t):
        return rate1(t % 1e-6)
    t = np.linspace(0.0, 2e-6, 1601)
    first = integrate_prescribed(comp, gap, rate, t[:801]).force
    both = integrate_prescribed(comp, gap, rate, t, max_step=1e-9).force
    assert np.allclose(both[:801], first, rtol=1e-7, atol=1e-12 * first.max())
    if history == "per-contact":
        assert np.allclose(both[800:1600], both[:800], rtol=1e-6, atol=1e-9 * first.max())
        return
    hit1 = np.nonzero(first > 0)[0][0]
    hit2 = np.nonzero(both[801:] > 0)[0][0]
    assert hit2 > hit1 + 5 and both[801:].max() < 0.95 * first.max()


def test_non_monotonic_contact_of_two_frequencies():
    """Bimodal-like indentation delta(t) with two maxima inside one contact (the contact
    radius shrinks and grows again: beyond Lee-Radok/Ting): the force is never
    attractive, continuous, and converges with the mesh (differences shrink ~4x per
    doubling)."""
    w1, w2 = 2 * math.pi * 0.5e6, 2 * math.pi * 3.1e6

    def gap(t):
        return 0.05e-9 - 2.2e-9 * math.sin(w1 * t) - 0.6e-9 * math.sin(w2 * t)

    def rate(t):
        return -2.2e-9 * w1 * math.cos(w1 * t) - 0.6e-9 * w2 * math.cos(w2 * t)
    t = np.linspace(0.0, 1e-6, 2001)
    ds = -np.gradient([gap(x) for x in t])
    assert np.count_nonzero(np.diff(np.sign(ds[(t > 0.05e-6) & (t < 0.95e-6)]))) >= 3
    forces = {}
    for elements in (32, 64, 128):
        comp = _component({"model": "prony", "moduli": ["0.5 GPa", "0.3 GPa"],
                           "relaxation_times": ["0.1 us", "1 us"], "elements": elements},
                          "hertz", youngs_modulus="0.4 GPa")
        f = integrate_prescribed(comp, gap, rate, t).force
        assert f.min() >= -1e-12 * f.max()
        assert np.abs(np.diff(f)).max() < 0.02 * f.max()          # no jumps
        forces[elements] = f
    d1 = np.abs(forces[64] - forces[32]).max()
    d2 = np.abs(forces[128] - forces[64]).max()
    assert d2 < d1 / 3.0 and d2 < 1e-3 * forces[128].max()


# ---- in the engine ------------------------------------------------------------------

def _tap_engine(sample, z="1 nm", cycles=20, transient=300, method="dop853", rtol=1e-8):
    return vedapy.run({
        "tool": "single-point",
        "cantilever": {"k": "40 N/m", "Q": 100, "f": "350 kHz"},
        "excitation": {"source": "acoustic", "frequency": "350 kHz", "free_amplitude": "5 nm"},
        "point": {"z": z, "cycles": cycles},
        "sample": sample,
        "simulation": {"transient_cycles": transient, "rtol": rtol, "method": method}})


RELAXING = {
    "maxwell": {"model": "maxwell", "viscosity": "2 Pa s"},
    "maxwell-continuous": {"model": "maxwell", "viscosity": "2 Pa s", "history": "continuous"},
    "three-element": {"model": "three-element", "modulus_2": "0.5 GPa", "viscosity": "0.2 Pa s"},
    "three-element-tau": {"model": "three-element", "relaxed_modulus": "0.3 GPa",
                          "relaxation_time": "0.3 us"},
    "prony": {"model": "prony", "moduli": ["0.4 GPa", "0.3 GPa"],
              "relaxation_times": ["0.1 us", "2 us"]},
}


@pytest.mark.parametrize("model", ["hertz", "dmt", "hertz-cone"])
@pytest.mark.parametrize("ve", sorted(RELAXING))
def test_tapping_a_relaxing_sample_in_the_engine(model, ve):
    """Every relaxing model on every profile contact: the repulsion is never attractive
    (only DMT's van der Waals pull), the relaxing solids dissipate (one impact per cycle),
    the Maxwell fluid too with VEDA's per-contact history, while with its continuous history
    it yields until the tip only grazes it, and the energy balance
    E_med + E_ts + E_bs = E_drive holds per cycle."""
    sample = {"model": model, "youngs_modulus": "1 GPa", "viscoelastic": RELAXING[ve]}
    if model == "hertz-cone":
        sample["tip_half_angle"] = "60 deg"
    ds = _tap_engine(sample)
    f_ad = 0.0
    if model == "dmt":
        p = build_sample(sample).params
        f_ad = p.hr6() / p.a0() ** 2
    assert float(ds.force.min()) >= -f_ad * (1 + 1e-9)
    e_ts = float(ds.dissipated_energy)
    e_drive = float(ds.energy_drive.sum())
    if ve == "maxwell-continuous":
        # a Maxwell sample never recovers: the taps push its surface down to the tip's
        # lowest point, where the tip only grazes it and nothing is dissipated any more
        assert abs(e_ts) < 5e-4 * e_drive
    else:
        assert float(ds.impacts) == 1.0 and e_ts > 1e-3 * e_drive
    assert float(ds.energy_medium.sum()) + e_ts + float(ds.energy_base) == pytest.approx(e_drive, rel=1e-5)


def test_engine_elastic_limit_and_methods_agree():
    """Relaxation far slower than the run: the MDR sample taps like plain Hertz with E0
    and a rigid tip (the relaxing models' assumption, as VEDA's); measured at 32, 64, 128
    elements: amplitude 1.5e-4, 7.9e-5, 1.5e-5 relative, phase 4e-3, 2e-3, 4e-4 deg.
    DOP853 and Radau agree on a relaxing sample."""
    hertz = {"model": "hertz", "youngs_modulus": "1 GPa", "tip_youngs_modulus": "1e9 GPa"}
    slow = dict(hertz, viscoelastic={"model": "three-element", "relaxed_modulus": "0.5 GPa",
                                     "relaxation_time": "10 s"})
    a, b = _tap_engine(hertz), _tap_engine(slow)
    assert abs(float(a.amplitude - b.amplitude)) < 2e-4 * float(a.amplitude)
    assert abs(float(a.phase - b.phase)) < 5e-3
    ve = dict(hertz, viscoelastic=RELAXING["prony"])
    e, i = _tap_engine(ve, cycles=5, transient=100), _tap_engine(ve, cycles=5, transient=100, method="radau")
    assert abs(float(e.amplitude - i.amplitude)) < 1e-5 * float(e.amplitude)
    assert abs(float(e.phase - i.phase)) < 1e-3


def test_indenting_beyond_the_mesh_stops_with_a_message():
    sample = {"model": "hertz", "youngs_modulus": "0.01 GPa",
              "viscoelastic": dict(RELAXING["prony"], max_indentation="0.5 nm")}
    with pytest.raises(SimulationError, match="sample.viscoelastic.max_indentation"):
        _tap_engine(sample, z="0 nm", transient=50)


def test_bad_relaxing_input_names_the_parameter():
    with pytest.raises(ConfigError, match=r"sample\.viscoelastic\.relaxation_times = -1e-06 s is out of range: allowed > 0 s"):
        _tap_engine({"model": "hertz", "viscoelastic": {
            "model": "prony", "moduli": ["1 GPa"], "relaxation_times": ["-1 us"]}})
    with pytest.raises(ConfigError, match="damping"):
        _tap_engine({"model": "linear", "viscoelastic": {
            "model": "three-element", "stiffness2": "10 N/m", "damping": "-1 N s/m"}})


@pytest.mark.parametrize("example", ["force-viewer/2", "force-viewer/3"])
def test_compiled_path_equals_scipy(example):
    """The force viewer's compiled integration (engine.path, on the engine's loop) against
    the plain scipy one (interactions.prescribed) along the same program: the forces
    agree to 1e-6 of the peak and the dissipated energy to 1e-6."""
    from vedapy.interactions.prescribed import PathPiece
    from vedapy.tools.force_viewer import GapProgram
    cfg = vedapy.examples.load(example)
    ds = vedapy.run(cfg)
    parsed = vedapy.parse(cfg)
    path = GapProgram(parsed.motion)
    T = path.duration
    pieces = [PathPiece(pc.ua * T, pc.ub * T, (lambda t, k=k: float(path.gap(t / T, k))),
                        (lambda t, k=k: float(path.rate(t / T, k))))
              for k, pc in enumerate(path.pieces)]
    ref = integrate_prescribed(parsed.sample.components()[0], pieces, None, ds.time.values,
                               weights=(lambda t, d, r: r,))
    peak = np.abs(ref.force).max()
    assert np.abs(ds.force.values - ref.force).max() < 1e-6 * peak
    assert float(ds.dissipated_energy) == pytest.approx(-ref.integrals[0], rel=1e-6)


@pytest.mark.parametrize("window", [6, 1])
def test_screened_switch_is_a_lower_bound_exact_near_crossings(window):
    """The switching function evaluates only a window of elements around the contact edge
    and bounds the others from below (mdr._scan): along a non-monotonic contact with two
    relaxation times it is never above the exact smallest distance of all elements
    (so no crossing is missed), equals it wherever that distance is within 2 % of the
    depth of a crossing, and its bounds cause few of the events."""
    from vedapy.interactions.viscoelastic import mdr
    e_inf, moduli, times = 0.4e9 * C, [0.5e9 * C, 0.3e9 * C], [0.1e-6, 1e-6]
    g_of_x, _ = mdr.sphere_profile(R)
    p = mdr.pack_mdr(e_inf, moduli, times, g_of_x, R, 64)
    p[mdr.H_WIN] = window       # (1: the bounds are the smallest far more often)
    k, m = 2, 64
    w1, w2 = 2 * math.pi * 0.5e6, 2 * math.pi * 3.1e6

    def delta(t):
        return -0.05e-9 + 2.2e-9 * math.sin(w1 * t) + 0.6e-9 * math.sin(w2 * t)
    t_grid = np.linspace(0.0, 2.5e-6, 25001)     # contact, free flight, a second contact
    aux = np.zeros(k + 1)
    branch = mdr.mdr_initial_branch(-delta(0.0), 0.0, aux, p)
    events = bound_events = checked_near = bounded = 0
    for t0, t1 in zip(t_grid[:-1], t_grid[1:]):
        d0, d1 = delta(t0), delta(t1)
        for j in range(k):      # exact low-pass of the piecewise-linear delta
            a = math.exp(-(t1 - t0) / times[j])
            slope = (d1 - d0) / (t1 - t0)
            aux[j] = d1 - slope * times[j] + (aux[j] - d0 + slope * times[j]) * a
        aux[k] = t1
        gap, rate = -d1, -(d1 - d0) / (t1 - t0)
        for _ in range(64):
            g = mdr.mdr_switch(branch, gap, rate, aux, p)
            offs = mdr._offsets(k, m)
            ek, uo, ee, ez, go, fo, do = (offs[i] for i in (0, 3, 7, 8, 10, 12, 13))
            nt = int(p[mdr.H_NT])
            exact = min(mdr._distance(i, d1, aux, p, k, nt, ek, uo, ee, ez, go, fo, do)
                        for i in range(min(nt + 1, m)))
            assert g <= exact + 1e-12 * 2.2e-9
            bounded += g < exact
            if exact < 0.02 * 2.2e-9 and window > 1:
                checked_near += 1
                assert g == exact
            if g >= 0.0:
                break
            events += 1
            bound_events += mdr._scan(gap, aux, p)[1] == -3
            branch = mdr.mdr_next_branch(branch, gap, rate, aux, p)
    if window > 1:              # the default: exact near crossings, bounds rarely the smallest
        assert events > 150 and checked_near > 1000
        assert bound_events <= 0.05 * events
    else:                       # the bounds were used, and are lower bounds
        assert bounded > 100


def test_maxwell_fluid_continuous_history_taps_without_chattering():
    """Regression: am-approach-basic/3 on a Maxwell fluid with the continuous history
    stopped after 2599 periods (Z = 58.07 nm) with 'more than 50 consecutive zero-length
    events'. The fluid relaxes every element in contact to almost no force, so at each
    lower turning point all of them let go together; those within the flip tolerance
    were freed (and emerged at the tip's speed), one left in contact a rounding error
    beyond the tolerance reached zero force within 1e-20 s of that emergence, and no
    instant was inside (mdr_next_branch now applies its early rule to the elements it
    has just changed over too). The same approach, up to just past that Z, completes; the
    fluid keeps every dent, so the deepest indentation follows the tip's lowest reach
    below the undeformed surface (A - Z at the end of each point, to 1e-3 once dug in),
    while VEDA's per-contact history recovers between taps and is indented less than
    half as deep; the force is never attractive beyond 1e-6 of the peak."""
    def approach(history):
        cfg = vedapy.examples.load("am-approach-basic/3")
        cfg["sample"]["viscoelastic"] = {"model": "maxwell", "viscosity": "500 Pa s",
                                         "history": history}
        cfg["approach"]["z_end"] = "57.46 nm"      # (the example's spacing of Z: 0.13 nm)
        cfg["simulation"]["points"] = 58
        with pytest.warns(ResultWarning, match="A/A0 = 0.55"):   # (never reached)
            return vedapy.run(cfg)
    ds = approach("continuous")
    assert ds.attrs["status"] == "complete"
    z = ds.z.values
    reach = ds.amplitude.values - (z - 0.5 * (z[0] - z[1])) - ds.mean_force.values / 3.0
    assert np.allclose(ds.indentation.values[-10:], reach[-10:], rtol=1e-3)
    assert float(ds.peak_force_attractive.min()) >= -1e-6 * float(ds.peak_force_repulsive.max())
    vedas = approach("per-contact")
    assert float(vedas.indentation[-1]) < 0.5 * float(ds.indentation[-1])
