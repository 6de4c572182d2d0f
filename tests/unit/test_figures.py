"""Figures and `vedapy plot`: display units, noise shown as noise, one line per mode /
harmonic / history, tool defaults, --x, errors, layout, and the CLI on every tool's result."""
import math

import numpy as np
import pytest
import xarray as xr

import vedapy
from vedapy import examples
from vedapy.cli import main
from vedapy.results.dataset import variable
from vedapy.results.display import noise_tolerance, noise_view, scale_for
from vedapy.results.figures import approach_figure
from vedapy.results.io import read_result, write_netcdf
from vedapy.results.overlay import overlay_figure
from vedapy.tools import plot_defaults
from vedapy.tools import TOOLS
from vedapy.units import DISPLAY_CHOICES, display_unit, from_si

EV = 1.602176634e-19


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt
    plt.close("all")


# ---------------------------------------------------------------- small synthetic results

def approach_ds(n=30, modes=2, tool="am-approach-advanced", dissipation=None, **attrs):
    """An approach-like result: Z from 30 to 20 nm, a conservative (noise) dissipation
    unless `dissipation` [J] is given, per-mode energies, two time histories."""
    z = np.linspace(30e-9, 20e-9, n)
    rng = np.random.default_rng(1)
    amp = z - 2e-9
    drive = np.linspace(200, 300, n) * EV
    diss = rng.normal(0, 1e-3 * EV, n) if dissipation is None else np.full(n, dissipation)
    t = np.arange(400) * 1e-8
    hist = np.array([np.sin(2e6 * math.pi * t), 0.9 * np.sin(2e6 * math.pi * t)]) * 20e-9
    ds = xr.Dataset(
        {"amplitude": variable("amplitude", "z", amp),
         "phase": variable("phase", "z", np.linspace(95, 60, n)),
         "amplitude_ratio": variable("amplitude_ratio", "z", amp / amp[0]),
         "amplitude_2": variable("amplitude_2", "z", np.linspace(1e-9, 0.5e-9, n)),
         "phase_2": variable("phase_2", "z", np.linspace(-100, -120, n)),
         "dissipated_energy": variable("dissipated_energy", "z", diss),
         "virial": variable("virial", "z", np.linspace(0, 50, n) * EV),
         "energy_drive": variable("energy_drive", ("z", "mode"), np.c_[drive, 0.1 * drive][:, :modes]),
         "energy_propagated": variable("energy_propagated", ("z", "mode"),
                                       np.c_[-drive / 100, drive / 100][:, :modes]),
         "harmonic_amplitude": variable("harmonic_amplitude", ("z", "harmonic"),
                                        np.c_[amp / 1e3, amp / 2e3, amp / 4e3]),
         "deflection": variable("deflection", ("history", "time"), hist),
         "force": variable("force", ("history", "time"), np.abs(hist) * 0.1),
         },
        coords={"z": variable("z", "z", z), "mode": variable("mode", "mode", np.arange(1, modes + 1)),
                "harmonic": variable("harmonic", "harmonic", [2, 3, 5]),
                "time": variable("time", "time", t),
                "history_amplitude_ratio": xr.Variable("history", [0.95, 0.9], {"units": "1"}),
                "history_z": xr.Variable("history", [28e-9, 26e-9], {"units": "m"})})
    ds.attrs.update({"tool": tool, "config": "[simulation]\nrtol = 1e-8\n", **attrs})
    return ds


def panel(fig, ylabel_start):
    """The axes whose y label starts with `ylabel_start`."""
    found = [ax for ax in fig.axes if ax.get_ylabel().startswith(ylabel_start)]
    assert found, [ax.get_ylabel() for ax in fig.axes]
    return found[0]


def assert_layout_clean(fig):
    """No axes (with its tick labels, axis labels, title) overlaps another or the figure
    title, and none is cut off at the figure's edge."""
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    W, H = fig.bbox.width, fig.bbox.height
    boxes = [ax.get_tightbbox(r) for ax in fig.axes if ax.get_visible()]
    if fig._suptitle is not None:
        boxes.append(fig._suptitle.get_window_extent(r))
    for b in boxes:
        assert b.x0 >= -1 and b.y0 >= -1 and b.x1 <= W + 1 and b.y1 <= H + 1, (b, W, H)
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            w = min(a.x1, b.x1) - max(a.x0, b.x0)
            h = min(a.y1, b.y1) - max(a.y0, b.y0)
            assert w <= 1 or h <= 1, (a, b)


