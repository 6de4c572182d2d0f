"""contact-scan (manual III K) against VEDA's own curves and against the physics it rests on.

VEDA's points lie at the end of their windows (x); its topography is the mean of the held Z
over the two windows ending there (centred one window before x), its deflection error and
indentation are the values at the window's last step. vedapy's point is one window centred
at its x: the comparisons below shift VEDA's x accordingly. Both runs hold the same
physics; VEDA's deflection alternates from point to point by up to +-0.13 nm (the contact
resonance, sampled once per window), so its deflection and forces are compared after a
9-point running mean of both curves.
"""
from functools import lru_cache

import numpy as np
import pytest

import vedapy
from vedapy.config.errors import ConfigError
from vedapy.interactions.laws import hertz_sphere_coefficient
from vedapy.notices import UnusedSettingWarning
from vedapy.tools import TOOLS
from vedapy.tools.scan import EngageFailure
from vedapy.topography import feature_profile, feature_surface
from tests.conftest import interp_on, veda_curve, veda_json

NM = 1e9
EX1 = "scancontact_ex1"
WIDTHS = {"35 nm": EX1, "25 nm": "scancontact_ex1_LF25", "15 nm": "scancontact_ex1_LF15",
          "5 nm": "scancontact_ex1_LF5", "1 nm": "scancontact_ex1_LF1"}


@lru_cache(maxsize=None)
def _run(width: str = "35 nm"):
    """contact-scan/1 with the feature `width` wide (the manual's series): config, result."""
    cfg = vedapy.examples.load("contact-scan/1")
    cfg["feature"]["width"] = width
    return cfg, vedapy.run(cfg)


@pytest.fixture(scope="module")
def ex1():
    return _run()[1]


def _veda_on(ds, folder, name, var, shift_windows):
    """VEDA's curve `name` and vedapy's `var` [nm, nN] at VEDA's x shifted by
    `shift_windows` of VEDA's windows (its x spacing) to where vedapy's points are centred."""
    vx, vy = veda_curve(folder, name)
    shift = shift_windows * (vx[1] - vx[0])
    mine = interp_on(vx - shift, ds.x.values * NM, ds[var].values * NM)
    return vx, vy, mine


def _smooth(y, n=9):
    return np.convolve(y, np.ones(n) / n, mode="valid")


def _width_at(x, y, level):
    above = x[y >= level]
    return above.max() - above.min()


def test_ex1_topography_and_measurement_error_match_veda(ex1):
    """Manual fig. 74: the image of the 30 nm x 35 nm sinusoid is the sinusoid widened by the
    5 nm tip. vedapy's topography against VEDA's, point by point, within 0.05 nm (it
    differs by 0.032 nm at most); the image's width at half height as VEDA's (24.44 nm, the
    sample's 17.5 nm) within 0.05 nm; the measurement error's rms as VEDA's (5.662 nm)
    within 0.5 %."""
    vx, topo, mine = _veda_on(ex1, EX1, "Topog", "topography", 1.0)
    assert np.max(np.abs(mine - topo)) < 0.05
    key = veda_json(EX1, "key_numbers.json")
    ref = key["width_at_0.5_of_sample_height (level 15 nm)"]
    x = ex1.x.values * NM
    assert _width_at(x, ex1.topography.values * NM, 15.0) == pytest.approx(ref["topography"][2], abs=0.05)
    assert _width_at(x, ex1.sample_height.values * NM, 15.0) == pytest.approx(ref["sample"][2], abs=0.05)
    err = ex1.measurement_error.values * NM
    assert np.sqrt(np.mean(err ** 2)) == pytest.approx(key["ErrorZ_rms_nm"], rel=0.005)
    vx, verr, mine = _veda_on(ex1, EX1, "ErrorZ", "measurement_error", 0.5)
    assert np.max(np.abs(mine - verr)) < 0.1


def test_ex1_deflection_force_and_indentation_follow_veda(ex1):
    """After a 9-point running mean of both: vedapy's deflection error (deflection -
    setpoint; VEDA's DeflErr is setpoint - deflection) within 0.05 nm of VEDA's (0.023 nm
    apart at most), the mean force within 0.02 nN (0.006 nN), the indentation within 0.1 nm
    (0.064 nm: vedapy's is the window's largest, VEDA's the last step's)."""
    for name, var, sign, tol in (("DeflErr", "deflection_error", -1.0, 0.05),
                                 ("MeanForce", "mean_force", 1.0, 0.02),
                                 ("Indent", "indentation", 1.0, 0.1)):
        vx, vy, mine = _veda_on(ex1, EX1, name, var, 0.5)
        assert np.max(np.abs(_smooth(sign * mine) - _smooth(vy))) < tol, name


