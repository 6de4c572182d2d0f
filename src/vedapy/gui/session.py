"""The GUI of one session (a browser tab, or a notebook cell): choose a tool or an example,
fill the tabs or the TOML beside them, Simulate, look at and download the results,
compare the session's runs.

Everything goes through the public API: ``vedapy.examples``, ``vedapy.parse`` (via
check.py), ``vedapy.run`` (in a worker process, jobs.py), the result writers and the
tools' figures. Nothing the user types becomes a path on the server: uploads are parsed
in memory and downloads are generated into a private temporary folder.
"""
from __future__ import annotations

import copy
import io
import tempfile
import time
import tomllib
import uuid
import zipfile
from pathlib import Path

import panel as pn

from .. import examples
from ..config.load import dumps_toml
from ..tools import TOOLS
from .check import check_config
from .form import ConfigForm
from .jobs import DONE, QueueFull, shared_runner
from .plots import overlay_figures, plottable, result_figures
from .sweep import SweepRuns, is_sweep

__all__ = ["VedapyApp", "example_label"]

POLL_MS = 300
MAX_UPLOAD_BYTES = 50 * 2**20
MAX_FAILED_LISTED = 12         # failed runs of an uploaded sweep listed with their messages


def example_label(name: str) -> str:
    """How the example chooser shows an example: its name and title."""
    return f"{name}: {examples.summary(name)}"[:80]


def _seconds(s: float) -> str:
    s = int(round(s))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


def _result_bytes(write, suffix: str) -> bytes:
    """What a result writer (write(path)) writes, read back: the file is made in a private
    temporary folder under a name of the server's choosing, then removed."""
    with tempfile.TemporaryDirectory(prefix="vedapy-gui-") as tmp:
        target = Path(tmp) / f"result{suffix}"
        written = write(target) or [target]
        written = written if isinstance(written, list) else [target]
        if len(written) == 1:
            return Path(written[0]).read_bytes()
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
            for p in written:
                z.write(p, Path(p).name)
        return buf.getvalue()