# ---------------------------------------------------------------- units

@pytest.mark.parametrize("units, value, unit, shown", [
    ("m/s", 4.8e-5, "um/s", 48.0),       # not 48,000 nm/s
    ("m/s", 0.06, "mm/s", 60.0),         # a tapping tip's speed, not 60,000 um/s
    ("m", 30e-9, "nm", 30.0),
    ("m", 0.5e-9, "nm", 0.5),            # the usual unit is kept down to 0.1
    ("m", 0.05e-9, "pm", 50.0),
    ("m", 2e-6, "um", 2.0),
    ("N", 1.4e-9, "nN", 1.4),
    ("N", 2e-12, "pN", 2.0),
    ("J", 9.96 * EV, "eV", 9.96),
    ("J", 1e-16, "eV", 624.15),
    ("J", 1e-15, "keV", 6.2415),
    ("s", 0.5e-3, "us", 500.0),
    ("s", 0.5, "ms", 500.0),
    ("W", 5.6e-13, "pW", 0.56),
    ("deg", 92.0, "deg", 92.0),
    ("1", 0.9, "", 0.9),
])
def test_display_unit_choice(units, value, unit, shown):
    got, factor = display_unit(units, value)
    assert got == unit
    assert value * factor == pytest.approx(shown, rel=1e-3)


def test_display_unit_keeps_numbers_readable():
    """Over the whole table, the largest value shown is within [0.1, 1000) (the usual
    unit) or [1, 1000) (any other)."""
    for units, (usual, choices) in DISPLAY_CHOICES.items():
        lo, hi = 1.0 / from_si(1.0, choices[0]), 1.0 / from_si(1.0, choices[-1])
        for value in np.geomspace(lo, 999 * hi, 97):
            unit, factor = display_unit(units, value)
            shown = round(value * factor, 9)
            assert (0.1 <= shown < 1000) if unit == usual else (1 <= shown < 1000), (units, value, unit)
    assert display_unit("N", 0.0)[0] == "nN" and display_unit("N", float("nan"))[0] == "nN"


def test_one_unit_per_axis_from_all_lines():
    s = scale_for("m", [[1e-9, 2e-9], [3e-6]])
    assert s.unit == "um" and s.label("gap") == "gap [um]"


# ---------------------------------------------------------------- noise

def test_noise_view_zero_constant_and_real():
    ref = 300 * EV
    noise = np.array([1e-3, -1.3e-3, 2e-4]) * EV
    v = noise_view([noise], "J", ref, "energy_drive", tolerance=1e-4)
    assert v is not None and v.lo == -v.hi and v.hi == pytest.approx(1e-3 * ref)
    assert v.hi > 100 * np.abs(noise).max()           # the noise is a flat line at 0
    assert "0 within numerical noise" in v.note and "energy_drive" in v.note
    # a viscoelastic sample's dissipation (1.6e-2 of the drive's energy) is drawn as it is
    assert noise_view([np.linspace(0.5, 5, 5) * EV], "J", ref, "energy_drive", tolerance=1e-4) is None
    assert noise_view([np.zeros(4)], "m").note == "0 throughout"
    c = noise_view([20e-9 * (1 + 1e-9 * np.arange(5))], "m", tolerance=1e-4)
    assert c is not None and c.lo < 20e-9 < c.hi and "constant" in c.note


def test_noise_tolerance_follows_the_integrator_rtol():
    ds = approach_ds()
    assert noise_tolerance(ds) == pytest.approx(1e-4)
    ds.attrs["config"] = "[simulation]\nrtol = 1e-10\n"
    assert noise_tolerance(ds) == pytest.approx(1e-6)
    ds.attrs["config"] = ""       # no integrator (force viewer): the default
    assert noise_tolerance(ds) == pytest.approx(1e-4)


