"""Images of am-scan-basic (scan.lines, scan.size_y, scan.retrace, [height_map]): bad
input is one ConfigError naming the key, its value, the allowed range and the unit; the
scan surface of a map (topography.MapSurface) in 2-D."""
import numpy as np
import pytest

import vedapy
from vedapy.config.errors import ConfigError
from vedapy.topography import HeightMap, MapSurface

NM = 1e-9


def base(**scan):
    cfg = vedapy.examples.load("am-scan-basic/4")
    cfg["scan"] = {"size": "6 nm", "lines_per_second": 300, **scan}
    cfg["feature"] = {"shape": "step", "height": "1 nm", "width": "2 nm"}
    cfg["simulation"]["points"] = 50
    return cfg


def on_map(**table):
    cfg = base(lines=2)
    cfg.pop("feature")
    cfg["height_map"] = {"heights": np.zeros((4, 40)), "pixel_size": "0.2 nm", **table}
    return cfg


def _with(cfg, section, **values):
    cfg[section] = {**cfg.get(section, {}), **values}
    return cfg


def _without(cfg, section, key):
    del cfg[section][key]
    return cfg


BAD = {
    "lines zero": (lambda: base(lines=0), ["scan.lines = 0", "allowed >= 1 and <= 4096"]),
    "lines fraction": (lambda: base(lines=2.5), ["scan.lines = 2.5", "whole number"]),
    "size_y without lines": (lambda: base(size_y="5 nm"), ["scan.size_y = 5 nm", "set scan.lines"]),
    "size_y negative": (lambda: base(lines=4, size_y="-5 nm"), ["scan.size_y = -5 nm", "allowed > 0 nm"]),
    "retrace not a bool": (lambda: base(retrace="yes"), ["scan.retrace = 'yes'", "true or false"]),
    # less than one drive cycle per pixel: 150 kHz / 5000 lines/s = 30 cycles for 50 pixels
    "too fast for the pixels": (lambda: base(lines=4, lines_per_second=5000),
                                ["scan.lines_per_second = 5000 /s", "allowed up to 3000 /s",
                                 "one drive cycle per pixel", "simulation.points = 50"]),
    "feature larger than the scan": (lambda: _with(base(lines=4), "feature", width="8 nm"),
                                     ["feature.width = 8 nm", "allowed up to scan.size = 6 nm"]),
    "scan wider than the map": (lambda: _with(on_map(), "scan", size="10 nm"),
                                ["scan.size = 10 nm", "allowed up to the height map's length along x, 8 nm"]),
    "scan longer than the map": (lambda: _with(on_map(), "scan", size_y="1 nm"),
                                 ["scan.size_y = 1 nm", "along y, 0.8 nm"]),
    "map and feature": (lambda: _with(on_map(), "feature", shape="step"),
                        ["[feature] and [height_map] are both given"]),
    "map without lines": (lambda: _without(on_map(), "scan", "lines"), ["scan.lines is not set"]),
    "ragged rows": (lambda: on_map(heights=[[0, 1], [2]]), ["height_map.heights", "rows of different lengths"]),
    "not finite": (lambda: on_map(heights=[[0, float("nan")], [2, 3]]),
                   ["height_map.heights: 1 values are not finite", "row 1, column 2: nan"]),
    "text": (lambda: on_map(heights=[["a", "b"]]), ["height_map.heights", "expected real numbers"]),
    "three dimensions": (lambda: on_map(heights=np.zeros((2, 2, 2))),
                         ["height_map.heights", "has 3 dimensions (2, 2, 2)"]),
    "file and heights": (lambda: on_map(file="m.npy"), ["height_map.file: give file or heights, not both"]),
    "pixel size and size": (lambda: on_map(size="8 nm"), ["height_map.pixel_size", "both are given"]),
    "no pixel size": (lambda: _without(on_map(), "height_map", "pixel_size"),
                      ["height_map.pixel_size", "neither is given"]),
    "negative pixel": (lambda: on_map(pixel_size="-1 nm"), ["height_map.pixel_size = -1 nm", "allowed > 0 nm"]),
    "material of another shape": (lambda: on_map(material=np.zeros((3, 40))),
                                  ["height_map.material", "shape (3, 40)", "(4, 40)"]),
    "material without its sample": (lambda: on_map(material=np.ones((4, 40))),
                                    ["height_map.material marks pixels", "height_map.sample"]),
    "sample without a material map": (lambda: on_map(sample={"model": "dmt"}),
                                      ["height_map.sample is given", "height_map.material"]),
    "map keys without a map": (lambda: _with(base(), "height_map", pixel_size="1 nm"),
                               ["height_map.pixel_size", "needs file or heights"]),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_image_input_is_one_clear_error(case, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    np.save("m.npy", np.zeros((4, 40)))
    make, needles = BAD[case]
    with pytest.raises(ConfigError) as err:
        vedapy.parse(make())
    text = str(err.value)
    assert text.count("\n") == 0, text
    for needle in needles:
        assert needle in text, (needle, text)


@pytest.mark.parametrize("name, content, needle", [
    ("ragged.csv", "0, 1, 2\n3, 4\n", "line 2 has 2 values, the first row 3"),
    ("text.csv", "0, a, 2\n", "line 1, column 2: 'a' is not a number"),
    ("empty.csv", "# nothing\n", "holds no numbers"),
    ("broken.png", "not an image", "is not a readable image"),
    ("map.dat", "1 2\n", "unknown kind of file '.dat'"),
])
def test_malformed_map_files_name_the_key_and_the_file(tmp_path, name, content, needle):
    path = tmp_path / name
    path.write_text(content)
    cfg = on_map()
    del cfg["height_map"]["heights"]
    cfg["height_map"]["file"] = str(path)
    with pytest.raises(ConfigError) as err:
        vedapy.parse(cfg)
    assert f"height_map.file = {str(path)!r}" in str(err.value) and needle in str(err.value)


def test_a_map_file_sets_the_scan_to_its_size(tmp_path):
    np.save(tmp_path / "m.npy", np.zeros((5, 40)))
    cfg = base(lines=2)
    cfg.pop("feature")
    cfg["scan"].pop("size")
    cfg["height_map"] = {"file": str(tmp_path / "m.npy"), "pixel_size": "0.25 nm"}
    from vedapy.tools.raster import raster_plan
    plan = raster_plan(vedapy.parse(cfg))
    assert plan.size_x == pytest.approx(10 * NM) and plan.size_y == pytest.approx(1.25 * NM)
    np.testing.assert_allclose(plan.ys, [0.3125 * NM, 0.9375 * NM])
    assert plan.passes == 3 and plan.image


# ---- the surface a scan meets on a map, in 2-D -----------------------------------------
def _ridge_map(n=48, dx=0.25 * NM):
    """A ridge 2 nm high along x, 1 nm wide in y, centred at y = 6 nm, on a flat map."""
    c = (np.arange(n) + 0.5) * dx
    X, Y = np.meshgrid(c, c)
    return HeightMap.from_array(np.where(np.abs(Y - 6 * NM) < 0.5 * NM, 2 * NM, 0.0) + 0.0 * X,
                                pixel_size=dx)


def test_the_tip_beside_a_ridge_rests_on_it():
    """A sphere R = 4 nm on the line y = 3 nm, 3 nm beside a 2 nm high ridge (its near edge
    2.5 nm away): in 2-D it rests on the ridge's edge, its apex at
    2 nm + sqrt(R^2 - 2.375^2) - R (the nearest row of the ridge, at y = 5.625 nm); the line
    alone is flat."""
    hm = _ridge_map()
    R = 4 * NM
    x = np.linspace(1, 11, 21) * NM
    seen = MapSurface(hm, tip_radius=R).seen(x, 3 * NM)
    flat = MapSurface(hm).seen(x, 3 * NM)
    expected = 2 * NM + np.sqrt(R ** 2 - (2.625 * NM) ** 2) - R
    np.testing.assert_allclose(seen.height, expected, rtol=1e-12)
    assert np.all(flat.height == 0.0)


def test_the_map_convolution_is_the_grey_dilation_on_the_grid():
    """At the pixel centres the 2-D image of a map under a sphere is at least the grey
    dilation of the pixel grid by the sphere's cap (scipy.ndimage), the exact image of the
    grid's points, and above it only where the straight segments between the pixels of a
    row reach higher (by less than half a pixel times the steepest slope); and above the
    image along x alone, which misses what lies beside the line."""
    from scipy import ndimage
    rng = np.random.default_rng(3)
    dx, R = 0.5 * NM, 2 * NM
    heights = ndimage.gaussian_filter(rng.normal(0, 1, (30, 30)), 2) * 4 * NM
    hm = HeightMap.from_array(heights, pixel_size=dx)
    r = int(R // dx)
    u = np.arange(-r, r + 1) * dx
    U, V = np.meshgrid(u, u)
    cap = np.where(U ** 2 + V ** 2 <= R ** 2, np.sqrt(np.maximum(R ** 2 - U ** 2 - V ** 2, 0)) - R, -np.inf)
    grid = ndimage.grey_dilation(heights, structure=cap, mode="nearest")
    surface = MapSurface(hm, tip_radius=R)
    inner = slice(r, 30 - r)
    mine = np.array([surface.seen(hm.x, y).height for y in hm.y])
    assert np.all(mine[inner, inner] >= grid[inner, inner] - 1e-18)
    slope = np.abs(np.gradient(heights, dx, axis=1)).max()
    assert np.max(mine[inner, inner] - grid[inner, inner]) < slope * dx / 2
    # the rows beside the line count: along x alone the sphere would often rest lower
    along_x = np.array([hm.line(y).convolved(hm.x, R).height for y in hm.y])
    assert np.max(grid[inner, inner] - along_x[inner, inner]) > 0.1 * NM
    assert np.all(mine >= along_x - 1e-18)
