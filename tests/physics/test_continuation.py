"""Continuation of periodic orbits (vedapy.continuation) against closed forms, the
time-integrated approach and retract curves, and a single-harmonic balance.

* Free linear cantilever: the periodic orbit is the linear steady state and the Floquet
  multipliers of mode i are mu = exp(lambda_i T), T = 2 pi / w_d, with lambda_i the roots
  of lambda^2 + (w_i/Q_i) lambda + w_i^2 = 0: lambda_i = w_i (-1/(2 Q_i) +- i sqrt(1 -
  1/(4 Q_i^2))) (the monodromy matrix of x' = A x over T is exp(A T)).
* am-approach-basic/1: the approach jumps at the fold of the low-amplitude (attractive)
  branch and the retract at the fold of the high-amplitude (repulsive) one. A curve
  swept at speed v lags the fold (slow passage through a saddle-node: the lag falls like
  v^(2/3)); at 10 nm/s it is < 0.1 nm, at the example's 200 nm/s ~0.35 nm (VEDA's curve
  AMAC_EX1 jumps 27.48 -> 27.41 nm; the fold is at 27.83 nm). Away from the jumps the
  time-integrated curves lie on the stable branches.
* Soft tapping: the single-harmonic balance agrees with the shooting solution.
* The frequency response far from the sample is the linear one (closed form); near it,
  the resonance bends and folds.
"""
import copy
import math

import numpy as np
import pytest

import vedapy
from vedapy import examples
from vedapy.api import parse
from vedapy.cantilever import linear_response, modal_forcing_from_drive
from vedapy.config.errors import ConfigError
from vedapy.continuation.arclength import continue_branch
from vedapy.continuation.harmonic_balance import harmonic_balance
from vedapy.continuation.period_map import PeriodMap
from vedapy.continuation.run import ContinuationSetup, branch_dataset, parse_continuation, run_continuation
from vedapy.continuation.shooting import monodromy, newton_fixed_point
from vedapy.continuation.stability import is_stable
from vedapy.engine.build import ZProgram, build_engine
from vedapy.numerics.status import SimulationError
from vedapy.observables import window_observables
from vedapy.tools.common import cantilever_and_drive

from ..conftest import veda_curve

EX1 = "am-approach-basic/1"


def ex1(**continuation):
    raw = examples.load(EX1)
    raw["continuation"] = continuation
    return raw


@pytest.fixture(scope="module")
def s_curve():
    """am-approach-basic/1's amplitude curve continued through the bistable region."""
    return run_continuation(ex1(start="29.5 nm", end="27 nm", step="0.05 nm", max_step="0.1 nm"))


def test_free_linear_cantilever_multipliers_closed_form():
    """Two eigenmodes, no sample, a drive off resonance: orbit = linear steady state,
    multipliers = exp(lambda_i 2 pi / w_d) to 5e-8 (the finite-difference monodromy matrix at
    the default rtol 1e-11: shooting.FD_STEP)."""
    raw = examples.load(EX1)
    raw["tool"] = "am-approach-advanced"
    raw["cantilever"].update({"modes": 2, "Q": [50, 120]})
    raw["excitation"]["frequency"] = "320 kHz"
    parsed = parse(raw)
    modes, forcing = cantilever_and_drive(parsed.cantilever, parsed.excitation)
    fd, a0 = 320e3, 30e-9
    setup = build_engine(modes, forcing, None, ZProgram(100e-9), time_scale=2 * math.pi * fd,
                         length_scale=a0, harmonic_frequencies=[fd])
    pm = PeriodMap(setup, "z", z=100e-9 / a0, omega=1.0, rtol=1e-11)
    x0 = pm.start_state()
    res = newton_fixed_point(pm, x0 * 1.01)             # a start off the orbit
    assert res.converged
    np.testing.assert_allclose(res.x, x0, atol=1e-9)    # the linear steady state (nondim / A0)
    mu = np.linalg.eigvals(monodromy(pm, res.x))
    expected = []
    for w, Q in zip(modes.angular_frequency, modes.quality_factor):
        lam = w * (-1 / (2 * Q) + 1j * math.sqrt(1 - 1 / (4 * Q * Q)))
        expected += [np.exp(lam / fd), np.exp(np.conj(lam) / fd)]   # T = 1 / fd
    for e in expected:
        assert np.min(np.abs(mu - e)) < 5e-8, (mu, expected)


