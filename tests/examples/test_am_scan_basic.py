"""am-scan-basic (manual III B) against VEDA's own curves and against the physics it rests on.

VEDA's runs carry one realisation of gfortran's RAND as noise; vedapy's another (its own
seeded generator at the same bandwidth): the noise-free quantities are compared in value,
the noisy ones statistically (their scatter on the flat substrate).
"""
import numpy as np
import pytest

import vedapy
from vedapy.numerics.status import SimulationError
from tests.conftest import interp_on, veda_curve, veda_json

NM = 1e9


@pytest.fixture(scope="module")
def ex4():
    return vedapy.run(vedapy.examples.load("am-scan-basic/4"))


@pytest.fixture(scope="module")
def ex1():
    return vedapy.run(vedapy.examples.load("am-scan-basic/1"))


def _regions(x, lo, hi, margin):
    """Substrate (away from the feature) and feature-top masks [nm]."""
    return (x < lo - margin) | (x > hi + margin), (x > lo + margin) & (x < hi - margin)


def test_ex4_step_topography_and_amplitude_match_veda(ex4):
    x = ex4.x.values * NM
    vx, topo = veda_curve("AMS_Ex4", "Topog")
    sub, top = _regions(vx, 10.0, 20.0, 2.0)
    mine = interp_on(vx, x, ex4.topography.values * NM)
    # the 1 nm step is measured as 0.967 nm on its top (the feature's different adhesion
    # is not modelled in this example: it is the substrate's material), 0.012 nm off it
    assert mine[top].mean() == pytest.approx(topo[top].mean(), abs=0.01)
    assert mine[sub].mean() == pytest.approx(topo[sub].mean(), abs=0.01)
    # the controller's lag on the step edge (x = 10 nm): VEDA's step response, point by point.
    # VEDA's Topog at x is the mean of the two windows ending at x (centred one window
    # before it); vedapy's point is one window, centred at its x
    steps = veda_json("AMS_Ex4_KI_series", "step_response.json")
    ref = next(s for s in steps if s["KI"] == 0.001)
    window = float(x[1] - x[0])
    for xs in (10.5, 11.0, 12.0, 14.0):
        assert interp_on([xs - window], x, ex4.topography.values * NM)[0] == pytest.approx(
            ref[f"topog_at_X={xs:g}"], abs=0.015)
    for name, var, scale, tol in (("Amp", "amplitude", NM, 0.005), ("Phase", "phase", 1.0, 0.05),
                                  ("MeanForce", "mean_force", NM, 2e-4),
                                  ("FPeakAtt", "peak_force_attractive", NM, 1e-3)):
        vx, vy = veda_curve("AMS_Ex4", name)
        m = interp_on(vx, x, ex4[var].values * scale)
        sub, top = _regions(vx, 10.0, 20.0, 2.0)
        assert m[sub].mean() == pytest.approx(vy[sub].mean(), abs=tol), name
        assert m[top].mean() == pytest.approx(vy[top].mean(), abs=tol), name


@pytest.mark.parametrize("ki", [0.002, 0.004, 0.008])
def test_ex4_integral_gain_series_follows_veda(ki):
    """Manual III B 4: a larger integral gain follows the step faster, then overshoots
    (0.004) and rings (0.008); vedapy's step response against VEDA's, point by point."""
    cfg = vedapy.examples.load("am-scan-basic/4")
    cfg["controller"]["integral_gain"] = ki
    ds = vedapy.run(cfg)
    steps = veda_json("AMS_Ex4_KI_series", "step_response.json")
    ref = next(s for s in steps if s["KI"] == ki)
    x = ds.x.values * NM
    window = float(x[1] - x[0])
    topo = ds.topography.values * NM
    for xs in (10.5, 11.0, 12.0, 14.0):
        assert interp_on([xs - window], x, topo)[0] == pytest.approx(ref[f"topog_at_X={xs:g}"], abs=0.03)
    on_step = (x > 10) & (x < 20)
    assert topo[on_step].max() == pytest.approx(ref["overshoot_max_on_step_nm"], abs=0.03)


