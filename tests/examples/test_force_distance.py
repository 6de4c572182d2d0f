"""force-distance/1 (DMT) and /2 (JKR), manual III G: snap-in and pull-off against the
models' closed forms, the static balance in contact, VEDA's own DeflZ/FtsZ/gapZ curves
(veda-reference/FZ_Ex1, FZ_Ex2), triggered and other Z programs, bad input."""
import math

import numpy as np
import pytest

import vedapy
from vedapy.config.errors import ConfigError
from tests.conftest import veda_curve

K, Q, F1 = 0.87, 33.0, 44e3                      # Table V
R, H, F_AD = 10e-9, 3.4e-20, 1.4167e-9
E_STAR = 1.0 / (0.91 / 130e9 + 0.91 / 1e9)       # eq. 5 (VEDA's Misc: 1.0905e9 Pa)
C_VDW = H * R / 6
A0 = math.sqrt(C_VDW / F_AD)                     # 0.2 nm (VEDA's aDMT)
DZ = 0.03e-9                                     # Z per output interval: 60 nm/s x 0.5 ms
C_MEDIUM = K / (2 * math.pi * F1 * Q)            # modal damping k / (omega Q) [N s/m]


def load(n, **changes):
    cfg = vedapy.examples.load(f"force-distance/{n}")
    for key, value in changes.items():
        section, name = key.split("__")
        cfg.setdefault(section, {})[name] = value
    return cfg


@pytest.fixture(scope="module")
def ex1():
    return vedapy.run(load(1))


@pytest.fixture(scope="module")
def ex2():
    return vedapy.run(load(2))


@pytest.fixture(scope="module")
def triggered():
    return vedapy.run(load(1, curve__triggered=True, curve__trigger_deflection="2 nm",
                           simulation__points=200))


def test_example_files():
    for n in (1, 2):
        text = vedapy.examples.text(f"force-distance/{n}")
        assert text.startswith(f"# force-distance/{n}: ")
        assert "Provenance" in text.splitlines()[1]
        cfg = vedapy.parse(load(n))
        c = cfg.curve
        assert (c.program, c.triggered, c.z_start, c.z_end, c.curve_rate) == \
            ("triangle", False, pytest.approx(10e-9), pytest.approx(-5e-9), 2.0)
        assert cfg.cantilever.k == (0.87,) and cfg.cantilever.Q == (33.0,) and cfg.cantilever.f == (44e3,)
        assert cfg.simulation.points == 1000 and cfg.cantilever.z_drag == 0.0
    assert vedapy.parse(load(1)).sample.params.a0() == pytest.approx(0.2e-9, rel=2e-5)


def test_layout_and_units(ex1, tmp_path):
    assert ex1.sizes["time"] == 1001 and ex1.mode_displacement.dims == ("mode", "time")
    t, z = ex1.time.values, ex1.z.values
    # VEDA's rule: speed 2 (Z0 - Zf) x curve rate = 60 nm/s, an output interval of 0.5 ms
    assert ex1.attrs["speed_m_per_s"] == pytest.approx(60e-9, rel=1e-12)
    np.testing.assert_allclose(t, np.arange(1001) * 0.5e-3, rtol=0, atol=1e-12)
    np.testing.assert_allclose(z, 10e-9 - 60e-9 * np.minimum(t, 0.5 - t), rtol=0, atol=1e-18)
    d = ex1.direction.values.astype(str)
    assert (d[:501] == "approach").all() and (d[501:] == "retract").all()
    for name, var in ex1.variables.items():
        assert "units" in var.attrs, name
    assert ex1.force.attrs["units"] == "N" and ex1.z.attrs["units"] == "m"
    assert ex1.pull_off_force.dims == () and ex1.snap_in_z.dims == ()
    # one mode, chi_1 = 1: the observed deflection is q_1 and the gap is Z + q_1
    np.testing.assert_array_equal(ex1.deflection.values, ex1.mode_displacement.values[0])
    np.testing.assert_allclose(ex1.gap.values, z + ex1.deflection.values, rtol=0, atol=1e-20)
    from vedapy.results.io import read_result, write_netcdf
    back = read_result(write_netcdf(ex1, tmp_path / "fz.nc", ex1.attrs["config"]))
    np.testing.assert_array_equal(back.force.values, ex1.force.values)
    fig = vedapy.tools.TOOLS.get("force-distance").figure(back)
    assert len(fig.axes) == 4


