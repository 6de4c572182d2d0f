"""am-approach-basic examples 1-3 (manual III A), shortened in Z, headline findings asserted,
and compared with VEDA's own curves (veda-reference/AMAC_EX1) where they overlap."""
import numpy as np
import pytest

import vedapy
from tests.conftest import interp_on, veda_curve, run_example as approach

HALF_WINDOW_NM = 123 * 200.0 / 350e3 / 2   # VEDA reports Z at the end of a 123-cycle window



@pytest.fixture(scope="module")
def ex1():
    """Example 1 from Z = 29 to 25.5 nm (VEDA's speed and windows of 123 cycles)."""
    return approach("am-approach-basic/1", approach={"z_start": "29.3 nm", "z_end": "25.5 nm"},
                    simulation={"points": 54})


def test_ex1_attractive_to_repulsive_jump_near_27_nm(ex1):
    z = ex1.z.values * 1e9
    phase = ex1.phase.values
    i = int(np.argmax(np.abs(np.diff(phase))))
    z_jump = 0.5 * (z[i] + z[i + 1])
    assert abs(z_jump - 27.0) < 1.0                     # the manual: "around Z = 27 nm"
    assert abs(z_jump - (27.444 + HALF_WINDOW_NM)) < 0.15  # VEDA's own run (window midpoint)
    assert phase[i] > 90 > phase[i + 1]                 # attractive -> repulsive regime
    mf = ex1.mean_force.values
    # mean force changes sign at the jump (the window holding the jump is mixed)
    assert mf[i - 1] < 0 < mf[i + 2]
    k = int(np.argmax((mf[:-1] < 0) & (mf[1:] > 0)))
    assert abs(k - i) <= 1
    assert ex1.amplitude.values[i + 1] > ex1.amplitude.values[i]


def test_ex1_matches_veda_curves_outside_the_jump(ex1):
    z = ex1.z.values * 1e9
    # outside the jump, and after the first 0.5 nm: the shortened run starts at rest, and the
    # lag of the state behind the moving Z (~Q cycles = 0.23 nm) builds up over that distance
    away = (np.abs(z - 27.45) > 0.5) & (z < z[0] - 0.5)
    for curve, var, scale, tol in [("Amp", "amplitude", 1e9, 2e-3), ("Phase", "phase", 1, 5e-3),
                                   ("MeanForce", "mean_force", 1e9, 5e-3),
                                   ("FPeakRep", "peak_force_repulsive", 1e9, 0.05),
                                   ("Indent", "indentation", 1e9, 5e-3)]:
        x, y = veda_curve("AMAC_EX1", curve)
        ref = interp_on(z, x + HALF_WINDOW_NM, y)
        got = ex1[var].values * scale
        # VEDA samples 400 points per cycle (peak force) and sums rectangles; vedapy's
        # values are exact integrals/extrema: the tolerances are VEDA's own resolution
        assert np.max(np.abs(got - ref)[away]) < tol + 1e-3 * np.abs(ref[away]).max(), curve


def test_ex1_time_history_at_055():
    ds = approach("am-approach-basic/1", approach={"z_start": "16 nm", "z_end": "13.5 nm"},
                  simulation={"points": 20, "transient_cycles": 400})
    assert ds.sizes["history"] == 1
    assert ds.history_requested_ratio.values[0] == 0.55
    # labelled with the A/A0 of its own cycles: just past 0.55, within a window's step
    actual = float(ds.history_amplitude_ratio[0])
    step = np.max(np.abs(np.diff(ds.amplitude_ratio.values)))
    assert 0.55 - 2 * step < actual < 0.55
    force = ds.force.values[0]
    assert ds.sizes["time"] == 5 * 400
    assert np.nanmax(force) > 15e-9                    # repulsive impacts of ~19 nN
    f_ad = -7.1e-20 * 20e-9 / (6 * 0.164e-9**2)        # DMT adhesion H R / (6 a0^2)
    assert np.nanmin(force) == pytest.approx(f_ad, rel=0.03)  # sampled, 400 per cycle
    # the per-point peak attractive force is the exact extremum: the DMT adhesion
    assert np.allclose(ds.peak_force_attractive.values, f_ad, rtol=1e-9)


def test_ex2_retract_hysteresis():
    """Retracting from the repulsive regime, the jump back to the attractive regime happens
    further out than the approach jump (manual III A 2: hysteresis for 27 < Z < 30 nm)."""
    ds = approach("am-approach-basic/2", approach={"z_start": "24 nm", "z_end": "30.5 nm"},
                  simulation={"points": 60, "points_per_cycle": 400})
    z = ds.z.values * 1e9
    mf = ds.mean_force.values
    i = int(np.argmax((mf[:-1] > 0) & (mf[1:] < 0)))
    z_release = 0.5 * (z[i] + z[i + 1])
    assert z_release > 27.444 + 0.5                     # beyond the approach jump
    assert abs(z_release - (28.57 - HALF_WINDOW_NM)) < 0.3   # VEDA's retract curve
    assert np.all(ds.phase.values[z < 27.0] < 90)


