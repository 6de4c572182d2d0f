"""A parameter study (a ``vedapy sweep`` result, uploaded as its NetCDF export) in the GUI:
one selector per sweep axis picks a run, drawn by "This run"; the finished runs, a line
each labelled by their swept values, join "All runs"; failed runs are listed with their
messages, never drawn.

The runs are cut out of the sweep by ``vedapy.sweep.view`` (as ``vedapy plot sweep.nc``
does), and a picked run carries its own resolved config (``vedapy.sweep.run_config``), so
that its NetCDF download reruns it alone.
"""
from __future__ import annotations

import json

import numpy as np
import panel as pn

from ..config.load import dumps_toml
from ..sweep import run_config
from ..sweep.store import STATUS_DONE, STATUS_FAILED
from ..sweep.view import is_sweep, run_label, split_runs

__all__ = ["SweepRuns", "is_sweep"]


class SweepRuns:
    """The widgets and runs of one uploaded sweep (`ds`, named `name`); `on_pick()` is
    called when the selectors pick another run."""

    def __init__(self, ds, name: str, on_pick):
        self.ds, self.name = ds, name
        info = json.loads(ds.attrs["sweep"])
        self.dims = list(ds["run_status"].dims)
        keys = {n: k for k, n in info["keys"].items()}
        status = ds["run_status"].values
        self.selectors = []
        for d in self.dims:
            on_axis = [n for n in keys if n in ds.variables and ds[n].dims == (d,)]
            options = {}
            for i in range(ds.sizes[d]):
                position = tuple(i if dd == d else 0 for dd in self.dims)
                # the axis's own values (a zipped axis: each of its keys)
                text = run_label(ds, position, on_axis) or str(i)
                options[text if text not in options else f"{text} [{i}]"] = i   # (values alike when shown)
            sel = pn.widgets.Select(label=", ".join(keys[n] for n in on_axis) or d, options=options,
                                    value=0, width=260, css_classes=["vedapy-sweep-axis"])
            sel.param.watch(lambda e: on_pick(), "value")
            self.selectors.append(sel)
        counts = {w: int((status == s).sum()) for w, s in (("done", STATUS_DONE), ("failed", STATUS_FAILED))}
        missing = status.size - counts["done"] - counts["failed"]
        shape = " x ".join(f"{d} ({ds.sizes[d]})" for d in self.dims)
        self.summary = (f"**Sweep** `{name}` ({ds.attrs.get('tool', '')}, {info.get('design', 'grid')}): "
                        f"{status.size} runs over {shape}: {counts['done']} done, {counts['failed']} failed"
                        + (f", {missing} not run" if missing else "")
                        + ". The form holds its base config; pick a run with the selectors.")
        self.failed = [(run_label(ds, p), str(ds["run_message"].values[p]))
                       for p in np.ndindex(*status.shape) if status[p] == STATUS_FAILED]
        try:         # the "All runs" view: a line per finished run
            self.runs, self.labels = split_runs(ds, name)
            self.note = ""
        except ValueError as exc:
            self.runs, self.labels, self.note = [], [], f"All runs: {exc}"
        self._picked: dict = {}

    @property
    def tool(self) -> str:
        return self.ds.attrs.get("tool", "")

    def position(self) -> tuple:
        return tuple(int(s.value) for s in self.selectors)

    def picked(self):
        """(the picked run's result, its label), or (None, why it has no result)."""
        p = self.position()
        if p not in self._picked:
            self._picked[p] = self._cut(p)
        return self._picked[p]

    def _cut(self, p):
        ds = self.ds
        label = run_label(ds, p)
        status = int(ds["run_status"].values[p])
        if status == STATUS_FAILED:
            return None, f"Run {label} of the sweep failed: {ds['run_message'].values[p]}"
        if status != STATUS_DONE:
            return None, f"Run {label} was not run (the sweep stopped before it; the same `vedapy sweep` resumes it)"
        one = ds.isel({d: [i] for d, i in zip(self.dims, p)})    # (a one-run sweep)
        (run,), (text,) = split_runs(one, self.name)
        run.attrs["config"] = dumps_toml(run_config(ds.isel(dict(zip(self.dims, p)))))
        for attr in ("sweep", "sweep_format"):       # a result of its own, no longer a sweep
            run.attrs.pop(attr, None)
        return run, text