def test_dmt_snap_in_and_pull_off(ex1):
    u, z = ex1.deflection.values, ex1.z.values
    # snap-in: the van der Waals branch turns unstable where dF/dd = 2 C / d^3 reaches k,
    # at d_j = (2 C / k)^(1/3) = 0.507 nm, Z = 3/2 d_j = 0.7604 nm; the tip reaches d = a0
    # (snap_in_z: the contact event) ~2 natural periods later (measured 0.0027 nm of Z)
    z_snap = 1.5 * (2 * C_VDW / K) ** (1 / 3)
    assert 0 < z_snap - float(ex1.snap_in_z) < 0.005e-9
    app = slice(0, 501)
    assert np.diff(u[app]).min() < -0.25e-9          # a visible jump (VEDA: -0.17 -> -0.49 nm)
    # pull-off: contact breaks at d = a0 under the force -F_ad: Z = a0 + F_ad / k = 1.828 nm
    assert abs(float(ex1.pull_off_z) - (A0 + F_AD / K)) <= DZ / 2 + 1e-13
    assert np.diff(u[500:]).max() > 0.9e-9           # jump off (VEDA: -1.33 -> -0.53 nm)
    # the pull-off force is the model's adhesion H R / (6 a0^2) (requirement: 1 %)
    assert float(ex1.pull_off_force) == pytest.approx(-H * R / (6 * A0**2), rel=0.01)
    assert float(ex1.pull_off_force) == pytest.approx(-F_AD, rel=1e-6)      # measured 1e-9
    # the samples alone miss the minimum by up to k x one interval of Z (VEDA: -1.397 nN)
    fmin = ex1.force.values[501:].min()
    assert -F_AD < fmin < -F_AD + K * DZ


def test_jkr_snap_in_and_pull_off(ex2):
    params = vedapy.parse(load(2)).sample.params
    w = params.work_of_adhesion()
    u = ex2.deflection.values
    # no force before contact: the tip touches at d = 0, Z = 0, and is pulled in (-4/3 pi R W)
    assert abs(float(ex2.snap_in_z)) < 1e-15
    assert np.diff(u[:501]).min() < -0.2e-9
    # the soft cantilever follows the contact branch through its minimum -3/2 pi R W
    assert float(ex2.pull_off_force) == pytest.approx(-1.5 * math.pi * R * w, rel=0.02)
    assert float(ex2.pull_off_force) == pytest.approx(-F_AD, rel=1e-6)      # measured 4e-9
    # ... and jumps off just past it: Z = d(a_min) + F_ad / k with a_min^3 = 9 pi W R^2 / (8 E*)
    a = (9 * math.pi * w * R * R / (8 * E_STAR)) ** (1 / 3)
    d_min = -a * a / R + math.sqrt(2 * math.pi * w * a / E_STAR)
    assert 0 <= float(ex2.pull_off_z) - (d_min + F_AD / K) <= DZ
    assert np.diff(u[500:]).max() > 1.0e-9
    # the JKR tip snaps in later than the DMT one (manual III G 2)
    assert float(ex2.snap_in_z) < 0.7e-9


def test_static_contact_deflection_is_force_over_k():
    # Z held in contact (start indented, 1000 natural periods to settle): k u = F
    ds = vedapy.run(load(1, curve__program="approach", curve__z_start="-2 nm", curve__z_end="-2.1 nm",
                         simulation__transient_cycles=1000, simulation__points=2))
    u0, f0 = float(ds.deflection[0]), float(ds.force[0])
    assert f0 > 1e-9 and abs(K * u0 - f0) / f0 < 1e-6


def test_moving_contact_is_quasi_static(ex1):
    # in contact far from the snap, moving at 60 nm/s: k u + c du/dt = F (the mode's viscous
    # drag c = k / (omega_1 Q) at the deflection rate du/dt = gap rate - dZ/dt)
    z, u, f = ex1.z.values, ex1.deflection.values, ex1.force.values
    zdot = np.where(ex1.direction.values.astype(str) == "approach", -60e-9, 60e-9)
    udot = ex1.gap_rate.values - zdot
    n = np.arange(z.size)
    use = (z < -1e-9) & (np.abs(n - 500) > 8)        # not the ringing after the instant reversal
    assert use.sum() > 240
    rel = np.abs(K * u + C_MEDIUM * udot - f) / np.abs(f)
    assert rel[use].max() < 1e-6                      # measured 3.3e-10
    # F / k alone is off by that drag: c du/dt / F = 1.4e-6 (Z = -5 nm) .. 8.8e-6 (Z = -1 nm)
    lag = np.abs(f - K * u) / np.abs(f)
    assert lag[use].max() < 1e-5
    np.testing.assert_allclose((f - K * u)[use], (C_MEDIUM * udot)[use], rtol=1e-3)