def test_flat_substrate_holds_the_force_k_times_the_setpoint(ex1):
    """Before the tip meets the feature (x < 1.2 nm) the controller holds the deflection at
    the setpoint, so the mean tip-sample force is k u_sp = 0.6 N/m x 2 nm = 1.2 nN (the
    static cantilever, eq. 101 without q'' and q'): each point's deflection within 0.1 % of
    2 nm and its force within 1 % (the contact resonance's oscillation, +-0.04 nN, is not
    a whole number of periods in a window), their means within 0.2 %. The indentation is
    Hertz's for the peak force, delta = (F / (4/3 E* sqrt R))^(2/3), to rounding at every
    point (the window's largest indentation is where its force is largest)."""
    cfg, _ = _run()
    flat = ex1.x.values < 1.2e-9
    assert flat.sum() > 20
    k, sp = 0.6, 2e-9
    defl, force = ex1.deflection.values[flat], ex1.mean_force.values[flat]
    np.testing.assert_allclose(defl, sp, rtol=1e-3)
    np.testing.assert_allclose(force, k * sp, rtol=1e-2)
    assert defl.mean() == pytest.approx(sp, rel=2e-3) and force.mean() == pytest.approx(k * sp, rel=2e-3)
    assert ex1.attrs["setpoint_force_n"] == pytest.approx(k * sp)
    sample = TOOLS.get("contact-scan").parse(cfg).sample
    coeff = hertz_sphere_coefficient(sample.params.e_star(), sample.tip_radius())
    np.testing.assert_allclose(ex1.indentation.values,
                               (ex1.peak_force_repulsive.values / coeff) ** (2.0 / 3.0), rtol=1e-12)


def _quasi_static_image(cfg, ds):
    """What the controller images where the tip stays in contact: with the cantilever static
    (u = F / k) and Hertz's indentation delta(F), Z = h* - delta - u, so the topography
    (Z from its engaged value) is h* - e - (delta(k (u_sp + e)) - delta(k u_sp)), h* the
    convolved surface (manual IV H) and e the deflection error. Returns the image, where the
    tip is in contact (a force above 0.2 nN), h* and the true profile."""
    parsed = TOOLS.get("contact-scan").parse(cfg)
    coeff = hertz_sphere_coefficient(parsed.sample.params.e_star(), parsed.sample.tip_radius())
    k, sp = float(parsed.cantilever.k[0]), parsed.controller.setpoint
    e = ds.deflection_error.values
    force = k * (sp + e)

    def delta(f):
        return (np.maximum(f, 0.0) / coeff) ** (2.0 / 3.0)
    h_star = feature_surface(parsed.feature, ds.x.values, parsed.scan.size, parsed.sample.tip_radius()).height
    plain = feature_profile(parsed.feature, parsed.scan.size).height(ds.x.values)
    return h_star - e - (delta(force) - delta(k * sp)), force > 0.2e-9, h_star, plain


STEP = {"feature": {"shape": "step", "height": "2 nm", "width": "10 nm", "convolution": True},
        "scan": {"size": "20 nm", "lines_per_second": 20}, "simulation": {"points": 500}}


@pytest.mark.parametrize("case", ["35 nm", "15 nm", "5 nm", "1 nm", "step"])
def test_image_is_the_convolved_surface_less_the_controllers_lag(case):
    """Convolution (manual IV H), exact on the sinusoids and on a step (whose image has the
    tip's arc at the corner): the topography is the quasi-static image of the convolved
    surface h* (see _quasi_static_image) wherever the tip is in contact, within 0.02 nm
    (0.015 nm at most; 0.1 nm on the 1 nm sinusoid, whose flanks are steep enough for the
    cantilever's dynamics to show, 0.057 nm), and h* itself within as much where the
    controller has settled (|e| < 0.01 nm; on the 1 nm sinusoid e also passes through 0 on
    the flanks, 0.044 nm off h*); the true profile is up to several nm away."""
    if case == "step":
        cfg = {**vedapy.examples.load("contact-scan/1"), **STEP}
        ds = vedapy.run(cfg)
    else:
        cfg, ds = _run(case)
    image, contact, h_star, plain = _quasi_static_image(cfg, ds)
    topo = ds.topography.values
    tol = 0.1e-9 if case == "1 nm" else 0.02e-9
    assert contact.mean() > 0.85
    assert np.max(np.abs(topo - image)[contact]) < tol
    settled = np.abs(ds.deflection_error.values) < 0.01e-9
    assert settled.sum() > 20
    assert np.max(np.abs(topo - h_star)[settled]) < tol
    assert np.max(np.abs(topo - plain)) > 1.5e-9


@pytest.mark.parametrize("width", ["25 nm", "15 nm", "5 nm", "1 nm"])
def test_width_series_topography_matches_veda(width):
    """Manual fig. 75, the feature widths 25, 15, 5 and 1 nm: vedapy's topography against
    VEDA's, point by point, within 0.05 nm (0.035 nm at most), on the 1 nm feature within
    0.25 nm (0.19 nm: its image's flanks rise 30 nm over a few nm, where half a window of
    x is a tenth of a nm of height)."""
    _, ds = _run(width)
    vx, topo, mine = _veda_on(ds, WIDTHS[width], "Topog", "topography", 1.0)
    assert np.max(np.abs(mine - topo)) < (0.25 if width == "1 nm" else 0.05)