def test_ex4_noise_scatter_is_veda_like(ex4):
    """30 dB of uniform noise at 1000 values per cycle: the scatter of the Fourier amplitude
    and of the topography on the flat substrate within a factor 2 of VEDA's."""
    x = ex4.x.values * NM
    for name, var in (("Amp", "amplitude"), ("Topog", "topography"), ("LockinR", "lockin_amplitude")):
        vx, vy = veda_curve("AMS_Ex4", name)
        flat_v, flat_m = (vx > 2) & (vx < 8), (x > 2) & (x < 8)
        ratio = np.std(ex4[var].values[flat_m] * NM) / np.std(vy[flat_v])
        assert 0.5 < ratio < 2.0, (name, ratio)


def test_ex1_trench_matches_veda(ex1):
    x = ex1.x.values * NM
    vx, topo = veda_curve("AMS_Ex1", "Topog")
    sub, floor = _regions(vx, 20.0, 130.0, 5.0)
    floor &= (vx > 55) & (vx < 95)           # the trench's flat floor
    mine = interp_on(vx, x, ex1.topography.values * NM)
    assert mine[floor].mean() == pytest.approx(topo[floor].mean(), abs=0.05)    # -40.02 nm
    assert mine[sub].mean() == pytest.approx(topo[sub].mean(), abs=0.05)
    # the error is the controller's lag on the walls: its rms as VEDA's (0.765 nm)
    key = veda_json("AMS_Ex1", "key_numbers.json")
    err = ex1.measurement_error.values * NM
    assert np.sqrt(np.mean(err ** 2)) == pytest.approx(key["ErrorZ_rms_nm"], rel=0.1)
    vx, phase = veda_curve("AMS_Ex1", "Phase")
    assert interp_on(vx, x, ex1.phase.values).mean() == pytest.approx(phase.mean(), abs=0.2)


