"""Time histories of an AM scan (am-scan-basic/2, manual III B 2) against VEDA's own history
of that example (x = 15 nm, 5 cycles of 367 samples, on the less viscous feature) and
against the scan's points at the same x, on the substrate (5 nm) and on the feature.

VEDA starts its history at the first integration step past x, vedapy at the first drive
cycle at or after x: the two start at different drive phases, so the comparisons are of
what does not depend on the phase (extremes, means, the first harmonic). The scan itself
differs from VEDA's by 0.009 nm in indentation and 0.01 nm in topography at 15 nm (the
per-point comparison of this example): the histories show the same differences, no more.
"""
import math

import numpy as np
import pytest

import vedapy
from tests.conftest import interp_on, veda_curve

NM = 1e9
A0 = 30e-9
SPP = 367


@pytest.fixture(scope="module")
def ex2():
    cfg = vedapy.examples.load("am-scan-basic/2")
    assert cfg["output"]["time_histories"] == {"x": ["15 nm"], "cycles": 5}     # VEDA's request
    cfg["output"]["time_histories"]["x"] = ["5 nm", "15 nm"]                    # and one on the substrate
    return vedapy.run(cfg)


def _middle(ds, j) -> float:
    """The x [m] at the middle of history j."""
    duration = ds.sizes["time"] * float(ds.time[1])
    return float(ds.history_x[j]) + 0.5 * duration * ds.attrs["scan_speed_m_per_s"]


def test_history_at_15_nm_matches_veda(ex2):
    j = 1
    assert 0.0 <= float(ex2.history_x[j]) - 15e-9 < ex2.attrs["scan_speed_m_per_s"] / 30e3   # a cycle
    _, gap = veda_curve("AMS_Ex2", "gap1")
    _, force = veda_curve("AMS_Ex2", "Fts1")
    _, q = veda_curve("AMS_Ex2", "eig11")
    _, topo = veda_curve("AMS_Ex2", "Topo1")
    assert gap.size == ex2.sizes["time"] == 5 * SPP
    mine_gap, mine_force = ex2.gap.values[j] * NM, ex2.force.values[j] * NM
    mine_q = ex2.mode_displacement.values[j, 0] * NM
    # the deepest indentation (VEDA 1.6333 nm, vedapy 1.6239 nm: the scans' own 0.009 nm)
    assert mine_gap.min() == pytest.approx(gap.min(), abs=0.015)
    assert mine_gap.max() == pytest.approx(gap.max(), abs=0.02)
    assert mine_force.max() == pytest.approx(force.max(), rel=1e-3)           # peak force 0.490 nN
    assert mine_force.mean() == pytest.approx(force.mean(), rel=5e-3)         # mean force 0.031 nN
    assert mine_q.min() == pytest.approx(q.min(), abs=2e-3)                   # -27.004 nm
    assert mine_q.max() == pytest.approx(q.max(), abs=2e-3)                   # 27.016 nm
    theta = 2 * math.pi * np.arange(q.size) / SPP           # (VEDA's: whole cycles from its start)
    veda_amp = 2 * abs(np.sum(q * np.exp(-1j * theta))) / q.size
    assert float(ex2.history_amplitude_ratio[j]) * A0 * NM == pytest.approx(veda_amp, abs=1e-3)   # 27.000
    # VEDA's "sample topography" history is its Z in units of A0 (not converted to nm):
    # times A0 it is its topography at 15 nm; vedapy's is in metres, its own topography there
    vx, vtopog = veda_curve("AMS_Ex2", "Topog")
    assert topo.mean() * A0 * NM == pytest.approx(interp_on([15.0], vx, vtopog)[0], abs=2e-4)
    middle = _middle(ex2, j)
    assert ex2.topography_history.values[j].mean() == pytest.approx(
        np.interp(middle, ex2.x.values, ex2.topography.values), abs=1e-12)
    assert ex2.topography_history.values[j].mean() * NM == pytest.approx(topo.mean() * A0 * NM, abs=0.015)


@pytest.mark.parametrize("j, where", [(0, "substrate"), (1, "feature")])
def test_history_agrees_with_the_scan_at_its_x(ex2, j, where):
    """Its A/A0 (Fourier over its 5 cycles) is the scan's amplitude ratio there: the
    controller holds it to 2e-6 and the 80 dB measurement noise, which is in the scan's
    Fourier integrals and not in the history's, moves a window's by about 3e-6; its sampled
    gap minimum is the scan's -indentation (= min_gap) to the sampling error of a minimum,
    1/2 A (pi/367)^2 = 1e-3 nm."""
    middle = _middle(ex2, j)
    x = ex2.x.values
    label = float(ex2.history_amplitude_ratio[j])
    assert label == pytest.approx(np.interp(middle, x, ex2.amplitude_ratio.values), abs=1e-5)
    assert label == pytest.approx(0.9, abs=1e-5)                            # the setpoint
    u = ex2.deflection.values[j]
    theta = 2 * math.pi * np.arange(u.size) / SPP
    assert 2 * abs(np.sum(u * np.exp(-1j * theta))) / u.size / A0 == pytest.approx(label, abs=1e-6)
    bound = 0.5 * 27e-9 * (math.pi / SPP) ** 2
    indentation = np.interp(middle, x, ex2.indentation.values)
    assert ex2.gap.values[j].min() == pytest.approx(-indentation, abs=bound)
    assert ex2.gap.values[j].min() == pytest.approx(np.interp(middle, x, ex2.min_gap.values), abs=bound)
    # (the scan's peak force of this viscoelastic sample is the largest at the integrator's
    # points, 8e-5 below the history's sampled maximum here)
    assert ex2.force.values[j].max() == pytest.approx(np.interp(middle, x, ex2.peak_force_repulsive.values),
                                                      rel=1e-3)
    # the feature is indented 0.26 nm deeper (the example's finding), in the histories too
    if where == "feature":
        assert ex2.gap.values[1].min() - ex2.gap.values[0].min() == pytest.approx(-0.26e-9, abs=0.01e-9)
