"""Sample geometry of the scanning tools (vedapy.topography): features, tip convolution
(manual IV H) against closed forms, height maps, and VEDA's own sample-height curves."""
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from pydantic import ValidationError
from scipy import optimize

from vedapy.config.errors import ConfigError, from_validation_error
from vedapy.topography import (FeatureConfig, HeightMap, HeightMapConfig, Profile, check_within,
                               feature_profile, feature_surface, height, load_height_map, material_at,
                               read_map_file)
from vedapy.topography.profile import Line, Wave

from ..conftest import REFERENCE, veda_curve

NM = 1e-9


def parse(**table) -> FeatureConfig:
    """[feature] as a tool validates it: errors in the config's terms."""
    try:
        return FeatureConfig(**table)
    except ValidationError as exc:
        raise from_validation_error(exc, "feature", FeatureConfig) from None


# ---- shapes -------------------------------------------------------------------------------
def test_veda_layout_step_centred_in_the_scan():
    f = parse(shape="step", height="2 nm", width="10 nm")
    x = np.array([0, 9.999, 10.001, 15, 19.999, 20.001, 30]) * NM
    np.testing.assert_array_equal(height(f, x, 30 * NM), [0, 0, 2 * NM, 2 * NM, 2 * NM, 0, 0])
    np.testing.assert_array_equal(material_at(f, x, 30 * NM), [0, 0, 1, 1, 1, 0, 0])


def test_trapezoid_sinusoid_cylinder_formulas():
    size = 100 * NM
    trap = feature_profile(parse(shape="trapezoid", height=-40, width=60, top_width=20), size)
    # base from 20 to 80 nm, flanks 20 nm long each, top (here the floor) from 40 to 60 nm
    x = np.array([20, 30, 40, 50, 60, 70, 80]) * NM
    np.testing.assert_allclose(trap.height(x) / NM, [0, -20, -40, -40, -40, -20, 0], atol=1e-12)
    sine = feature_profile(parse(shape="sinusoid", height=30, width=50), size)
    u = np.linspace(0, 50, 11)
    np.testing.assert_allclose(sine.height((25 + u) * NM) / NM, 15 * (1 - np.cos(2 * np.pi * u / 50)),
                               atol=1e-12)
    cyl = parse(shape="cylinder", width=20)
    assert cyl.height == pytest.approx(20 * NM)               # a cylinder's height is its diameter
    u = np.linspace(-9.9, 9.9, 23)
    np.testing.assert_allclose(height(cyl, (50 + u) * NM, size) / NM, 10 + np.sqrt(100 - u * u), rtol=1e-13)
    flat = feature_profile(parse(shape="none"), size)
    assert not flat.height(x).any() and not flat.material_at(x).any()


def test_sinusoid_periods_and_position():
    f = parse(shape="sinusoid", height=2, width=30, periods=3, position="20 nm")
    x = np.array([5, 10, 15, 20, 25, 35]) * NM          # base from 5 to 35 nm, period 10 nm
    np.testing.assert_allclose(height(f, x, 40 * NM) / NM, [0, 2, 0, 2, 0, 0], atol=1e-12)


# ---- config errors ------------------------------------------------------------------------
@pytest.mark.parametrize("table, needle", [
    (dict(shape="stepp"), "did you mean 'step'"),
    (dict(shape="trapezoid", height=1, width=10), "feature.top_width: not given; a trapezoid needs"),
    (dict(shape="trapezoid", width=10, top_width=12), "feature.top_width = 12 nm is out of range: allowed 0 nm to the width, 10 nm"),
    (dict(shape="step", top_width=3), "feature.top_width: not used by shape = 'step'"),
    (dict(shape="step", periods=2), "feature.periods: not used by shape = 'step'"),
    (dict(shape="none", width=5), "feature.width: not used by shape = 'none'"),
    (dict(shape="cylinder", width=10, height=4), "as high as its diameter, the width (10 nm)"),
    (dict(width=0), "feature.width = 0 nm is out of range: allowed > 0 nm"),
    (dict(width="3 GPa"), "feature.width = '3 GPa' is a modulus or pressure"),
    (dict(position="left"), "feature.position"),
    (dict(heigth=1), "did you mean 'height'"),
    (dict(sample={"model": "dmtt"}), "feature.sample.model = 'dmtt' is not a known model (did you mean 'dmt'?)"),
    (dict(sample={"model": "hertz", "youngs_modulus": "-1 GPa"}), "feature.sample.youngs_modulus = -1 GPa"),
])
def test_feature_errors_name_the_key(table, needle):
    with pytest.raises(ConfigError) as err:
        parse(**table)
    assert needle in str(err.value)
    assert "\n" not in str(err.value)


