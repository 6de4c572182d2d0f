"""force-viewer/1 (manual III H 1, DMT): the closed form of eq. 8 at every sample, and
VEDA's own FtsGap / FtsGrad curves (veda-reference/ForceViewer_Ex1)."""
import math

import numpy as np
import pytest

import vedapy
from tests.conftest import interp_on, veda_curve

R, H, F_AD = 10e-9, 3.4e-20, 1.4167e-9          # Table V, Example 1
E_STAR = 1.0 / (0.91 / 130e9 + 0.91 / 1e9)      # eq. 5 (VEDA's Misc: 1.0905e9 Pa)
A0 = math.sqrt(H * R / (6 * F_AD))              # ~0.2 nm (VEDA's Misc: aDMT 0.2 nm)
C = H * R / 6
K = 4.0 / 3.0 * E_STAR * math.sqrt(R)
VEDA_STEP_NM = 5.9 / 1000                       # VEDA's sample spacing: d_i = 5 - 0.0059 i nm


def dmt(d):
    """Manual eq. 8 [N]."""
    d = np.asarray(d)
    return np.where(d > A0, -C / np.maximum(d, A0) ** 2,
                    -C / A0**2 + K * np.maximum(A0 - d, 0.0) ** 1.5)


def dmt_k(d):
    """k_int = -dF/dd of eq. 8 [N/m]: -H R / (3 d^3) above a0, 3/2 K sqrt(a0 - d) below."""
    d = np.asarray(d)
    return np.where(d > A0, -2 * C / np.maximum(d, A0) ** 3, 1.5 * K * np.sqrt(np.maximum(A0 - d, 0.0)))


def dmt_f3(d):
    """|F'''(d)| of eq. 8 [N/m^3] (bounds VEDA's centred-difference error)."""
    d = np.asarray(d)
    return np.where(d > A0, 24 * C / np.maximum(d, A0) ** 5,
                    0.375 * K / np.maximum(A0 - d, 1e-15) ** 1.5)


def run(**motion):
    cfg = vedapy.examples.load("force-viewer/1")
    cfg["motion"].update(motion)
    return vedapy.run(cfg)


@pytest.fixture(scope="module")
def ex1():
    return run()


@pytest.fixture(scope="module")
def on_veda_gaps():
    """1001 samples from 5 to -0.9 nm: exactly VEDA's gaps d_i = Z0 + i (Zf - Z0) / 1000."""
    return run(points=1001)


def test_example_file():
    text = vedapy.examples.text("force-viewer/1")
    assert text.startswith("# force-viewer/1: ")
    assert "Provenance" in text.splitlines()[1]
    cfg = vedapy.parse(vedapy.examples.load("force-viewer/1"))
    assert cfg.motion.gap_start == pytest.approx(5e-9) and cfg.motion.gap_end == pytest.approx(-0.9e-9)
    assert cfg.motion.points == 1000 and cfg.motion.program == "quasi-static"
    assert cfg.sample.params.a0() == pytest.approx(0.2e-9, rel=2e-5)   # VEDA's aDMT 0.2 nm


def test_layout_and_units(ex1):
    assert ex1.force.dims == ("gap",) and ex1.sizes["gap"] == 1000
    assert ex1.gap.values[0] == pytest.approx(5e-9) and ex1.gap.values[-1] == pytest.approx(-0.9e-9)
    assert set(ex1.direction.values) == {"approach"}
    assert np.all(ex1.gap_rate.values == 0.0)
    for name, var in ex1.variables.items():
        assert "units" in var.attrs, name
    assert ex1.force.attrs["units"] == "N" and ex1.interaction_stiffness.attrs["units"] == "N/m"
    assert "dissipated_energy" not in ex1      # like VEDA: only for the timed programs


def test_force_is_eq8_at_every_sample(ex1):
    d = ex1.gap.values
    np.testing.assert_allclose(ex1.force.values, dmt(d), rtol=1e-12, atol=0)
    # the one branch switch is the contact at a0, located exactly
    assert ex1.sizes["event"] == 1
    assert ex1.event_gap.values[0] == pytest.approx(A0, rel=1e-13)
    assert float(ex1.peak_force_attractive) == pytest.approx(-F_AD, rel=1e-12)   # at d = a0
    assert float(ex1.peak_force_repulsive) == pytest.approx(float(dmt(-0.9e-9)), rel=1e-12)


