"""Attard's model (manual IV B 8): the surface kernel against Boussinesq's closed forms,
the elastic limit against Hertz, the Fourier-reduced solve against the full one, VEDA's
own force viewer example 3, the engine, and bad input."""
from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError
from scipy.optimize import minimize_scalar

import vedapy
from vedapy.config.sample import build_sample
from vedapy.interactions.attard import AttardParams
from vedapy.interactions.attard.kernel_matrix import kernel_matrix, radial_mesh
from vedapy.interactions.prescribed import integrate_prescribed
from tests.conftest import veda_curve
from tests.physics.paths import half_sine

R = 10e-9
NU = 0.3


def test_kernel_gives_boussinesq_displacements():
    """u = -(1/E*) W P on the default mesh (200 points to 20 nm): a uniform pressure on a
    disc of radius a sinks the centre by 2 P a / E* and the rim by 4 P a / (pi E*); the
    Hertz pressure p0 sqrt(1 - r^2/a^2) gives pi p0 (2 a^2 - r^2) / (4 a E*) inside
    (Johnson, Contact Mechanics, 3.4). Measured: 1.0 %, 2.1 % (the rim cell straddles the
    pressure jump) and 0.64 %."""
    r, _ = radial_mesh(2 * R, 200)
    W = kernel_matrix(2 * R, 200)
    a = R
    disc = W @ np.where(r < a, 1.0, 0.0)
    assert disc[0] == pytest.approx(2 * a, rel=0.015)
    assert disc[np.argmin(abs(r - a))] == pytest.approx(4 * a / math.pi, rel=0.03)
    hertz = W @ np.sqrt(np.clip(1 - (r / a) ** 2, 0.0, None))
    inside = r < 0.9 * a
    want = math.pi / (4 * a) * (2 * a * a - r[inside] ** 2)
    assert np.abs(hertz[inside] - want).max() < 0.01 * want[0]


def _component(**sample):
    table = {"model": "attard", "tip_radius": "10 nm", "youngs_modulus": "1.3 GPa", "poisson": NU}
    table.update(sample)
    return build_sample(table).components()[0]


def _indent(depth=2e-9, start=6e-9, duration=1e-3):
    return (*half_sine(start, depth, duration), np.linspace(0.0, duration, 401))


def test_elastic_limit_is_hertz():
    """Elastic sample, repulsive pressure only: the force follows Hertz,
    4/3 E* sqrt(R) (delta + h0)^(3/2), within 2 % for indentations of 0.5-2 nm at the
    mesh defaults, h0 ~ r0 the separation the repulsive wall keeps (fitted: 0.28 nm)."""
    gap, rate, t = _indent()
    path = integrate_prescribed(_component(adhesion=False), gap, rate, t)
    delta = -path.gap
    sel = (delta > 0.5e-9) & (delta < 2.0e-9)
    e_star = 1.3e9 / (1 - NU**2)

    def worst(h0_nm):
        hertz = 4 / 3 * e_star * math.sqrt(R) * (delta[sel] + h0_nm * 1e-9) ** 1.5
        return np.abs(path.force[sel] / hertz - 1).max()
    fit = minimize_scalar(worst, bounds=(0.0, 0.6), method="bounded", options={"xatol": 1e-4})
    assert 0.2 < fit.x < 0.35
    assert fit.fun < 0.02


def test_fourier_reduced_solve_matches_the_full_solve():
    """A viscoelastic tap with adhesion on a 60-point mesh: 10 cosine modes (eq. 68-69)
    against the full 60 x 60 solve (eq. 67), and 20 modes closer still (measured: 0.63 %
    and 0.078 % of the peak force)."""
    gap, rate, t = _indent(duration=2e-4)
    ve = {"model": "three-element", "relaxed_modulus": "0.26 GPa", "relaxation_time": "50 us"}
    forces = {m: integrate_prescribed(_component(points=60, fourier_terms=m, viscoelastic=ve),
                                      gap, rate, t).force for m in (0, 10, 20)}
    peak = np.abs(forces[0]).max()
    d10 = np.abs(forces[10] - forces[0]).max()
    d20 = np.abs(forces[20] - forces[0]).max()
    print(f"fourier vs full: 10 modes {d10 / peak:.2e}, 20 modes {d20 / peak:.2e} of the peak")
    assert d10 < 0.02 * peak and d20 < d10


