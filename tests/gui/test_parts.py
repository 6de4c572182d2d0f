"""The GUI's parts without a browser: forms from every tool's schemas, values between config
and fields, errors placed at their keys, the job runner's bounds and time limit, an
uploaded sweep's runs."""
from __future__ import annotations

import time

import pytest

pytest.importorskip("panel", reason="the gui extra (panel) is not installed")

import vedapy  # noqa: E402
from vedapy.gui.check import check_config, errors_by_key  # noqa: E402
from vedapy.gui.schema import section_specs, tool_tabs, unit_choices  # noqa: E402
from vedapy.gui.values import convert_numbers, join_quantity, parse_literal, set_path, split_quantity  # noqa: E402
from vedapy.tools import TOOLS  # noqa: E402


def _keys(specs):
    for s in specs:
        yield s.dotted
        yield from _keys(s.children)
        for v in s.variants.values():
            yield from _keys(v)


@pytest.mark.parametrize("tool", TOOLS.names())
def test_every_key_of_every_tool_has_a_field(tool):
    """The form of each registered tool holds every key of each of its sections, in a tab."""
    t = TOOLS.get(tool)
    tabbed = [s for _, sections in tool_tabs(tool) for s in sections]
    assert sorted(tabbed) == sorted(list(t.sections) + (["sample"] if t.needs_sample else []))
    for name, cls in t.sections.items():
        keys = set(_keys(section_specs(cls, (name,))))
        assert {f"{name}.{k}" for k in cls.model_fields} <= keys


def test_the_form_of_each_tool_builds_from_its_example():
    """The first worked example of each tool opens in the form (the tool's tabs, a field for
    each of its keys that the example sets, showing its value) and is valid there."""
    from vedapy.gui.form import ConfigForm
    firsts = {n.split("/")[0]: n for n in reversed(vedapy.examples.names())}
    for name in firsts.values():
        raw = vedapy.examples.load(name)
        form = ConfigForm(raw, lambda: None)
        assert len(form.tabs) == len(tool_tabs(raw["tool"]))
        for section, table in raw.items():
            if isinstance(table, dict) and section != "sample":
                for key, value in table.items():
                    if not isinstance(value, dict):
                        assert f"{section}.{key}" in form.fields, (name, section, key)
        assert raw == vedapy.examples.load(name)          # building the form changes nothing
        errors, _ = check_config(raw)
        assert errors == {}, (name, errors)


def test_quantity_text_round_trip():
    units = unit_choices("kHz")
    assert units == ("Hz", "kHz", "MHz", "GHz")
    assert split_quantity("350 kHz", "kHz", units) == ("350", "kHz")
    assert split_quantity(["30 kHz", "2 MHz"], "kHz", units) == ("30 kHz, 2 MHz", "kHz")
    assert split_quantity(0.3, "", ()) == ("0.3", "")
    assert join_quantity("350", "kHz") == "350 kHz"
    assert join_quantity("350, 2200", "kHz") == ["350 kHz", "2200 kHz"]
    assert join_quantity("auto", "nm") == "auto"
    assert join_quantity("  ", "nm") is None           # empty: the key is left out
    assert convert_numbers("350, 1", "kHz", "MHz") == "0.35, 0.001"
    assert parse_literal("[2, 7]") == [2, 7] and parse_literal("auto") == "auto"
    raw = {"a": {"b": 1}}
    set_path(raw, ("a", "b"), None)
    assert raw == {}


def test_errors_are_placed_at_their_keys():
    raw = vedapy.examples.load("am-approach-basic/1")
    raw["cantilever"]["k"] = "-40 N/m"
    errors, _ = check_config(raw)
    assert list(errors) == ["cantilever.k"]
    assert "out of range" in errors["cantilever.k"] and "N/m" in errors["cantilever.k"]
    assert errors_by_key("invalid configuration:\n  sample.hamaker = 0 J is out of range\n  a line") == {
        "sample.hamaker": "sample.hamaker = 0 J is out of range", "": "a line"}