def test_s_curve_folds_and_stability(s_curve):
    ds = s_curve
    assert ds.attrs["continuation_status"] == "complete"
    assert ds.z.values[-1] == pytest.approx(27e-9, abs=1e-15)      # ends exactly at the end
    folds = np.sort(ds.z.values[ds.fold.values])
    assert folds.size == 2
    # the stability changes exactly at the folds: stable, unstable (one multiplier > 1), stable
    k = np.flatnonzero(ds.fold.values)
    st = ds.stable.values
    assert st[:k[0]].all() and not st[k[0] + 1:k[1]].any() and st[k[1] + 1:].all()
    mu = ds.floquet_multipliers.values[..., 0] + 1j * ds.floquet_multipliers.values[..., 1]
    np.testing.assert_allclose(np.abs(mu[k, 0]), 1.0, atol=1e-5)    # a multiplier at +1
    assert np.all(mu[k, 0].real > 0)
    # a conservative force (DMT): det M = exp(-2 pi w1/(Q w_d)) on the whole branch
    np.testing.assert_allclose(np.prod(mu, axis=1).real, math.exp(-2 * math.pi / 400), rtol=1e-6)
    assert not ds.period_doubling.values.any()


def _jump(ds):
    a = ds.amplitude.values
    k = int(np.argmax(np.abs(np.diff(a))))
    return 0.5 * (ds.z.values[k] + ds.z.values[k + 1]), k


def _time_integrated(z0, z1, velocity):
    raw = examples.load(EX1)
    raw["approach"].update({"z_start": z0, "z_end": z1, "velocity": velocity})
    raw["simulation"]["points"] = 300
    raw["output"]["time_histories"] = {"amplitude_ratios": []}
    del raw["simulation"]["points_per_cycle"]
    return vedapy.run(raw)


def _stable_piece(ds, first: bool):
    """(z, amplitude, phase) of the first or the last stable piece of the branch, z increasing."""
    k = np.flatnonzero(ds.fold.values)
    sl = slice(0, k[0] + 1) if first else slice(k[-1], None)
    z, a, p = ds.z.values[sl], ds.amplitude.values[sl], ds.phase.values[sl]
    o = np.argsort(z)
    return z[o], a[o], p[o]


@pytest.mark.parametrize("direction", ["approach", "retract"])
def test_folds_are_the_jumps_of_slow_time_integrated_curves(s_curve, direction):
    """The fold of each stable branch is where a slow (10 nm/s) time-integrated curve
    jumps (within 0.1 nm), and the curve lies on the stable branches elsewhere."""
    ds = s_curve
    folds = np.sort(ds.z.values[ds.fold.values])      # (L branch's fold, H branch's fold)
    if direction == "approach":     # from the attractive branch only (above the H fold)
        run, fold, before, after = _time_integrated("28.8 nm", "27.4 nm", "10 nm/s"), folds[0], True, False
    else:                           # from the repulsive branch only (below the L fold)
        run, fold, before, after = _time_integrated("27.6 nm", "29.0 nm", "10 nm/s"), folds[1], False, True
    z_jump, k = _jump(run)
    assert abs(z_jump - fold) < 0.1e-9, (direction, z_jump, fold)
    lag = (fold - z_jump) if direction == "approach" else (z_jump - fold)
    assert lag > 0                   # the swept curve jumps after the fold, never before
    z = run.z.values
    for piece, sel in ((before, np.arange(z.size) < k - 2), (after, np.arange(z.size) > k + 5)):
        zb, ab, pb = _stable_piece(ds, piece)
        sel = sel & (np.abs(z - fold) > 0.15e-9) & (z > zb[0]) & (z < zb[-1])
        assert sel.sum() > 20
        np.testing.assert_allclose(run.amplitude.values[sel], np.interp(z[sel], zb, ab), atol=0.02e-9)
        np.testing.assert_allclose(run.phase.values[sel], np.interp(z[sel], zb, pb), atol=0.15)