def test_feature_material_is_a_validated_sample():
    f = parse(shape="step", height=0, width=10, sample={"model": "dmt", "youngs_modulus": "1.2 GPa"})
    spec = f.material()
    assert spec.model == "dmt" and spec.params.youngs_modulus == pytest.approx(1.2e9)
    assert parse().material() is None


def test_check_within_names_parameter_value_range_and_unit():
    check_within(parse(width=10), 30 * NM)
    check_within(parse(width=10, position=5), 30 * NM)                  # touching the scan's start
    with pytest.raises(ConfigError, match=r"feature.width = 110 nm is out of range: allowed up to "
                       r"scan.size = 100 nm"):
        check_within(parse(width=110), 100 * NM)
    with pytest.raises(ConfigError, match=r"feature.position = 28 nm is out of range: allowed 5 nm to "
                       r"25 nm .*scan.size = 30 nm"):
        check_within(parse(width=10, position=28), 30 * NM)
    check_within(parse(shape="none"), 1 * NM)


# ---- tip convolution: closed forms ----------------------------------------------------------
R = 10 * NM


def test_step_edge_is_the_exact_corner_arc():
    H = 4 * NM
    p = feature_profile(parse(shape="step", height=H / NM, width=40), 100 * NM)       # 30 .. 70 nm
    edge = 30 * NM
    reach = math.sqrt(2 * R * H - H * H)                  # where the arc meets the substrate
    x = edge - np.linspace(0, 1.2 * reach, 2001)
    c = p.convolved(x, R)
    arc = H + np.sqrt(np.maximum(R * R - (x - edge) ** 2, 0)) - R
    expected = np.where(edge - x < reach, arc, 0.0)
    np.testing.assert_allclose(c.height, expected, rtol=0, atol=1e-15 * R)
    on_arc = edge - x < reach * (1 - 1e-9)
    np.testing.assert_array_equal(c.contact[on_arc], edge)
    np.testing.assert_array_equal(c.contact[edge - x > reach * (1 + 1e-9)], x[edge - x > reach * (1 + 1e-9)])


def test_never_below_the_surface_and_equal_on_flat_parts():
    rng = np.random.default_rng(4)
    size = 100 * NM
    for table in (dict(shape="step", height=-6, width=12), dict(shape="trapezoid", height=9, width=40, top_width=7),
                  dict(shape="sinusoid", height=25, width=15, periods=2), dict(shape="cylinder", width=18),
                  dict(shape="trapezoid", height=-30, width=30, top_width=0)):
        f = parse(**table)
        p = feature_profile(f, size)
        x = rng.uniform(0, size, 3000)
        c = p.convolved(x, R)
        h = p.height(x)
        assert np.all(c.height >= h - 1e-15 * R), table
        a, b = f.extent(size)
        flat = (x < a - R) | (x > b + R)
        np.testing.assert_array_equal(c.height[flat], h[flat])
        np.testing.assert_array_equal(c.contact[flat], x[flat])
        # the imaged height is the sample's height at the contact point (at a wall: its top)
        # seen by the sphere
        top = np.maximum(p.height(c.contact), p.height(np.nextafter(c.contact, -np.inf)))
        np.testing.assert_allclose(c.height, top + np.sqrt(R * R - (x - c.contact) ** 2) - R,
                                   rtol=0, atol=1e-12 * R)


def test_hole_narrower_than_the_tip_is_bridged():
    # a trench 8 nm wide and 20 nm deep: the sphere rests on both rims at the centre
    p = feature_profile(parse(shape="step", height=-20, width=8), 50 * NM)
    c = p.convolved(np.array([25 * NM]), R)
    assert c.height[0] == pytest.approx(math.sqrt(R * R - (4 * NM) ** 2) - R, rel=1e-13)


def test_straight_flank_offset():
    # on a long flank of slope s the apex rides R (sqrt(1 + s^2) - 1) above the surface
    p = feature_profile(parse(shape="trapezoid", height=60, width=200, top_width=80), 300 * NM)
    s = 60 / 60
    x = np.linspace(70, 100, 31) * NM                      # flank from 50 to 110 nm
    np.testing.assert_allclose(p.convolved(x, R).height, p.height(x) + R * (math.sqrt(1 + s * s) - 1),
                               rtol=1e-13)


