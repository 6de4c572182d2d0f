"""force-viewer (manual III H): gap programs, branch walks of hysteretic and rate-dependent
models located on the exact path, path integrals, bad input."""
import math

import numpy as np
import pytest

import vedapy
from vedapy import ConfigError
from vedapy.tools.force_viewer import GapProgram, MotionConfig

EV = 1.602176634e-19
NM = 1e-9
DMT = {"model": "dmt", "tip_radius": "10 nm", "youngs_modulus": "1 GPa", "hamaker": "3.4e-20 J",
       "adhesion_force": "1.4167 nN"}
HERTZ = {"model": "hertz", "tip_radius": "10 nm", "youngs_modulus": "1 GPa"}
JKR = {"model": "jkr", "tip_radius": "10 nm", "youngs_modulus": "1 GPa", "adhesion_force": "1.4167 nN"}
CAPILLARY = {"critical_gap": "0.6 nm", "energy": "5 eV"}


def config(sample, **motion):
    m = {"program": "triangle", "gap_start": "2 nm", "gap_end": "-0.5 nm", "duration": "10 us",
         "points": 1000}
    m.update(motion)
    return {"tool": "force-viewer", "motion": m, "sample": sample}


def run(sample, **motion):
    return vedapy.run(config(sample, **motion))


# ---- gap programs -------------------------------------------------------------------

def _path(**kw):
    m = dict(program="triangle", gap_start=2.0, gap_end=-0.5, duration=10.0)
    m.update(kw)
    return GapProgram(MotionConfig(**m))


def _sample(path, u):
    k = path.piece_index(u)
    gap = np.array([path.gap(x, i) for x, i in zip(u, k)], dtype=float)
    rate = np.array([path.rate(x, i) for x, i in zip(u, k)], dtype=float)
    return gap, rate


@pytest.mark.parametrize("program", ["triangle", "sine", "rounded-triangle"])
def test_timed_programs_go_there_and_back(program):
    path = _path(program=program, rounding=5)
    u = np.linspace(0, 1, 4001)
    gap, rate = _sample(path, u)
    assert gap[0] == pytest.approx(2 * NM, abs=1e-22) and gap[-1] == pytest.approx(2 * NM, abs=1e-22)
    apex = -0.5 * NM + (2.5 * NM * 0.05 if program == "rounded-triangle" else 0.0)
    assert gap.min() == pytest.approx(apex, rel=1e-12)        # rounded: df - (df - d0) h
    assert np.allclose(gap, gap[::-1], rtol=0, atol=1e-22)      # symmetric approach / retract
    # the rate is the time derivative of the gap (a smooth rate away from the triangle's apex)
    t = u * 10e-6
    fd = np.gradient(gap, t)
    # away from the ends and from the breaks of the rate's slope (triangle apex, ramp ends)
    smooth = np.min(np.abs(u[:, None] - path.breaks[None, :]), axis=1) > 1e-3
    assert np.allclose(fd[smooth], rate[smooth], rtol=0, atol=1e-5 * np.abs(rate).max())
    assert path.direction(0.25) == "approach" and path.direction(0.75) == "retract"


def test_program_rates():
    tri = _path()
    assert _sample(tri, np.array([0.3]))[1][0] == pytest.approx(-2 * 2.5 * NM / 10e-6)   # -2 |Δ| / T
    sine = _path(program="sine")
    assert _sample(sine, np.array([0.25]))[1][0] == pytest.approx(-math.pi * 2.5 * NM / 10e-6)
    rounded = _path(program="rounded-triangle", rounding=10)
    # the rate ramps linearly from -v to +v over 0.4 T .. 0.6 T (rounding 10 %)
    _, r = _sample(rounded, np.array([0.35, 0.45, 0.5, 0.55]))
    v = 2 * 2.5 * NM / 10e-6
    assert r[0] == pytest.approx(-v) and r[1] == pytest.approx(-0.5 * v)
    assert r[2] == pytest.approx(0, abs=1e-12 * v) and r[3] == pytest.approx(0.5 * v)


# ---- branch walks ---------------------------------------------------------------------

def test_branch_switches_do_not_depend_on_the_samples():
    sample = dict(DMT, capillary=CAPILLARY)
    a, b = run(sample, points=1000), run(sample, points=3)
    np.testing.assert_array_equal(a.event_gap.values, b.event_gap.values)
    np.testing.assert_array_equal(a.event_branch_after.values, b.event_branch_after.values)
    assert float(a.dissipated_energy) == float(b.dissipated_energy)
    assert float(a.peak_force_attractive) == float(b.peak_force_attractive)


def test_capillary_on_hertz_dissipates_its_energy():
    """Manual eq. 19 with a0 = 0: one approach-retract loop dissipates Delta E."""
    for program in ("triangle", "sine", "rounded-triangle"):
        ds = run(dict(HERTZ, capillary=CAPILLARY), program=program)
        assert float(ds.dissipated_energy) == pytest.approx(5 * EV, rel=1e-9), program


