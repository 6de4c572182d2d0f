"""Peak force tapping (tools.peak_force, manual III L): the feedback on the flat sample
against the quasi-static force-distance closed form, and the examples against VEDA's runs
(PeakForce_ex3, PeakForceAttard_ex4)."""
from __future__ import annotations

import math

import numpy as np
import pytest

import vedapy
from vedapy.config.errors import ConfigError
from tests.conftest import veda_curve


def _flat(lines_per_second=20.0, **controller):
    cfg = vedapy.examples.load("peak-force/1")
    cfg["feature"] = {"shape": "none"}
    cfg["scan"]["lines_per_second"] = lines_per_second
    cfg["controller"].update(controller)
    cfg.pop("output")
    cfg["simulation"].pop("points_per_cycle")
    return cfg


@pytest.fixture(scope="module")
def flat():
    return vedapy.run(_flat())


def _hertz_indentation(force, radius=10e-9, e_tip=130e9, e_s=1e9, nu=0.3):
    e_star = 1.0 / ((1 - nu**2) / e_s + (1 - nu**2) / e_tip)
    return (3.0 * force / (4.0 * e_star * math.sqrt(radius))) ** (2.0 / 3.0)


def test_flat_peak_force_settles_to_the_setpoint(flat):
    # the controller engaged (2 % for 4.5 cycles) and then the error decays geometrically
    err = flat["peak_force_error"].values
    assert abs(err[0]) < 0.02 * 2e-9
    assert abs(err[-1]) < 1e-4 * 2e-9          # steady state: the setpoint
    assert abs(err[-1]) < abs(err[0])
    # VEDA's engage of this cantilever: 13-14 Z cycles (its Z0 transient: 14 points to 11.34 nm)
    assert 12 <= flat.attrs["engage_cycles"] <= 16


def test_flat_closed_loop_z_is_the_open_loop_force_distance_z(flat):
    """At the bottom of a quasi-static cycle the base is at -A, the tip deflects by
    (F + F_load)/k and indents by Hertz's delta(F): Z = A - delta(F) - F/k + a r^2 A, with
    the base's inertial load F_load = -k a r^2 A (a = beta/mu = 1.566, r = f_z/f_1; its
    damping load vanishes with the base's speed there). The dynamic rest (the tip's own
    inertia and damping lag, O(r^2) of the deflection) is below 3e-12 m."""
    f, k, a_z, r, a = 2e-9, 20.0, 12e-9, 2.0 / 70.0, 0.3915 / 0.25
    delta = _hertz_indentation(f)
    z = a_z - delta - f / k + a * r**2 * a_z
    assert flat.attrs["z_engaged_m"] == pytest.approx(z, abs=3e-12)
    # the topography of the flat sample is the drift from the engaged Z: below 1e-12 m at the end
    assert abs(flat["topography"].values[-1]) < 5e-13 + 1e-3 * abs(flat["topography"].values).max()
    # the largest indentation is Hertz's at the peak force
    assert flat["indentation"].values[-1] == pytest.approx(delta, rel=1e-6)
    # Hertz has no attraction: no adhesion
    assert np.all(flat["adhesion"].values == 0.0)


@pytest.mark.parametrize("key,value,match", [
    ("controller.setpoint", "-1 nN", "allowed > 0 nN"),
    ("peak_force.frequency", "20 kHz", "allowed up to 7 kHz"),
    ("scan.lines_per_second", 5000, "Z cycles"),
])
def test_bad_input(key, value, match):
    cfg = _flat()
    sec, name = key.split(".")
    cfg[sec][name] = value
    with pytest.raises(ConfigError, match=match):
        vedapy.run(cfg)


# ---- peak-force/1 against VEDA's run of its example (PeakForce_ex3) ------------------------
def _veda(run: str, curve: str) -> np.ndarray:
    return np.column_stack(veda_curve(run, curve))


@pytest.fixture(scope="module")
def example1():
    return vedapy.run(vedapy.examples.load("peak-force/1"))


