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


def _ripple(amplitude_nm, time_constant, drive_frequency):
    """Amplitude [nm] of the 2 omega ripple a 2nd-order lock-in leaves on R
    (docs/user-guide.md, lock-in: A |H_2(2 i omega)|, RC = TC / 2 pi)."""
    s = 2j * 2 * np.pi * drive_frequency * time_constant / (2 * np.pi)
    return amplitude_nm * abs(1.0 / (s * s + np.sqrt(2) * s + 1.0))


def _lockin_within_its_ripple(ds, folder, regions, ripple, phase_ripple_deg):
    """The lock-in read at a window's end carries the 2 omega ripple at the drive phase
    of that instant: vedapy's windows end on whole drive periods, VEDA's scan windows at
    the step where its engage ended (its TransientStateMachine, checked at every step), a
    different phase. Both lie within the ripple of the Fourier amplitude and phase."""
    x = ds.x.values * NM
    for lockin, fourier, var, fvar, scale, bound in (
            ("LockinR", "Amp", "lockin_amplitude", "amplitude", NM, ripple),
            ("LockinPhase", "Phase", "lockin_phase", "phase", 1.0, phase_ripple_deg)):
        vx, vl = veda_curve(folder, lockin)
        _, vf = veda_curve(folder, fourier)
        mine_l = interp_on(vx, x, ds[var].values * scale)
        mine_f = interp_on(vx, x, ds[fvar].values * scale)
        for lo, hi in regions:
            r = (vx > lo) & (vx < hi)
            assert abs(vl[r].mean() - vf[r].mean()) < 1.15 * bound, (lockin, lo)
            assert abs(mine_l[r].mean() - mine_f[r].mean()) < 1.15 * bound, (lockin, lo)


@pytest.fixture(scope="module")
def ex2():
    return vedapy.run(vedapy.examples.load("am-scan-basic/2"))


EV_PER_J = 1.0 / 1.602176634e-19


def test_ex2_viscous_contrast_matches_veda(ex2):
    """Manual III B 2 (three-element samples, the same moduli, 10x less viscous feature):
    the spurious step down is the feature's deeper indentation, its phase is lower and it
    dissipates less. On the substrate (2-8, 22-28 nm) and on the feature (12-18 nm),
    against VEDA's curves. Measured differences (substrate / feature): topography 6 / 9 pm,
    indentation -0.45 / -0.55 %, phase 0.00 / 0.04 deg, mean force 0.02 / 0.2 %, peak force
    0.06 / 0.03 %, dissipation 0.03 / -4.0 %. vedapy's MDR force is converged (256 instead
    of 64 elements and rtol 1e-10 change these by < 1e-4) and equals Ting's solution,
    which VEDA integrates from its samples (367 per cycle; on the feature the relaxation
    time 0.13 us is 1.4 sample intervals). Re-doing that sampling on a prescribed tap
    (benchmarks/veda_ting_sampling.py, docs/veda-algorithms.md 4.4) gives 0.7 % less force
    at the same indentation (hence VEDA's 0.5 % deeper indentation at the same amplitude)
    and +3.3 % dissipation on the feature."""
    x = ex2.x.values * NM
    means = {}
    for name, var, scale, tol, rel in (
            ("Topog", "topography", NM, 0.015, None), ("Indent", "indentation", NM, None, 0.01),
            ("Amp", "amplitude", NM, 0.002, None), ("Phase", "phase", 1.0, 0.1, None),
            ("MeanForce", "mean_force", NM, None, 0.005),
            ("FPeakRep", "peak_force_repulsive", NM, None, 0.002),
            ("FPeakAtt", "peak_force_attractive", NM, 1e-6, None),
            ("Pts", "dissipated_energy", EV_PER_J, None, 0.005)):
        vx, vy = veda_curve("AMS_Ex2", name)
        m = interp_on(vx, x, ex2[var].values.squeeze() * scale)
        sub = ((vx > 2) & (vx < 8)) | ((vx > 22) & (vx < 28))
        top = (vx > 12) & (vx < 18)
        for region, r in (("substrate", sub), ("feature", top)):
            want = vy[r].mean()
            if name == "Pts" and region == "feature":
                rel = 0.05          # VEDA's sampled hereditary integral (docstring): -4.0 %
            assert m[r].mean() == pytest.approx(want, abs=tol, rel=rel), (name, region)
            means[name, region] = (m[r].mean(), want)
    step = {k: means[k, "feature"][0] - means[k, "substrate"][0] for k in ("Topog", "Indent", "Phase", "Pts")}
    veda_step = {k: means[k, "feature"][1] - means[k, "substrate"][1] for k in ("Topog", "Indent")}
    # the spurious step (VEDA -0.263 nm, vedapy -0.260) is the extra indentation (0.26 nm)
    assert step["Topog"] == pytest.approx(veda_step["Topog"], abs=0.005)
    assert step["Indent"] == pytest.approx(veda_step["Indent"], abs=0.005)
    assert abs(step["Topog"] + step["Indent"]) < 0.005
    assert step["Phase"] < -0.5 and step["Pts"] < -0.3          # lower phase, less dissipation
    _lockin_within_its_ripple(ex2, "AMS_Ex2", [(2, 8), (12, 18), (22, 28)],
                              _ripple(27.0, 500e-6, 30e3), np.degrees(_ripple(1.0, 500e-6, 30e3)))