def test_cylinder_images_as_a_circle_of_radius_r_plus_R():
    r = 6 * NM
    p = feature_profile(parse(shape="cylinder", width=2 * r / NM), 60 * NM)        # centre 30 nm
    u = np.linspace(-(r + R) * 1.1, (r + R) * 1.1, 4001)
    c = p.convolved(30 * NM + u, R)
    circle = r + np.sqrt(np.maximum((r + R) ** 2 - u * u, 0)) - R
    expected = np.where(np.abs(u) <= r + R, np.maximum(circle, 0.0), 0.0)
    np.testing.assert_allclose(c.height, expected, rtol=0, atol=1e-13 * R)


def _wave_profile(amplitude, period, periods=8):
    """A raised cosine of `periods` periods (valleys at 0, crests 2 amplitude) in 0..L."""
    L = periods * period
    return Profile((Line(-math.inf, 0.0, 0.0), Wave(0.0, L, 0.0, period, 0.0, 2 * amplitude),
                    Line(L, math.inf, 0.0)))


@pytest.mark.parametrize("curvature", [0.3, 0.99])      # a k^2 R < 1: the tip follows the sinusoid
def test_sinusoid_followed_when_valleys_are_wider_than_the_tip(curvature):
    period = 20 * NM
    k = 2 * np.pi / period
    a = curvature / (R * k * k)
    p = _wave_profile(a, period)
    # the sphere touches every point: its apex follows the offset curve of the surface
    xs = np.linspace(2 * period, 6 * period, 4001)
    slope = a * k * np.sin(k * xs)
    norm = np.sqrt(1 + slope * slope)
    X = xs - R * slope / norm
    Z = p.height(xs) + R / norm - R
    c = p.convolved(X, R)
    np.testing.assert_allclose(c.height, Z, rtol=0, atol=1e-12 * R)
    np.testing.assert_allclose(c.contact, xs, rtol=0, atol=1e-9 * R)
    depth = c.height.max() - c.height.min()
    assert depth == pytest.approx(2 * a, rel=1e-12)          # the full peak-to-peak depth


def _valley_apex(a, k, R):
    """Exact apex height above a valley bottom of z = -a cos(k u) (brute force + polish)."""
    f = lambda u: -(-a * np.cos(k * u) + np.sqrt(R * R - u * u) - R)
    u = np.linspace(0, R, 200001)
    i = int(np.argmin(f(u)))
    res = optimize.minimize_scalar(f, bounds=(u[max(i - 1, 0)], u[min(i + 1, u.size - 1)]),
                                   method="bounded", options={"xatol": 1e-16 * R})
    return -res.fun


@pytest.mark.parametrize("curvature", [1.5, 4.0, 20.0])   # a k^2 R > 1: valleys are clipped
def test_sinusoid_valleys_clipped_when_sharper_than_the_tip(curvature):
    period = 12 * NM
    k = 2 * np.pi / period
    a = curvature / (R * k * k)
    p = _wave_profile(a, period)
    valley, crest = 4 * period, 4.5 * period
    c = p.convolved(np.array([valley, crest]), R)
    assert c.height[1] == pytest.approx(2 * a, rel=1e-13)          # crests are imaged as they are
    apex = _valley_apex(a, k, R) + a            # in the raised cosine the valley bottom is at 0
    assert c.height[0] == pytest.approx(apex, rel=0, abs=1e-10 * R)
    depth = c.height[1] - c.height[0]
    assert depth < 2 * a * (1 - 1e-3)           # the apparent depth is short of the true one


def test_sinusoids_against_brute_force_maximisation():
    """Random raised cosines (1-7 periods, sharp crests included) under tips of 0.5-30 nm:
    the convolution is never below a dense brute-force maximisation (it finds the true
    maximum) and above it by no more than that grid's own error."""
    rng = np.random.default_rng(7)
    t = np.linspace(-1, 1, 100001)
    cases = [(18.0, 6.0, 3, 7.8 * NM, 120)]   # crests sharper than the grid, several under the tip
    cases += [(rng.uniform(-30, 30), rng.uniform(1, 60), int(rng.integers(1, 8)), rng.uniform(0.5, 30) * NM, 8)
              for _ in range(12)]
    for H, w, n, tip, count in cases:
        p = feature_profile(parse(shape="sinusoid", height=H, width=w, periods=n), 100 * NM)
        x = rng.uniform(50 - w / 2 - tip / NM, 50 + w / 2 + tip / NM, count) * NM
        ours = p.convolved(x, tip).height
        xs = x[:, None] + tip * t[None, :]
        brute = (p.height(xs) + tip * np.sqrt(1 - t * t) - tip).max(axis=1)
        assert np.all(ours >= brute - 1e-13 * tip)
        assert np.all(ours <= brute + 1e-4 * tip)