def test_force_viewer_example_3_matches_veda():
    """force-viewer/3 against VEDA's ForceViewer_Ex3: the peak repulsion and the adhesion
    minimum within 1 % (measured 0.24 %, 0.08 %), the whole history within 4 % of the
    peak (3 %, where the surface jumps to and from the tip); the surface is lifted
    towards the tip before contact and pushed in under load."""
    ds = vedapy.run(vedapy.examples.load("force-viewer/3"))
    t, f_veda = veda_curve("ForceViewer_Ex3", "FtsTime")
    f = np.interp(t, ds.time.values, ds.force.values * 1e9)
    assert f.max() == pytest.approx(f_veda.max(), rel=0.01)
    assert f.min() == pytest.approx(f_veda.min(), rel=0.01)
    assert np.abs(f - f_veda).max() < 0.04 * f_veda.max()
    u0 = ds.surface_displacement.values
    assert u0.max() > 0.05e-9 and u0.min() < -0.3e-9
    assert ds.surface_profile.dims == ("time", "radius") and ds.sizes["radius"] == 200


def test_movie_of_the_surface(tmp_path):
    from vedapy.results.movie import surface_movie
    cfg = vedapy.examples.load("force-viewer/3")
    cfg["motion"]["points"] = 60
    ds = vedapy.run(cfg)
    out = surface_movie(ds, tmp_path / "surface.gif", frames=10)
    assert out.stat().st_size > 10_000 and out.read_bytes()[:3] == b"GIF"
    with pytest.raises(ValueError, match="gif or .mp4"):
        surface_movie(ds, tmp_path / "surface.avi")


def test_tapping_in_the_engine():
    """Attard's model on a tapping cantilever: DOP853 and Radau agree, the sample
    dissipates, the force is bounded by the pressure law's adhesion."""
    runs = {}
    for method in ("dop853", "radau"):
        runs[method] = vedapy.run({
            "tool": "single-point",
            "cantilever": {"k": "40 N/m", "Q": 100, "f": "350 kHz"},
            "excitation": {"source": "acoustic", "frequency": "350 kHz", "free_amplitude": "5 nm"},
            "point": {"z": "2 nm", "cycles": 2},
            "sample": {"model": "attard", "youngs_modulus": "1.3 GPa", "points": 100,
                       "viscoelastic": {"model": "three-element", "relaxed_modulus": "0.26 GPa",
                                        "relaxation_time": "1 us"}},
            "simulation": {"transient_cycles": 5, "method": method}})
    e, i = runs["dop853"], runs["radau"]
    assert abs(float(e.amplitude - i.amplitude)) < 1e-4 * float(e.amplitude)
    assert abs(float(e.phase - i.phase)) < 0.01
    assert float(e.dissipated_energy) > 1e-19
    assert float(e.force.max()) > 1e-9 and float(e.force.min()) < 0.0


ATTARD_SMALL = {"model": "attard", "youngs_modulus": "1.3 GPa", "points": 60, "fourier_terms": 8}
TAPPING = {"cantilever": {"k": "40 N/m", "Q": 100, "f": "350 kHz"},
           "excitation": {"source": "acoustic", "frequency": "350 kHz", "free_amplitude": "5 nm"},
           "sample": ATTARD_SMALL, "simulation": {"transient_cycles": 3}}


def test_contact_outputs_are_undefined_in_every_tool():
    """The model has no contact branch (the pressure acts at every gap): every tool that
    runs it stores indentation, contact time and impacts as NaN, not 0, while the tip
    visibly deforms the surface and feels a repulsive force (docs: "not defined")."""
    point = vedapy.run({"tool": "single-point", "point": {"z": "2 nm", "cycles": 2}, **TAPPING})
    approach = vedapy.run({"tool": "am-approach-basic", **TAPPING,
                           "approach": {"z_start": "2.2 nm", "z_end": "2 nm", "velocity": "70000 nm/s"},
                           "simulation": {"transient_cycles": 3, "points": 2}})
    curve = vedapy.run({"tool": "force-distance", "sample": ATTARD_SMALL,
                        "cantilever": {"k": "5 N/m", "Q": 33, "f": "44 kHz"},
                        "curve": {"z_start": "3 nm", "z_end": "-1 nm", "curve_rate": 50},
                        "simulation": {"points": 40, "transient_cycles": 2}})
    for ds in (point, approach):
        assert float(ds.peak_force_repulsive.max()) > 1e-9      # the tip taps the surface
        for name in ("indentation", "contact_time", "impacts"):
            assert np.isnan(ds[name].values).all(), name
    assert float(curve.force.max()) > 1e-9
    assert np.isnan(curve.indentation.values).all()
    assert np.isnan(float(curve.snap_in_z)) and np.isnan(float(curve.pull_off_z))
    # a contact model next to it still reports its (finite) indentation
    hertz = vedapy.run({"tool": "single-point", "point": {"z": "2 nm", "cycles": 2},
                        **{**TAPPING, "sample": {"model": "hertz"}}})
    assert float(hertz.indentation) > 0 and float(hertz.contact_time) > 0


