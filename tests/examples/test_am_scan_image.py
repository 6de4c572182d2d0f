"""am-scan-basic images (scan.lines, scan.retrace, [height_map]; tools.raster): the image's
lines are VEDA's scan line, strung together as a real AFM scans them.

Small, fast scans of the am-scan-basic/4 cantilever (150 kHz, A0 = 10 nm, A/A0 = 0.85):
a 6 nm line of 500 drive cycles (lines_per_second 300) in 50 points, a few lines.
"""
import numpy as np
import pytest

import vedapy
from vedapy.config.load import dumps_toml

NM = 1e-9


def base(**scan):
    cfg = vedapy.examples.load("am-scan-basic/4")
    cfg["scan"] = {"size": "6 nm", "lines_per_second": 300, **scan}
    cfg["feature"] = {"shape": "step", "height": "1 nm", "width": "2 nm"}
    cfg["simulation"]["points"] = 50
    return cfg


def on_map(cfg, heights, pixel_size, **extra):
    cfg = dict(cfg)
    cfg.pop("feature")
    cfg["height_map"] = {"heights": heights, "pixel_size": pixel_size, **extra}
    return cfg


@pytest.fixture(scope="module")
def line():
    return vedapy.run(base())


@pytest.fixture(scope="module")
def image():
    return vedapy.run(base(lines=3, retrace=True))


def test_the_image_has_every_variable_of_the_line_on_y_and_x(line, image):
    assert image.sizes["y"] == 3 and image.sizes["x"] == line.sizes["x"] == 50
    np.testing.assert_allclose(image.y.values, (np.arange(3) + 0.5) * 6 * NM / 3, rtol=1e-12)
    assert image.y.attrs["units"] == "m" and image.x.attrs["units"] == "m"
    np.testing.assert_array_equal(image.x.values, line.x.values)
    for name, var in line.data_vars.items():
        for n in (name, name + "_retrace"):
            assert image[n].dims == ("y",) + var.dims, n
            assert image[n].attrs["units"] == var.attrs["units"], n
    assert image.attrs["lines"] == 3 and image.attrs["passes"] == 6
    assert image.attrs["drive_cycles"] == 6 * line.attrs["drive_cycles"]


def test_the_first_line_of_an_image_is_the_single_line_exactly(line, image):
    """The same engage, the same noise stream from the scan's start: the first trace of
    an image is VEDA's scan line, bit for bit (the noise of later passes runs on)."""
    first = image.isel(y=0)
    for name in line.data_vars:
        np.testing.assert_array_equal(first[name].values, line[name].values, err_msg=name)
    assert not np.array_equal(image.topography.values[1], line.topography.values)   # (other noise)


def test_trace_and_retrace_of_a_step_are_mirror_images():
    """A step centred in the scan, no noise, 4500 cycles a pass (the controller settles on
    the flat ends): the retrace at x is the trace at size - x (within 0.01 nm), while at
    the same x they differ by the controller's lag on the edges (0.9 nm)."""
    cfg = base(lines_per_second=30, retrace=True)
    cfg["noise"] = {}
    ds = vedapy.run(cfg)
    assert ds.topography.dims == ("x",) and ds.topography_retrace.dims == ("x",)
    tr, re = ds.topography.values, ds.topography_retrace.values
    assert np.abs(re[::-1] - tr).max() < 0.01 * NM
    assert np.abs(re - tr).max() > 0.8 * NM
    # the lag: the trace climbs the step at x = 2 nm, the retrace comes down it late
    x = ds.x.values
    edge = np.argmin(np.abs(x - 2.1 * NM))
    assert tr[edge] < 0.5 * NM < re[edge]


def test_a_map_of_the_feature_reproduces_the_line():
    """A trapezoid (1 nm high, its kinks on pixel centres: the map's straight segments are
    the trapezoid itself) scanned as a one-line image of a map and as VEDA's feature: the
    same topography and amplitude within rounding."""
    cfg = base()
    cfg["feature"] = {"shape": "trapezoid", "height": "1 nm", "width": "2.1 nm", "top_width": "1.1 nm"}
    feature = vedapy.run(cfg)
    x = (np.arange(60) + 0.5) * 0.1
    row = np.interp(x, [1.95, 2.45, 3.55, 4.05], [0, 1, 1, 0])         # nm
    mapped = vedapy.run(on_map(dict(cfg, scan=dict(cfg["scan"], lines=1)), np.tile(row, (3, 1)), "0.1 nm"))
    assert mapped.topography.dims == ("y", "x") and mapped.sizes["y"] == 1
    for name, tol in (("topography", 1e-4 * NM), ("sample_height", 1e-6 * NM), ("amplitude", 1e-4 * NM)):
        np.testing.assert_allclose(mapped[name].values[0], feature[name].values, rtol=0, atol=tol, err_msg=name)


def test_on_a_flat_map_every_line_gives_the_same_topography():
    """A flat map with noise: the lines agree with one another to 2 pm (the controller's
    residual from the engage, within VEDA's 1.5 % tolerance, dies out over the first
    line: there within 10 pm), each line flat within its noise."""
    ds = vedapy.run(on_map(base(lines=4), np.zeros((4, 60)), "0.1 nm"))
    topo = ds.topography.values[:, 25:]        # (each line's second half)
    assert np.all(topo.std(axis=1) < 0.01 * NM)
    means = topo.mean(axis=1)
    assert np.ptp(means[1:]) < 0.002 * NM
    assert abs(means[0] - means[1]) < 0.01 * NM
    assert np.abs(ds.topography.values).max() < 0.1 * NM
    assert np.abs(ds.sample_height.values).max() == 0.0


def test_a_map_from_python_is_stored_in_the_result_and_reruns():
    """An array given to vedapy.run is kept in the result's config as TOML (nested lists),
    and the config parses back to the same map."""
    heights = np.arange(12.0).reshape(3, 4) / 10
    cfg = on_map(base(lines=2, size="2 nm"), heights, "0.5 nm", material=heights > 0.5,
                 sample={"model": "dmt", "youngs_modulus": "1 GPa"})
    parsed = vedapy.parse(cfg)
    text = dumps_toml(parsed.raw)
    again = vedapy.parse(__import__("tomllib").loads(text))
    np.testing.assert_array_equal(again.height_map.load().heights, parsed.height_map.load().heights)
    np.testing.assert_array_equal(again.height_map.load().material, heights > 0.5)