def test_scanned_surface_and_the_material_the_tip_rests_on():
    size = 40 * NM
    mat = {"model": "hertz", "youngs_modulus": "1 GPa"}
    bump = parse(shape="step", height=3, width=10, sample=mat)                  # 15 .. 25 nm
    x = np.array([5.0, 14.0, 20.0, 26.0]) * NM
    plain = feature_surface(bump, x, size, R)
    np.testing.assert_array_equal(plain.contact, x)
    np.testing.assert_array_equal(plain.height, height(bump, x, size))
    assert plain.material.tolist() == [False, False, True, False]
    seen = feature_surface(bump.model_copy(update={"convolution": True}), x, size, R)
    a, b = bump.extent(size)
    np.testing.assert_array_equal(seen.contact, [5 * NM, a, 20 * NM, b])
    assert seen.material.tolist() == [False, True, True, True]    # resting on the step's corners
    hole = parse(shape="step", height=-3, width=10, sample=mat, convolution=True)
    inside = feature_surface(hole, np.array([16.0, 20.0]) * NM, size, R)
    assert inside.material.tolist() == [False, False]              # bridged: on the substrate's rims
    with pytest.raises(ValueError, match="needs the tip radius"):
        feature_surface(hole, x, size, None)


def test_convolution_is_vectorised_over_any_shape():
    p = feature_profile(parse(shape="sinusoid", height=30, width=35), 40 * NM)
    x = np.linspace(0, 40, 60).reshape(3, 4, 5) * NM
    c = p.convolved(x, 5 * NM)
    assert c.height.shape == x.shape and c.contact.shape == x.shape
    flat = p.convolved(x.ravel(), 5 * NM)
    np.testing.assert_array_equal(c.height.ravel(), flat.height)


def test_bad_tip_radius():
    p = Profile.flat()
    for bad in (0.0, -1e-9, math.nan, math.inf):
        with pytest.raises(ValueError, match="tip_radius"):
            p.convolved([0.0], bad)


# ---- VEDA's own sample-height curves ---------------------------------------------------------
VEDA_SHAPES = {"1": "step", "2": "trapezoid", "3": "sinusoid", "4": "cylinder"}
HSAMPLE_RUNS = ["AMS_Ex1", "AMS_Ex2", "AMS_Ex3", "AMS_Ex4", "AMS_Ex5", "AMS_adv_Ex1",
                "PeakForce_ex3", "scancontact_ex1", "scancontact_ex1_LF25", "scancontact_ex1_LF15",
                "scancontact_ex1_LF5", "scancontact_ex1_LF1"]


def veda_feature(folder):
    """(FeatureConfig, scan size [m], tip radius [m]) from VEDA's driver.xml of a run."""
    path = REFERENCE / folder / "driver.xml"
    if not path.exists():
        pytest.skip(f"VEDA reference data not found at {path}")
    phases = {p.get("id"): p for p in ET.parse(path).getroot().iter("phase")}

    def value(phase, kind, key):
        return phases[phase].find(f"{kind}[@id='{key}']/current").text

    shape = VEDA_SHAPES[value("feature", "choice", "FeatureType")]
    table = dict(shape=shape, width=float(value("feature", "number", "LF")),
                 convolution=value("feature", "boolean", "WantTSCON") == "yes")
    if shape != "cylinder":
        table["height"] = float(value("feature", "number", "HF"))        # bare numbers: nm
    if shape == "trapezoid":
        table["top_width"] = float(value("feature", "number", "LF2"))
    return (parse(**table), float(value("sim", "number", "LS")) * NM,
            float(value("ts", "number", "Rtip")) * NM)


@pytest.mark.parametrize("folder", HSAMPLE_RUNS)
def test_veda_sample_height_is_reproduced(folder):
    """VEDA's 'Sample height vs X distance' from its inputs, to 1e-4 nm (the curves' 7
    significant digits in x and height)."""
    x, h = veda_curve(folder, "Hsample")
    feature, size, _ = veda_feature(folder)
    check_within(feature, size)
    np.testing.assert_allclose(height(feature, x * NM, size) / NM, h, rtol=0, atol=1e-4)