def test_conservative_dissipation_on_a_zero_scale():
    """DMT is conservative: the approach figure's dissipation axis is symmetric about 0 and
    wide compared with the noise, so the curve is a flat line at 0, with a note."""
    ds = approach_ds()
    fig = approach_figure(ds, "z")
    ax = panel(fig, "dissipated energy")
    lo, hi = ax.get_ylim()
    assert lo == pytest.approx(-hi)
    noise = np.abs(ds.dissipated_energy.values).max() / EV
    assert ax.get_ylabel() == "dissipated energy [eV]"
    assert hi > 100 * noise
    assert any("0 within numerical noise" in t.get_text() for t in ax.texts)
    # a real dissipation is autoscaled to its values
    real = approach_figure(approach_ds(dissipation=2 * EV), "z")
    lo, hi = panel(real, "dissipated energy").get_ylim()
    assert lo < 2 < hi and hi - lo < 1


# ---------------------------------------------------------------- lines, defaults, --x

def test_one_line_per_mode_harmonic_and_history():
    ds = approach_ds(modes=2)
    fig = overlay_figure([ds], ["a"], ["energy_propagated", "harmonic_amplitude", "force"])
    ax_e, ax_h, ax_f = fig.axes
    assert [ln.get_label() for ln in ax_e.lines] == ["mode 1", "mode 2"]
    assert [ln.get_label() for ln in ax_h.lines] == ["harmonic 2", "harmonic 3", "harmonic 5"]
    assert [ln.get_label() for ln in ax_f.lines] == ["A/A0 = 0.95", "A/A0 = 0.9"]
    np.testing.assert_allclose(ax_e.lines[1].get_ydata(), ds.energy_propagated.values[:, 1] / EV)
    assert ax_f.get_xlabel() == "time [us]"
    # two files: every curve of each, labelled with the file, one colour per file
    fig = overlay_figure([ds, approach_ds(modes=1)], ["a", "b"], ["energy_propagated"])
    labels = [ln.get_label() for ln in fig.axes[0].lines]
    assert labels == ["a: mode 1", "a: mode 2", "b: mode 1"]
    colours = [ln.get_color() for ln in fig.axes[0].lines]
    assert colours[0] == colours[1] != colours[2]


def test_x_is_selectable():
    ds = approach_ds()
    ax = overlay_figure([ds], ["a"], ["amplitude"], x="amplitude_ratio").axes[0]
    np.testing.assert_allclose(ax.lines[0].get_xdata(), ds.amplitude_ratio.values)
    assert ax.get_xlabel() == "A/A0"
    ax = overlay_figure([ds], ["a"], ["amplitude"], defaults=plot_defaults).axes[0]      # the tool's default: Z
    np.testing.assert_allclose(ax.lines[0].get_xdata(), ds.z.values * 1e9)
    assert ax.get_xlabel() == "Z distance [nm]"
    with pytest.raises(ValueError, match="amplitude .* cannot be drawn against --x time"):
        overlay_figure([ds], ["a"], ["amplitude"], x="time")
    with pytest.raises(ValueError, match="no variable 'nope'"):
        overlay_figure([ds], ["a"], ["amplitude"], x="nope")


@pytest.mark.parametrize("tool, variables, x", [
    ("am-approach-basic", ("amplitude", "phase"), "z"),
    ("am-approach-advanced", ("amplitude", "phase", "amplitude_2", "phase_2", "harmonic_amplitude"), "z"),
    ("single-point", ("deflection", "force"), "time"),
    ("force-viewer", ("force", "interaction_stiffness"), "gap"),
    ("force-distance", ("deflection", "force"), "z"),
    ("frequency-sweep", ("amplitude", "phase", "lockin_amplitude", "mean_force"), "frequency"),
])
def test_default_variables_follow_the_tool(tool, variables, x):
    assert plot_defaults(xr.Dataset(attrs={"tool": tool})) == (variables, x)


