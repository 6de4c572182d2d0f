"""frequency-sweep examples 1-3 (manual III F) against VEDA's own curves
(veda-reference/FreqSweep_*), and the manual's findings: the softening-then-hardening
backbone of the free-amplitude series, the modulus series, the sweep up vs down.

VEDA's windows: through a missing 1/(2 pi) in its cycle count (docs/veda-algorithms.md
3.17) VEDA's sweeps of 4400 cycles at 1000 points use windows of 28 cycles (157 points),
and it labels each with the frequency at its end. The comparisons run vedapy with
simulation.points = 158, whose windows are the same 28 cycles, and read VEDA's curve half
a window (14 cycles, 3.18 Hz on these 10 kHz/s sweeps) lower.
"""
import numpy as np
import pytest

import vedapy
from tests.conftest import interp_on, veda_curve, veda_json

SWEEP_RATE = 1e3 / 0.1                       # Hz/s, examples 1-3
HALF_WINDOW_HZ = 14 / 44e3 * SWEEP_RATE      # VEDA's label: the end of its 28-cycle window
VEDA_POINTS = {"simulation": {"points": 158}}
EV = 1.0 / 1.602176634e-19


def sweep(name, **sections):
    cfg = vedapy.examples.load(name)
    for sec, values in sections.items():
        cfg.setdefault(sec, {}).update(values)
    return vedapy.run(cfg)


def against_veda(ds, folder, curve, var, scale, skip_hz=0.0):
    """(vedapy, VEDA) on VEDA's frequencies, half a VEDA window lower; points within
    `skip_hz` of the first are left out."""
    x, y = veda_curve(folder, curve)
    f = x * 1e3 - HALF_WINDOW_HZ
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