def test_runner_bounds_sessions_and_time_limit():
    """At most max_per_session jobs per session; a session sees only its own; a run over
    the time limit is stopped with a message; a queued job cancels."""
    from vedapy.gui.jobs import CANCELLED, FAILED, JobRunner, QueueFull
    runner = JobRunner(workers=1, max_per_session=2, time_limit=1.0)
    try:
        long = vedapy.examples.load("am-approach-basic/1")
        long["approach"]["velocity"] = "20 nm/s"
        first = runner.submit("a", long, "a1")
        queued = runner.submit("a", long, "a2")
        with pytest.raises(QueueFull, match="at most 2"):
            runner.submit("a", long, "a3")
        other = runner.submit("b", vedapy.examples.load("force-viewer/1"), "b1")
        assert runner.jobs_of("b") == [other] and other not in runner.jobs_of("a")
        runner.cancel(queued)
        assert queued.state == CANCELLED
        deadline = time.monotonic() + 120
        while not first.finished_state and time.monotonic() < deadline:
            time.sleep(0.1)
        assert first.state == FAILED and "time limit of 1 s" in first.error
    finally:
        runner.shutdown()


def test_app_for_jupyter_is_a_panel_layout():
    """vedapy.gui.app() is what a notebook cell displays: a Panel layout that renders, the
    example's config in the TOML editor, Simulate enabled."""
    import panel as pn
    import vedapy.gui
    from vedapy.config.load import dumps_toml
    layout = vedapy.gui.app("force-viewer/1")
    assert isinstance(layout, pn.layout.Panel)
    assert layout.get_root() is not None
    editors = layout.select(pn.widgets.CodeEditor)
    assert [e.value for e in editors] == [dumps_toml(vedapy.examples.load("force-viewer/1"))]
    assert not any(b.disabled for b in layout.select(pn.widgets.Button) if "Simulate" in b.label)


def test_a_served_page_takes_no_server_paths():
    """Keys that name files or modules (custom forces, force tables, height-map files,
    Attard's pressure law), at any depth, are refused without validating (which would read
    or import them)."""
    from vedapy.gui.check import server_file_keys
    raw = vedapy.examples.load("am-approach-basic/1")
    raw["sample"] = {"model": "custom", "force": "/tmp/not-there.py:f"}
    errors, _ = check_config(raw, files_allowed=False)
    assert list(errors) == ["sample.force"] and "does not read or import" in errors["sample.force"]
    assert server_file_keys({"tool": "am-scan-basic", "height_map": {"file": "/etc/passwd"},
                             "feature": {"sample": {"model": "custom-table", "table": "x.csv"}}}) == [
        "height_map.file", "feature.sample.table"]
    assert server_file_keys({"sample": {"model": "attard", "pressure": "antigravity:fly"}}) == [
        "sample.pressure"]
    errors, _ = check_config(raw, files_allowed=True)       # (a notebook: validated, and refused there)
    assert "no file" in errors["sample.force"]


def test_form_and_toml_edit_each_other():
    """A field's change rewrites the TOML beside the form; an edit of the TOML (once valid
    TOML) rebuilds the form, its bad values marked at their fields; invalid TOML is a note."""
    from vedapy.gui.session import VedapyApp

    class NoRunner:
        pass
    app = VedapyApp("am-approach-basic/1", runner=NoRunner())
    velocity = app.form.fields["approach.velocity"]
    velocity.unit.value = "um/s"                           # the number follows the unit
    assert velocity.input.value == "0.2"
    velocity.input.value = "2"
    assert 'velocity = "2 um/s"' in app.toml.value and app.edited
    app.toml.value = app.toml.value.replace('k = "40 N/m"', 'k = "-4 N/m"')
    assert app.raw["cantilever"]["k"] == "-4 N/m"
    assert app.form.fields["cantilever.k"].input.value == "-4"
    assert "out of range" in app.form.fields["cantilever.k"].error.object and app.simulate.disabled
    app.toml.value = "tool = [unclosed"
    assert "Not valid TOML" in app.toml_status.object and app.raw["cantilever"]["k"] == "-4 N/m"
    app.form.fields["cantilever.k"].input.value = "40"
    assert not app.simulate.disabled and not app.form.fields["cantilever.k"].error.visible


def test_a_models_own_parameters_appear_when_it_is_chosen():
    """Conditional fields: the sample tab shows the chosen model's parameters, a
    viscoelastic kind's own fields, an additive force's fields once it is ticked."""
    import panel as pn
    from vedapy.gui.session import VedapyApp
    from vedapy.interactions import MODELS

    class NoRunner:
        pass
    app = VedapyApp("am-approach-basic/1", runner=NoRunner())

    def select(label):
        return next(w for w in app.form.tabs[1].select(pn.widgets.Widget) if w.label == label)
    assert "sample.hamaker" in app.form.fields
    select("model").value = "hertz"
    assert app.raw["sample"] == {"model": "hertz"}
    assert {k for k in app.form.fields if k.startswith("sample.")} == {
        f"sample.{k}" for k in MODELS.get("hertz").params.model_fields if k != "viscoelastic"}
    select("viscoelastic: model").value = "kelvin-voigt"
    assert "sample.viscoelastic.viscosity" in app.form.fields
    assert not any(k.startswith("sample.capillary") for k in app.form.fields)
    select(next(w.label for w in app.form.tabs[1].select(pn.widgets.Checkbox)
                if w.label.startswith("add capillary"))).value = True
    assert app.raw["sample"]["capillary"] == {} and any(k.startswith("sample.capillary.") for k in app.form.fields)