def test_ex3_kelvin_voigt_shifts_phase_and_dissipates():
    sections = dict(approach={"z_start": "44 nm", "z_end": "40 nm"}, simulation={"points": 5})
    ve = approach("am-approach-basic/3", **sections)
    el_cfg = vedapy.examples.load("am-approach-basic/3")
    del el_cfg["sample"]["viscoelastic"]
    for sec, values in sections.items():
        el_cfg[sec].update(values)
    el = vedapy.run(el_cfg)
    # amplitude barely changes, phase shifts, energy is dissipated, peak force rises
    assert np.max(np.abs(ve.amplitude.values / el.amplitude.values - 1)) < 0.02
    assert np.min(np.abs(ve.phase.values - el.phase.values)) > 1.0
    assert np.all(ve.dissipated_energy.values > 1e-19)      # > 0.6 eV per cycle
    assert np.all(np.abs(el.dissipated_energy.values) < 1e-21)
    assert np.all(ve.peak_force_repulsive.values > el.peak_force_repulsive.values)



def test_ex3_contact_time_is_vedas_time_below_the_surface():
    """VEDA's contact time is the time with d < a0, counted on a Kelvin-Voigt sample also
    while the relaxing surface lags behind the withdrawing tip and pushes on it no more
    (the detached branch). Against AMAC_EX3 near Z = 55 nm: within 2 % (measured 0.3 %
    over the whole curve; counting only the pushing branches gave 0.42 against 0.68 us)."""
    ds = approach("am-approach-basic/3", approach={"z_start": "57 nm", "z_end": "53 nm"},
                  simulation={"points": 3})
    z, t_veda = veda_curve("AMAC_EX3", "tcontact")
    order = np.argsort(z)
    want = np.interp(ds.z.values * 1e9, z[order], t_veda[order])
    assert np.all(want > 0.6)
    np.testing.assert_allclose(ds.contact_time.values * 1e6, want, rtol=0.02)

EX3_RELAXING = {
    "three-element": {"model": "three-element", "modulus_2": "1 GPa", "viscosity": "500 Pa s"},
    "three-element-tau": {"model": "three-element", "relaxed_modulus": "0.5 GPa",
                          "relaxation_time": "1 us"},
    "prony": {"model": "prony", "moduli": ["0.5 GPa", "0.3 GPa", "0.2 GPa"],
              "relaxation_times": ["0.1 us", "1 us", "10 us"]},
    "maxwell": {"model": "maxwell", "viscosity": "1000 Pa s"},
    "maxwell-continuous": {"model": "maxwell", "viscosity": "1000 Pa s", "history": "continuous"},
}


@pytest.mark.parametrize("name", sorted(EX3_RELAXING))
def test_ex3_with_every_relaxing_model(name):
    """am-approach-basic/3 with each relaxing sample instead of Kelvin-Voigt (the window
    of the Kelvin-Voigt test; the run starts inside the free amplitude, so the first
    taps indent deeply: the mesh covers 40 nm). The solids (measured: 0.3-0.5 % in
    amplitude, 0.6-1.8 deg, 11-18 eV per cycle) barely change the amplitude, shift the
    phase and dissipate, and so does the Maxwell fluid with VEDA's per-contact history
    (each tap meets an undeformed surface); with its continuous history the fluid yields
    to the tip, which swings wider and pushes less."""
    sections = dict(approach={"z_start": "44 nm", "z_end": "40 nm"}, simulation={"points": 5})
    el_cfg = vedapy.examples.load("am-approach-basic/3")
    del el_cfg["sample"]["viscoelastic"]
    for sec, values in sections.items():
        el_cfg[sec].update(values)
    el = vedapy.run(el_cfg)
    cfg = vedapy.examples.load("am-approach-basic/3")
    cfg["sample"]["viscoelastic"] = dict(EX3_RELAXING[name], max_indentation="40 nm")
    for sec, values in sections.items():
        cfg[sec].update(values)
    ve = vedapy.run(cfg)
    ratio = ve.amplitude.values / el.amplitude.values
    if name == "maxwell-continuous":
        assert np.all(ratio > 1.2)
        assert np.all(ve.peak_force_repulsive.values < 0.5 * el.peak_force_repulsive.values)
        return
    assert np.max(np.abs(ratio - 1)) < 0.02
    assert np.min(np.abs(ve.phase.values - el.phase.values)) > 0.3
    assert np.all(ve.dissipated_energy.values > 5 * 1.602e-19)