def test_defaults_drawn_are_those_the_result_has():
    ds = approach_ds(x_axis="amplitude_ratio")                 # output.x_axis wins
    fig = overlay_figure([ds], ["a"], defaults=plot_defaults)
    assert [ax.get_ylabel().split(" [")[0] for ax in fig.axes] == [
        "amplitude A", "phase", "amplitude at drive 2", "phase at drive 2", "harmonic amplitude"]
    assert fig.axes[0].get_xlabel() == "A/A0"
    basic = approach_ds(tool="am-approach-basic").drop_vars(["amplitude_2", "phase_2"])
    assert len(overlay_figure([basic], ["b"], defaults=plot_defaults).axes) == 2


def test_an_approach_drawn_against_its_smallest_gap():
    """output.x_axis = "min_gap" (VEDA's x-axis choice): every panel against the point's
    smallest gap, from a real (short) am-approach-basic/1 run."""
    import vedapy
    from vedapy.results.figures import approach_figure
    ds = vedapy.run(vedapy.examples.load("am-approach-basic/1"),
                    overrides=['approach.z_start="31 nm"', 'approach.z_end="30.5 nm"', "simulation.points=4",
                               "output.time_histories.amplitude_ratios=[]", 'output.x_axis="min_gap"'])
    assert ds.attrs["x_axis"] == "min_gap"
    fig = approach_figure(ds, ds.attrs["x_axis"])
    ax = panel(fig, "amplitude")
    assert ax.get_xlabel().startswith("min")
    np.testing.assert_allclose(ax.lines[0].get_xdata(), ds.min_gap.values * 1e9, rtol=1e-12)



def test_a_bimodal_approach_drawn_against_its_second_amplitude_ratio():
    """output.x_axis = "amplitude_ratio_2" (VEDA's A2/A0,2 x axis): amplitude_ratio_2 is
    amplitude_2 over the second free amplitude, every panel drawn against it; a single
    drive has no A2/A0,2: an error naming the key."""
    import vedapy
    from vedapy.config.errors import ConfigError
    from vedapy.results.figures import approach_figure
    ds = vedapy.run(vedapy.examples.load("am-approach-advanced/5"),
                    overrides=['approach.z_start="15 nm"', 'approach.z_end="14.5 nm"', "simulation.points=3",
                               "output.time_histories.amplitude_ratios=[]", 'output.x_axis="amplitude_ratio_2"'])
    np.testing.assert_allclose(ds.amplitude_ratio_2.values, ds.amplitude_2.values / 0.56e-9, rtol=1e-12)
    fig = approach_figure(ds, ds.attrs["x_axis"])
    ax = panel(fig, "amplitude")
    np.testing.assert_allclose(ax.lines[0].get_xdata(), ds.amplitude_ratio_2.values, rtol=1e-12)
    with pytest.raises(ConfigError, match="output.x_axis = 'amplitude_ratio_2'.*second drive"):
        vedapy.run(vedapy.examples.load("am-approach-basic/1"), overrides=['output.x_axis="amplitude_ratio_2"'])

def test_missing_or_empty_is_an_error():
    ds = approach_ds()
    with pytest.raises(ValueError, match="no result has a variable 'amplitud'"):
        overlay_figure([ds], ["a"], ["amplitud"])
    empty = ds.copy()
    empty["amplitude"] = variable("amplitude", "z", np.full(ds.sizes["z"], np.nan))
    with pytest.raises(ValueError, match="nothing to draw for amplitude"):
        overlay_figure([empty], ["a"], ["amplitude"])
    with pytest.raises(ValueError, match="none of its tool's default variables"):
        overlay_figure([ds[["virial"]].assign_attrs(tool="force-viewer")], ["v"])
    fv = xr.Dataset({"force": variable("force", "gap", [1e-9, 2e-9])},
                    coords={"gap": variable("gap", "gap", [1e-9, 0.0])}, attrs={"tool": "force-viewer"})
    with pytest.raises(ValueError, match="different quantities"):
        overlay_figure([ds, fv], ["a", "fv"], ["force"])
    fv = fv.assign_coords(direction=("gap", ["approach", "retract"]))
    with pytest.raises(ValueError, match="--x direction is not numeric"):
        overlay_figure([fv], ["fv"], ["force"], x="direction")
    with pytest.raises(ValueError, match="would be 30 curves"):     # one per Z: unreadable
        overlay_figure([ds], ["a"], ["energy_drive"], x="mode")