class VedapyApp:
    """The widgets and state of one session."""

    def __init__(self, example: str = "am-approach-basic/1", runner=None, files_allowed: bool = False):
        self.runner = runner or shared_runner()
        # whether a config may name files or modules of this machine (custom forces, height
        # map files): in a notebook (the user's own kernel), not in a served page
        self.files_allowed = files_allowed
        self.session = uuid.uuid4().hex
        self.raw = examples.load(example)
        self.source, self.edited = example, False
        self.runs: list[tuple] = []        # (dataset, label) of the session's finished runs
        self.sweep: SweepRuns | None = None   # an uploaded sweep, while "This run" shows its runs
        self.job = None
        self.callback = None
        self.syncing = False

        tools = TOOLS.names()
        self.tool = pn.widgets.Select(label="Tool", options=tools, value=self.raw["tool"], width=230,
                                      css_classes=["vedapy-tool"])
        self.example = pn.widgets.Select(label="Worked example (manual section III)", width=330,
                                         options={example_label(n): n for n in examples.names()},
                                         value=example, css_classes=["vedapy-example"])
        self.load_example = pn.widgets.Button(label="Load example", color="primary",
                                              css_classes=["vedapy-load-example"], align="end")
        self.upload = pn.widgets.FileInput(accept=".toml,.nc", css_classes=["vedapy-upload"], align="end",
                                           multiple=False)
        self.save = pn.widgets.FileDownload(callback=self._toml_file, filename="vedapy-config.toml",
                                            label="Save TOML", color="default", align="end",
                                            css_classes=["vedapy-save-toml"], embed=False)
        self.tool.param.watch(self._tool_chosen, "value")
        self.load_example.on_click(self._example_chosen)
        self.upload.param.watch(self._uploaded, "value")

        self.form = ConfigForm(self.raw, self._form_changed)
        self.toml = pn.widgets.CodeEditor(value=dumps_toml(self.raw), language="toml", theme="chrome",
                                          sizing_mode="stretch_width", height=560, css_classes=["vedapy-toml"],
                                          on_keyup=False)
        self.toml.param.watch(self._toml_edited, "value")
        self.toml_status = pn.pane.Markdown("", css_classes=["vedapy-toml-status"],
                                            styles={"color": "#b00020"})

        self.simulate = pn.widgets.Button(label="▶ Simulate", color="success", width=140,
                                          css_classes=["vedapy-simulate"])
        self.cancel = pn.widgets.Button(label="■ Cancel", color="danger", width=110, disabled=True,
                                        css_classes=["vedapy-cancel"])
        self.simulate.on_click(self._simulate)
        self.cancel.on_click(self._cancel)
        self.progress = pn.indicators.Progress(value=0, max=1000, width=320, bar_color="success",
                                               css_classes=["vedapy-progress"], visible=False)
        self.status = pn.pane.Markdown("Ready: load an example or fill the tabs, then Simulate.",
                                       css_classes=["vedapy-status"], sizing_mode="stretch_width")
        self.problems = pn.pane.Alert("", alert_type="danger", visible=False, css_classes=["vedapy-problems"],
                                      sizing_mode="stretch_width")
        # the last run's failure (a message from vedapy: why, and what to change)
        self.run_error = pn.pane.Alert("", alert_type="danger", visible=False, css_classes=["vedapy-run-error"],
                                       sizing_mode="stretch_width")

        self.figures = pn.GridBox(ncols=2, sizing_mode="stretch_width", css_classes=["vedapy-figures"])
        self.variables = pn.widgets.MultiChoice(label="Variables", options=[], width=500,
                                                placeholder="the tool's own; choose others to draw them",
                                                css_classes=["vedapy-variables"])
        self.variables.param.watch(lambda e: self._show_latest(), "value")
        self.downloads = pn.Row(
            pn.widgets.FileDownload(callback=self._netcdf_file, filename="vedapy-result.nc", label="NetCDF",
                                    embed=False, css_classes=["vedapy-download-nc"], color="primary"),
            pn.widgets.FileDownload(callback=self._csv_file, filename="vedapy-result-csv.zip", label="CSV",
                                    embed=False, css_classes=["vedapy-download-csv"]),
            pn.widgets.FileDownload(callback=self._png_file, filename="vedapy-result.png", label="PNG (manual figure)",
                                    embed=False, css_classes=["vedapy-download-png"]),
            visible=False)
        self.highlight = pn.widgets.Select(label="Highlight run", options=["none"], width=300,
                                           css_classes=["vedapy-highlight"])
        self.highlight.param.watch(lambda e: None if self.syncing else self._show_all(), "value")
        # an uploaded sweep: its summary, a selector per sweep axis, its failed runs
        self.sweep_panel = pn.Column(visible=False, sizing_mode="stretch_width", css_classes=["vedapy-sweep"])
        self.all_figures = pn.GridBox(ncols=2, sizing_mode="stretch_width", css_classes=["vedapy-all-figures"])
        self.results = pn.Tabs(
            ("This run", pn.Column(pn.Row(self.variables, self.downloads), self.figures,
                                   sizing_mode="stretch_width")),
            ("All runs", pn.Column(self.highlight, self.all_figures, sizing_mode="stretch_width")),
            dynamic=False, sizing_mode="stretch_width", css_classes=["vedapy-results"])
        self._check()

    # -- the layout ----------------------------------------------------------------------------
    def view(self):
        bar = pn.Row(self.tool, self.example, self.load_example, pn.Spacer(width=20),
                     pn.Column(pn.pane.Markdown("Load a TOML, a result or a sweep (.nc)", margin=(0, 5)),
                               self.upload),
                     self.save, sizing_mode="stretch_width", css_classes=["vedapy-bar"])
        inputs = pn.Row(pn.Column(self.form.tabs, sizing_mode="stretch_width", min_width=560),
                        pn.Column(pn.pane.Markdown("**Config (TOML)**: edit here or in the tabs", margin=(0, 5)),
                                  self.toml, self.toml_status, width=430),
                        sizing_mode="stretch_width")
        run = pn.Row(self.simulate, self.cancel, self.progress, self.status, sizing_mode="stretch_width",
                     css_classes=["vedapy-run"])
        return pn.Column(bar, inputs, self.problems, run, self.run_error, self.sweep_panel, self.results,
                         sizing_mode="stretch_width",
                         css_classes=["vedapy-app"])

    # -- inputs ------------------------------------------------------------------------------
    def _set_raw(self, raw: dict, source: str) -> None:
        self.raw.clear()
        self.raw.update(raw)
        self.source, self.edited = source, False
        self.syncing = True
        try:
            self.tool.value = self.raw.get("tool", self.tool.value)
        finally:
            self.syncing = False
        self.form.build()
        self._show_toml()

    def _tool_chosen(self, event):
        if self.syncing or event.new == self.raw.get("tool"):
            return
        own = [n for n in examples.names() if n.split("/")[0] == event.new]
        if own:           # a tool's first worked example as its starting point
            self.example.value = own[0]
            self._set_raw(examples.load(own[0]), own[0])
        else:
            self._set_raw({"tool": event.new, **({"sample": {"model": "dmt"}}
                                                if TOOLS.get(event.new).needs_sample else {})}, event.new)

    def _example_chosen(self, event=None):
        self._set_raw(examples.load(self.example.value), self.example.value)
        self.status.object = f"Loaded example **{self.example.value}**: {examples.summary(self.example.value)}"

    def _uploaded(self, event):
        data, name = self.upload.value, self.upload.filename or "upload"
        if not data:
            return
        if len(data) > MAX_UPLOAD_BYTES:
            self._problem(f"{name}: larger than {MAX_UPLOAD_BYTES // 2**20} MiB; not loaded")
            return
        try:
            raw, ds = self._parse_upload(data)
        except ValueError as exc:
            self._problem(f"{name}: {exc}")
            return
        self._set_raw(raw, Path(name).name)
        self.run_error.visible = False             # (the last run's failure is not this file's)
        if ds is not None and is_sweep(ds):
            try:
                self._show_sweep(ds, Path(name).name)
            except Exception as exc:  # noqa: BLE001 - a damaged sweep file is a message
                self._problem(f"{name}: its base config is loaded, but its runs cannot be shown "
                              f"(a damaged sweep file? {type(exc).__name__}: {exc})")
                return
            self.status.object = f"Loaded the sweep `{Path(name).name}` (its base config is in the form)"
            return
        if ds is not None:
            self._add_run(ds, f"{len(self.runs) + 1}: {Path(name).name} (loaded)")
        self.status.object = f"Loaded **{Path(name).name}**"

    @staticmethod
    def _parse_upload(data: bytes):
        """(raw config, result or None) of an uploaded file, parsed in memory."""
        from ..config.load import HDF5_SIGNATURE
        if data.startswith(HDF5_SIGNATURE):
            import xarray as xr
            try:
                ds = xr.open_dataset(io.BytesIO(data), engine="h5netcdf").load()
            except Exception as exc:  # noqa: BLE001 - a damaged file is a message
                raise ValueError(f"not a readable NetCDF4 result ({type(exc).__name__})") from None
            if "config" not in ds.attrs:
                raise ValueError("a NetCDF file but not a vedapy result (no 'config' attribute)")
            return tomllib.loads(ds.attrs["config"]), ds
        try:
            raw = tomllib.loads(data.decode("utf-8"))
        except UnicodeDecodeError:
            raise ValueError("not a TOML text file (not UTF-8)") from None
        except tomllib.TOMLDecodeError as exc:
            raise ValueError(f"not valid TOML: {exc}") from None
        if raw.get("tool") not in TOOLS:
            raise ValueError(f"tool = {raw.get('tool')!r} is not a known tool; known: {', '.join(TOOLS.names())}")
        return raw, None

    def _toml_edited(self, event):
        if self.syncing:
            return
        try:
            raw = tomllib.loads(event.new)
        except tomllib.TOMLDecodeError as exc:
            self.toml_status.object = f"Not valid TOML yet: {exc}"
            return
        if raw.get("tool") not in TOOLS:
            self.toml_status.object = (f"tool = {raw.get('tool')!r} is not a known tool; known: "
                                       f"{', '.join(TOOLS.names())}")
            return
        self.toml_status.object = ""
        self.raw.clear()
        self.raw.update(raw)
        self.edited = True
        self.syncing = True
        try:
            self.tool.value = raw["tool"]
        finally:
            self.syncing = False
        self.form.build()
        self._check()

    def _form_changed(self):
        self.edited = True
        self._show_toml()

    def _show_toml(self):
        self.syncing = True
        try:
            self.toml.value = dumps_toml(self.raw)
        finally:
            self.syncing = False
        self.toml_status.object = ""
        self._check()

    def _check(self) -> bool:
        """Validate the config; mark each error at its field. True when it is valid."""
        errors, notes = check_config(self.raw, self.files_allowed)
        self.form.mark_errors(errors)
        if errors:
            self.problems.object = "**The config is not valid:**\n\n" + "\n\n".join(
                f"- {v}" for v in (errors.values()))
            self.problems.alert_type = "danger"
            self.problems.visible = True
        elif notes:
            self.problems.object = "\n\n".join(f"- {n}" for n in notes)
            self.problems.alert_type = "warning"
            self.problems.visible = True
        else:
            self.problems.visible = False
        self.simulate.disabled = bool(errors) or (self.job is not None and not self.job.finished_state)
        return not errors

    def _problem(self, text: str) -> None:
        self.problems.object = text
        self.problems.alert_type = "danger"
        self.problems.visible = True

    def _toml_file(self):
        return io.BytesIO(dumps_toml(self.raw).encode())

    # -- running ---------------------------------------------------------------------------------
    def _simulate(self, event=None):
        if not self._check():
            return
        label = f"{len(self.runs) + 1}: {self.source}" + (" (edited)" if self.edited else "")
        # an example run as it is: its result is labelled with the example's name
        self.job_example = self.source if self.source in examples.names() and not self.edited else None
        try:
            self.job = self.runner.submit(self.session, copy.deepcopy(self.raw), label)
        except QueueFull as exc:
            self._problem(str(exc))
            return
        self.simulate.disabled = True
        self.cancel.disabled = False
        self.run_error.visible = False
        self.progress.value, self.progress.visible = 0, True
        self.status.object = f"Run {label}: queued"
        self.callback = pn.state.add_periodic_callback(self._poll, period=POLL_MS)

    def _cancel(self, event=None):
        if self.job is not None:
            self.runner.cancel(self.job)
            self._poll()

    def _poll(self):
        job = self.job
        if job is None:
            return
        if job.state == "queued":
            self.status.object = f"Run {job.label}: queued (waiting for a free worker)"
        elif job.state == "running":
            if job.compiling():
                self.status.object = (f"Run {job.label}: **compiling the engine** (the first run after "
                                      "installing; about a minute, cached for later runs) ...")
                self.progress.value = -1           # (an indeterminate bar: no cycles yet)
            elif job.total > 0:
                eta = job.eta()
                self.progress.value = int(1000 * job.fraction())
                self.status.object = (f"Run {job.label}: {job.description} {job.done:,.0f} / {job.total:,.0f} "
                                      f"cycles ({100 * job.fraction():.0f} %)"
                                      + (f", ETA {_seconds(eta)}" if eta is not None else ""))
            else:
                self.status.object = f"Run {job.label}: starting ..."
        if not job.finished_state:
            return
        if self.callback is not None:
            self.callback.stop()
            self.callback = None
        self.cancel.disabled = True
        self.job = None
        took = (job.finished or time.monotonic()) - (job.started or job.submitted)
        if job.state == DONE:
            self.progress.value = 1000
            ds = job.result
            if self.job_example is not None:
                ds.attrs.setdefault("example", self.job_example)
            try:
                self._add_run(ds, job.label)
            except Exception as exc:  # noqa: BLE001 - a result that cannot be drawn is a message
                self.run_error.object = (f"Run {job.label} finished, but its plots failed: "
                                         f"{type(exc).__name__}: {exc} (the downloads still work)")
                self.run_error.visible = True
            self.status.object = f"Run {job.label}: done in {took:.1f} s"
        elif job.state == "cancelled":
            self.progress.visible = False
            self.status.object = f"Run {job.label}: cancelled"
        else:
            self.progress.visible = False
            self.status.object = f"Run {job.label}: **failed**"
            self.run_error.object = f"**The simulation could not proceed:** {job.error}"
            self.run_error.visible = True
        self._check()

    # -- results -----------------------------------------------------------------------------------
    def _add_run(self, ds, label: str) -> None:
        self.sweep = None                 # "This run" shows the new run
        self.sweep_panel.visible = False
        self.runs.append((ds, label))
        self._show_current(keep_variables=False)

    def _show_sweep(self, ds, name: str) -> None:
        """An uploaded sweep: its finished runs join the session's (a line each in "All
        runs"); "This run" shows the run its selectors pick."""
        taken = {lab for _, lab in self.runs}
        shown, k = name, 1
        while any(lab.startswith(f"{shown}: ") for lab in taken):    # (the same file again)
            k += 1
            shown = f"{name} ({k})"
        self.sweep = SweepRuns(ds, shown, self._sweep_picked)
        self.runs += list(zip(self.sweep.runs, self.sweep.labels))
        listed = self.sweep.failed[:MAX_FAILED_LISTED]
        more = len(self.sweep.failed) - len(listed)
        failed = pn.pane.Alert("**Failed runs (not drawn):**\n\n" + "\n".join(
            f"- {label}: {message}" for label, message in listed) + (
            f"\n- ... and {more} more (each failed run's message is in the variable run_message)" if more else ""),
            alert_type="warning",
            visible=bool(self.sweep.failed), sizing_mode="stretch_width", css_classes=["vedapy-sweep-failed"])
        note = pn.pane.Alert(self.sweep.note, alert_type="warning", visible=bool(self.sweep.note),
                             sizing_mode="stretch_width")
        self.sweep_panel[:] = [pn.pane.Markdown(self.sweep.summary, css_classes=["vedapy-sweep-summary"]),
                               pn.Row(*self.sweep.selectors), failed, note]
        self.sweep_panel.visible = True
        self._show_current(keep_variables=False, highlight=True)

    def _sweep_picked(self):
        self._show_current(keep_variables=True, highlight=True)

    def _current(self):
        """What "This run" shows: (result, label) of the sweep's run picked or of the latest
        run; (None, why) for a sweep's run without a result; None before any run."""
        if self.sweep is not None:
            return self.sweep.picked()
        return self.runs[-1] if self.runs else None

    def _show_current(self, keep_variables: bool, highlight: bool = False) -> None:
        """Draw "This run" and "All runs" anew; `highlight`: the run shown bold in "All runs"."""
        current = self._current()
        ds = current[0] if current else None
        names = plottable(ds) if ds is not None else []
        self.syncing = True
        try:
            kept = [v for v in self.variables.value if v in names] if keep_variables else []
            self.variables.options = names
            self.variables.value = kept
        finally:
            self.syncing = False
        self.downloads.visible = ds is not None
        self._show_latest()
        self._show_all(current[1] if highlight and ds is not None else None)

    def _show_latest(self):
        current = self._current()
        if current is None or self.syncing:
            return
        ds, label = current
        if ds is None:                # a sweep's failed (or not run) run: its message, no plots
            self.figures[:] = [pn.pane.Alert(label, alert_type="danger", css_classes=["vedapy-sweep-run-failed"])]
            return
        try:
            figs = result_figures(ds, self.variables.value or None)
        except ValueError as exc:
            self.figures[:] = [pn.pane.Alert(str(exc), alert_type="warning")]
            return
        self.figures[:] = [pn.pane.Bokeh(f, sizing_mode="stretch_width", min_width=380,
                                         css_classes=["vedapy-plot"]) for f in figs]

    def _show_all(self, highlight: str | None = None):
        if not self.runs:
            self.all_figures[:] = []
            return
        current = self._current()
        tool = (current[0].attrs.get("tool") if current and current[0] is not None
                else self.sweep.tool if self.sweep is not None else self.runs[-1][0].attrs.get("tool"))
        runs = [(ds, lab) for ds, lab in self.runs if ds.attrs.get("tool") == tool]
        labels = [lab for _, lab in runs]
        self.syncing = True           # (the selector offers the runs drawn: those of this tool)
        try:
            self.highlight.options = ["none"] + labels
            if highlight in labels:
                self.highlight.value = highlight
            if self.highlight.value not in labels:
                self.highlight.value = "none"
        finally:
            self.syncing = False
        pick = labels.index(self.highlight.value) if self.highlight.value in labels else None
        try:
            figs = overlay_figures(runs, highlight=pick)
        except ValueError as exc:
            self.all_figures[:] = [pn.pane.Alert(str(exc), alert_type="warning")]
            return
        self.all_figures[:] = [pn.pane.Bokeh(f, sizing_mode="stretch_width", min_width=380,
                                             css_classes=["vedapy-all-plot"]) for f in figs]

    def _latest(self):
        """The result the downloads write: the one "This run" shows."""
        current = self._current()
        return current[0] if current else None

    def _netcdf_file(self):
        from ..results.io import write_netcdf
        ds = self._latest()
        return io.BytesIO(_result_bytes(lambda p: write_netcdf(ds, p, ds.attrs.get("config", "")), ".nc"))

    def _csv_file(self):
        from ..results.io import write_csv
        ds = self._latest()
        data = _result_bytes(lambda p: write_csv(ds, p), ".csv")
        if not data.startswith(b"PK"):          # one table: a zip of one file all the same
            buf = io.BytesIO()
            with zipfile.ZipFile(buf, "w") as z:
                z.writestr("result.csv", data)
            data = buf.getvalue()
        return io.BytesIO(data)

    def _png_file(self):
        ds = self._latest()
        fig = TOOLS.get(ds.attrs["tool"]).figure(ds)
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=110)
        import matplotlib.pyplot as plt
        plt.close(fig)
        buf.seek(0)
        return buf
