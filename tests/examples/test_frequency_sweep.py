"""frequency-sweep examples 1-3 (manual III F) against VEDA's own curves
(veda-reference/FreqSweep_*), and the manual's findings: the softening-then-hardening
backbone of the free-amplitude series, the modulus series, the sweep up vs down.

VEDA's windows: through a missing 1/(2 pi) in its cycle count (docs/veda-algorithms.md
3.15) VEDA's sweeps of 4400 cycles at 1000 points use windows of 28 cycles (157 points),
and it labels each with the frequency at its end. The comparisons run vedapy with
simulation.points = 158, whose windows are the same 28 cycles, and read VEDA's curve half
a window (14 cycles, 3.18 Hz on these 10 kHz/s sweeps) lower.
"""
import numpy as np
import pytest

from tests.conftest import interp_on, veda_curve, veda_json, run_example as sweep

SWEEP_RATE = 1e3 / 0.1                       # Hz/s, examples 1-3
HALF_WINDOW_HZ = 14 / 44e3 * SWEEP_RATE      # VEDA's label: the end of its 28-cycle window
VEDA_POINTS = {"simulation": {"points": 158}}
EV = 1.0 / 1.602176634e-19



def against_veda(ds, folder, curve, var, scale, skip_hz=0.0):
    """(vedapy, VEDA) on VEDA's frequencies, half a VEDA window back along the sweep;
    points within `skip_hz` of the first are left out."""
    x, y = veda_curve(folder, curve)
    f = x * 1e3 - (1.0 if ds.attrs["sweep"] == "up" else -1.0) * HALF_WINDOW_HZ
    keep = np.abs(f - f[0]) >= skip_hz
    got = interp_on(f, ds.frequency.values, ds[var].values * scale)
    return got[keep], y[keep], f[keep]


@pytest.fixture(scope="module")
def ex1():
    """Example 1 at its real parameters (4500 cycles), in VEDA's 28-cycle windows."""
    return sweep("frequency-sweep/1", **VEDA_POINTS)


def test_ex1_matches_veda(ex1):
    """VEDA's integrals are rectangle sums over 1000 samples per cycle; its lock-in is a
    forward-Euler filter at those samples. The tolerances below are 10-30x what the two
    differ by here, and 100x less than the features the examples are about."""
    for curve, var, scale, tol in [("Amp", "amplitude", 1e9, 0.01), ("Phase", "phase", 1, 0.01),
                                   ("LockinR", "lockin_amplitude", 1e9, 0.01),
                                   ("LockinPhase", "lockin_phase", 1, 0.01),
                                   ("MeanForce", "mean_force", 1e9, 5e-5),
                                   ("FPeakAtt", "peak_force_attractive", 1e9, 3e-3)]:
        got, ref, _ = against_veda(ex1, "FreqSweep_Ex1", curve, var, scale)
        assert np.max(np.abs(got - ref)) < tol, curve
    # a conservative model: no dissipation but the change of the interaction energy over a
    # window of a growing orbit (VEDA: the same, by the trapezoid rule), ~1e-5 eV
    got, ref, _ = against_veda(ex1, "FreqSweep_Ex1", "Pts", "dissipated_energy", EV)
    assert np.max(np.abs(got)) < 1e-4 and np.max(np.abs(ref)) < 1e-4


def test_ex1_nearly_linear_resonance(ex1):
    """A0 = 89.3 nm at Z = 90 nm: the tip stays 0.7 nm above the sample; the peak is the
    linear resonance (44 kHz, 90 deg), the mean force weakly attractive throughout."""
    amp = ex1.amplitude.values
    i = int(np.argmax(amp))
    assert abs(amp[i] * 1e9 - 89.33) < 0.01
    assert abs(ex1.frequency.values[i] - 44e3) < 10.0
    key = veda_json("FreqSweep_Ex1", "key_numbers.json")["Amp"]
    assert abs(amp[i] * 1e9 - key["peak_amp_nm"]) < 3e-3
    assert np.all(ex1.mean_force.values < 0)
    assert ex1.attrs["cycles_per_point"] == 28 and ex1.frequency.size == 157


def jump(ds):
    """(frequency before, after, amplitude before, after) of the largest amplitude step."""
    a, f = ds.amplitude.values, ds.frequency.values
    i = int(np.argmax(np.abs(np.diff(a))))
    return f[i], f[i + 1], a[i], a[i + 1]