def _rising_through(x, z, level):
    i = np.flatnonzero((z[:-1] < level) & (z[1:] >= level))[0]
    return x[i] + (level - z[i]) * (x[i + 1] - x[i]) / (z[i + 1] - z[i])


@pytest.mark.parametrize("folder", ["scancontact_ex1", "scancontact_ex1_LF25", "scancontact_ex1_LF15",
                                    "scancontact_ex1_LF5", "scancontact_ex1_LF1"])
def test_veda_contact_scan_images_the_convolved_surface(folder):
    """Manual III K 1 (convolution on, 30 nm sinusoids 35 ... 1 nm wide, R = 5 nm). VEDA
    does not output its convolved surface; its measured topography minus the deflection
    error (the controller's lag, which the deflection shows) is the surface the tip sits
    on. On the rising flank, where the tip keeps contact, that surface crosses 5 and 15 nm
    within 0.15 nm of the convolution's crossings (the plain sinusoid: 3 to 5 nm away);
    for the wider features (35 ... 15 nm) it stays within 0.6 nm of h* in height there."""
    xt, topog = veda_curve(folder, "Topog")
    xd, deflection_error = veda_curve(folder, "DeflErr")
    np.testing.assert_array_equal(xt, xd)
    feature, size, tip = veda_feature(folder)
    profile = feature_profile(feature, size)
    surface = topog - deflection_error
    fine = np.linspace(0, size / 2, 20001)
    assert feature.convolution
    imaged = feature_surface(feature, fine, size, tip).height / NM
    plain = profile.height(fine) / NM
    for level in (5.0, 15.0):
        veda = _rising_through(xt, surface, level)
        assert abs(veda - _rising_through(fine / NM, imaged, level)) < 0.15
        assert abs(veda - _rising_through(fine / NM, plain, level)) > 3.0
    if feature.width >= 15 * NM:
        rising = xt < size / 2 / NM
        h_star = profile.convolved(xt[rising] * NM, tip).height / NM
        assert np.max(np.abs(surface[rising] - h_star)) < 0.6


# ---- height maps ----------------------------------------------------------------------------
def test_extruded_map_line_and_convolution_match_the_profile():
    dx = 0.5 * NM
    x = (np.arange(120) + 0.5) * dx
    row = np.where((x > 20 * NM) & (x < 35 * NM), 3 * NM, 0.0)
    hm = HeightMap.from_array(np.tile(row, (40, 1)), pixel_size=dx, material=np.tile(row > 0, (40, 1)))
    line = hm.line(7.3 * NM)
    np.testing.assert_allclose(line.height(x), row)
    assert line.material_at(np.array([19.9, 20.1, 34.9, 35.1]) * NM).tolist() == [False, True, True, False]
    xs = np.linspace(0, 60, 601) * NM
    two_d = line.convolved(xs, 4 * NM)
    three_d = hm.convolved_line(7.3 * NM, xs, 4 * NM)
    np.testing.assert_allclose(three_d.height, two_d.height, atol=1e-15)
    assert np.all(three_d.contact_y == 7.3 * NM)
    np.testing.assert_array_equal(three_d.material, line.surface(xs, 4 * NM).material)
    assert three_d.material.any() and not three_d.material.all()


def test_map_of_a_sphere_images_as_a_sphere_of_radius_r_plus_R():
    """A spherical cap (radius r, centre on the surface) under a sphere R: along the line
    through its centre, the image is a circle of radius r + R (within the pixelisation)."""
    r, tip, dx = 8 * NM, 5 * NM, 0.1 * NM
    n = 400
    c = np.arange(n) + 0.5
    X, Y = np.meshgrid(c * dx, c * dx)
    rho2 = (X - 20 * NM) ** 2 + (Y - 20 * NM) ** 2
    hm = HeightMap.from_array(np.sqrt(np.maximum(r * r - rho2, 0.0)), pixel_size=dx)
    u = np.linspace(-10, 10, 81) * NM
    img = hm.convolved_line(20 * NM, 20 * NM + u, tip)
    expected = np.sqrt(np.maximum((r + tip) ** 2 - u * u, 0.0)) - tip
    inside = np.abs(u) < 0.95 * (r + tip) * math.sqrt(1 - (tip / (r + tip)) ** 2)
    np.testing.assert_allclose(img.height[inside], expected[inside], atol=0.02 * NM)
    assert np.all(np.abs(img.contact_y - 20 * NM) < 2 * dx)


