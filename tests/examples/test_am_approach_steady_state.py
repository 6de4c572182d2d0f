"""am-approach-steady-state (manual III E): examples against VEDA's own curves
(veda-reference/Amp_Red_Avg_*), example 1 against the time-integrated am-approach-basic/1
(AMAC_EX1), closed forms of the single-harmonic integrals, the winding number, bad input."""
import math

import numpy as np
import pytest

import vedapy
from tests.conftest import interp_on, veda_curve, run_example as run
from vedapy.config.errors import ConfigError
from vedapy.tools.steady_state.winding import rounded_ratio

EV = 1.602176634e-19



@pytest.fixture(scope="module")
def ex1():
    return run("am-approach-steady-state/1")


@pytest.fixture(scope="module")
def ex2():
    return run("am-approach-steady-state/2", approach={"setpoints": {"start": 0.999, "end": 0.05,
                                                                     "points": 100}})


def _against_veda(ds, folder, points, checks):
    """Per point (the same setpoints as VEDA's run): Z and each curve within tolerance."""
    z = ds.z.values * 1e9
    xz, _ = veda_curve(folder, "Amp")
    for name, var, scale, tol in checks:
        x, y = veda_curve(folder, name)
        got = ds[var].values * scale
        assert np.max(np.abs(got[points] - y[points])) < tol, name
    return np.abs(z[points] - xz[points])


def test_ex1_matches_veda_point_by_point(ex1):
    """The same setpoints, the same Z within VEDA's iteration tolerance (A/A0 to 1e-3:
    dZ ~ 1e-3 A0), the same phase and forces; up to A/A0 = 0.079 (point 93 on VEDA's
    upward search jumps to another, attractive, root at larger Z: phase ~176 deg, where
    vedapy continues the repulsive branch it was on), except at the jump: at A/A0 = 0.9504
    (point 4) vedapy still finds the attractive state (Z = 28.3 nm, the time-integrated
    curve's there), VEDA's bracket search has already moved to the repulsive one."""
    pts = np.delete(np.arange(93), 4)
    dz = _against_veda(ex1, "Amp_Red_Avg_Ex1A", pts, [
        ("Amp", "amplitude", 1e9, 1e-6), ("Phase", "phase", 1.0, 0.25),
        ("MeanForce", "mean_force", 1e9, 0.04), ("FPeakRep", "peak_force_repulsive", 1e9, 0.3),
        ("Indent", "indentation", 1e9, 0.01), ("virial", "virial", 1 / EV, 1.0)])
    assert dz.max() < 0.01
    _, phase = veda_curve("Amp_Red_Avg_Ex1A", "Phase")
    assert phase[93] > 170 and ex1.phase.values[93] < 10
    assert phase[4] < 90 < ex1.phase.values[4] and ex1.stable.values[4]
    x, y = veda_curve("AMAC_EX1", "Amp")
    assert abs(interp_on(ex1.z.values[4] * 1e9, x, y) - ex1.amplitude.values[4] * 1e9) < 0.1


def test_ex1_jump_from_attractive_to_repulsive(ex1):
    z = ex1.z.values * 1e9
    ph = ex1.phase.values
    i = int(np.argmax(np.abs(np.diff(ph))))
    assert ph[i] > 90 > ph[i + 1]                    # attractive -> repulsive
    assert z[i] - z[i + 1] > 1.5                     # Z jumps at one setpoint (28.7 -> 26.7 nm)
    assert 26 < z[i + 1] < 27.5 < 28 < z[i] < 29     # the basic tool jumps near 27.4 nm
    assert np.all(np.diff(ex1.amplitude.values) < 0)  # monotonic amplitude reduction


