"""contact-scan images (scan.lines, scan.retrace, [height_map]; tools.raster with
tools.contact_scan.ContactScanner): the image's lines are VEDA's contact scan line, strung
together as a real AFM scans them.

Small scans of the contact-scan/1 cantilever (0.6 N/m, 10 kHz, Q = 50, setpoint 2 nm) with
KI = 0.01 (the example's 0.02 lets the contact resonance grow: test_contact_scan): a 20 nm
line over a 2 nm step 10 nm wide (x = 5-15 nm), 1e5 controller samples a pass, 100 points.
"""
import numpy as np
import pytest

import vedapy
from vedapy.cli import main
from vedapy.config.errors import ConfigError
from vedapy.results.io import read_result, write_netcdf
from vedapy.tools import TOOLS

NM = 1e-9
K, SETPOINT = 0.6, 2e-9


def base(**scan):
    cfg = vedapy.examples.load("contact-scan/1")
    cfg["controller"]["integral_gain"] = 0.01
    cfg["scan"] = {"size": "20 nm", "lines_per_second": 10, **scan}
    cfg["feature"] = {"shape": "step", "height": "2 nm", "width": "10 nm"}
    cfg["simulation"] = {"points": 100}
    return cfg


@pytest.fixture(scope="module")
def line():
    return vedapy.run(base())


@pytest.fixture(scope="module")
def image():
    return vedapy.run(base(lines=2, retrace=True))


def test_the_image_has_every_variable_of_the_line_on_y_and_x(line, image):
    assert image.sizes["y"] == 2 and image.sizes["x"] == line.sizes["x"] == 100
    np.testing.assert_allclose(image.y.values, (np.arange(2) + 0.5) * 20 * NM / 2, rtol=1e-12)
    assert image.y.attrs["units"] == "m" and image.x.attrs["units"] == "m"
    np.testing.assert_array_equal(image.x.values, line.x.values)
    assert set(line.data_vars) >= {"topography", "measurement_error", "deflection", "deflection_error",
                                   "mean_force", "indentation"}
    for name, var in line.data_vars.items():
        for n in (name, name + "_retrace"):
            assert image[n].dims == ("y", "x"), n
            assert image[n].attrs["units"] == var.attrs["units"], n
    assert image.attrs["lines"] == 2 and image.attrs["passes"] == 4
    assert image.attrs["title"] == "contact scan: hertz, step, 2 lines"
    # four passes of 1e5 samples after the same engage as the line's
    assert image.attrs["controller_samples"] - line.attrs["controller_samples"] == 3 * 100_000


def test_the_first_line_of_an_image_is_the_single_line_exactly(line, image):
    """The same engage, the same table of heights: the first trace of an image is VEDA's
    contact scan line, bit for bit."""
    first = image.isel(y=0)
    for name in line.data_vars:
        np.testing.assert_array_equal(first[name].values, line[name].values, err_msg=name)


def test_trace_and_retrace_of_a_step_are_mirror_images(image):
    """A step centred in the scan (the controller settles on the flat ends and on top:
    |deflection error| < 1e-4 nm at both ends of each pass): on every line the retrace at x
    is the trace at size - x within 0.001 nm (1e-4 nm measured), while at the same x they
    differ by the controller's lag on the edges (1.67 nm): the trace climbs the step at
    x = 5 nm late, the retrace comes down it late."""
    x = image.x.values
    up = np.argmin(np.abs(x - 5.1 * NM))          # the first point on the step
    for j in range(2):
        tr, re = image.topography.values[j], image.topography_retrace.values[j]
        e, er = image.deflection_error.values[j], image.deflection_error_retrace.values[j]
        assert max(abs(e[0]), abs(e[-1]), abs(er[0]), abs(er[-1])) < 1e-4 * NM
        assert np.abs(re[::-1] - tr).max() < 0.001 * NM
        assert np.abs(re - tr).max() > 1.5 * NM
        assert tr[up] < 1.0 * NM < re[up]
        np.testing.assert_allclose(image.deflection_retrace.values[j][::-1], image.deflection.values[j],
                                   atol=1e-4 * NM)