def test_the_example_speed_lags_the_fold(s_curve):
    """VEDA's am-approach-basic/1 (200 nm/s) jumps below the attractive branch's fold, by
    the slow-passage lag (0.2 to 0.6 nm), on the stable branches' amplitudes."""
    z, a = veda_curve("AMAC_EX1", "Amp")
    k = int(np.argmax(np.abs(np.diff(a))))
    z_jump = 0.5 * (z[k] + z[k + 1]) * 1e-9
    fold = np.sort(s_curve.z.values[s_curve.fold.values])[0]
    assert 0.2e-9 < fold - z_jump < 0.6e-9


@pytest.fixture(scope="module")
def soft():
    cs = ContinuationSetup(*parse_continuation(ex1(start="31 nm", end="29 nm"))[:2])
    return cs


@pytest.mark.parametrize("z_nm, tol_nm, tol_deg", [(31.0, 1e-4, 1e-3), (30.0, 0.01, 0.1), (29.7, 0.01, 0.1)])
def test_harmonic_balance_agrees_with_shooting_in_soft_tapping(soft, z_nm, tol_nm, tol_deg):
    """31 nm: 1 nm from the surface (no contact); 30 and 29.7 nm: attractive-regime soft
    tapping (A/A0 > 0.98, the smallest gap at a0 = 0.164 nm or just inside)."""
    pm = soft.pm
    pm.set_p(z_nm * 1e-9 / soft.a0)
    res = newton_fixed_point(pm, pm.start_state(), tol=1e-10, max_iterations=30)
    assert res.converged
    obs = window_observables(soft.setup, res.orbit.quad, res.orbit.mon, pm.period)
    amp, phase = obs["harmonics"][0]
    hb = harmonic_balance(soft.setup, pm.fp_template, pm.omega, (0.0, res.x[0], res.x[1]))
    assert hb.converged and hb.residual < 1e-12
    assert abs(hb.amplitude - amp) < tol_nm * 1e-9
    assert abs(hb.phase - phase) < tol_deg


def test_frequency_response_linear_far_from_resonance_and_folds_near_the_sample():
    """At Z = 27 nm the tapping resonance bends and folds (four folds, unstable parts
    between); where the tip stays > 5 nm from the sample the response is the linear one
    of the same base motion (closed form, cantilever.linear_response)."""
    ds = run_continuation(ex1(parameter="frequency", z="27 nm", start="347 kHz", end="353 kHz"))
    assert ds.attrs["continuation_status"] == "complete"
    assert ds.fold.values.sum() == 4
    assert (~ds.stable.values).sum() > 5
    assert ds.frequency.values[0] == pytest.approx(347e3) and ds.frequency.values[-1] == pytest.approx(353e3)
    parsed = parse(examples.load(EX1))
    modes, forcing = cantilever_and_drive(parsed.cantilever, parsed.excitation)
    far = ds.min_gap.values > 5e-9
    assert far.sum() > 20
    for f, amp, ph in zip(ds.frequency.values[far], ds.amplitude.values[far], ds.phase.values[far]):
        lin = complex(np.atleast_1d(linear_response(modal_forcing_from_drive(
            "acoustic", modes, f, forcing.drive_amplitude, "photodiode")))[0])
        assert amp == pytest.approx(abs(lin), rel=2e-3)
        assert ph == pytest.approx(-math.degrees(np.angle(lin)) % 360, abs=0.2)


class FailingMap(PeriodMap):
    """The engine's period map, failing below a Z (a simulation that cannot proceed)."""

    z_fail = 28.8e-9 / 30e-9

    def orbit(self, x):
        if self.z < self.z_fail:
            raise SimulationError("tip through the sample (test)")
        return super().orbit(x)


def test_a_continuation_that_cannot_go_on_keeps_its_branch_and_says_where_and_why(soft):
    cs = soft
    pm = FailingMap(cs.setup, "z", z=31e-9 / cs.a0, omega=1.0, rtol=1e-11)
    branch = continue_branch(pm, pm.start_state(), 31e-9 / cs.a0, 27e-9 / cs.a0, cs.settings)
    assert not branch.reached_end and len(branch.points) > 3
    assert "stopped at Z = 28.8" in branch.status and "min_step" in branch.status
    assert "tip through the sample" in branch.status
    ds = branch_dataset(cs, branch)
    assert ds.attrs["status"] == "partial" and ds.sizes["point"] == len(branch.points)
    assert ds.z.values.min() >= 28.8e-9


def test_max_points_stops_with_a_partial_result():
    ds = run_continuation(ex1(start="31 nm", end="29 nm", max_points=4))
    assert ds.sizes["point"] == 4 and ds.attrs["status"] == "partial"
    assert "continuation.max_points" in ds.attrs["continuation_status"]