def test_ex1_same_as_time_integrated_basic_example_away_from_the_jump(ex1):
    """Manual III E: nearly the same result as am-approach-basic/1 (VEDA's AMAC_EX1),
    except just after the jump, where the time-integrated amplitude grows again."""
    z = ex1.z.values * 1e9
    away = (z > 28.8) | ((z > 0.5) & (z < 26.6))
    for curve, var, scale, tol in [("Amp", "amplitude", 1e9, 0.08), ("Phase", "phase", 1, 0.6),
                                   ("MeanForce", "mean_force", 1e9, 0.06),
                                   ("Indent", "indentation", 1e9, 0.05)]:
        x, y = veda_curve("AMAC_EX1", curve)
        ref = interp_on(z, x, y)
        assert np.max(np.abs(ex1[var].values * scale - ref)[away]) < tol, curve
    # just after the time-integrated jump (27.4 nm) its amplitude grows again, above the
    # amplitude the steady-state tool jumps to: that part has no steady-state point
    x, y = veda_curve("AMAC_EX1", "Amp")
    missed = (x > 27.0) & (x < 27.4)
    i = int(np.argmax(np.abs(np.diff(ex1.phase.values))))
    assert np.all(y[missed] > ex1.amplitude.values[i + 1] * 1e9)
    assert not np.any((z > z[i + 1] + 1e-6) & (z < z[i] - 1e-6))


def test_ex1_time_history_and_internal_values(ex1):
    assert ex1.sizes["history"] == 1 and ex1.sizes["time"] == 750
    assert ex1.history_amplitude_ratio.values[0] <= 0.55
    f_ad = -7.1e-20 * 20e-9 / (6 * 0.164e-9**2)      # DMT adhesion H R / (6 a0^2)
    assert f_ad <= np.nanmin(ex1.force.values) < 0.98 * f_ad      # sampled 750 per cycle
    # the extrema include the located contact events: the adhesion exactly
    touching = ex1.indentation.values > 0
    assert np.allclose(ex1.peak_force_attractive.values[touching], f_ad, rtol=1e-9)
    assert ex1.attrs["natural_frequencies_hz"] == [350e3]
    assert ex1.attrs["winding_number"] == 1
    assert ex1.attrs["effective_modulus_pa"] == pytest.approx(0.13066e10, rel=1e-4)   # VEDA's Misc


def test_ex2_capillary_matches_veda_and_dissipates_delta_e(ex2):
    dz = _against_veda(ex2, "Amp_Red_Avg_Ex4", np.arange(100), [
        ("Phase", "phase", 1.0, 0.3), ("MeanForce", "mean_force", 1e9, 0.1),
        ("FPeakRep", "peak_force_repulsive", 1e9, 0.2)])
    assert dz.max() < 0.03
    # a0 = 0 (linear contact): one neck formed and broken per tap dissipates exactly
    # Delta E = 5 eV (manual eq. 19); VEDA's sampled sums scatter by +-10 % around it
    dis = ex2.dissipated_energy.values / EV
    assert np.all(np.abs(dis - 5.0) < 0.01)
    _, veda = veda_curve("Amp_Red_Avg_Ex4", "Pts")
    assert np.max(np.abs(veda - 5.0)) > 0.3


def test_free_cantilever_and_linear_contact_closed_form():
    """Far from the sample A = A0 at 90 deg; in contact with a linear spring the virial
    of q = A cos(theta) has a closed form, and the setpoint equation holds with it."""
    k, Q, ks = 2.0, 200.0, 5.0
    cfg = {"tool": "am-approach-steady-state",
           "cantilever": {"k": f"{k} N/m", "Q": Q, "f": "50 kHz"},
           "excitation": {"free_amplitude": "10 nm"},
           "approach": {"setpoints": [1.0, 0.8, 0.5, 0.2]},
           "sample": {"model": "linear", "stiffness": f"{ks} N/m"},
           "simulation": {"points_per_cycle": 4000, "setpoint_tolerance": 1e-10}}
    ds = vedapy.run(cfg)
    assert ds.phase.values[0] == pytest.approx(90.0, abs=1e-9)
    assert ds.virial.values[0] == 0.0 and ds.z.values[0] >= 10e-9
    a0 = 10e-9
    for s, z, v, ph in zip(ds.amplitude_ratio.values[1:], ds.z.values[1:], ds.virial.values[1:],
                           ds.phase.values[1:]):
        A = s * a0
        th0 = math.acos(-z / A)          # contact where cos(theta) < -Z/A
        exact = ks * A / (2 * math.pi) * (-2 * z * math.sin(th0)
                                          + A * (math.pi - th0 - math.sin(2 * th0) / 2))
        assert v == pytest.approx(exact, rel=1e-6)
        ratio = (1 / Q) / math.sqrt((1 / Q) ** 2 + (2 * exact / (k * A * A)) ** 2)
        assert ratio == pytest.approx(s, abs=1e-5)
        assert ph == pytest.approx(math.degrees(math.atan2(1 / Q, 2 * exact / (k * A * A))), abs=1e-3)
        assert ds.dissipated_energy.values[1] == pytest.approx(0.0, abs=1e-30)