def test_example1_matches_veda(example1):
    """Point for point (1000 Z cycles over 100 nm) after the x labels' offsets: VEDA labels a
    point with the x at its cycle's end (vedapy: the middle, 0.05 nm earlier), its ErrorZ is
    the Z just set minus the height there (vedapy's topography of the cycle centred at that x
    minus the true height), its Topog the mean of the held Z over that cycle and the one
    before (its anti-aliasing filter: vedapy's topography 1.5 cycles, 0.15 nm, earlier; the
    filter's first points, which average the pre-engage Z, left out)."""
    ds = example1
    x, topo = ds["x"].values * 1e9, ds["topography"].values * 1e9
    height = ds["sample_height"].values * 1e9
    peak = ds["peak_force_repulsive"].values * 1e9
    assert x.size == 1000
    err = _veda("PeakForce_ex3", "ErrorZ")
    mine = np.interp(err[:, 0], x, topo) - np.interp(err[:, 0], x, height)
    assert np.max(np.abs(mine - err[:, 1])) < 0.005          # nm (VEDA's range -0.41 .. 0.58 nm)
    tg = _veda("PeakForce_ex3", "Topog")[3:]
    assert np.max(np.abs(np.interp(tg[:, 0] - 0.15, x, topo) - tg[:, 1])) < 0.005     # nm
    pk = _veda("PeakForce_ex3", "PeakDistR")
    d = np.interp(pk[:, 0] - 0.05, x, peak) - pk[:, 1]
    assert np.max(np.abs(d)) < 0.02 and np.sqrt(np.mean(d**2)) < 0.01      # nN (range 0.12 .. 3.88)
    # the shape: the peak force rises on the way up the feature and falls on the way down
    assert peak.max() == pytest.approx(3.884, abs=0.01) and peak.min() == pytest.approx(0.119, abs=0.01)
    assert 36.0 < x[np.argmax(peak)] < 39.5 and 61.5 < x[np.argmin(peak)] < 64.5
    # the force curves at x = 30, 50, 60 nm: their peak forces (VEDA's Fts1-3 maxima)
    for j, curve in enumerate(("Fts1", "Fts2", "Fts3")):
        veda = _veda("PeakForce_ex3", curve)[:, 1].max()
        assert ds["history_peak_force"].values[j] * 1e9 == pytest.approx(veda, abs=0.01)
    gap = _veda("PeakForce_ex3", "gap1")[:, 1].min()
    assert ds["gap"].isel(history=0).min().item() * 1e9 == pytest.approx(gap, abs=0.005)


# ---- peak-force/2 (Attard, two materials) against VEDA's PeakForceAttard_ex4 -------------
@pytest.fixture(scope="module")
def example2_short():
    """The example at 40 lines/s (50 Z cycles, 2 nm each) instead of 10: the plateaus on each
    material are the same steady state (the full example takes about 30 s)."""
    cfg = vedapy.examples.load("peak-force/2")
    cfg["scan"]["lines_per_second"] = 40
    cfg.pop("output")
    cfg["simulation"].pop("points_per_cycle")
    return vedapy.run(cfg)


def _plateau(x, y, lo, hi):
    sel = (x > lo) & (x < hi)
    return float(np.mean(y[sel]))


def test_example2_images_the_materials_like_veda(example2_short):
    """The adhesion separates the materials (H = 3.4e-22 vs 3.4e-20 J) while the peak force is
    held: on the substrate VEDA's most attractive force is -0.004755 nN, on the feature
    -0.49988 nN (vedapy: 1.6 % and 2.5 % less, within 3 %); the topography reads the softer,
    more adhesive feature 0.0381 nm higher in VEDA, 0.061 nm in vedapy (within 0.03 nm:
    Attard's surface discretisations differ; the step is 0.4 % of the indentation)."""
    ds = example2_short
    x = ds["x"].values * 1e9
    low = ds["peak_force_attractive"].values * 1e9
    vx, vlow = veda_curve("PeakForceAttard_ex4", "PeakDistA")
    for lo, hi in ((5.0, 20.0), (35.0, 70.0), (85.0, 98.0)):
        veda = _plateau(vx, vlow, lo, hi)
        assert _plateau(x, low, lo, hi) == pytest.approx(veda, rel=0.03)
    assert np.all(ds["adhesion"].values == np.maximum(0.0, -ds["peak_force_attractive"].values))
    topo = ds["topography"].values * 1e9
    tx, ty = veda_curve("PeakForceAttard_ex4", "Topog")
    step = _plateau(x, topo, 35.0, 70.0) - _plateau(x, topo, 5.0, 20.0)
    veda_step = _plateau(tx, ty, 35.0, 70.0) - _plateau(tx, ty, 5.0, 20.0)
    assert veda_step == pytest.approx(0.0381, abs=0.001)
    assert step == pytest.approx(veda_step, abs=0.03) and step > 0.0
    peak = ds["peak_force_repulsive"].values * 1e9
    for lo, hi in ((5.0, 20.0), (35.0, 70.0)):
        assert _plateau(x, peak, lo, hi) == pytest.approx(2.0, abs=2e-3)