def test_bad_input():
    with pytest.raises(ValidationError, match="attard: viscoelastic 'prony' is not available"):
        AttardParams(viscoelastic={"model": "prony", "moduli": [1], "relaxation_times": [1e-6]})
    with pytest.raises(ValidationError, match="fourier_terms = 50 exceeds points = 30"):
        AttardParams(points=30, fourier_terms=50)
    with pytest.raises(ValidationError, match="points"):
        AttardParams(points=5)
    with pytest.raises(ValidationError, match="equilibrium_distance"):
        AttardParams(equilibrium_distance="-0.3 nm")


def test_force_distance_example_3_matches_veda():
    """force-distance/3 against VEDA's FZ_Ex3 (measured: trigger reversal at Z = -1.90 nm,
    VEDA -1.93; peak force 5.07 / 5.13 nN, adhesion -0.856 / -0.865 nN, largest deflection
    1.015 / 1.027 nm, surface under the apex from -1.144 to +0.079 nm, VEDA -1.161 to
    +0.078). Unlike VEDA, the released surface keeps relaxing (VEDA resets it flat)."""
    ds = vedapy.run(vedapy.examples.load("force-distance/3"))
    z, _ = veda_curve("FZ_Ex3", "ZT")
    _, defl = veda_curve("FZ_Ex3", "DeflZ_A")
    _, f_app = veda_curve("FZ_Ex3", "FtsZ_A")
    _, f_ret = veda_curve("FZ_Ex3", "FtsZ_R")
    _, surf = veda_curve("FZ_Ex3", "AttardSurfPos")
    _, zt = veda_curve("FZ_Ex3", "ZT")
    assert float(ds.z.min()) * 1e9 == pytest.approx(zt.min(), abs=0.06)
    assert float(ds.force.max()) * 1e9 == pytest.approx(f_app.max(), rel=0.02)
    assert float(ds.force.min()) * 1e9 == pytest.approx(min(f_app.min(), f_ret.min()), rel=0.02)
    assert float(ds.deflection.max()) * 1e9 == pytest.approx(defl.max(), rel=0.02)
    u0 = ds.surface_displacement.values * 1e9
    assert u0.min() == pytest.approx(surf.min(), rel=0.03)
    assert u0.max() == pytest.approx(surf.max(), rel=0.03)
    assert np.isnan(float(ds.snap_in_z)) and np.isnan(ds.indentation.values).all()   # no contact branch


def test_a_custom_pressure_law():
    """sample.pressure = a Python function: the default law written out gives the
    built-in model's force history (its slope by a central difference: within 1e-6 of the
    peak); a law that is not finite is refused with a message naming the separation."""
    gap, rate, t = _indent(duration=2e-4)
    ve = {"model": "three-element", "relaxed_modulus": "0.26 GPa", "relaxation_time": "50 us"}
    built_in = integrate_prescribed(_component(points=60, viscoelastic=ve), gap, rate, t).force
    custom = integrate_prescribed(_component(points=60, viscoelastic=ve,
                                             pressure="vedapy.examples.forces:lennard_jones_pressure"),
                                  gap, rate, t).force
    assert np.abs(custom - built_in).max() < 1e-6 * np.abs(built_in).max()

    def undefined(h):
        return math.sqrt(1e-9 - h)        # nan beyond 1 nm
    with pytest.raises(ValidationError, match="returns nan at h = 1.0"):
        AttardParams(pressure=undefined)
