"""Bimodal output windows hold a whole number of periods of both drives (the winding
number of f2/f1), or the result says how much of a period each window cuts."""
import numpy as np
import pytest

import vedapy
from vedapy.tools.common import drive_leakage, window_cycles


def free_air(frequency_2="2275 kHz", velocity="16666.667 nm/s"):
    """A bimodal approach from 200 to 190 nm over a hard sample: the tip never comes near
    it, so every point is the free oscillation. At 16,667 nm/s VEDA's rule gives windows of
    21 drive-1 cycles, 136.5 periods of drive 2 for f2/f1 = 6.5."""
    return vedapy.run({
        "tool": "am-approach-advanced",
        "cantilever": {"modes": 2, "k": ["30 N/m", "1200 N/m"], "Q": [400, 1200],
                       "f": ["350 kHz", "2275 kHz"]},
        "excitation": {"source": "magnetic-lorentz", "frequency": ["350 kHz", frequency_2],
                       "free_amplitude": ["20 nm", "1.17 nm"]},
        "approach": {"z_start": "200 nm", "z_end": "190 nm", "velocity": velocity},
        "sample": {"model": "hertz"},
        "simulation": {"points": 10, "transient_cycles": 3000}})


def test_free_air_second_drive_is_flat():
    """Before: windows of 21 cycles, phase_2 alternating between -90.74 and -89.30 deg."""
    ds = free_air()
    assert ds.attrs["cycles_per_point"] == 22                 # even: 143 periods of drive 2
    assert ds.attrs["drive_2_periods_per_point"] == pytest.approx(143.0, abs=1e-9)
    assert ds.attrs["drive_2_leakage_periods"] == pytest.approx(0.0, abs=1e-9)
    assert np.ptp(ds.phase_2.values) < 0.01
    # the free amplitude of the second drive (measured 6e-7 off: the integrator's rtol 1e-8
    # on the 17 times smaller second signal)
    assert np.allclose(ds.amplitude_2.values, 1.17e-9, rtol=1e-5)
    assert np.ptp(ds.phase.values) < 0.01 and np.allclose(ds.amplitude.values, 20e-9, rtol=1e-5)


def test_ratio_without_a_small_winding_number_reports_its_leakage():
    """f2/f1 = 2271.3 / 350 = 22713/3500: whole windows would need 3500 cycles, far more
    than twice VEDA's 21; the window in [21, 42] that cuts drive 2 least is used and its
    leakage reported."""
    freqs = [350e3, 2271.3e3]
    ds = free_air(frequency_2="2271.3 kHz")
    n = ds.attrs["cycles_per_point"]
    assert 21 <= n <= 42
    leak = ds.attrs["drive_2_leakage_periods"]
    assert leak == pytest.approx(float(drive_leakage(n, freqs)[0, 0]), abs=1e-9)
    others = np.abs(drive_leakage(np.arange(21, 43), freqs)[0])
    assert abs(leak) == pytest.approx(others.min(), abs=1e-12) and abs(leak) > 1e-3
    assert ds.attrs["drive_2_periods_per_point"] == pytest.approx(n * 2271.3 / 350, rel=1e-12)


@pytest.mark.parametrize("base, freqs, expected", [
    (21, [350e3, 2275e3], 22),          # 6.5 = 13/2: the next even number
    (175, [350e3, 2275e3], 176),
    (1, [1.0, 6.5], 2),                 # the window may double
    (10, [4.0, 25.0], 12),              # 6.25 = 25/4: the next multiple of 4
    (10, [9.3e3, 72e3], 12),            # 240/31: no multiple of 31 in [10, 20]; 12 cuts 0.097
    (7, [350e3], 7),                    # one drive: VEDA's window
])
def test_window_cycles(base, freqs, expected):
    assert window_cycles(base, freqs) == expected


def test_am_approach_advanced_4_windows_are_whole():
    """The manual's bimodal example 4 (2275 / 350 kHz) gets whole windows."""
    cfg = vedapy.examples.load("am-approach-advanced/4")
    cfg["approach"].update(z_start="19.5 nm", z_end="19.4 nm")
    cfg["simulation"]["points"] = 3
    cfg["output"]["time_histories"] = {"amplitude_ratios": []}
    ds = vedapy.run(cfg)
    assert ds.attrs["cycles_per_point"] % 2 == 0 and ds.attrs["drive_2_leakage_periods"] == 0.0