def test_single_values_against_single_values():
    """Single-point results: one point per file (and per harmonic) with --x z."""
    pts = []
    for z, a in ((20e-9, 18e-9), (25e-9, 24e-9)):
        data = {"amplitude": variable("amplitude", (), a),
                "harmonic_amplitude": variable("harmonic_amplitude", "harmonic", [a / 100, a / 300])}
        coords = {"z": variable("z", (), z), "harmonic": variable("harmonic", "harmonic", [2, 3])}
        pts.append(xr.Dataset(data, coords=coords, attrs={"tool": "single-point"}))
    fig = overlay_figure(pts, ["p20", "p25"], ["amplitude", "harmonic_amplitude"], x="z")
    assert [ln.get_xdata()[0] for ln in fig.axes[0].lines] == pytest.approx([20, 25])
    assert len(fig.axes[1].lines) == 4
    with pytest.raises(ValueError, match="single value"):
        overlay_figure(pts, ["p20", "p25"], ["amplitude"])


def test_advanced_figure_shows_the_second_drive():
    fig = approach_figure(approach_ds(), "z")
    for start in ("amplitude at drive 2 [nm]", "phase at drive 2 [deg]", "harmonic amplitude"):
        panel(fig, start)
    h = panel(fig, "harmonic amplitude")
    assert len(h.lines) == 3
    assert len(panel(fig, "deflection").lines) == 2        # both histories
    assert_layout_clean(fig)


def test_single_point_without_histories_keeps_its_title_inside():
    from vedapy.results.figures import single_point_figure
    ds = xr.Dataset({name: variable(name, (), v) for name, v in (
        ("amplitude", 27.39e-9), ("phase", 69.28), ("mean_force", 1.461e-9),
        ("dissipated_energy", 4e-23), ("energy_drive", 1e-16))},
        coords={"z": variable("z", (), 25e-9)}, attrs={"tool": "single-point"})
    fig = single_point_figure(ds)
    assert "dissipated energy = 0 (" in fig._suptitle.get_text()     # 0.25 meV of 624 eV: noise
    assert_layout_clean(fig)


# ---------------------------------------------------------------- real results, the CLI

RUNS = {
    "basic": ("am-approach-basic/1", ['approach.z_start="31 nm"', 'approach.z_end="29 nm"',
                                      "simulation.points=20",
                                      "output.time_histories={amplitude_ratios=[0.99],cycles=2}"]),
    "bimodal": ("am-approach-advanced/4", ['approach.z_start="12 nm"', 'approach.z_end="11 nm"',
                                           "simulation.points=20"]),
    "viewer": ("force-viewer/1", ["motion.points=200"]),
    "viewer-timed": ("force-viewer/1", ["motion.points=200", "motion.program=triangle"]),
    "fz": ("force-distance/1", ["simulation.points=100"]),
    "sweep": ("frequency-sweep/3", ['frequency_sweep.duration="10 ms"', "simulation.points=100"]),
}


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    folder = tmp_path_factory.mktemp("results")
    out = {}
    for key, (name, sets) in RUNS.items():
        ds = vedapy.run(examples.load(name), overrides=sets)
        out[key] = write_netcdf(ds, folder / f"{key}.nc", ds.attrs["config"])
    sp = {"tool": "single-point", "cantilever": {"k": 40, "Q": 100, "f": 350},
          "excitation": {"frequency": 350, "free_amplitude": 30},
          "point": {"z": 25, "cycles": 10, "history_cycles": 2},
          "sample": {"model": "dmt", "tip_radius": 20, "youngs_modulus": 1.2,
                     "intermolecular_distance": 0.164},
          "simulation": {"transient_cycles": 20}, "output": {"harmonics": [2, 3]}}
    ds = vedapy.run(sp)
    out["point"] = write_netcdf(ds, folder / "point.nc", ds.attrs["config"])
    return out