def test_an_uploaded_sweep_loads_its_base_config_and_picks_each_run(sweep_nc):
    """A sweep's NetCDF: its base config in the form; a selector per sweep axis; each done
    run drawn (its own values, its own config in the NetCDF download), the failed one shown
    with its message and not drawn; "All runs" a line per done run, labelled by its values."""
    import io

    import numpy as np
    import panel as pn
    import xarray as xr
    from vedapy.gui.session import VedapyApp

    class NoRunner:
        pass
    path, base, swept = sweep_nc
    app = VedapyApp("force-viewer/1", runner=NoRunner())
    raw, ds = app._parse_upload(path.read_bytes())
    assert raw == tomllib_loads(swept.attrs["config"]) and ds.amplitude.dims == ("youngs_modulus", "Q", "z")
    app.upload.filename, app.upload.value = "study.nc", path.read_bytes()
    assert not app.problems.visible and app.raw["tool"] == "am-approach-basic" == app.tool.value
    assert app.form.fields["sample.youngs_modulus"].input.value == "1.2"        # the base config's
    assert app.form.fields["approach.z_end"].input.value == "29"
    assert "4 runs" in app.sweep.summary and "3 done, 1 failed" in app.sweep.summary
    axes = app.sweep.selectors
    assert [a.label for a in axes] == ["sample.youngs_modulus", "cantilever.Q"]
    assert list(axes[0].options) == ["youngs_modulus = 1 GPa", "youngs_modulus = 5 GPa"]
    assert app.sweep_panel.visible and "simulated failure" in app.sweep_panel[2].object
    labels = ["study.nc: youngs_modulus = 1 GPa, Q = 100", "study.nc: youngs_modulus = 1 GPa, Q = 300",
              "study.nc: youngs_modulus = 5 GPa, Q = 100"]
    assert [lab for _, lab in app.runs] == labels and app.highlight.options == ["none"] + labels
    amplitude = next(f.object for f in app.all_figures if _is_amplitude(f.object))
    assert [i.label.value for i in amplitude.legend[0].items] == labels          # a line per done run
    for e, q in ((0, 0), (0, 1), (1, 0)):
        axes[0].value, axes[1].value = e, q
        figs = [f.object for f in app.figures]
        assert figs and all(isinstance(f, pn.pane.Bokeh) for f in app.figures) and app.downloads.visible
        drawn = next(f for f in figs if _is_amplitude(f))
        y = np.concatenate([r.data_source.data["y"] for r in drawn.renderers])
        want = swept.amplitude.isel(youngs_modulus=e, Q=q).values * 1e9      # (shown in nm)
        assert np.allclose(np.sort(y), np.sort(want)), (e, q)
        assert app.highlight.value == labels[[(0, 0), (0, 1), (1, 0)].index((e, q))]
        one = xr.open_dataset(io.BytesIO(app._netcdf_file().getvalue()), engine="h5netcdf")
        own = tomllib_loads(one.attrs["config"])
        assert own["cantilever"]["Q"] == swept.Q.values[q] and "sweep" not in one.attrs
        assert own["sample"]["youngs_modulus"] == f"{float(swept.youngs_modulus.values[e])!r} Pa"
        assert one.amplitude.dims == ("z",)
    axes[1].value = 1                                  # (5 GPa, 300): failed
    assert [type(f) for f in app.figures] == [pn.pane.Alert]
    assert "failed: simulated failure" in app.figures[0].object and not app.downloads.visible
    app.upload.value = b""                             # the same file again: its runs labelled apart
    app.upload.value = path.read_bytes()
    assert [lab for _, lab in app.runs][3:] == [lab.replace("study.nc", "study.nc (2)") for lab in labels]
    damaged = xr.open_dataset(path, engine="h5netcdf").load()
    damaged.attrs["sweep"] = "{not json"
    app.upload.value = bytes(damaged.to_netcdf(engine="h5netcdf"))
    assert app.problems.visible and "its runs cannot be shown" in app.problems.object
    app._add_run(app.runs[0][0], "5: a run")           # a new run: "This run" is it again
    assert not app.sweep_panel.visible and app.sweep is None and app.downloads.visible


