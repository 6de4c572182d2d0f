"""Time histories of the scanning tools (output.time_histories.x): each history is taken
where the tip reaches the requested x, holds what the scan measures there, and is
labelled with it; bad requests are refused in the config's terms.

What a history must agree with, and why to these tolerances:
* A history that spans exactly one output window (its x at the window's start, `cycles`
  the window's cycles) is that window's data: its A/A0 label is the window's
  amplitude_ratio to rounding (the same integrals), its sampled gap minimum lies above the
  window's exact min_gap by at most the sampling error of a minimum, 1/2 A (pi/spp)^2
  (spp samples per cycle: the minimum falls at most half a sample from one), and the mean
  of its samples is the window's mean force and topography to the rectangle rule.
* A history elsewhere spans parts of two windows: its label agrees with the scan's
  amplitude ratio interpolated at the history's middle to second order in the window
  (measured 2e-6 on the step of am-scan-basic/4, where the amplitude changes by 9e-4
  from one window to the next; 1e-5 allowed).
"""
import math

import numpy as np
import pytest

import vedapy
from vedapy.config.errors import ConfigError
from vedapy.results.io import read_result, write_netcdf
from vedapy.tools import TOOLS
from vedapy.tools.scan import line_windows

SPP = 400
NM = 1e-9


def _am_config():
    """am-scan-basic/4 (a 1 nm step, 10 to 20 nm, in a 30 nm line) without noise, in 100
    windows of 46 cycles: a history at the start of window 16 (substrate) and one at 15 nm
    (the step's top), each a window long."""
    cfg = vedapy.examples.load("am-scan-basic/4")
    del cfg["noise"]
    cfg["simulation"]["points"] = 100
    per, _ = line_windows(vedapy.parse(cfg))
    dx = 30e-9 * 33.33 / 150e3                    # the tip's travel in a drive cycle [m]
    cfg["output"] = {"time_histories": {"x": [f"{16 * per * dx / NM!r} nm", "15 nm"], "cycles": per}}
    return cfg, per, dx


@pytest.fixture(scope="module")
def am():
    cfg, per, dx = _am_config()
    return vedapy.run(cfg), per, dx


def sampled_amplitude(u):
    """The first-harmonic Fourier amplitude of whole cycles of SPP samples [m]."""
    theta = 2 * math.pi * np.arange(u.size) / SPP
    return 2 * abs(np.sum(u * np.exp(-1j * theta))) / u.size


def test_am_history_of_a_whole_window_is_that_windows_data(am):
    ds, per, dx = am
    x = ds.x.values
    w = x[1] - x[0]
    k = 16
    assert float(ds.history_requested_x[0]) == pytest.approx(k * per * dx, rel=1e-12)
    assert float(ds.history_x[0]) == pytest.approx(x[k] - w / 2, abs=1e-6 * w)   # the window's start
    assert float(ds.history_cycles[0]) == per and ds.sizes["time"] == per * SPP
    label = float(ds.history_amplitude_ratio[0])
    assert label == pytest.approx(float(ds.amplitude_ratio[k]), rel=1e-12)
    assert sampled_amplitude(ds.deflection.values[0]) / 10e-9 == pytest.approx(label, abs=1e-6)
    bound = 0.5 * float(ds.amplitude[k]) * (math.pi / SPP) ** 2
    assert 0.0 <= ds.gap.values[0].min() - float(ds.min_gap[k]) <= bound
    assert ds.force.values[0].mean() == pytest.approx(float(ds.mean_force[k]), rel=1e-4)
    assert ds.topography_history.values[0].mean() == pytest.approx(float(ds.topography[k]), abs=1e-13)
    # the modal response of the one mode is the deflection (photodiode slope 1)
    assert np.allclose(ds.mode_displacement.values[0, 0], ds.deflection.values[0], rtol=0, atol=1e-15)
    assert np.allclose(np.diff(ds.time.values), 1 / (SPP * 150e3), rtol=1e-9)


def test_am_history_on_the_step_agrees_with_the_scan_there(am):
    ds, per, dx = am
    x = ds.x.values
    start = float(ds.history_x[1])
    assert 0.0 <= start - 15e-9 < dx                        # the first cycle at or after x
    middle = start + 0.5 * per * dx
    assert 10e-9 < start and middle < 20e-9 - per * dx       # on the step's top
    label = float(ds.history_amplitude_ratio[1])
    assert label == pytest.approx(np.interp(middle, x, ds.amplitude_ratio.values), abs=1e-5)
    assert sampled_amplitude(ds.deflection.values[1]) / 10e-9 == pytest.approx(label, abs=1e-6)
    bound = 0.5 * np.interp(middle, x, ds.amplitude.values) * (math.pi / SPP) ** 2
    assert ds.gap.values[1].min() == pytest.approx(np.interp(middle, x, ds.min_gap.values), abs=bound)
    # Z follows the step: the topography the history saw is the step's height (1 nm), as
    # the scan's there, to its lag
    assert ds.topography_history.values[1].mean() == pytest.approx(np.interp(middle, x, ds.topography.values),
                                                                   abs=1e-13)