def test_interaction_stiffness_is_the_derivative_of_eq8(ex1):
    d = ex1.gap.values
    k = ex1.interaction_stiffness.values
    # within a branch, also at the samples next to the a0 kink (one-sided there)
    np.testing.assert_allclose(k, dmt_k(d), rtol=1e-7, atol=1e-9)
    above = d > A0
    np.testing.assert_allclose(k[above], -H * R / (3 * d[above] ** 3), rtol=1e-7)


def test_force_matches_veda(on_veda_gaps, ex1):
    x, y = veda_curve("ForceViewer_Ex1", "FtsGap")       # nm, nN; i = 2..1000 (999 points)
    assert len(x) == 999
    g = on_veda_gaps.gap.values * 1e9
    idx = np.rint((5.0 - x) / VEDA_STEP_NM).astype(int)
    assert np.max(np.abs(g[idx] - x)) < 1e-9             # the same gaps
    got = on_veda_gaps.force.values[idx] * 1e9
    # VEDA writes 7 significant digits (measured: 4.7e-7 at most)
    np.testing.assert_allclose(got, y, rtol=2e-6, atol=1e-9)
    # on vedapy's own 1000-point grid, VEDA's curve interpolated: linear interpolation over
    # 5.9 pm (error F'' h^2 / 8), worst at the a0 kink
    ref = interp_on(ex1.gap.values * 1e9, x, y)
    inside = ex1.gap.values * 1e9 <= x[0]
    dev = np.abs(ex1.force.values * 1e9 - ref)[inside]
    assert dev.max() < 0.01                               # nN (measured 0.0087 at the kink)
    smooth = np.abs(ex1.gap.values[inside] - A0) > 0.02e-9
    assert dev[smooth].max() < 1e-3


def test_stiffness_matches_veda(on_veda_gaps):
    x, y = veda_curve("ForceViewer_Ex1", "FtsGrad")      # nm, nN/nm; i = 1..1000
    assert len(x) == 1000
    idx = np.rint((5.0 - x) / VEDA_STEP_NM).astype(int)
    d = on_veda_gaps.gap.values[idx]
    k = on_veda_gaps.interaction_stiffness.values[idx]
    n = np.arange(len(x))
    # VEDA's first two points use its unevaluated F_1 = 0, its last point is one-sided, and
    # the centred difference straddles the a0 kink within one sample of it
    use = (n >= 2) & (n < len(x) - 1) & (np.abs(d - A0) > 2 * VEDA_STEP_NM * 1e-9)
    # VEDA's centred difference over +-5.9 pm differs from the exact derivative by
    # h^2 F'''/6: 2 h^2 / d^2 = 2.8e-6 relative at 5 nm, most (7.3e-3 relative) in contact
    # two samples below a0, where F''' ~ (a0 - d)^-1.5
    bound = 1.5 * (VEDA_STEP_NM * 1e-9) ** 2 * dmt_f3(d) / 6 + 2e-6 * np.abs(y) + 1e-9
    assert np.all(np.abs(k - y)[use] < bound[use])
    assert np.max((np.abs(k - y) / np.abs(y))[use]) < 1e-2
    far = use & (np.abs(d - A0) > 0.1e-9)
    assert np.max((np.abs(k - y) / np.abs(y))[far]) < 1e-3
    # VEDA's algorithm applied to vedapy's samples reproduces FtsGrad to its 7 digits
    g = on_veda_gaps.gap.values
    f = on_veda_gaps.force.values
    central = -(f[2:] - f[:-2]) / (g[2:] - g[:-2])
    np.testing.assert_allclose(central[idx[use] - 1], y[use], rtol=2e-6, atol=1e-9)


def test_figure_and_file(ex1, tmp_path):
    from vedapy.results.io import read_result, write_netcdf
    path = write_netcdf(ex1, tmp_path / "fv.nc", ex1.attrs["config"])
    back = read_result(path)
    np.testing.assert_array_equal(back.force.values, ex1.force.values)
    assert list(back.direction.values[:2]) == ["approach", "approach"]
    fig = vedapy.tools.TOOLS.get("force-viewer").figure(back)
    assert len(fig.axes) == 2