@pytest.mark.parametrize("table, words", [
    ({"step": "-1 nm"}, ["step", "-1 nm", "> 0 nm"]),
    ({"parameter": "amplitude"}, ["parameter", "'z'", "'frequency'"]),
    ({"start": "30 nm", "end": "30 nm"}, ["range is empty"]),
    ({"start": "30 nm", "end": "29 nm", "step": "5 nm"}, ["continuation.step", "exceeds the range"]),
    ({"step": "1 nm", "max_step": "0.5 nm"}, ["continuation.step", "continuation.max_step = 0.5 nm"]),
    ({"min_step": "1 nm", "max_step": "0.1 nm"}, ["min_step", "max_step"]),
    ({"start": "350 kHz", "end": "30 nm"}, ["end", "30 nm"]),
    ({"start": 30}, ["start", "with its unit"]),
    ({"parameter": "frequency"}, ["continuation.z"]),
    ({"stepsize": "1 nm"}, ["stepsize"]),
    ({"tolerance": 0.5}, ["tolerance", "0.5"]),
])
def test_invalid_settings_are_one_clear_error_naming_the_parameter(table, words):
    with pytest.raises(ConfigError) as err:
        cs = ContinuationSetup(*parse_continuation(ex1(**table))[:2])
        del cs
    msg = str(err.value)
    for w in words:
        assert w in msg, msg


def test_a_tool_that_is_not_continued_is_refused():
    raw = copy.deepcopy(examples.load("force-distance/1"))
    with pytest.raises(ConfigError, match="force-distance.*am-approach-basic"):
        parse_continuation(raw)


def test_every_continuation_key_is_documented():
    from pathlib import Path
    from vedapy.continuation.config import ContinuationConfig
    page = (Path(__file__).resolve().parents[2] / "docs" / "continuation.md").read_text()
    for key in ContinuationConfig.model_fields:
        assert f"`{key}`" in page, key


@pytest.mark.parametrize("mu_a, mu_b, kind", [
    ([0.99 + 0.01j, 0.99 - 0.01j], [0.995, 1.01], "fold"),
    ([1.01, 0.9], [0.99, 0.9], "fold"),
    ([-0.99, 0.5], [-1.02, 0.5], "period_doubling"),
    ([0.6 + 0.79j, 0.6 - 0.79j], [0.61 + 0.8j, 0.61 - 0.8j], "torus"),
    ([0.99 + 0.01j, 0.99 - 0.01j], [0.98, 0.97], ""),
])
def test_the_multiplier_that_crosses_names_the_bifurcation(mu_a, mu_b, kind):
    from vedapy.continuation.stability import crossing_kind
    assert crossing_kind(np.array(mu_a), np.array(mu_b)) == kind
    assert crossing_kind(np.array(mu_b), np.array(mu_a)) == kind     # either direction


def test_grazings_are_where_the_smallest_gap_crosses_the_contact_gap():
    from vedapy.continuation.stability import grazings
    a0 = 0.164e-9
    g = np.array([1.0, 0.5, 0.17, 0.1, -0.5, -0.4, 0.3]) * 1e-9
    assert grazings(g, a0).tolist() == [False, False, False, True, False, False, True]
    impacts = np.array([0, 0, 0, 1, 1, 2, 2])     # a second impact per period from point 5
    assert grazings(g, a0, impacts).tolist() == [False, False, False, True, False, True, True]