def assert_matches_veda_but_the_jump(ds, folder):
    """Amplitude and phase on VEDA's curve within 0.01 nm and 0.01 deg, the mean force within
    1e-4 nN + 1e-3 of it (VEDA's rectangle sums over a tapping cycle), but in the two
    windows either side of the jump (there the same windows jump, and the part of the window
    past the jump decides its mean: within 0.05 nm, 0.1 deg, 3e-3 nN)."""
    fj = 0.5 * (jump(ds)[0] + jump(ds)[1])
    for curve, var, scale, tol, at_jump in [("Amp", "amplitude", 1e9, 0.01, 0.05),
                                            ("Phase", "phase", 1, 0.01, 0.1),
                                            ("MeanForce", "mean_force", 1e9, 1e-4, 3e-3)]:
        got, ref, f = against_veda(ds, folder, curve, var, scale)
        near = np.abs(f - fj) < 1.5 * 2 * HALF_WINDOW_HZ
        rel = 1e-3 * np.abs(ref) if curve == "MeanForce" else 0.0
        assert np.max((np.abs(got - ref) - rel)[~near]) < tol, curve
        assert np.max(np.abs(got - ref)[near]) < at_jump, curve
    x, y = veda_curve(folder, "Amp")
    k = int(np.argmax(np.abs(np.diff(y))))
    sign = 1.0 if ds.attrs["sweep"] == "up" else -1.0
    veda_jump = 0.5 * (x[k] + x[k + 1]) * 1e3 - sign * HALF_WINDOW_HZ
    assert abs(fj - veda_jump) < 0.1         # the same pair of windows (6.4 Hz apart)
    return fj


def test_ex1_free_amplitude_series_backbone():
    """Manual III F 1 (fig. 54): raising A0 from 89.3 nm moves the peak down in frequency
    (van der Waals softening) until 89.7 nm, then up (DMT hardening) past the linear peak
    by 90.0 nm; the mean force turns repulsive first at 90.0 nm (fig. 55). Each peak on
    VEDA's (backbone.json, its runs of the series) within one 6.4 Hz window, 0.01 nm."""
    backbone = {round(r["A0_nm"], 1): r for r in veda_json("FreqSweep_Ex1_A0_series", "backbone.json")}
    peaks = {}
    for a0 in (89.3, 89.5, 89.7, 89.9, 90.0, 90.2):
        ds = sweep("frequency-sweep/1", excitation={"free_amplitude": f"{a0} nm"}, **VEDA_POINTS)
        i = int(np.argmax(ds.amplitude.values))
        peaks[a0] = ds.frequency.values[i]
        ref = backbone[a0]
        assert abs(peaks[a0] + HALF_WINDOW_HZ - ref["f_at_peak_kHz"] * 1e3) < 6.5, a0
        assert abs(ds.amplitude.values[i] * 1e9 - ref["peak_amp_nm"]) < 0.01, a0
        repulsive = ds.mean_force.values.max() > 0
        assert repulsive == (a0 >= 90.0), a0
    assert peaks[89.3] > peaks[89.5] > peaks[89.7] < peaks[89.9] < peaks[90.0] < peaks[90.2]
    assert peaks[90.0] > peaks[89.3] + 20.0     # past the linear peak


def test_ex2_stiffer_samples_jump_further_right():
    """Manual III F 2 (fig. 57): the jump down moves right with the sample modulus; the
    5 and 25 GPa ends of the series against VEDA's runs."""
    f5 = assert_matches_veda_but_the_jump(sweep("frequency-sweep/2", **VEDA_POINTS), "FreqSweep_Ex2_E5")
    f25 = assert_matches_veda_but_the_jump(
        sweep("frequency-sweep/2", sample={"youngs_modulus": "25 GPa"}, **VEDA_POINTS), "FreqSweep_Ex2_E25")
    assert 43.85e3 < f5 < 43.95e3 and 44.4e3 < f25 < 44.46e3


def test_ex3_sweep_up_and_down_bistable():
    """Manual III F 3 (fig. 58): swept up, the repulsive (high) branch holds to 44.25 kHz
    and the amplitude jumps down; swept down, the amplitude follows the attractive (low)
    branch to about 44.0 kHz, where the mean force turns repulsive: at 44.2 kHz the two
    directions differ by 3.6 nm (bistability), each on VEDA's run of it."""
    down = sweep("frequency-sweep/3", **VEDA_POINTS)
    up = sweep("frequency-sweep/3", frequency_sweep={"start": "43.5 kHz", "stop": "44.5 kHz"}, **VEDA_POINTS)
    assert up.attrs["sweep"] == "up" and down.attrs["sweep"] == "down"
    f_up = assert_matches_veda_but_the_jump(up, "FreqSweep_Ex3_up")
    assert_matches_veda_but_the_jump(down, "FreqSweep_Ex3_down")
    assert jump(up)[3] < jump(up)[2] - 2e-9 and 44.2e3 < f_up < 44.3e3        # the jump down
    f_d, mf_d = down.frequency.values, down.mean_force.values
    turned = f_d[int(np.argmax(mf_d > 0))]                  # repulsive from here, in sweep order
    assert 43.98e3 < turned < 44.04e3
    at = lambda ds, var, f: np.interp(f, *(ds.frequency.values, ds[var].values) if ds.attrs["sweep"] == "up"  # noqa: E731
                                      else (ds.frequency.values[::-1], ds[var].values[::-1]))
    assert at(up, "amplitude", 44.2e3) - at(down, "amplitude", 44.2e3) > 3e-9
    assert at(up, "mean_force", 44.1e3) > 0 > at(down, "mean_force", 44.1e3)