def test_am_figure_shows_the_histories_labelled_with_their_x(am):
    ds, _, _ = am
    fig = TOOLS.get("am-scan-basic").figure(ds)
    timed = [ax for ax in fig.axes if ax.get_xlabel().startswith("time")]
    assert len(timed) == 2                                   # deflection and force
    labels = [t.get_text() for t in timed[0].get_legend().get_texts()]
    assert labels[0].startswith("x = 4.906 nm, A/A0 = 0.85")
    assert labels[1].startswith("x = 15.01 nm (asked 15.00 nm), A/A0 = 0.849")


CONTACT = {
    "tool": "contact-scan",
    "cantilever": {"k": "0.6 N/m", "Q": 5, "f": "10 kHz"},
    "scan": {"size": "3 nm", "lines_per_second": 100}, "feature": {"height": "1 nm", "width": "1 nm"},
    "sample": {"model": "hertz"}, "simulation": {"points": 20},
    # 20 windows of 0.5 ms (5 periods of f_1, 0.15 nm): 0.4 nm on the substrate, 1.5 nm the
    # start of window 10, on the step
    "output": {"time_histories": {"x": ["0.4 nm", "1.5 nm"], "cycles": 5}},
}


@pytest.fixture(scope="module")
def contact(tmp_path_factory):
    ds = vedapy.run(CONTACT)
    path = tmp_path_factory.mktemp("contact") / "line.nc"
    write_netcdf(ds, path, "")
    return ds, read_result(path)


def test_contact_history_mean_deflection_is_the_scans_there(contact):
    ds, _ = contact
    x = ds.x.values
    w = x[1] - x[0]
    window = ds.attrs["window_s"]
    assert ds.sizes["time"] == 5 * SPP                      # 5 periods of f_1 at SPP samples each
    assert np.allclose(np.diff(ds.time.values), window / (5 * SPP), rtol=1e-9)
    assert list(ds.history_cycles.values) == [5.0, 5.0]
    d = ds.deflection_history.values                        # (ds.deflection: the scan's, per point)
    for j in range(2):
        assert float(ds.history_deflection[j]) == pytest.approx(d[j].mean(), rel=1e-12)
    # on the flat substrate, where the controller holds the setpoint
    assert float(ds.history_deflection[0]) == pytest.approx(2e-9, abs=1e-13)
    assert float(ds.history_deflection[0]) == pytest.approx(np.interp(0.4e-9 + w / 2, x, ds.deflection.values),
                                                            abs=1e-13)
    # on the step: the history is window 10, its mean deflection the window's to the
    # rectangle rule (2000 samples: measured 4e-15 m)
    k = 10
    assert float(ds.history_x[1]) == pytest.approx(x[k] - w / 2, abs=1e-6 * w)
    assert float(ds.history_deflection[1]) == pytest.approx(float(ds.deflection[k]), abs=1e-13)
    assert float(ds.history_deflection[1]) - 2e-9 > 1e-11          # it is not the setpoint there
    assert 0.0 <= ds.gap.values[1].min() - float(ds.min_gap[k]) <= 1e-13
    assert ds.topography_history.values[1].mean() == pytest.approx(float(ds.topography[k]), abs=1e-13)
    assert ds.force.values[1].mean() == pytest.approx(float(ds.mean_force[k]), rel=1e-5)


def test_contact_histories_survive_the_file_and_are_drawn(contact, tmp_path):
    ds, back = contact
    for name in ("history_x", "history_requested_x", "history_deflection", "history_cycles"):
        assert np.array_equal(back[name].values, ds[name].values), name
    assert np.array_equal(back.deflection_history.values, ds.deflection_history.values)
    fig = TOOLS.get("contact-scan").figure(back)
    timed = [ax for ax in fig.axes if ax.get_xlabel().startswith("time")]
    assert [ax.get_ylabel().split(" [")[0] for ax in timed] == ["deflection", "tip-sample force"]
    from vedapy.results.io import write_csv
    written = write_csv(back, tmp_path / "line.csv")
    assert any(p.name == "line_history_time.csv" for p in written)