def test_period_doubling_is_located_and_its_period_two_branch_followed():
    """A soft lever (1 N/m, Q = 50) oscillating in the attractive force above a stiff
    sample (50 GPa): as Z falls, its complex pair of multipliers meets on the negative real
    axis and one leaves the unit circle through -1 at Z = 11.29 nm. The located point has a
    multiplier -1; past it, a deviation from the period-1 orbit integrated in time flips sign
    every period and grows by |mu|, and settles on the period-2 orbit that the continuation
    follows from the period doubling (supercritical: stable, P(x) != x, P(P(x)) = x), until
    that orbit doubles again at 10.47 nm (period 4)."""
    raw = ex1(start="35 nm", end="10.3 nm")
    raw["cantilever"].update(Q=50, k="1 N/m")
    raw["sample"]["youngs_modulus"] = "50 GPa"
    cs = ContinuationSetup(*parse_continuation(raw)[:2])
    from vedapy.continuation.run import _doubled_branch, _first_state
    p0, p1 = cs.nondim(cs.start), cs.nondim(cs.end)
    branch = continue_branch(cs.pm, _first_state(cs), p0, p1, cs.settings)
    assert branch.reached_end
    pds = [i for i, p in enumerate(branch.points) if p.bifurcation == "period_doubling"]
    assert len(pds) == 1
    pd = branch.points[pds[0]]
    assert cs.si(pd.p) == pytest.approx(11.29e-9, abs=0.01e-9)
    assert np.min(np.abs(pd.multipliers + 1.0)) < 1e-4
    assert all(p.multipliers is not None for p in branch.points)
    st = [is_stable(p.multipliers) for p in branch.points]
    assert all(st[:pds[0]]) and not any(st[pds[0] + 1:])
    # the flip, in time: a deviation along the multiplier's eigenvector
    past = branch.points[pds[0] + 1]
    mu, vec = np.linalg.eig(past.monodromy)
    j = int(np.argmin(mu.real))
    assert mu[j].real < -1.0
    pm = cs.pm
    pm.set_p(past.p)
    v = vec[:, j].real
    x = past.x + 1e-6 * v
    dev = []
    for _ in range(4):
        x = pm(x)
        dev.append((x - past.x) @ v)
    ratios = np.array(dev[1:]) / np.array(dev[:-1])
    np.testing.assert_allclose(ratios, mu[j].real, rtol=0.02)
    # the period-2 branch, and the attractor the time integration reaches at one of its Z
    two = _doubled_branch(cs, pd, p0, p1, None)
    assert two.periods == 2 and two.reached_end and len(two.points) > 5
    q = min(two.points, key=lambda b: abs(cs.si(b.p) - 11.1e-9))
    pm.set_p(q.p)
    split = np.max(np.abs(pm(q.x) - q.x))
    assert split > 1e-3 and np.max(np.abs(pm(pm(q.x)) - q.x)) < 1e-8
    assert is_stable(q.multipliers)
    # at the first point past the doubling, the time integration from the (unstable)
    # period-1 orbit, nudged along the flip's eigenvector, settles on a period-2 orbit whose
    # amplitude (over its two periods) is the continued period-2 branch's there
    pm.set_p(past.p)
    y = past.x + 1e-3 * v / np.linalg.norm(v)
    for _ in range(3000):
        y = pm(y)
    assert np.max(np.abs(pm(pm(y)) - y)) < 1e-9 and np.max(np.abs(pm(y) - y)) > 1e-3
    pm.periods = 2
    orb = pm.orbit(y)
    pm.periods = 1
    amp = window_observables(cs.setup, orb.quad, orb.mon, pm.period)["harmonics"][0][0]
    ds2 = branch_dataset(cs, two)
    stable2 = ds2.stable.values
    z2, a2 = ds2.z.values[stable2], ds2.amplitude.values[stable2]
    o = np.argsort(z2)
    assert z2.min() < cs.si(past.p) < z2.max()
    assert amp == pytest.approx(np.interp(cs.si(past.p), z2[o], a2[o]), abs=1e-3 * 1e-9)
    ds = branch_dataset(cs, branch, [two])
    assert ds.attrs["branches"] == 2 and set(np.unique(ds.orbit_periods.values)) == {1, 2}
    assert ds.period_doubling.values.sum() == 2          # 11.29 nm (period 1 -> 2), 10.47 nm (2 -> 4)
    second = ds.z.values[ds.period_doubling.values & (ds.branch.values == 1)]
    assert second == pytest.approx([10.465e-9], abs=0.01e-9)