def test_winding_number_rounding():
    assert rounded_ratio(6.5) == (13, 2)                         # manual: winding number 2
    assert rounded_ratio(6.25, 2) == (25, 4)                     # 4
    assert rounded_ratio(6.249, 3) == (6249, 1000)               # 1000
    assert rounded_ratio(6.24, 1) == (31, 5)                     # 6.2: 5
    assert rounded_ratio(6.24, max_denominator=10) == (25, 4)    # "intelligent": 6.25, 4
    assert rounded_ratio(6.249999, max_denominator=10) == (25, 4)


@pytest.mark.parametrize("section, values, words", [
    ("approach", {"setpoints": [0.9, 1.2]}, ["setpoint", "1.2", "0 < A/A0 <= 1"]),
    ("approach", {"setpoints": [0.9, 0.0]}, ["setpoint", "0.0", "0 < A/A0 <= 1"]),
    ("approach", {"setpoints": [0.9, 0.95]}, ["setpoints", "decrease", "0.95"]),
    ("approach", {"setpoints": {"start": 0.5, "end": 0.9, "points": 5}}, ["end", "start"]),
    ("approach", {"setpoints": {"start": 1.5, "end": 0.5, "points": 5}}, ["start", "1.5"]),
    ("excitation", {"free_amplitude": ["30 nm", "1 nm"], "ratio_max_denominator": 0},
     ["ratio_max_denominator", "0"]),
    ("excitation", {"free_amplitude": ["30 nm", "1 nm"], "ratio_decimals": 4}, ["ratio_decimals", "4"]),
    ("excitation", {"free_amplitude": ["30 nm", "1 nm"]}, ["cantilever.modes", "2"]),
    ("output", {"harmonics": [2]}, ["output.harmonics", "not used"]),
])
def test_bad_input_names_the_parameter(section, values, words):
    cfg = vedapy.examples.load("am-approach-steady-state/1")
    cfg[section].update(values)
    with pytest.raises(ConfigError) as err:
        vedapy.run(cfg)
    for w in words:
        assert w in str(err.value), (w, str(err.value))


def test_import_veda_maps_the_steady_state_tool():
    from tests.conftest import REFERENCE
    from vedapy.veda_files import import_inputs
    imp = import_inputs(REFERENCE / "Amp_Red_Avg_Ex1A" / "driver.xml")
    assert imp.tool == "am-approach-steady-state" and not imp.unmapped
    cfg = imp.config
    assert cfg["approach"]["setpoints"] == {"start": 0.99, "end": 0.01, "points": 100}
    assert cfg["simulation"] == {"points_per_cycle": 750, "setpoint_tolerance": 0.001}
    ex = vedapy.examples.load("am-approach-steady-state/1")
    assert cfg["sample"]["model"] == ex["sample"]["model"] == "dmt"


def test_ex3_attard_repulsive_first_setpoint_matches_veda():
    """Attard's creeping polymer (VEDA's Amp_Red_Avg_Ex5C), its first setpoint: VEDA's
    iteration tolerance is 0.01 in A/A0 (0.75 nm of Z here); its flat reset of the surface
    far from the tip, where vedapy lets it relax, and its sampled sums leave a few percent."""
    ds = run("am-approach-steady-state/3", approach={"setpoints": [0.9]},
             output={"time_histories": {"amplitude_ratios": [0.9]}})
    x, _ = veda_curve("Amp_Red_Avg_Ex5C", "Amp")
    _, phase = veda_curve("Amp_Red_Avg_Ex5C", "Phase")
    _, pts = veda_curve("Amp_Red_Avg_Ex5C", "Pts")
    assert abs(ds.z.values[0] * 1e9 - x[0]) < 0.5
    assert abs(ds.phase.values[0] - phase[0]) < 2.0 and ds.phase.values[0] < 90   # repulsive
    assert ds.dissipated_energy.values[0] / EV == pytest.approx(pts[0], rel=0.1)
    assert np.isnan(ds.indentation.values[0])          # no contact branch in Attard's model
    # the surface under the tip is pushed down during the tap and back at rest at the top
    u0 = ds.surface_displacement.values[0]
    assert u0.min() < -1e-9 and abs(u0[0]) < 1e-12
    assert ds.surface_profile.dims == ("history", "time", "radius")