IMAGE = {
    "tool": "am-scan-advanced",
    "cantilever": {"k": "0.3 N/m", "Q": 100, "f": "150 kHz"},
    "excitation": {"frequency": "150 kHz", "free_amplitude": "10 nm"},
    "scan": {"size": "3 nm", "lines_per_second": 333, "lines": 2}, "controller": {"setpoint": 0.85},
    "lockin": {"time_constant": "50 us"}, "feature": {"height": "1 nm", "width": "1 nm"},
    "sample": {"model": "dmt", "youngs_modulus": "60 GPa"}, "simulation": {"points": 20},
    "output": {"time_histories": {"x": ["0.3 nm"], "cycles": 23, "lines": [1]}},
}


def test_image_history_is_taken_on_the_line_asked_for():
    ds = vedapy.run(IMAGE)
    assert ds.sizes["history"] == 1
    assert float(ds.history_y[0]) == pytest.approx(float(ds.y[1]))      # the second line
    x = ds.x.values
    middle = float(ds.history_x[0]) + 0.5 * (x[1] - x[0])
    label = float(ds.history_amplitude_ratio[0])
    assert label == pytest.approx(np.interp(middle, x, ds.amplitude_ratio.values[1]), abs=1e-4)
    assert ds.topography_history.values[0].mean() == pytest.approx(
        np.interp(middle, x, ds.topography.values[1]), abs=1e-12)
    fig = TOOLS.get("am-scan-advanced").figure(ds)         # the images, then the histories
    assert sum(ax.get_xlabel().startswith("time") for ax in fig.axes) == 2


def test_size_estimate_counts_the_history_samples():
    cfg, per, _ = _am_config()
    size = TOOLS.get("am-scan-basic").estimate(vedapy.parse(cfg))
    assert size.history_samples == 2 * per * SPP
    assert TOOLS.get("contact-scan").estimate(vedapy.parse(CONTACT)).history_samples == 2 * 5 * SPP


def _with(base, **th):
    import copy
    cfg = copy.deepcopy(base)
    cfg["output"]["time_histories"].update(th)
    return cfg


BAD = [
    (_with(CONTACT, x=["3.2 nm"]), ["output.time_histories.x = 3.2 nm", "allowed 0 to 3 nm", "scan.size = 3 nm"]),
    (_with(CONTACT, x=["2.9 nm"]), ["output.time_histories.cycles = 5", "x = 2.9 nm",
                                    "3.333 periods of f_1 left", "allowed up to 3 periods of f_1",
                                    "x up to 2.85 nm for 5 periods of f_1"]),
    (_with(CONTACT, lines=[1]), ["output.time_histories.lines = [1] is out of range",
                                 "allowed [0] (the scan is a single line: scan.lines is not set)"]),
    (_with(CONTACT, x=["-1 nm"]), ["output.time_histories.x", "-1 nm", ">= 0 nm"]),
    (_with(CONTACT, x=["1 kHz"]), ["output.time_histories.x", "a length"]),
    (_with(CONTACT, x=[f"{i * 0.1} nm" for i in range(21)]), ["output.time_histories.x", "0 to 20 values"]),
    (_with(CONTACT, cycles=0), ["output.time_histories.cycles", ">= 1"]),
    (_with(IMAGE, lines=[2]), ["output.time_histories.lines = [2]", "allowed 0 to 1",
                               "scan.lines = 2 lines, numbered from 0"]),
    (_with(IMAGE, lines=[-1]), ["output.time_histories.lines", "line -1", "allowed 0 to scan.lines - 1"]),
    (_with(IMAGE, lines=["first"]), ["output.time_histories.lines", "'first' is not a line number"]),
    (_with(IMAGE, cycles=500), ["output.time_histories.cycles = 500", "allowed up to 437 drive cycles",
                                "the whole trace line"]),
    (_with(IMAGE, cycles=400), ["output.time_histories.cycles = 400", "x = 0.3 nm", "391 drive cycles left",
                                "allowed up to 391 drive cycles, or x up to 0.24642 nm for 400 drive cycles"]),
]


@pytest.mark.parametrize("cfg, needles", BAD, ids=[str(n[0])[:50] for _, n in BAD])
def test_bad_requests_name_the_key_value_range_and_unit(cfg, needles):
    with pytest.raises(ConfigError) as err:
        vedapy.parse(cfg)
    msg = str(err.value)
    for needle in needles:
        assert needle in msg, msg