def test_ex2_contact_time_is_the_time_the_sample_carries_the_tip(ex2):
    """VEDA's tcontact counts the time below the undeformed surface (d < 0: 3.63 us per
    cycle on the feature); vedapy's the time the relaxing sample carries the tip, which
    lets go before d = 0. VEDA's own force history on the feature (Fts1, 367 samples per
    cycle) is positive for 3.54 us; vedapy's contact time is that, within a sample."""
    x = ex2.x.values * NM
    top = (x > 12) & (x < 18)
    mine = ex2.contact_time.values[top].mean() * 1e6
    t, force = veda_curve("AMS_Ex2", "Fts1")
    period_us = 1e6 / 30e3
    carried = np.mean(force > 0) * period_us
    assert mine == pytest.approx(carried, abs=period_us / 367)
    vx, tc = veda_curve("AMS_Ex2", "tcontact")
    assert tc[(vx > 12) & (vx < 18)].mean() > mine + 0.05
    sub = (x > 2) & (x < 8)
    assert ex2.contact_time.values[sub].mean() * 1e6 < tc[(vx > 2) & (vx < 8)].mean() - 0.2


def test_ex2_noise_scatter_is_veda_like(ex2):
    """80 dB at 367 values per cycle: the scatter of the Fourier amplitude and the
    topography on the flat substrate within a factor 2 of VEDA's (one realisation each)."""
    x = ex2.x.values * NM
    for name, var in (("Amp", "amplitude"), ("Topog", "topography")):
        vx, vy = veda_curve("AMS_Ex2", name)
        ratio = np.std(ex2[var].values[(x > 2) & (x < 8)] * NM) / np.std(vy[(vx > 2) & (vx < 8)])
        assert 0.5 < ratio < 2.0, (name, ratio)


@pytest.fixture(scope="module")
def ex3():
    return vedapy.run(vedapy.examples.load("am-scan-basic/3"))


def test_ex3_regimes_and_the_viscous_step_match_veda(ex3):
    """Manual III B 3 with VEDA's example file (setpoint 0.95, the feature's ad-hoc
    Kelvin-Voigt contact): attractive imaging before the step (phase 109 deg, mean force
    -0.032 nN, no contact), repulsive on the step and, bistable, after it on the same
    substrate (phase 73 deg), which then images 0.14 nm lower. Each region against VEDA:
    measured differences below 1 pm in topography, 0.01 deg in phase, 0.4 % in the forces,
    indentation, contact time and dissipation."""
    x = ex3.x.values * NM
    regions = {"before": (2, 8), "step": (12, 18), "after": (22, 28)}
    for name, var, scale, tol, rel in (
            ("Topog", "topography", NM, 0.005, None), ("Phase", "phase", 1.0, 0.05, None),
            ("Amp", "amplitude", NM, 0.003, None), ("MeanForce", "mean_force", NM, 2e-4, None),
            ("FPeakRep", "peak_force_repulsive", NM, 1e-6, 0.005),
            ("FPeakAtt", "peak_force_attractive", NM, None, 0.01),
            ("Indent", "indentation", NM, 1e-6, 0.005),
            ("tcontact", "contact_time", 1e6, 1e-6, 0.01),
            ("Pts", "dissipated_energy", EV_PER_J, 0.01, 0.01)):
        vx, vy = veda_curve("AMS_Ex3", name)
        m = interp_on(vx, x, ex3[var].values.squeeze() * scale)
        for region, (lo, hi) in regions.items():
            r = (vx > lo) & (vx < hi)
            assert m[r].mean() == pytest.approx(vy[r].mean(), abs=tol, rel=rel), (name, region)
    phase = {k: ex3.phase.values[(x > lo) & (x < hi)].mean() for k, (lo, hi) in regions.items()}
    assert phase["before"] > 100 and phase["step"] < 80 and phase["after"] < 80
    _lockin_within_its_ripple(ex3, "AMS_Ex3", list(regions.values()),
                              _ripple(12.35, 50e-6, 150e3), np.degrees(_ripple(1.0, 50e-6, 150e3)))


def test_ex3_impact_on_the_step_edge_matches_veda(ex3):
    """The tip runs into the 1 nm step before Z responds: one window of hard tapping on
    the viscous step (VEDA 59.7 nN, 7.67 eV per cycle, 0.363 nm). The extremes of the
    curves, which fall in the same window (VEDA labels a window by its end, vedapy by its
    middle)."""
    for name, var, scale in (("FPeakRep", "peak_force_repulsive", NM),
                             ("MeanForce", "mean_force", NM),
                             ("Pts", "dissipated_energy", EV_PER_J), ("Indent", "indentation", NM)):
        _, vy = veda_curve("AMS_Ex3", name)
        assert (ex3[var].values.squeeze() * scale).max() == pytest.approx(vy.max(), rel=0.02), name
    x = ex3.x.values * NM
    vx, vy = veda_curve("AMS_Ex3", "FPeakRep")
    window = float(x[1] - x[0])
    assert x[np.argmax(ex3.peak_force_repulsive.values)] == pytest.approx(
        vx[np.argmax(vy)] - 0.5 * window, abs=0.1 * window)


def test_ex3_noise_scatter_is_veda_like(ex3):
    """30 dB at 1000 values per cycle: the scatter on the flat substrate before the step
    within a factor 2 of VEDA's."""
    x = ex3.x.values * NM
    for name, var in (("Amp", "amplitude"), ("Topog", "topography"), ("Phase", "phase")):
        vx, vy = veda_curve("AMS_Ex3", name)
        scale = 1.0 if name == "Phase" else NM
        ratio = np.std(ex3[var].values[(x > 2) & (x < 8)] * scale) / np.std(vy[(vx > 2) & (vx < 8)])
        assert 0.5 < ratio < 2.0, (name, ratio)