@pytest.mark.parametrize("n", [1, 2])
def test_matches_veda_curves_outside_the_jumps(n, ex1, ex2):
    ds = {1: ex1, 2: ex2}[n]
    folder = f"FZ_Ex{n}"
    t_veda, z_veda = veda_curve(folder, "ZT")                  # s, nm: VEDA's points p = 1..999
    np.testing.assert_allclose(t_veda, ds.time.values[1:1000], rtol=0, atol=1e-9)
    np.testing.assert_allclose(z_veda, ds.z.values[1:1000] * 1e9, rtol=0, atol=1e-5)
    p = np.arange(1, 1000)
    contact = ds.indentation.values != 0
    snap = int(np.argmax(contact))                             # first sample in contact
    pull = int(np.nonzero(contact)[0].max()) + 1               # first sample after contact
    assert 250 < snap < 500 < pull < 800
    # away from the jumps and the ringing after them (6 intervals = 3 ms = 12 decay times),
    # the instant reversal (V in Z) and VEDA's first point (its first block counted twice)
    use = (np.abs(p - snap) > 6) & (np.abs(p - pull) > 6) & (np.abs(p - 500.5) > 2) & (p > 1)
    for name, ours, tol_shift, tol_same in (("DeflZ", ds.deflection.values * 1e9, 3e-4, 0.03),
                                            ("FtsZ", ds.force.values * 1e9, 3e-4, 0.03 * K),
                                            ("gapZ", ds.gap.values * 1e9, 3e-4, 0.05)):
        xa, ya = veda_curve(folder, f"{name}_A")                # p = 1..500
        xr, yr = veda_curve(folder, f"{name}_R")                # p = 501..999
        assert len(xa) == 500 and len(xr) == 499
        veda = np.concatenate([ya, yr])
        # VEDA reports the mean over its last two output intervals: for a value linear in
        # time that is the value one interval earlier. Residual: the curvature term
        # (dZ^2 / 6) u'' of that mean, and the tail of the snap-in ringing.
        shifted = np.abs(veda - ours[0:999])
        assert shifted[use].max() < tol_shift, (name, shifted[use].max())   # measured <= 1.8e-4
        # the same instant: the average's one-interval lag, slope x 0.03 nm (0.89 in contact)
        same = np.abs(veda - ours[1:1000])
        assert same[use].max() < tol_same, (name, same[use].max())          # measured 0.027 nm


def test_triggered_curve_reverses_at_the_trigger(triggered):
    ds = triggered
    trig = 2e-9
    u, z = ds.deflection.values, ds.z.values
    dz = 200e-9 * ds.attrs["output_interval_s"]       # Z per output interval (0.12 nm)
    assert ds.attrs["speed_m_per_s"] == pytest.approx(200e-9)
    # the reversal is exact (engine event on the observed deflection); the samples see at
    # most one interval's deflection change less
    assert trig - dz < u.max() <= trig * (1 + 1e-9)
    z_rev = ds.attrs["reversal_z_m"]
    apex = int(np.argmin(z))
    assert abs(z[apex] - z_rev) <= dz
    # the approach's quasi-static deflection at the reversal Z is the trigger
    app = ds.direction.values.astype(str) == "approach"
    last = np.nonzero(app)[0][-2:]                     # the two approach samples nearest to it
    slope = (u[last[1]] - u[last[0]]) / (z[last[1]] - z[last[0]])
    u_rev = u[last[1]] + slope * (z_rev - z[last[1]])
    assert abs(u_rev - trig) < 1e-3 * trig
    # and the curve ends back at z_start, within one interval
    assert 10e-9 <= z[-1] < 10e-9 + dz
    assert (ds.direction.values.astype(str) == "retract").sum() > 90
    assert float(ds.pull_off_force) == pytest.approx(-F_AD, rel=1e-6)