@pytest.mark.parametrize("key", [*RUNS, "point"])
def test_tool_figures_are_clean(results, key):
    ds = read_result(results[key])
    fig = TOOLS.get(ds.attrs["tool"]).figure(ds)
    assert_layout_clean(fig)
    for ax in fig.axes:
        if ax.get_visible() and ax.lines:
            ax.yaxis.get_major_formatter().set_locs(ax.get_yticks())
            assert ax.yaxis.get_offset_text().get_text() == ""    # no '1e-7 + 29.99' offsets


def test_real_figures(results):
    bimodal = read_result(results["bimodal"])
    fig = TOOLS.get("am-approach-advanced").figure(bimodal)
    panel(fig, "amplitude at drive 2")
    panel(fig, "phase at drive 2")
    # DMT is conservative: its dissipation is noise, drawn on a symmetric zero scale
    for key in ("basic", "bimodal"):
        ds = read_result(results[key])
        ax = panel(TOOLS.get(ds.attrs["tool"]).figure(ds), "dissipated energy")
        lo, hi = ax.get_ylim()
        assert lo == pytest.approx(-hi) and any("numerical noise" in t.get_text() for t in ax.texts)
    point = read_result(results["point"])
    fig = TOOLS.get("single-point").figure(point)
    assert panel(fig, "gap rate").get_ylabel() == "gap rate [mm/s]"     # 60 mm/s, not 60,000 um/s
    assert "numerical noise" in fig._suptitle.get_text()


@pytest.mark.parametrize("key", [*RUNS, "point"])
def test_cli_plot_every_tool(results, key, tmp_path, capsys):
    png = tmp_path / f"{key}.png"
    assert main(["plot", str(results[key]), "-o", str(png)]) == 0
    assert png.stat().st_size > 5000
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_plot_several_files_and_options(results, tmp_path, capsys):
    png = tmp_path / "o.png"
    assert main(["plot", str(results["basic"]), str(results["bimodal"]), "--var", "amplitude",
                 "energy_propagated", "force", "--x", "z", "-o", str(png)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("vedapy: error: ") and "force" in err and err.count("\n") == 1
    assert main(["plot", str(results["basic"]), str(results["bimodal"]), "--var", "amplitude",
                 "energy_propagated", "--x", "amplitude_ratio", "-o", str(png)]) == 0
    assert main(["plot", str(results["viewer"]), str(results["viewer-timed"]), "-o", str(png)]) == 0
    # default output name beside the first file
    assert main(["plot", str(results["fz"])]) == 0
    assert results["fz"].with_name("fz-overlay.png").exists()


@pytest.mark.parametrize("content, message", [
    (None, "does not exist"),
    ("tool = 'single-point'\n", "not a readable NetCDF4 result file"),
    (b"\x89HDF\r\n\x1a\n truncated", "not a readable NetCDF4 result file"),
    ("", "not a readable NetCDF4 result file"),
])
def test_cli_plot_bad_files_one_line_error(tmp_path, capsys, content, message):
    path = tmp_path / ("c.toml" if isinstance(content, str) and content else "r.nc")
    if isinstance(content, str):
        path.write_text(content)
    elif content is not None:
        path.write_bytes(content)
    assert main(["plot", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("vedapy: error: ") and err.count("\n") == 1 and "Traceback" not in err
    assert message in err and path.name in err


def test_read_result_errors(tmp_path, results):
    with pytest.raises(ValueError, match="does not exist"):
        read_result(tmp_path / "none.nc")
    with pytest.raises(ValueError, match="is a directory"):
        read_result(tmp_path)
    truncated = tmp_path / "t.nc"
    truncated.write_bytes(results["basic"].read_bytes()[:4000])
    with pytest.raises(ValueError, match="t.nc: not a readable NetCDF4 result file"):
        read_result(truncated)
    foreign = tmp_path / "f.nc"
    xr.Dataset({"a": ("x", [1.0])}).to_netcdf(foreign, engine="h5netcdf")
    with pytest.raises(ValueError, match="f.nc: a NetCDF file but not a vedapy result"):
        read_result(foreign)