@pytest.fixture(scope="module")
def flat():
    """A flat height map 3 nm high (20 x 3 pixels of 1 nm), 3 lines of 50 points."""
    cfg = vedapy.examples.load("contact-scan/1")
    cfg.pop("feature")
    cfg["controller"]["integral_gain"] = 0.01
    cfg["scan"] = {"lines_per_second": 50, "lines": 3}
    cfg["height_map"] = {"heights": np.full((3, 20), 3.0), "pixel_size": "1 nm"}
    cfg["simulation"] = {"points": 50}
    return vedapy.run(cfg)


def test_a_flat_map_holds_the_setpoint_on_every_line(flat):
    """The steady state of the controller on a flat sample: the deflection at its setpoint
    and the mean force k u_sp = 0.6 N/m x 2 nm = 1.2 nN (the static cantilever, eq. 101
    without q'' and q'), at every point of every line within 0.1 % (3.2e-4 on the first
    line, where the engage's oscillation dies out; 1e-10 on the others); the topography is
    the map's 3 nm (the tip engages on it: Z - Z_engaged + h(start)) within 1e-3 nm
    (1e-3 pm measured)."""
    assert flat.sizes["y"] == 3 and flat.sizes["x"] == 50
    assert flat.attrs["title"] == "contact scan: hertz, height map, 3 lines"
    np.testing.assert_allclose(flat.deflection.values, SETPOINT, rtol=1e-3)
    np.testing.assert_allclose(flat.mean_force.values, K * SETPOINT, rtol=1e-3)
    np.testing.assert_allclose(flat.deflection.values[1:], SETPOINT, rtol=1e-6)
    np.testing.assert_allclose(flat.topography.values, 3 * NM, atol=1e-3 * NM)
    np.testing.assert_allclose(flat.sample_height.values, 3 * NM, rtol=1e-12)
    assert np.abs(flat.measurement_error.values).max() < 1e-3 * NM


def test_the_image_is_drawn_and_exported_in_contact_channels(image, tmp_path):
    """The figure and the Gwyddion export show the contact channels: topography,
    measurement error, deflection error (the controller's error: no amplitude or phase)
    and mean force, trace beside retrace."""
    fig = TOOLS.get("contact-scan").figure(image)
    titles = [ax.get_title() for ax in fig.axes if ax.get_label() != "<colorbar>" and ax.get_visible()]
    assert titles == [f"{n}: {p}" for n in ("topography", "measurement_error", "deflection_error",
                                            "mean_force") for p in ("trace", "retrace")]
    nc = write_netcdf(image, tmp_path / "img.nc", 'tool = "contact-scan"\n')
    assert main(["export", str(nc), "--gsf", str(tmp_path / "img.gsf")]) == 0
    written = sorted(p.name for p in tmp_path.glob("img_*.gsf"))
    assert written == sorted(f"img_{n}{r}.gsf" for n in ("topography", "measurement_error",
                                                         "deflection_error", "mean_force")
                             for r in ("", "_retrace"))
    back = read_result(nc)
    assert back.deflection_error.dims == ("y", "x")


@pytest.mark.parametrize("change, message", [
    ({"scan": {"size_y": "10 nm"}}, r"scan.size_y = 10 nm is used by an image only"),
    ({"height_map": {"heights": [[0.0, 1.0], [0.0, 1.0]], "pixel_size": "1 nm"}},
     r"\[feature\] and \[height_map\] are both given"),
    ({"scan": {"lines": 0}}, r"scan.lines"),
])
def test_bad_image_input_names_the_key(change, message):
    cfg = base()
    for section, table in change.items():
        cfg[section] = {**cfg.get(section, {}), **table}
    with pytest.raises(ConfigError, match=message):
        vedapy.parse(cfg)