def test_map_files(tmp_path):
    from PIL import Image
    grid = np.array([[0.0, 1.0, 2.0], [3.0, 4.0, 5.0]])
    np.save(tmp_path / "m.npy", grid)
    (tmp_path / "m.csv").write_text("# heights in nm\n0, 1, 2\n3, 4, 5,\n")
    (tmp_path / "m.txt").write_text("0 1 2\n3\t4 5\n")
    for name in ("m.npy", "m.csv", "m.txt"):
        np.testing.assert_array_equal(read_map_file(tmp_path / name), grid)
    Image.fromarray(np.array([[0, 51, 255]], dtype=np.uint8)).save(tmp_path / "g8.png")
    np.testing.assert_allclose(read_map_file(tmp_path / "g8.png"), [[0, 0.2, 1.0]])
    Image.fromarray(np.array([[0, 65535, 13107]], dtype=np.uint16)).save(tmp_path / "g16.png")
    np.testing.assert_allclose(read_map_file(tmp_path / "g16.png"), [[0, 1.0, 0.2]])
    Image.fromarray(np.array([[0.5, -2.0]], dtype=np.float32)).save(tmp_path / "f.tif")
    np.testing.assert_allclose(read_map_file(tmp_path / "f.tif"), [[0.5, -2.0]])
    hm = load_height_map(tmp_path / "m.csv", size=30 * NM, height_scale=2 * NM)
    assert hm.pixel_size == pytest.approx(10 * NM)
    np.testing.assert_allclose(hm.heights, 2 * NM * grid)
    cfg = HeightMapConfig(file=str(tmp_path / "g8.png"), pixel_size="2 nm", height_scale="10 nm",
                          material_file=str(tmp_path / "g8.png"))
    m = cfg.load()
    np.testing.assert_allclose(m.heights, [[0, 2 * NM, 10 * NM]])
    assert m.material.tolist() == [[False, False, True]]


@pytest.mark.parametrize("name, content, needle", [
    ("a.csv", "1, 2, 3\n4, 5\n", "line 2 has 2 values, the first row 3"),
    ("b.csv", "1, x, 3\n", "line 1, column 2: 'x' is not a number"),
    ("c.csv", "1, nan\n", "not finite"),
    ("d.csv", "# nothing\n", "holds no numbers"),
    ("e.dat", "1 2\n", "unknown kind of file '.dat'"),
    ("f.png", "not an image", "is not a readable image"),
    ("g.npy", "not numpy", "not a plain NumPy array file"),
])
def test_malformed_map_files_say_which_and_what(tmp_path, name, content, needle):
    path = tmp_path / name
    path.write_text(content)
    with pytest.raises(ValueError) as err:
        read_map_file(path)
    assert needle in str(err.value) and name in str(err.value)


def test_map_file_refusals(tmp_path):
    from PIL import Image
    with pytest.raises(ValueError, match="no such file"):
        read_map_file(tmp_path / "missing.npy")
    np.save(tmp_path / "cube.npy", np.zeros((2, 2, 2)))
    with pytest.raises(ValueError, match="has 3 dimensions"):
        read_map_file(tmp_path / "cube.npy")
    rgb = np.zeros((2, 2, 3), dtype=np.uint8)
    rgb[0, 0] = (255, 0, 0)
    Image.fromarray(rgb).save(tmp_path / "colour.png")
    with pytest.raises(ValueError, match="colour .* image; its colours are a palette"):
        read_map_file(tmp_path / "colour.png")
    np.save(tmp_path / "m.npy", np.zeros((2, 3)))
    np.save(tmp_path / "mat.npy", np.zeros((3, 3)))
    with pytest.raises(ValidationError, match="differs from the height map's"):
        HeightMapConfig(file=str(tmp_path / "m.npy"), pixel_size=1, material_file=str(tmp_path / "mat.npy"))
    with pytest.raises(ValidationError, match="give either pixel_size or size"):
        HeightMapConfig(file=str(tmp_path / "m.npy"))
    with pytest.raises(ValueError, match="outside the map"):
        HeightMap.from_array(np.zeros((2, 3)), pixel_size=NM).line(5 * NM)