def test_capillary_on_dmt_hysteresis():
    """On DMT the meniscus forms at a0 on approach and breaks at D0 on retract; the loop
    dissipates Delta E (1 - a0/D0)^2 (the stretched meniscus is linear from a0 to D0)."""
    sample = dict(DMT, capillary=CAPILLARY)
    ds = run(sample)
    a0 = vedapy.parse(config(sample)).sample.contact_gap()
    cap = ds.event_component.values == "capillary"
    np.testing.assert_allclose(ds.event_gap.values[cap], [a0, a0, 0.6 * NM], rtol=1e-12)
    np.testing.assert_array_equal(ds.event_branch_after.values[cap], [2, 1, 0])
    assert float(ds.dissipated_energy) == pytest.approx(5 * EV * (1 - a0 / (0.6 * NM)) ** 2, rel=1e-9)
    # the same gap, two forces: retract is more attractive between a0 and D0
    g, f, direction = ds.gap.values, ds.force.values, ds.direction.values
    between = (g > a0 + 0.02 * NM) & (g < 0.58 * NM)
    app = between & (direction == "approach")
    ret = between & (direction == "retract")
    f_app = np.interp(g[ret], g[app][::-1], f[app][::-1])
    assert np.all(f[ret] < f_app)
    assert np.max(f_app - f[ret]) > 1e-9
    # and without the capillary force, DMT is conservative
    assert abs(float(run(DMT).dissipated_energy)) < 1e-12 * 5 * EV


def test_jkr_pull_off_at_the_neck_break():
    """JKR (eq. 10-11): contact at d = 0 on approach; on retract the neck holds to d_crit > 0,
    where it breaks; the minimum force on the way is the pull-off force -F_ad = -3/2 pi R W."""
    from vedapy.interactions.jkr import JKRParams
    params = vedapy.parse(config(JKR)).sample.params
    assert isinstance(params, JKRParams)
    ds = run(JKR, gap_end="-1 nm")
    np.testing.assert_array_equal(ds.event_branch_after.values, [1, 0])
    assert ds.event_gap.values[0] == 0.0 or abs(ds.event_gap.values[0]) < 1e-24
    assert ds.event_gap.values[1] == pytest.approx(params.critical_gap(), rel=1e-12)
    assert ds.direction.values[np.searchsorted(ds.time.values, ds.event_time.values[1])] == "retract"
    assert float(ds.peak_force_attractive) == pytest.approx(-1.4167e-9, rel=1e-9)
    g, f, direction = ds.gap.values, ds.force.values, ds.direction.values
    neck = (g > 0) & (g < params.critical_gap())
    assert np.all(f[neck & (direction == "approach")] == 0.0)     # no force before contact
    assert np.all(f[neck & (direction == "retract")] < 0.0)       # the neck pulls
    assert np.all(f[(g > params.critical_gap())] == 0.0)
    # the force jumps from 0 to -4/3 pi R W at contact and from -5/6 pi R W to 0 at the break
    prw = math.pi * 10e-9 * params.work_of_adhesion()
    # (a(d) has a square-root branch point at d_crit: a located to 1e-16 gives F to ~1e-8)
    np.testing.assert_allclose(ds.event_force_before.values, [0.0, -5 / 6 * prw], rtol=1e-6, atol=0)
    np.testing.assert_allclose(ds.event_force_after.values, [-4 / 3 * prw, 0.0], rtol=1e-9, atol=0)
    assert float(ds.dissipated_energy) > 0


def test_kelvin_voigt_sine_tap_dissipates_and_vanishes_with_viscosity():
    def diss(eta):
        sample = dict(HERTZ, viscoelastic={"model": "kelvin-voigt", "viscosity": eta})
        return float(run(sample, program="sine", gap_start="0.5 nm", gap_end="-2 nm",
                         duration="1 us").dissipated_energy)
    w = [diss(eta) for eta in (500, 5, 0.05)]
    assert w[0] > w[1] > w[2] > 0
    assert 0.005 < w[2] / w[1] < 0.02          # ~ linear in eta at small viscosity
    assert abs(diss(0)) < 1e-9 * w[1]          # elastic limit: conservative


def test_kelvin_voigt_approach_and_retract_differ():
    sample = dict(HERTZ, viscoelastic={"model": "kelvin-voigt", "viscosity": 50})
    ds = run(sample, program="triangle", gap_start="0.5 nm", gap_end="-2 nm", duration="1 us")
    # loading (1), unloading (2), detached below the surface (3), free (0)
    np.testing.assert_array_equal(ds.event_branch_after.values, [1, 2, 3, 0])
    assert ds.event_time.values[1] == pytest.approx(0.5e-6, rel=1e-12)   # the triangle's apex
    g, f, direction = ds.gap.values, ds.force.values, ds.direction.values
    mid = (g < -0.5 * NM) & (g > -1.5 * NM)
    app, ret = mid & (direction == "approach"), mid & (direction == "retract")
    f_app = np.interp(-1 * NM, g[app][::-1], f[app][::-1])
    f_ret = np.interp(-1 * NM, g[ret], f[ret])
    assert f_app > f_ret