def _is_amplitude(fig) -> bool:
    return fig.yaxis[0].axis_label.startswith("amplitude ")


def tomllib_loads(text):
    import tomllib
    return tomllib.loads(text)


def test_a_drawn_designs_axis_is_labelled_by_its_keys():
    """A random/LHS design (one axis design_point, each key a variable on it, as the NetCDF
    export stores them): the selector and the runs are labelled by the keys' values; a run
    not yet run says so."""
    import json

    import numpy as np
    import xarray as xr
    from vedapy.gui.sweep import SweepRuns
    ds = xr.Dataset(
        {"amplitude": (("design_point", "z"), np.ones((3, 2)), {"units": "m"}),
         "youngs_modulus": ("design_point", [1e9, 2.5e9, 4e9], {"units": "Pa"}),
         "Q": ("design_point", [100.0, 200.0, 300.0], {"units": "1"}),
         "run_status": ("design_point", np.array([1, 1, 0], dtype="int8")),
         "run_message": ("design_point", ["", "", ""])},
        coords={"z": ("z", [2e-8, 1e-8], {"units": "m"})},
        attrs={"tool": "am-approach-basic", "config": 'tool = "am-approach-basic"',
               "sweep": json.dumps({"design": "lhs", "dims": ["design_point"],
                                    "keys": {"sample.youngs_modulus": "youngs_modulus", "cantilever.Q": "Q"}})})
    sweep = SweepRuns(ds, "lhs.nc", lambda: None)
    (axis,) = sweep.selectors
    assert axis.label == "sample.youngs_modulus, cantilever.Q"
    assert list(axis.options) == ["youngs_modulus = 1 GPa, Q = 100", "youngs_modulus = 2.5 GPa, Q = 200",
                                  "youngs_modulus = 4 GPa, Q = 300"]
    assert sweep.labels == ["lhs.nc: youngs_modulus = 1 GPa, Q = 100", "lhs.nc: youngs_modulus = 2.5 GPa, Q = 200"]
    assert "2 done, 0 failed, 1 not run" in sweep.summary
    axis.value = 2
    assert sweep.picked()[0] is None and "was not run" in sweep.picked()[1]
    alike = ds.assign(youngs_modulus=("design_point", [1e9, 1.00001e9, 4e9], {"units": "Pa"}))
    assert list(SweepRuns(alike, "x", lambda: None).selectors[0].options)[:2] == [
        "youngs_modulus = 1 GPa, Q = 100", "youngs_modulus = 1 GPa, Q = 200"]
    same = alike.assign(Q=("design_point", [100.0, 100.0, 300.0], {"units": "1"}))
    assert list(SweepRuns(same, "x", lambda: None).selectors[0].options)[:2] == [
        "youngs_modulus = 1 GPa, Q = 100", "youngs_modulus = 1 GPa, Q = 100 [1]"]   # (shown alike, kept apart)


def test_many_failed_runs_are_listed_in_part():
    """A sweep whose 20 runs all failed: the first ones listed with their messages, the
    rest counted; no plots, no downloads; the run picked says why it has no result."""
    import json

    import numpy as np
    import xarray as xr
    from vedapy.gui.session import MAX_FAILED_LISTED, VedapyApp

    class NoRunner:
        pass
    n = 20
    ds = xr.Dataset(
        {"amplitude": (("Q", "z"), np.full((n, 2), np.nan), {"units": "m"}),
         "run_status": ("Q", np.full(n, 2, dtype="int8")),
         "run_message": ("Q", [f"reason {i}" for i in range(n)])},
        coords={"Q": ("Q", np.arange(1.0, n + 1), {"units": "1"}), "z": ("z", [2e-8, 1e-8], {"units": "m"})},
        attrs={"tool": "am-approach-basic", "config": 'tool = "am-approach-basic"',
               "sweep": json.dumps({"design": "grid", "dims": ["Q"], "keys": {"cantilever.Q": "Q"}})})
    app = VedapyApp("am-approach-basic/1", runner=NoRunner())
    app._show_sweep(ds, "bad.nc")
    listed = app.sweep_panel[2].object
    assert "Q = 1: reason 0" in listed and f"reason {MAX_FAILED_LISTED - 1}" in listed
    assert f"reason {MAX_FAILED_LISTED}" not in listed and f"and {n - MAX_FAILED_LISTED} more" in listed
    assert app.runs == [] and not app.downloads.visible and len(app.all_figures) == 0
    assert "failed: reason 0" in app.figures[0].object
