"""fm-approach/1 (manual III I 1, Si(111) Morse + van der Waals) against VEDA's own run of
it (veda-reference/FMAC_Ex1): frequency shift and drive amplitude against the minimum gap,
the loop's errors, its automatic gains against the ones VEDA reports, and the loop's
failures (a loop that does not lock, inputs that cannot work)."""
import math

import numpy as np
import pytest

import vedapy
from tests.conftest import interp_on, veda_curve, example_config
from vedapy.config.errors import ConfigError

# VEDA's "Misc internal values" of FMAC_Ex1 (output_string_Misc.txt)
VEDA_GAINS = {"pll_proportional_gain": 0.34633e-1, "pll_integral_gain": 0.50125e-3,
              "amplitude_proportional_gain": 0.20780e4, "amplitude_integral_gain": 0.30075e2}


def config(**sections):
    return example_config("fm-approach/1", **sections)


@pytest.fixture(scope="module")
def ex1():
    """The example at its real parameters (2 nm/s, 180,000 cycles; ~10 s)."""
    return vedapy.run(config())


def test_frequency_shift_matches_veda(ex1):
    """df/f0 against the minimum gap: within 1.5% of VEDA's where the gap is >= 0.2 nm
    (the attractive branch down to the bottom of the well: it differs by <= 0.7% there),
    and within 5% of the curve's range everywhere, including the steep repulsive end
    where a gap difference of 1 pm moves df/f0 by 3e-5."""
    x, ref = veda_curve("FMAC_Ex1", "DriveFreq")
    got = interp_on(x, ex1.min_gap.values * 1e9, ex1.frequency_shift_normalized.values)
    inside = (x > ex1.min_gap.values.min() * 1e9) & (x < ex1.min_gap.values.max() * 1e9)
    far = inside & (x >= 0.2)
    assert np.all(np.abs(got[far] - ref[far]) <= 0.015 * np.abs(ref[far]))
    assert np.max(np.abs(got[inside] - ref[inside])) < 0.05 * np.ptp(ref[inside])
    # the manual's finding: the minimum (the Morse well) near 0.23 nm, the zero crossing near 0.14 nm
    mg, dfn = ex1.min_gap.values * 1e9, ex1.frequency_shift_normalized.values
    assert abs(mg[np.argmin(dfn)] - 0.2321) < 0.02
    assert dfn.min() == pytest.approx(-1.2864e-3, rel=0.01)
    cross = mg[np.flatnonzero((dfn[:-1] < 0) & (dfn[1:] >= 0))]
    assert cross.size == 1 and abs(cross[0] - 0.13838) < 0.005
    # Hz and the normalised shift agree
    np.testing.assert_allclose(ex1.frequency_shift.values, dfn * 150e3, rtol=1e-12)


def test_drive_amplitude_matches_veda(ex1):
    """The drive amplitude (apparent dissipation) within 5e-4 of VEDA's (its range 0.011):
    ~1.0015 far away, the dip where the shift falls fastest and the rise at the repulsive end."""
    x, ref = veda_curve("FMAC_Ex1", "DriveAmp")
    got = interp_on(x, ex1.min_gap.values * 1e9, ex1.drive_amplitude.values)
    inside = (x > ex1.min_gap.values.min() * 1e9) & (x < ex1.min_gap.values.max() * 1e9)
    assert np.max(np.abs(got[inside] - ref[inside])) < 5e-4


def test_loop_holds_amplitude_and_phase(ex1):
    """Manual III I 1: the phase constant to ~0.1 deg, the amplitude to 0.1%."""
    assert np.max(np.abs(ex1.phase_error.values)) < 0.05
    assert np.max(np.abs(ex1.amplitude_error.values)) < 1e-3 * 7e-9
    assert np.max(np.abs(ex1.lockin_amplitude.values / 7e-9 - 1)) < 1e-3
    assert ex1.attrs["lock_phase_error_deg"] < 0.01 and ex1.attrs["lock_amplitude_error"] < 1e-4
    # the forces of a conservative model: peak attraction at the bottom of the Morse well,
    # where the tip's turning point is the force's extremum (min gap >= 0.3 nm: located
    # there, as a zero of the gap rate). Closer, the tip passes through the well and the
    # extremum lies where the force's gradient vanishes, mid-step: the monitors sample it
    # at the steps' ends only (up to 5 % low: a known limitation of smooth models' peak
    # attraction, not located)
    x, ref = veda_curve("FMAC_Ex1", "FPeakAtt")
    got = interp_on(x, ex1.min_gap.values * 1e9, ex1.peak_force_attractive.values * 1e9)
    inside = (x > max(0.3, ex1.min_gap.values.min() * 1e9)) & (x < ex1.min_gap.values.max() * 1e9)
    assert np.max(np.abs(got[inside] - ref[inside])) < 3e-3
    deep = (x > ex1.min_gap.values.min() * 1e9) & (x < 0.3)
    assert np.all(got[deep] >= ref[deep] - 1e-3) and np.all(got[deep] <= 0.94 * ref[deep])