def test_the_narrowest_feature_images_the_tip():
    """Manual III K 1: for very small features the measured geometry is the tip's circle of
    radius 5 nm on top: within 2 nm of the 1 nm feature's centre the topography lies within
    0.25 nm of 30 nm - R + sqrt(R^2 - (x - 20 nm)^2) (0.2 nm; the controller's lag)."""
    _, ds = _run("1 nm")
    x, r = ds.x.values * NM, 5.0
    near = np.abs(x - 20.0) < 2.0
    cap = 30.0 - r + np.sqrt(r * r - (x[near] - 20.0) ** 2)
    assert np.max(np.abs(ds.topography.values[near] * NM - cap)) < 0.25


def test_integral_gain_beyond_the_contact_resonances_damping_is_unstable():
    """The controller's integral action lags the contact resonance (omega_c = omega_1
    sqrt(1 + k_ts / k), 26 kHz for contact-scan/1 with k_ts = 3.5 N/m) by 90 deg: it acts
    as a negative damping k_ts KI omega_1 / omega_c^2, which with the sample-and-hold's
    half-sample delay (k_ts KP / (2 f_s)) cancels the cantilever's k / (omega_1 Q) at
    KI = 0.0195 (the example's 0.02 lets the oscillation grow by 4 over its line). On a flat
    sample the oscillation left by the engage dies out with KI = 0.01 and grows with 0.03
    until the controller cannot settle (VEDA's engage timeout, with its hints)."""
    cfg = vedapy.examples.load("contact-scan/1")
    cfg["feature"] = {"shape": "none"}
    cfg["scan"]["lines_per_second"] = 50
    cfg["simulation"]["points"] = 100
    cfg["controller"]["integral_gain"] = 0.01
    ds = vedapy.run(cfg)
    swing = ds.peak_force_repulsive.values - ds.peak_force_attractive.values
    assert swing[-1] < 0.05 * swing[0]
    np.testing.assert_allclose(ds.mean_force.values, 1.2e-9, rtol=1e-3)
    cfg["controller"]["integral_gain"] = 0.03
    with pytest.raises(EngageFailure, match=r"could not bring the deflection to controller.setpoint "
                                            r"= 2 nm .* decrease controller.proportional_gain"):
        vedapy.run(cfg)


@pytest.mark.parametrize("change, message", [
    ({"controller": {"sampling_frequency": "0.0001 MHz"}},
     r"controller.sampling_frequency = 0.0001 MHz is very low: .* allowed >= 0.000333 MHz"),
    ({"simulation": {"points": 2000}, "scan": {"lines_per_second": 1000}},
     r"scan.lines_per_second = 1000: the line lasts 1000 controller samples, fewer than "
     r"simulation.points = 2000"),
    ({"feature": {"width": "50 nm"}}, r"feature.width = 50 nm is out of range: allowed up to scan.size = 40 nm"),
    ({"controller": {"setpoint": 0}}, r"controller.setpoint.*other than zero"),
    ({"controller": {"setpoint": 0.9, "proportional_gain": -1}}, r"controller.proportional_gain"),
    ({"excitation": {"frequency": "10 kHz"}}, r"excitation: unknown section for tool 'contact-scan'"),
    ({"noise": {"signal_to_noise": 30}}, r"noise: unknown section for tool 'contact-scan'"),
    ({"simulation": {"transient_cycles": 10}}, r"simulation.transient_cycles: not used by tool 'contact-scan'"),
])
def test_bad_input_names_the_key(change, message):
    cfg = vedapy.examples.load("contact-scan/1")
    for section, table in change.items():
        cfg[section] = {**cfg.get(section, {}), **table}
    with pytest.raises(ConfigError, match=message):
        vedapy.parse(cfg)


def test_z_drag_is_warned_and_the_size_estimate_counts_samples():
    cfg = vedapy.examples.load("contact-scan/1")
    cfg["cantilever"]["z_drag"] = 1e-6
    with pytest.warns(UnusedSettingWarning, match="cantilever.z_drag"):
        parsed = vedapy.parse(cfg)
    size = TOOLS.get("contact-scan").estimate(parsed)
    # the line (0.1 s), the engage's dwell (4 Q / omega_1) and first check (10 windows of
    # 0.1 ms): a period of 10 kHz and 0.4 cycles per sample at 1 MHz
    seconds = 0.1 + 4 * 50 / (2 * np.pi * 10e3) + 10 * 1e-4
    assert size.cycles == pytest.approx(seconds * (10e3 + 0.4 * 1e6), rel=1e-9)
    assert size.output_points == 1000