def test_quasi_static_kelvin_voigt_is_elastic():
    kv = dict(HERTZ, viscoelastic={"model": "kelvin-voigt", "viscosity": 500})
    a = run(kv, program="quasi-static")
    b = run(HERTZ, program="quasi-static")
    # rate 0: the elastic Hertz force, with VEDA's rigid-tip E* = E / (1 - nu^2) of IV B 2
    e_rigid, e_star = 1e9 / 0.91, 1.0 / (0.91 / 130e9 + 0.91 / 1e9)
    np.testing.assert_allclose(a.force.values, b.force.values * e_rigid / e_star, rtol=1e-12)
    assert a.force.dims == ("gap",)


def test_timed_layout_and_file(tmp_path):
    from vedapy.results.figures import force_viewer_figure
    from vedapy.results.io import read_result, write_netcdf
    ds = run(dict(DMT, capillary=CAPILLARY), points=400)
    assert ds.force.dims == ("time",) and ds.gap.dims == ("time",)
    assert ds.time.values[0] == 0.0 and ds.time.values[-1] == pytest.approx(10e-6)
    assert (ds.direction.values == "approach").sum() == 200
    assert ds.branch.dims == ("time", "component")
    assert list(ds.component.values) == ["dmt", "capillary"]
    assert ds.dissipated_energy.attrs["units"] == "J" and ds.virial.attrs["units"] == "J"
    for name, var in ds.variables.items():
        assert "units" in var.attrs, name
    back = read_result(write_netcdf(ds, tmp_path / "tri.nc", ds.attrs["config"]))
    assert float(back.dissipated_energy) == float(ds.dissipated_energy)
    assert len(force_viewer_figure(back).axes) == 4


def test_virial_matches_veda_definition():
    """VEDA: virial = -(1/T) int F (d - (d0 + df)/2) dt; compared with a fine trapezoid."""
    ds = run(HERTZ, program="sine", points=20001)
    f, g = ds.force.values, ds.gap.values
    mid = 0.5 * (2 - 0.5) * NM
    trap = -np.trapezoid(f * (g - mid), ds.time.values) / 10e-6
    assert float(ds.virial) == pytest.approx(trap, rel=1e-6)


# ---- bad input --------------------------------------------------------------------------

@pytest.mark.parametrize("key,value,needle", [
    ("gap_end", "2 nm", "motion.gap_end"),
    ("points", 1, "motion.points"),
    ("duration", "-1 us", "motion.duration"),
    ("duration", 0, "motion.duration"),
    ("rounding", 0, "motion.rounding"),
    ("rounding", 60, "motion.rounding"),
    ("program", "square", "motion.program"),
    ("gap_strat", "1 nm", "did you mean 'gap_start'"),
])
def test_bad_input_names_the_key(key, value, needle):
    with pytest.raises(ConfigError) as err:
        vedapy.parse(config(DMT, **{key: value}))
    assert needle in str(err.value)


def test_force_undefined_on_the_path():
    with pytest.raises(ConfigError, match="motion.gap_end"):
        run({"model": "lennard-jones"}, gap_end="-1 nm")


def test_history_models_need_a_timed_program():
    """Models with internal states or memory depend on time: the quasi-static sweep is
    refused with a message naming the timed programs."""
    import vedapy
    from vedapy.config.errors import ConfigError
    cfg = dict(vedapy.examples.load("force-viewer/1"))
    for sample in ({"model": "linear", "viscoelastic": {"model": "maxwell", "damping": "1e-6 N s/m"}},
                   {"model": "dmt-seh"}):
        with pytest.raises(ConfigError, match="choose a timed program: triangle, sine"):
            vedapy.run(dict(cfg, sample=sample))


def test_memory_model_along_a_timed_path():
    """Surface energy hysteresis (memory, no internal states) integrated along a
    triangle: the dissipated energy is the model's closed form (up to its transition
    tail beyond a0: measured 3.7e-4)."""
    import vedapy
    from vedapy.interactions.surface_energy_hysteresis import seh_work
    cfg = dict(vedapy.examples.load("force-viewer/1"))
    cfg["motion"] = dict(cfg["motion"], program="triangle", gap_start="3 nm", gap_end="-0.5 nm",
                         duration="1 us")
    cfg["sample"] = dict(cfg["sample"], model="dmt-seh")
    ds = vedapy.run(cfg)
    want = seh_work(vedapy.parse(cfg).sample.params, -0.5e-9, 3e-9)
    assert float(ds.dissipated_energy) == pytest.approx(want, rel=1e-3)
    assert ds.sizes["event"] >= 3        # contact, reversal, release