def test_auto_gains_are_veda_s(ex1):
    """Ziegler-Nichols on the envelope model: VEDA's gains to 0.3% (VEDA finds the -180 deg
    frequency by a bisection stopped at 1e-3)."""
    for key, veda in VEDA_GAINS.items():
        assert ex1.attrs[key] == pytest.approx(veda, rel=3e-3), key
    assert ex1.attrs["phase_setpoint_deg"] == pytest.approx(90.0, abs=1e-9)


def test_gains_overridable():
    from vedapy.tools.base import TOOLS
    from vedapy.tools.common import cantilever_and_drive
    from vedapy.tools.fm_approach import fm_loop
    cfg = TOOLS.get("fm-approach").parse(config(fm={"pll_integral_gain": 0.002}))
    gains, _, attrs = fm_loop(cfg, *cantilever_and_drive(cfg.cantilever, cfg.excitation))
    assert gains.pll_integral == 0.002 and attrs["pll_integral_gain"] == 0.002
    assert attrs["gains_auto"] == ["pll_proportional_gain", "amplitude_proportional_gain",
                                   "amplitude_integral_gain"]
    assert gains.pll_proportional == pytest.approx(VEDA_GAINS["pll_proportional_gain"], rel=3e-3)


def test_loop_that_does_not_lock_stops():
    """A PLL gain 60x the automatic one makes the loop oscillate: a clear error."""
    cfg = config(fm={"pll_proportional_gain": 2.0, "pll_integral_gain": 0.05},
                 approach={"velocity": "2000 nm/s"}, simulation={"transient_cycles": 1000, "points": 10})
    with pytest.raises(ConfigError, match="FM loop (did not lock|lost the resonance).*lower the gains"):
        vedapy.run(cfg)


@pytest.mark.parametrize("section,values,match", [
    ("lockin", {"time_constant": "5 us"}, r"lockin.time_constant = 5 us is out of range.*below the drive frequency"),
    ("lockin", {"order": 1}, r"1st-order lock-in never does"),
    ("fm", {"sampling_frequency": "0.01 MHz"}, r"fm.sampling_frequency = 0.01 MHz is out of range"),
    ("fm", {"pll_proportional_gain": -1}, r"pll_proportional_gain"),
])
def test_bad_input(section, values, match):
    with pytest.raises((ConfigError, ValueError), match=match):
        vedapy.run(config(**{section: values}))


@pytest.fixture(scope="module")
def ex2():
    """fm-approach/2 at its real parameters (two modes, Q = 3 and 4; 5000 cycles, ~6 s)."""
    return vedapy.run(vedapy.examples.load("fm-approach/2"))


def test_example2_in_liquid_matches_veda(ex2):
    """FMAC_Ex2 (mica in liquid, Hertz + hydration + viscous solvation): the PLL's frequency
    rises by 40 %, yet the points stay equally spaced in Z to the end, as VEDA's (windows of
    whole cycles lasting a fixed time), and df/f0, the drive amplitude and the peak force
    follow VEDA's curves (measured: df/f0 within 0.9 % of its value or 3e-4, the drive
    within 0.7 %, the peak force within 0.6 %, down to Z = 0.6 nm; at the last 0.1 nm the
    steep repulsion turns any lag of the loops into a few per cent)."""
    z = ex2.z.values * 1e9
    assert abs(z[0] - 2.99875) < 0.003 and abs(z[-1] - 0.50125) < 0.003   # (window middles)
    assert np.allclose(np.diff(z), np.diff(z).mean(), rtol=0.1)     # (whole cycles: 5-7 a window)
    half = 0.5 * abs(z[1] - z[0])                 # VEDA's Z: a window's end
    at = (z > 0.6)
    for curve, var, scale, rtol, atol in [("DriveFreq", "frequency_shift_normalized", 1.0, 0.015, 5e-4),
                                          ("DriveAmp", "drive_amplitude", 1.0, 0.01, 0.0),
                                          ("FPeakRep", "peak_force_repulsive", 1e9, 0.01, 2e-4)]:
        x, y = veda_curve("FMAC_Ex2", curve)
        ref = interp_on(z, x + half, y)
        got = ex2[var].values * scale
        assert np.all(np.abs(got - ref)[at] <= rtol * np.abs(ref[at]) + atol), curve
    # the dissipation channel: the drive rises with the viscous solvation damping (x 2.1)
    assert ex2.drive_amplitude.values[-1] > 2.0 and ex2.attrs["stiffnesses_n_per_m"][1] == pytest.approx(23.564, rel=1e-4)
