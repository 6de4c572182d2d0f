"""Physics of the non-contact and liquid models: Lennard-Jones, Morse, electrostatic
(Xu, Gil), magnetic dipole, solvation and hydration (manual IV A 10, 12, 13, 16, 18).

Every expected force is written here from the manual's equation with the raw SI
parameters, independent of the packers and kernels under test.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError

from vedapy.interactions import ADDITIVE_FORCES, MODELS
from vedapy.interactions import electrostatic, lennard_jones, magnetic, morse, solvation
from vedapy.interactions.kernels import (KERNEL_IDS, kernel_force, kernel_initial_branch,
                                         kernel_next_branch, kernel_switch)

EPS0 = 8.8541878128e-12
MU0 = 1.25663706212e-6
KB = 1.380649e-23
AUX = np.zeros(0)
RTOL = 1e-12          # force against the hand-computed formula
RTOL_DIFF = 1e-6      # force against -dU/dd by central differences

SMOOTH = ["lennard-jones", "morse", "electrostatic-xu", "electrostatic-gil",
          "magnetic-dipole"]
MINE_MODELS = SMOOTH + ["solvation"]
MINE_ADDITIVE = ["solvation", "hydration"]


def force(params, gap, branch=None, contact_gap=None):
    """Force through the compiled dispatch table (branch: the initial one if None)."""
    p = params.pack() if contact_gap is None else params.pack(contact_gap)
    kid = params.kernel_id()
    if branch is None:
        branch = kernel_initial_branch(kid, gap, 0.0, AUX, p)
    return kernel_force(kid, branch, gap, 0.0, AUX, p)


def central_difference(u, d, rel_step=1e-5):
    h = rel_step * d
    return (u(d + h) - u(d - h)) / (2.0 * h)


# --- registration and contract ---------------------------------------------------------

def test_registered_names_and_kernel_ids():
    for name in MINE_MODELS:
        assert name in MODELS
    for name in MINE_ADDITIVE:
        assert name in ADDITIVE_FORCES
    ids = {n: KERNEL_IDS[n] for n in SMOOTH + MINE_ADDITIVE}
    assert all(50 <= k <= 99 for k in ids.values())
    assert len(set(ids.values())) == len(ids)


@pytest.mark.parametrize("registry,name", [(MODELS, n) for n in MINE_MODELS]
                         + [(ADDITIVE_FORCES, n) for n in MINE_ADDITIVE])
def test_defaults_construct_and_pack(registry, name):
    entry = registry.get(name)
    params = entry.params()
    p = params.pack() if registry is MODELS else params.pack(0.2e-9)
    assert p.dtype == np.float64 and p.flags.c_contiguous and np.all(np.isfinite(p))
    assert params.kernel_id() == KERNEL_IDS[name]
    assert params.contact_gap() == 0.0
    assert math.isfinite(force(params, 1e-9, contact_gap=None if registry is MODELS else 0.2e-9))
    assert entry.parameters()


@pytest.mark.parametrize("name", SMOOTH)
def test_smooth_models_have_one_branch(name):
    params = MODELS.get(name).params()
    p, kid = params.pack(), params.kernel_id()
    for gap in (0.3e-9, 1e-9, 30e-9):
        assert kernel_initial_branch(kid, gap, 0.0, AUX, p) == 0
        assert kernel_switch(kid, 0, gap, 0.0, AUX, p) == 1.0
        assert kernel_next_branch(kid, 0, gap, 0.0, AUX, p) == 0


@pytest.mark.parametrize("name,module", [
    ("lennard-jones", lennard_jones), ("morse", morse),
    ("electrostatic-xu", electrostatic), ("electrostatic-gil", electrostatic),
    ("magnetic-dipole", magnetic), ("solvation", solvation)])
def test_dispatch_equals_module_kernel(name, module):
    params = MODELS.get(name).params()
    stem = name.replace("-", "_")
    kern = getattr(module, f"{stem}_force")
    p = params.pack()
    for gap in (0.25e-9, 0.7e-9, 3e-9):
        assert force(params, gap, branch=0) == kern(0, gap, 0.0, AUX, p)


@pytest.mark.parametrize("name", ["lennard-jones", "morse", "electrostatic-xu",
                                  "electrostatic-gil"])
def test_noncontact_models_undefined_at_and_below_zero_gap(name):
    """No contact force: VEDA halts when the gap reaches 0 (manual IV A 13)."""
    params = MODELS.get(name).params()
    for gap in (0.0, -1e-12, -1e-9):
        assert math.isnan(force(params, gap, branch=0))


# --- Lennard-Jones (eq. 15) --------------------------------------------------------------

def lj_force(d, H, R, E0, r0):
    return -H * R / (6 * d**2) + 12 * E0 / r0 * ((r0 / d) ** 13 - (r0 / d) ** 7)


def lj_potential(d, H, R, E0, r0):
    return E0 * ((r0 / d) ** 12 - 2 * (r0 / d) ** 6) - H * R / (6 * d)


LJ = dict(hamaker="1e-19 J", tip_radius="5 nm", binding_energy="3e-19 J",
          equilibrium_position="0.25 nm")
LJ_SI = dict(H=1e-19, R=5e-9, E0=3e-19, r0=0.25e-9)


@pytest.mark.parametrize("d", [0.2e-9, 0.24e-9, 0.3e-9, 0.5e-9, 2e-9, 10e-9])
def test_lennard_jones_force_eq15(d):
    params = lennard_jones.LennardJonesParams(**LJ)
    assert force(params, d) == pytest.approx(lj_force(d, **LJ_SI), rel=RTOL)


@pytest.mark.parametrize("d", [0.2e-9, 0.23e-9, 0.35e-9, 1e-9, 5e-9])
def test_lennard_jones_force_is_minus_potential_gradient(d):
    params = lennard_jones.LennardJonesParams(**LJ)
    expected = -central_difference(lambda x: lj_potential(x, **LJ_SI), d)
    assert force(params, d) == pytest.approx(expected, rel=RTOL_DIFF)


def test_lennard_jones_minimum_at_r0_with_depth_e0():
    r0, E0 = 0.3e-9, 4.806e-19
    params = lennard_jones.LennardJonesParams(hamaker=0, equilibrium_position=0.3)
    assert force(params, r0) == pytest.approx(0.0, abs=1e-12 * 12 * E0 / r0)
    assert force(params, 0.99 * r0) > 0 > force(params, 1.01 * r0)   # repulsive below r0
    u = lambda d: lj_potential(d, 0.0, 1.0, E0, r0)  # noqa: E731
    assert u(r0) == pytest.approx(-E0, rel=1e-15)
    assert u(r0) < u(0.999 * r0) and u(r0) < u(1.001 * r0)


def test_lennard_jones_long_range_is_van_der_waals():
    params = lennard_jones.LennardJonesParams(**LJ)
    d = 50e-9
    assert force(params, d) == pytest.approx(-LJ_SI["H"] * LJ_SI["R"] / (6 * d**2), rel=1e-9)


# --- Morse (eq. 16) ----------------------------------------------------------------------

MO = dict(hamaker="1.865e-19 J", tip_radius="5 nm", equilibrium_position="0.2357 nm",
          range="0.12 nm", depth="3.641e-19 J")        # manual III I, FM example 1
MO_SI = dict(H=1.865e-19, R=5e-9, rc=0.2357e-9, lam=0.12e-9, U0=3.641e-19)


def morse_force_eq16(d, H, R, rc, lam, U0):
    """Eq. 16 with the sign of a well of depth U0 at rc (positive = repulsive)."""
    return -H * R / (6 * d**2) + 2 * U0 / lam * (math.exp(2 * (rc - d) / lam)
                                                 - math.exp((rc - d) / lam))


def morse_potential(d, H, R, rc, lam, U0):
    return U0 * (math.exp(-2 * (d - rc) / lam) - 2 * math.exp(-(d - rc) / lam)) - H * R / (6 * d)


@pytest.mark.parametrize("d", [0.1e-9, 0.2e-9, 0.2357e-9, 0.3e-9, 0.6e-9, 3e-9])
def test_morse_force_eq16(d):
    params = morse.MorseParams(**MO)
    assert force(params, d) == pytest.approx(morse_force_eq16(d, **MO_SI), rel=RTOL)


@pytest.mark.parametrize("d", [0.12e-9, 0.2e-9, 0.32e-9, 0.8e-9, 4e-9])
def test_morse_force_is_minus_potential_gradient(d):
    params = morse.MorseParams(**MO)
    expected = -central_difference(lambda x: morse_potential(x, **MO_SI), d)
    assert force(params, d) == pytest.approx(expected, rel=RTOL_DIFF)


def test_morse_well_depth_u0_at_rc():
    si = dict(MO_SI, H=0.0)
    params = morse.MorseParams(**dict(MO, hamaker=0))
    rc, U0 = si["rc"], si["U0"]
    assert force(params, rc) == pytest.approx(0.0, abs=1e-12 * U0 / si["lam"])
    assert force(params, 0.9 * rc) > 0 > force(params, 1.1 * rc)     # repulsive below rc
    assert morse_potential(rc, **si) == pytest.approx(-U0, rel=1e-15)
    # the Morse part vanishes far away: only van der Waals is left
    full = morse.MorseParams(**MO)
    d = 10e-9
    assert force(full, d) == pytest.approx(-MO_SI["H"] * MO_SI["R"] / (6 * d**2), rel=1e-9)


# --- electrostatic, Xu (eq. 17) ----------------------------------------------------------

def xu_force(d, eps, R, V):
    return -4 * math.pi * EPS0 * (eps - 1) / (eps + 1) * R**2 / d**2 * V**2


@pytest.mark.parametrize("d", [0.5e-9, 2e-9, 10e-9, 100e-9])
def test_electrostatic_xu_force_eq17(d):
    params = electrostatic.ElectrostaticXuParams(
        tip_radius=20, dielectric_constant=5, dc_bias_voltage="3 V", surface_potential="0.5 V")
    assert force(params, d) == pytest.approx(xu_force(d, 5.0, 20e-9, 2.5), rel=RTOL)


def test_electrostatic_xu_scales_with_v_squared_and_inverse_d_squared():
    base = dict(tip_radius=20, dielectric_constant=80)
    f1 = force(electrostatic.ElectrostaticXuParams(**base, dc_bias_voltage=1), 3e-9)
    f2 = force(electrostatic.ElectrostaticXuParams(**base, dc_bias_voltage=2), 3e-9)
    fm = force(electrostatic.ElectrostaticXuParams(**base, dc_bias_voltage=-2), 3e-9)
    assert f1 < 0
    assert f2 / f1 == pytest.approx(4.0, rel=RTOL) and fm == pytest.approx(f2, rel=RTOL)
    # only V_DC - phi_surface matters
    fs = force(electrostatic.ElectrostaticXuParams(**base, dc_bias_voltage=5,
                                                   surface_potential=3), 3e-9)
    assert fs == pytest.approx(f2, rel=RTOL)
    f_far = force(electrostatic.ElectrostaticXuParams(**base, dc_bias_voltage=1), 6e-9)
    assert f1 / f_far == pytest.approx(4.0, rel=RTOL)
    # no dielectric contrast, no force
    air = electrostatic.ElectrostaticXuParams(tip_radius=20, dielectric_constant=1)
    assert force(air, 3e-9) == 0.0


def test_electrostatic_ac_bias_is_rejected_with_a_clear_message():
    with pytest.raises(ValidationError, match="ac_bias_voltage"):
        electrostatic.ElectrostaticXuParams(ac_bias_voltage="1 V")
    with pytest.raises(ValidationError, match="ac_bias_voltage"):
        electrostatic.ElectrostaticGilParams(ac_bias_voltage=0.5)


# --- electrostatic, Gil (eq. 18) ---------------------------------------------------------

GIL = dict(tip_radius=10, hamaker="3e-20 J", dielectric_constant=1, dc_bias_voltage=2,
           cantilever_length=100, cantilever_width=30, cantilever_angle=12, tip_height=12,
           cone_opening_angle=30)
GIL_SI = dict(R=10e-9, H=3e-20, eps=1.0, V=2.0, l=100e-6, w=30e-6,
              th_l=math.radians(12), h=12e-6, th_t=math.radians(30))


def gil_cone(d, R, eps, V, h, th_t, th_l, **_):
    """Eq. 18, cone term (attractive)."""
    delta = R / math.tan(th_t / 2) ** 2
    return -4 * math.pi / (math.pi - th_l) ** 2 * eps * EPS0 * V**2 * (
        math.log((d - delta / 2 + h) / (d + delta / 2))
        - math.sin(th_t / 2) * (h - delta) / (d - delta / 2 + h)
        * (d - delta / 2) / (d + delta / 2))


def gil_lever(d, eps, V, l, w, h, th_l, **_):
    return (-eps * EPS0 * V**2 * w * l * math.tan(th_l) ** 2 / th_l**2
            / ((h + d) * (h + d + 2 * l * math.tan(th_l / 2))))


@pytest.mark.parametrize("d", [0.3e-9, 2e-9, 20e-9, 200e-9, 2e-6])
def test_electrostatic_gil_force_eq18_without_lever(d):
    params = electrostatic.ElectrostaticGilParams(**dict(GIL, cantilever_width=0))
    si = GIL_SI
    expected = gil_cone(d, **si) - si["H"] * si["R"] / (6 * d**2)
    assert force(params, d) == pytest.approx(expected, rel=RTOL)


@pytest.mark.parametrize("d", [0.3e-9, 2e-9, 20e-9, 200e-9, 2e-6])
def test_electrostatic_gil_force_eq18_with_lever(d):
    params = electrostatic.ElectrostaticGilParams(**GIL)
    si = GIL_SI
    expected = gil_cone(d, **si) + gil_lever(d, **si) - si["H"] * si["R"] / (6 * d**2)
    assert force(params, d) == pytest.approx(expected, rel=RTOL)


def test_electrostatic_gil_scales_with_v_squared_and_is_attractive():
    base = dict(GIL, hamaker=0)
    f1 = force(electrostatic.ElectrostaticGilParams(**dict(base, dc_bias_voltage=1)), 5e-9)
    f3 = force(electrostatic.ElectrostaticGilParams(**dict(base, dc_bias_voltage=3)), 5e-9)
    assert f1 < 0 and f3 / f1 == pytest.approx(9.0, rel=RTOL)


def test_electrostatic_gil_flat_lever_is_the_small_angle_limit():
    flat = electrostatic.ElectrostaticGilParams(**dict(GIL, cantilever_angle=0))
    tilted = electrostatic.ElectrostaticGilParams(**dict(GIL, cantilever_angle="1e-7 rad"))
    assert force(flat, 5e-9) == pytest.approx(force(tilted, 5e-9), rel=1e-9)


def test_electrostatic_gil_tip_must_be_taller_than_its_truncation():
    # delta = 10 nm / tan^2(0.5 deg) = 131 um > 10 um
    with pytest.raises(ValidationError, match="tip_height"):
        electrostatic.ElectrostaticGilParams(cone_opening_angle=1, tip_height=10)


# --- magnetic dipole (IV A 18) -----------------------------------------------------------

MD = dict(tip_radius=20, sample_magnetic_moment="2e-19 A*m^2",
          tip_magnetic_moment="3e-17 A*m^2", particle_magnetic_diameter=8,
          nonmagnetic_layer_thickness=2)
MD_SI = dict(R=20e-9, mp=2e-19, mt=3e-17, dm=8e-9, delta=2e-9)


def dipole_distance(d, R, dm, delta, **_):
    return d + R / 2 + dm / 2 + delta


def dipole_force(d, mp, mt, **geo):
    """Coaxial point dipoles: -3 mu0 m_p m_t / (2 pi r^4)."""
    return -3 * MU0 * mp * mt / (2 * math.pi * dipole_distance(d, **geo) ** 4)


def dipole_potential(d, mp, mt, **geo):
    return -MU0 * mp * mt / (2 * math.pi * dipole_distance(d, **geo) ** 3)


@pytest.mark.parametrize("d", [-5e-9, 0.0, 1e-9, 10e-9, 100e-9])
def test_magnetic_dipole_force(d):
    params = magnetic.MagneticDipoleParams(**MD)
    assert force(params, d) == pytest.approx(dipole_force(d, **MD_SI), rel=RTOL)


@pytest.mark.parametrize("d", [0.5e-9, 5e-9, 50e-9])
def test_magnetic_dipole_force_is_minus_potential_gradient(d):
    params = magnetic.MagneticDipoleParams(**MD)
    expected = -central_difference(lambda x: dipole_potential(x, **MD_SI), d)
    assert force(params, d) == pytest.approx(expected, rel=RTOL_DIFF)


def test_magnetic_dipole_decays_as_fourth_power_of_centre_distance():
    params = magnetic.MagneticDipoleParams(**MD)
    z0 = 10e-9 + 4e-9 + 2e-9
    r = np.array([20e-9, 40e-9, 80e-9, 160e-9])
    f = np.array([force(params, x - z0) for x in r])
    assert np.all(f < 0)
    slopes = np.diff(np.log(-f)) / np.diff(np.log(r))
    np.testing.assert_allclose(slopes, -4.0, rtol=1e-12)
    twice = magnetic.MagneticDipoleParams(**dict(MD, tip_magnetic_moment="6e-17 A*m^2"))
    assert force(twice, 3e-9) / force(params, 3e-9) == pytest.approx(2.0, rel=RTOL)
    assert math.isnan(force(params, -z0))


# --- oscillatory solvation (eq. 21) and hydration (eq. 23) -------------------------------

SO = dict(sigma="0.25 nm", density="3e28 1/m^3", temperature="290 K",
          solvation_tip_radius="4 nm")
SO_SI = dict(sigma=0.25e-9, rho=3e28, T=290.0, Rs=4e-9)
HY = dict(decay_length="0.3 nm", scaling="1.2e7 Pa", solvation_tip_radius="6 nm")
HY_SI = dict(lam=0.3e-9, ph=1.2e7, Rs=6e-9)


def oscillatory(s, sigma, rho, T, Rs):
    return (2 * math.pi * Rs**2 * KB * T * rho * math.cos(2 * math.pi * s / sigma)
            * math.exp(-s / sigma))


def hydration(s, lam, ph, Rs):
    return 2 * math.pi * Rs**2 * ph * math.exp(-s / lam)


@pytest.mark.parametrize("cg", [0.0, 0.2e-9])
@pytest.mark.parametrize("s", [0.0, 0.03e-9, 0.1e-9, 0.2e-9, 0.6e-9, 2e-9])
def test_solvation_force_eq21(cg, s):
    params = solvation.SolvationParams(**SO)
    assert force(params, cg + s, contact_gap=cg) == pytest.approx(
        oscillatory(s, **SO_SI), rel=RTOL, abs=1e-15 * oscillatory(0, **SO_SI))


@pytest.mark.parametrize("cg", [0.0, 0.2e-9])
@pytest.mark.parametrize("s", [0.0, 0.05e-9, 0.3e-9, 1e-9, 3e-9])
def test_hydration_force_eq23(cg, s):
    params = solvation.HydrationParams(**HY)
    assert force(params, cg + s, contact_gap=cg) == pytest.approx(hydration(s, **HY_SI), rel=RTOL)


def test_solvation_limits():
    params = solvation.SolvationParams(**SO)
    sigma = SO_SI["sigma"]
    f0 = oscillatory(0.0, **SO_SI)
    # zeros of the cosine, maxima decaying by exp(-1) per period
    for k in range(3):
        assert abs(force(params, sigma / 4 + k * sigma / 2)) < 1e-12 * f0
    assert force(params, sigma) / force(params, 0.0) == pytest.approx(math.exp(-1), rel=RTOL)
    hyd = solvation.HydrationParams(**HY)
    lam = HY_SI["lam"]
    assert force(hyd, 2 * lam) / force(hyd, lam) == pytest.approx(math.exp(-1), rel=RTOL)
    attract = solvation.HydrationParams(**dict(HY, scaling="-1e7 Pa"))
    assert force(attract, 0.5e-9) < 0


@pytest.mark.parametrize("cls,kw,formula,si", [
    (solvation.SolvationParams, SO, oscillatory, SO_SI),
    (solvation.HydrationParams, HY, hydration, HY_SI)])
def test_solvation_saturates_below_the_surface_and_is_continuous(cls, kw, formula, si):
    cg = 0.164e-9
    params = cls(**kw)
    p, kid = params.pack(cg), params.kernel_id()
    f0 = formula(0.0, **si)
    # branches: 0 above the surface, 1 at/below it, switching functions >= 0 inside
    assert kernel_initial_branch(kid, cg + 1e-10, 0.0, AUX, p) == 0
    assert kernel_initial_branch(kid, cg - 1e-10, 0.0, AUX, p) == 1
    assert kernel_switch(kid, 0, cg + 1e-10, 0.0, AUX, p) > 0
    assert kernel_switch(kid, 1, cg - 1e-10, 0.0, AUX, p) > 0
    assert kernel_switch(kid, 0, cg, 0.0, AUX, p) == 0.0 == kernel_switch(kid, 1, cg, 0.0, AUX, p)
    assert kernel_next_branch(kid, 0, cg, 0.0, AUX, p) == 1
    assert kernel_next_branch(kid, 1, cg, 0.0, AUX, p) == 0
    # continuity at the boundary, saturation below it
    above = kernel_force(kid, 0, cg, 0.0, AUX, p)
    below = kernel_force(kid, 1, cg, 0.0, AUX, p)
    assert above == pytest.approx(below, rel=1e-12) and below == pytest.approx(f0, rel=RTOL)
    for gap in (cg - 0.1e-9, 0.0, -2e-9):
        assert force(params, gap, contact_gap=cg) == pytest.approx(f0, rel=RTOL)
    # finite slightly outside branch 0 (the integrator may evaluate there)
    assert math.isfinite(kernel_force(kid, 0, cg - 1e-15, 0.0, AUX, p))


@pytest.mark.parametrize("cls,kw,formula,si", [
    (solvation.SolvationParams, SO, oscillatory, SO_SI),
    (solvation.HydrationParams, HY, hydration, HY_SI)])
def test_solvation_continuous_gradient_continues_below_the_surface(cls, kw, formula, si):
    cg = 0.1e-9
    params = cls(**kw, continuous_gradient=True)
    p, kid = params.pack(cg), params.kernel_id()
    for gap in (cg - 0.2e-9, cg, cg + 0.3e-9):
        assert kernel_initial_branch(kid, gap, 0.0, AUX, p) == 0
        assert kernel_switch(kid, 0, gap, 0.0, AUX, p) == 1.0
        assert force(params, gap, contact_gap=cg) == pytest.approx(
            formula(gap - cg, **si), rel=RTOL, abs=1e-15 * formula(0.0, **si))


def test_standalone_solvation_model_has_its_surface_at_zero_gap():
    params = MODELS.get("solvation").params(**SO)
    assert params.contact_gap() == 0.0
    assert force(params, 0.3e-9) == pytest.approx(oscillatory(0.3e-9, **SO_SI), rel=RTOL)
    assert force(params, -0.3e-9) == pytest.approx(oscillatory(0.0, **SO_SI), rel=RTOL)


# --- configuration: units and validation -------------------------------------------------

def test_bare_numbers_are_gui_units():
    lj = lennard_jones.LennardJonesParams(equilibrium_position=0.3, binding_energy=4.806e-19,
                                          tip_radius=10)
    assert lj.equilibrium_position == pytest.approx(0.3e-9, rel=1e-15)
    assert lj.tip_radius == pytest.approx(10e-9, rel=1e-15)
    gil = electrostatic.ElectrostaticGilParams(cantilever_length=100, cantilever_angle=10,
                                               bias_frequency=5)
    assert gil.cantilever_length == pytest.approx(100e-6, rel=1e-15)
    assert gil.cantilever_angle == pytest.approx(math.radians(10), rel=1e-14)
    assert gil.bias_frequency == pytest.approx(5e3, rel=1e-15)
    hyd = solvation.HydrationParams(decay_length=0.245, scaling=2e7)
    assert hyd.decay_length == pytest.approx(0.245e-9, rel=1e-15) and hyd.scaling == 2e7
    assert morse.MorseParams(range="1.2 angstrom").range == pytest.approx(0.12e-9, rel=1e-15)


@pytest.mark.parametrize("cls,field,value", [
    (lennard_jones.LennardJonesParams, "equilibrium_position", 0),
    (lennard_jones.LennardJonesParams, "binding_energy", "-1e-19 J"),
    (lennard_jones.LennardJonesParams, "hamaker", -1e-20),
    (morse.MorseParams, "range", "-0.1 nm"),
    (morse.MorseParams, "depth", "3 nm"),                  # wrong dimension
    (electrostatic.ElectrostaticXuParams, "dielectric_constant", 0.5),
    (electrostatic.ElectrostaticXuParams, "dc_bias_voltage", "five volts"),
    (electrostatic.ElectrostaticGilParams, "cone_opening_angle", 200),
    (electrostatic.ElectrostaticGilParams, "cantilever_angle", "90 deg"),
    (electrostatic.ElectrostaticGilParams, "tip_height", 0),
    (magnetic.MagneticDipoleParams, "particle_magnetic_diameter", -1),
    (magnetic.MagneticDipoleParams, "tip_magnetic_moment", "1 T"),
    (solvation.SolvationParams, "sigma", 0),
    (solvation.SolvationParams, "density", -1),
    (solvation.SolvationParams, "temperature", "0 K"),
    (solvation.HydrationParams, "decay_length", "0 nm"),
    (solvation.HydrationParams, "solvation_tip_radius", -2),
])
def test_bad_input_names_the_parameter(cls, field, value):
    with pytest.raises(ValidationError, match=field):
        cls(**{field: value})


@pytest.mark.parametrize("cls", [lennard_jones.LennardJonesParams, morse.MorseParams,
                                 electrostatic.ElectrostaticXuParams,
                                 electrostatic.ElectrostaticGilParams,
                                 magnetic.MagneticDipoleParams, solvation.SolvationParams,
                                 solvation.HydrationParams])
def test_unknown_keys_are_errors(cls):
    with pytest.raises(ValidationError, match="bogus"):
        cls(bogus=1)