def test_rounded_triggered_turnaround():
    ds = vedapy.run(load(1, curve__triggered=True, curve__trigger_deflection="2 nm",
                         curve__rounding=2, simulation__points=200))
    t_round = ds.attrs["rounding_time_s"]
    # 2 % of VEDA's curve-length estimate 2 (Z0 + trigger) / v = 0.12 s
    assert t_round == pytest.approx(0.02 * 2 * 12e-9 / 200e-9, rel=1e-12)
    # the speed ramps from -v to +v over the turnaround: the apex overshoots by v T / 4
    apex = ds.attrs["reversal_z_m"] - 200e-9 * t_round / 4
    dt = ds.attrs["output_interval_s"]
    assert apex <= ds.z.values.min() <= apex + 200e-9 * dt**2 / t_round
    assert ds.deflection.values.max() > 2e-9        # pushed on past the trigger


def test_trigger_not_reached_is_an_error():
    with pytest.raises(ConfigError, match="curve.trigger_deflection") as err:
        vedapy.run(load(1, curve__triggered=True, curve__trigger_deflection="10 nm"))
    assert "curve.z_end" in str(err.value)
    # starting in contact beyond the trigger: refused (the trigger is disarmed while Z is held)
    with pytest.raises(ConfigError, match="curve.trigger_deflection"):
        vedapy.run(load(1, curve__triggered=True, curve__trigger_deflection="1 nm",
                        curve__z_start="-3 nm", curve__z_end="-6 nm", simulation__points=20))


def test_other_programs():
    # approach only: VEDA's mode 1, duration 1 / (2 f_c) at the same speed; no retract
    ds = vedapy.run(load(1, curve__program="approach", curve__curve_rate=10, simulation__points=100))
    assert ds.attrs["speed_m_per_s"] == pytest.approx(2 * 15e-9 * 10)
    assert ds.z.values[-1] == pytest.approx(-5e-9, abs=1e-18)
    assert set(ds.direction.values.astype(str)) == {"approach"}
    assert math.isnan(float(ds.pull_off_force))
    assert 0 < 0.7604e-9 - float(ds.snap_in_z) < 0.015e-9   # 300 nm/s: the jump lags 0.009 nm
    # sine: Z = Z0 + (Zf - Z0) sin(pi f_c t), one curve in 1 / f_c
    ds = vedapy.run(load(1, curve__program="sine", curve__curve_rate=10, simulation__points=100))
    t = ds.time.values
    np.testing.assert_allclose(ds.z.values, 10e-9 - 15e-9 * np.sin(np.pi * 10 * t), rtol=0, atol=1e-18)
    assert t[-1] == pytest.approx(0.1)
    assert float(ds.pull_off_force) == pytest.approx(-F_AD, rel=1e-6)
    # rounded untriggered triangle: reversal at Zf, apex v T / 4 beyond, back at Z0 at the end
    ds = vedapy.run(load(1, curve__rounding=5, curve__curve_rate=10, simulation__points=100))
    v, tr = ds.attrs["speed_m_per_s"], ds.attrs["rounding_time_s"]
    assert tr == pytest.approx(0.05 * 0.1) and ds.attrs["reversal_z_m"] == pytest.approx(-5e-9)
    assert ds.z.values.min() == pytest.approx(-5e-9 - v * tr / 4, abs=1e-15)
    assert ds.z.values[-1] == pytest.approx(10e-9, abs=1e-18)


@pytest.mark.parametrize("changes, key", [
    (dict(curve__program="approach", curve__z_end="12 nm"), "curve.z_end"),
    (dict(curve__z_end="10 nm"), "curve.z_end"),
    (dict(curve__triggered=True, curve__trigger_deflection=0), "curve.trigger_deflection"),
    (dict(curve__triggered=True, curve__trigger_deflection="-1 nm"), "curve.trigger_deflection"),
    (dict(curve__curve_rate=0), "curve.curve_rate"),
    (dict(curve__curve_rate="-2 Hz"), "curve.curve_rate"),
    (dict(curve__velocity=0), "curve.velocity"),
    (dict(curve__program="sine", curve__triggered=True), "curve.triggered"),
    (dict(curve__program="sine", curve__rounding=1), "curve.rounding"),
    (dict(curve__trigger="2 nm"), "curve.trigger"),
    (dict(simulation__points_per_cycle=100), "simulation.points_per_cycle"),
])
def test_bad_input_names_the_key(changes, key):
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        vedapy.parse(load(1, **changes))
