"""am-approach-advanced examples 1-5 (manual III C): headline findings, and VEDA's curves."""
import numpy as np
import pytest

from tests.conftest import interp_on, veda_curve, run_example as run



def at_ratio(ds, var, ratio):
    """Value of `var` at the first point where A/A0 falls below `ratio`."""
    i = int(np.argmax(ds.amplitude_ratio.values < ratio))
    return float(np.asarray(ds[var].values)[i] if ds[var].ndim == 1 else ds[var].values[i, 0])


@pytest.fixture(scope="module")
def ex1():
    return run("am-approach-advanced/1")


def impacts_per_cycle(force, samples_per_cycle):
    """Contact episodes (force rising above 1% of its peak) per cycle of a history."""
    on = force > 0.01 * np.nanmax(force)
    starts = np.count_nonzero(on[1:] & ~on[:-1])
    return starts / (len(force) / samples_per_cycle)


def test_ex1_single_double_triple_impacts(ex1):
    """Histories at A/A0 = 0.95, 0.9, 0.5 show 1, 2 and 3 impacts per period (manual fig. 39)."""
    assert list(ex1.history_requested_ratio.values) == [0.95, 0.9, 0.5]
    # each labelled with the A/A0 of its own cycles, just past the requested one
    assert np.all(ex1.history_amplitude_ratio.values < [0.95, 0.9, 0.5])
    assert np.all(ex1.history_amplitude_ratio.values > [0.94, 0.89, 0.49])
    counts = [impacts_per_cycle(ex1.force.values[j], 1000) for j in range(3)]
    assert counts == pytest.approx([1, 2, 3], abs=0.5)
    # the per-point impact count steps up through grazing points (G1, G2, ...)
    imp = np.round(ex1.impacts.values)
    assert {1.0, 2.0, 3.0} <= set(imp)


def test_ex1_matches_veda(ex1):
    for curve, var, scale, tol in [("Amp", "amplitude", 1e9, 1e-4), ("Phase", "phase", 1, 5e-3),
                                   ("LockinR", "lockin_amplitude", 1e9, 1e-3),
                                   ("NumImpact", "impacts", 1, 1e-6),
                                   ("MeanForce", "mean_force", 1e9, 1e-3)]:
        x, y = veda_curve("AMAC_adv_Ex1", curve)
        got = ex1[var].values * scale
        assert got.shape == y.shape, curve   # same output windows as VEDA (7 cycles each)
        # exact integrals vs VEDA's sums of 1000 samples per cycle; lock-in: VEDA's Euler filter
        assert np.max(np.abs(got - y)) < tol, curve


def test_ex2_bimodal_second_mode_responds_in_liquid():
    ds = run("am-approach-advanced/2")
    a2 = ds.lockin_amplitude_2.values * 1e9
    assert a2[0] == pytest.approx(1.0, rel=0.02)          # free second-mode amplitude
    assert a2.min() < 0.7                                  # the sample damps mode 2
    _, veda_a2 = veda_curve("AMAC_adv_Ex2", "LockinAmp2")
    assert a2.min() == pytest.approx(veda_a2.min(), abs=0.01)
    x, y = veda_curve("AMAC_adv_Ex2", "LockinR")
    # VEDA samples its lock-in at non-integer cycles (its bimodal windows): the 2w ripple of
    # the 500 us filter differs point to point; compare the median
    ref = interp_on(ds.z.values * 1e9, x + 0.5 * 9302 / 1000 * 20 / 9300, y)
    assert np.median(np.abs(ds.lockin_amplitude.values * 1e9 - ref)) < 0.2


def test_ex3_seventh_harmonic_contrast():
    """Internal resonance: the 7th harmonic (mode 2 = 7 x f1) differs strongly between
    1 and 5 GPa samples at the same A/A0 (manual III C 3)."""
    a7 = {}
    for e in ("1 GPa", "5 GPa"):
        ds = run("am-approach-advanced/3", approach={"z_start": "19.5 nm", "z_end": "17 nm"},
                 simulation={"points": 10}, sample={"youngs_modulus": e},
                 output={"time_histories": {"amplitude_ratios": [], "cycles": 2}})
        a7[e] = at_ratio(ds, "harmonic_amplitude", 0.92)
    assert a7["5 GPa"] > 1.2 * a7["1 GPa"] > 0


def test_ex4_bimodal_phase_contrast():
    """The second drive's phase separates 1 and 5 GPa far more than the first's (III C 4)."""
    ph1, ph2 = {}, {}
    for e in ("1 GPa", "5 GPa"):
        ds = run("am-approach-advanced/4", approach={"z_start": "19.5 nm", "z_end": "17 nm"},
                 simulation={"points": 10}, sample={"youngs_modulus": e},
                 output={"time_histories": {"amplitude_ratios": [], "cycles": 2}})
        ph1[e] = at_ratio(ds, "phase", 0.92)
        ph2[e] = at_ratio(ds, "phase_2", 0.92)
    assert abs(ph2["5 GPa"] - ph2["1 GPa"]) > 5.0
    assert abs(ph1["5 GPa"] - ph1["1 GPa"]) < 3.0


def test_ex5_hamaker_contrast_in_second_mode_phase():
    """On a 1 kPa sample the second-mode (lock-in) phase separates H = 4e-20 J from 9e-20 J
    (manual III C 5); both runs follow VEDA's own curves."""
    phase2 = {}
    for h, folder in (("4e-20 J", "AMAC_adv_Ex5"), ("9e-20 J", "AMAC_adv_Ex5_H9e-20")):
        ds = run("am-approach-advanced/5", sample={"hamaker": h})
        phase2[h] = at_ratio(ds, "lockin_phase_2", 0.8)
        x, y = veda_curve(folder, "LockinR")
        z = ds.z.values * 1e9
        away = (z > 3.0)   # the last nanometres: snap into the 1 kPa sample
        ref = interp_on(z, x + 0.5 * 9267 / 1000 * 100 / 48900, y)
        assert np.max(np.abs(ds.lockin_amplitude.values * 1e9 - ref)[away]) < 0.15
    assert abs(phase2["9e-20 J"] - phase2["4e-20 J"]) > 5.0


def test_poincare_sections_of_a_period_one_orbit():
    """In a period-1 single-impact regime the stroboscopic section is a slowly drifting
    point: its cycle-to-cycle change is the Z step per cycle (v / f_d); every cycle has an
    impact, at a drive phase that drifts smoothly with Z, with the tip moving towards the sample."""
    ds = run("am-approach-advanced/1", approach={"z_start": "9.6 nm", "z_end": "9.3 nm"},
             simulation={"points": 5},
             output={"poincare": True, "time_histories": {"amplitude_ratios": []}})
    step = np.diff(ds.strobe_gap.values[-100:])
    assert np.allclose(step, -20e-9 / 9.3e3, rtol=0.2)
    assert np.all(np.isfinite(ds.impact_phase.values[-100:]))
    assert np.max(np.abs(np.diff(ds.impact_phase.values[-100:]))) < 0.1   # drifts with Z only
    assert np.all(ds.impact_velocity.values[-100:] < 0)