def test_two_mode_biolever_in_liquid_overlays_its_time_integrated_curve_and_its_impact_regimes():
    """am-approach-advanced/1 (two eigenmodes, Q = 1.2 and 2, Hertz) from 10.5 to 7.5 nm: one
    stable branch without folds, on which the time-integrated approach (20 nm/s) lies, and
    the grazings where an impact per cycle appears (0 -> 1 at 10.01 nm, 1 -> 2 at 8.76 nm)
    where the time-integrated impacts per cycle step up."""
    raw = examples.load("am-approach-advanced/1")
    raw["approach"].update({"z_start": "10.5 nm", "z_end": "7.5 nm"})
    raw["output"]["time_histories"] = {"amplitude_ratios": []}
    del raw["simulation"]["points_per_cycle"]
    raw["simulation"]["points"] = 300
    ds = run_continuation({**raw, "continuation": {"step": "0.02 nm"}})
    assert ds.attrs["continuation_status"] == "complete" and ds.stable.values.all()
    assert not ds.fold.values.any()
    run = vedapy.run(raw)
    z = run.z.values
    o = np.argsort(ds.z.values)
    np.testing.assert_allclose(run.amplitude.values, np.interp(z, ds.z.values[o], ds.amplitude.values[o]),
                               atol=0.01e-9)
    grazing = np.sort(np.array([float(v.split()[0]) for v in ds.attrs["grazings"].split(", ")])) * 1e-9
    steps = np.flatnonzero(np.diff(np.floor(run.impacts.values + 1e-9)) > 0)
    stepped = np.sort(0.5 * (z[steps] + z[steps + 1]))
    assert grazing.size == stepped.size == 2
    np.testing.assert_allclose(grazing, stepped, atol=0.03e-9)


def test_a_period_one_orbit_continued_as_a_period_two_orbit_is_the_same_with_squared_multipliers():
    one = run_continuation(ex1(start="30.5 nm", end="29.5 nm", step="0.1 nm"))
    two = run_continuation(ex1(start="30.5 nm", end="29.5 nm", step="0.1 nm", periods=2))
    assert two.attrs["orbit_periods"] == 2 and two.attrs["continuation_status"] == "complete"
    o = np.argsort(one.z.values)
    np.testing.assert_allclose(two.amplitude.values, np.interp(two.z.values, one.z.values[o], one.amplitude.values[o]),
                               atol=1e-4 * 1e-9)
    mu1 = one.floquet_multipliers.values[0, :, 0] + 1j * one.floquet_multipliers.values[0, :, 1]
    mu2 = two.floquet_multipliers.values[0, :, 0] + 1j * two.floquet_multipliers.values[0, :, 1]
    np.testing.assert_allclose(np.sort_complex(mu2), np.sort_complex(mu1 ** 2), atol=1e-7)


def test_a_discontinuous_period_map_is_crossed_by_a_restart_jkr():
    """JKR's force jumps at contact (the neck forms at d = 0 and breaks below it): the first
    orbit that touches loses a finite energy, so the period map, and the branch, jump where
    the orbit grazes. The continuation stops there, says so, and restarts past it from the
    state a time integration reaches; both pieces lie on the time-integrated approach."""
    raw = examples.load(EX1)
    raw["sample"] = {"model": "jkr", "tip_radius": "10 nm", "tip_youngs_modulus": "130 GPa",
                     "tip_poisson": 0.3, "youngs_modulus": "1 GPa", "poisson": 0.3,
                     "adhesion_force": "1.4167 nN"}
    raw["approach"].update({"z_start": "30.6 nm", "z_end": "29.4 nm"})
    raw["output"]["time_histories"] = {"amplitude_ratios": []}
    del raw["simulation"]["points_per_cycle"]
    raw["simulation"]["points"] = 100
    ds = run_continuation(raw)
    assert ds.attrs["status"] == "complete" and ds.attrs["branches"] == 2
    assert "restarted past where the period map was discontinuous" in ds.attrs["continuation_status"]
    first, second = (ds.branch.values == 0), (ds.branch.values == 1)
    z_stop, z_restart = ds.z.values[first][-1], ds.z.values[second][0]
    assert 0 < z_stop - z_restart < 0.1e-9
    assert np.all(ds.dissipated_energy.values[first] < 1e-22)       # no touch: no loss
    assert np.all(ds.dissipated_energy.values[second] > 1e-20)      # the neck's hysteresis
    run = vedapy.run(raw)
    z = run.z.values
    for piece in (first, second):
        zp, ap = ds.z.values[piece], ds.amplitude.values[piece]
        o = np.argsort(zp)
        sel = (z > zp.min()) & (z < zp.max()) & (np.abs(z - z_stop) > 0.15e-9)
        assert sel.sum() > 10
        np.testing.assert_allclose(run.amplitude.values[sel], np.interp(z[sel], zp[o], ap[o]), atol=0.05e-9)