def test_flat_sample_engages_at_the_approach_curves_setpoint_z():
    """Closed loop on a flat sample: the (Z, A) it holds lies on the open-loop approach
    curve of the same inputs, and A/A0 is the setpoint (the controller holds the lock-in's
    amplitude, which differs from the Fourier one by its ripple, within 1 %)."""
    cfg = vedapy.examples.load("am-scan-basic/4")
    cfg["noise"] = {}
    cfg["feature"] = {"shape": "step", "height": "0 nm", "width": "10 nm"}
    scan = vedapy.run(cfg)
    appr = vedapy.run({"tool": "am-approach-basic", "cantilever": cfg["cantilever"],
                       "excitation": cfg["excitation"], "sample": cfg["sample"],
                       "approach": {"z_start": "11 nm", "z_end": "7 nm", "velocity": "100 nm/s"},
                       "simulation": {"points": 400},
                       "output": {"lockin_time_constant": "50 us"}})
    ratio = appr.amplitude_ratio.values
    a_closed = float(scan.amplitude.mean()) / 10e-9
    z_closed = scan.attrs["z_engaged_m"] + float(scan.topography.mean())
    assert a_closed == pytest.approx(0.85, rel=0.01)
    assert z_closed == pytest.approx(np.interp(a_closed, ratio[::-1], appr.z.values[::-1]), abs=0.02e-9)
    # no noise, no feature: flat once the controller's residual error (within the engage
    # tolerance, 0.5 % of A) has died out
    topo = scan.topography.values
    assert np.ptp(topo) < 0.1e-9 and np.ptp(topo[len(topo) // 2:]) < 1e-12


def test_same_seed_same_image_other_seed_other_noise():
    cfg = vedapy.examples.load("am-scan-basic/4")
    cfg["scan"]["size"] = "6 nm"
    cfg["feature"]["width"] = "2 nm"
    cfg["simulation"]["points"] = 200
    a, b = vedapy.run(cfg), vedapy.run(cfg)
    assert np.array_equal(a.topography.values, b.topography.values)
    cfg["noise"]["seed"] = 1
    c = vedapy.run(cfg)
    assert not np.array_equal(a.topography.values, c.topography.values)
    assert np.abs(a.topography.values - c.topography.values).max() < 0.02e-9


def test_a_controller_that_cannot_settle_stops_with_hints():
    cfg = vedapy.examples.load("am-scan-basic/4")
    cfg["controller"]["integral_gain"] = 1e-7           # far too slow to reach the setpoint
    cfg["controller"]["proportional_gain"] = 0.0
    with pytest.raises(SimulationError, match="did not settle") as err:
        vedapy.run(cfg)
    assert "increase them" in str(err.value) and "bistable" in str(err.value)


@pytest.mark.parametrize("section,key,value,needle", [
    ("controller", "setpoint", 1.0, "controller.setpoint"),
    ("controller", "integral_gain", 0, "controller.integral_gain"),
    ("controller", "sampling_frequency", "0.1 MHz", "below the drive frequency"),
    ("scan", "lines_per_second", 1e5, "scan.lines_per_second"),
    ("feature", "width", "40 nm", "feature.width"),
    ("simulation", "transient_cycles", 10, "simulation.transient_cycles"),
    ("feature", "sample", {"model": "dmt", "hamaker": "-3e-20 J"}, "feature.sample.hamaker"),
])
def test_bad_scan_inputs_are_named(section, key, value, needle):
    cfg = vedapy.examples.load("am-scan-basic/4")
    cfg[section][key] = value
    with pytest.raises(vedapy.ConfigError, match=needle.replace(".", r"\.")):
        vedapy.parse(cfg)


def test_settings_without_effect_are_warned():
    from vedapy.notices import UnusedSettingWarning
    cfg = vedapy.examples.load("am-scan-basic/4")
    cfg["noise"] = {"seed": 3}
    cfg["cantilever"]["z_drag"] = 1e-6
    with pytest.warns(UnusedSettingWarning) as caught:
        vedapy.parse(cfg)
    text = " ".join(str(w.message) for w in caught)
    assert "noise.seed = 3 has no effect" in text and "cantilever.z_drag" in text


@pytest.fixture(scope="module")
def ex5():
    return vedapy.run(vedapy.examples.load("am-scan-basic/5"))


def test_ex5_substrate_matches_veda_and_the_adhesive_feature_makes_the_controller_oscillate(ex5):
    """Manual III B 5: over the strongly adhesive feature (its own material: 15 nN of
    adhesion) the tip is caught and the controller's topography spikes by ~10 nm again and
    again; on the Hertz substrate everything is steady. VEDA's spikes and vedapy's: the
    same height, about the same number (the instability's phase is not reproducible)."""
    x = ex5.x.values * NM
    for name, var, scale, tol in (("Amp", "amplitude", NM, 0.002), ("Phase", "phase", 1.0, 0.05),
                                  ("MeanForce", "mean_force", NM, 1e-3), ("Indent", "indentation", NM, 2e-3)):
        vx, vy = veda_curve("AMS_Ex5", name)
        m = interp_on(vx, x, ex5[var].values * scale)
        sub = (vx > 5) & (vx < 20)
        assert m[sub].mean() == pytest.approx(vy[sub].mean(), abs=tol), name
    vx, topo = veda_curve("AMS_Ex5", "Topog")
    mine = ex5.topography.values * NM
    on = (x > 25) & (x < 75)
    assert mine[on].max() == pytest.approx(topo[(vx > 25) & (vx < 75)].max(), abs=0.3)   # 10.3 nm

    def spikes(z):
        high = z > 8.0
        return int(np.sum(high[1:] & ~high[:-1]))
    assert abs(spikes(mine[on]) - spikes(topo[(vx > 25) & (vx < 75)])) <= 3
    assert np.abs(mine[(x < 20) | (x > 80)]).max() < 0.05        # steady on the substrate


def test_a_scan_too_large_for_the_machine_is_refused_before_it_starts():
    cfg = vedapy.examples.load("am-scan-basic/4")
    cfg["scan"]["lines_per_second"] = 1e-4        # 1.8e9 drive cycles, 1.5e10 controller samples
    with pytest.raises(vedapy.ConfigError, match="more than this machine can give"):
        vedapy.run(cfg, allow_long_run=True)