def test_ex5_bimodal_hertz_matches_veda():
    ds = run("am-approach-steady-state/5")
    assert ds.attrs["winding_number"] == 2 and ds.attrs["natural_frequencies_hz"] == [350e3, 2275e3]
    assert ds.attrs["stiffnesses_n_per_m"][1] == pytest.approx(1571.0, rel=1e-3)   # VEDA's Misc
    assert ds.attrs["chi"][1] == pytest.approx(3.4731, rel=1e-4)
    dz = _against_veda(ds, "Amp_Red_Avg_Ex9", np.arange(20), [
        ("Phase", "phase", 1.0, 0.15), ("Amp2", "amplitude_2", 1e9, 0.01),
        ("Phase2", "phase_2", 1.0, 0.3), ("MeanForce", "mean_force", 1e9, 0.03),
        ("virial", "virial", 1 / EV, 0.6)])
    assert dz.max() < 0.01
    assert np.allclose(ds.dissipated_energy.values, 0.0, atol=1e-25)   # conservative


def test_ex6_frequencies_used_as_veda_reports_them():
    """Manual III E: the exact frequencies used are in "Misc internal values" (VEDA's
    Omega_i line for Amp_Red_Avg_Ex11: 0.2777778E+06 0.1736111E+07 Hz)."""
    from vedapy.tools.base import TOOLS
    from vedapy.tools.steady_state.tool import drive_of
    cfg = TOOLS.get("am-approach-steady-state").parse(vedapy.examples.load("am-approach-steady-state/6"))
    drive = drive_of(cfg)
    assert (drive.p, drive.q) == (25, 4)
    assert drive.frequency[1] == pytest.approx(1736111.25, rel=1e-9)
    assert list(drive.chi) == [1.0, 1.0]                 # true deflection (interferometer)


def test_stability_of_the_three_steady_states_in_the_bistable_range(ex1):
    """At A/A0 = 0.955 example 1 has three steady states (the residual changes sign three
    times in Z): the attractive (phase > 90) and repulsive ones are stable, the middle one
    a saddle of the averaged equations; the solved curve follows stable states."""
    from scipy.optimize import brentq
    from vedapy.tools.base import TOOLS
    from vedapy.tools.steady_state import layout as L
    from vedapy.tools.steady_state.kernel import ratios
    from vedapy.tools.steady_state.stability import is_stable, jacobian
    from vedapy.tools.steady_state.tool import _System, drive_of
    cfg = TOOLS.get("am-approach-steady-state").parse(vedapy.examples.load("am-approach-steady-state/1"))
    drive = drive_of(cfg)
    system = _System(cfg, drive)
    a0, k, q = drive.free_actual[0], drive.stiffness[0], drive.quality[0]
    s = 0.955
    a = s * a0

    def residual(z):
        r1, _ = ratios(z, a, 0.0, *system.args(), system.empty_rec, system.empty_x, system.out)
        return r1 - s

    zs = np.linspace(25e-9, 30e-9, 101)
    r = np.array([residual(z) for z in zs])
    roots = [brentq(residual, zs[i], zs[i + 1], xtol=1e-16) for i in range(100) if r[i] * r[i + 1] < 0]
    assert len(roots) == 3
    found = []
    for z in roots:
        residual(z)
        v = -system.out[L.S_FQ1] / (system.n * system.d[L.D_DT])
        phase = math.atan2(1 / q, 2 * v / (k * a * a))          # conservative: D = 0
        found.append((math.degrees(phase), is_stable(jacobian(system, z, a, k, q, a0, phase))))
    assert [st for _, st in found] == [True, False, True]      # repulsive, saddle, attractive
    assert found[0][0] < 90 < found[2][0]
    jump = int(np.argmax(np.abs(np.diff(ex1.phase.values))))
    assert ex1.stable.values[:jump + 10].all()
