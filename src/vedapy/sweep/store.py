"""The sweep's Zarr store: one Dataset written run by run, readable at any moment.

Layout (xarray's Zarr conventions; ``xarray.open_zarr`` reads it):

* the sweep axes are dimensions (the grid's keys, or ``design_point``), each key a
  coordinate on its axis (parsed values, SI, ``units``; attribute ``key`` = the dotted key);
* every variable of a run gets the sweep dimensions in front of its own (``amplitude``
  on (youngs_modulus, Q, z)), its units and long name kept, one Zarr chunk per run;
* the run's own coordinates are the first done run's (in plan order: SweepStore.expect);
  ``run_<dim>`` holds every run's own values of a float coordinate (they differ where the
  varied key moves it: an ``approach.z_start = "auto"`` with ``free_amplitude`` swept);
* per run: ``run_key`` (planned when the store is made), ``run_status`` (0 not run,
  1 done, 2 failed), ``run_message`` (why a run failed), ``run_seconds`` (wall time),
  ``noise_seed`` (tools with noise);
* attributes: ``tool``, ``config`` (the base config, TOML), ``sweep`` (the design, JSON),
  ``vedapy_version``, ``status``.

The arrays are made and written with plain zarr (zarr_io: xarray's conventions, without
xarray's cost), uncompressed, one chunk per run and variable.

Only the driver writes. Zarr writes each chunk atomically (a temporary file and a
rename); a run's data chunks are written before its ``run_status``, so a run counts as
done only when all of it is on disk, whatever moment a kill comes at.
"""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import xarray as xr

from .. import __version__
from ..config.errors import ConfigError
from ..config.load import dumps_toml
from .zarr_io import ArraySpec, create_arrays, write_chunks

__all__ = ["SweepStore", "STATUS_MISSING", "STATUS_DONE", "STATUS_FAILED", "is_sweep_store"]

STATUS_MISSING, STATUS_DONE, STATUS_FAILED = 0, 1, 2
FORMAT = "vedapy-sweep/1"


def is_sweep_store(path) -> bool:
    """Whether `path` is a folder holding a vedapy sweep's Zarr store."""
    p = Path(path)
    if not (p / "zarr.json").is_file():
        return False
    try:
        return json.loads((p / "zarr.json").read_text()).get("attributes", {}).get("sweep_format") == FORMAT
    except (OSError, ValueError):
        return False


def _fill(dtype) -> object:
    kind = np.dtype(dtype).kind
    return np.nan if kind in "fc" else (False if kind == "b" else 0)


def _sweep_attrs(plan) -> dict:
    return {"tool": plan.tool, "config": dumps_toml(plan.base), "vedapy_version": __version__,
            "sweep": json.dumps({**plan.design, "dims": list(plan.dims),
                                 "keys": {k: a.names[k] for a in plan.axes for k in a.keys}}),
            "sweep_format": FORMAT, "status": "incomplete"}


class SweepStore:
    """A sweep's Zarr store on disk (see the module's docstring)."""

    def __init__(self, path, plan):
        import zarr
        self.path, self.plan = Path(path), plan
        self.group = zarr.open_group(str(self.path), mode="r+")
        self.has_template = bool(self.group.attrs.get("has_template", False))
        self._arrays: dict = {}
        self._template = None
        self._order, self._next, self._held = None, 0, {}

    def _array(self, name):
        """The Zarr array `name`, opened once (each opening reads its metadata)."""
        if name not in self._arrays:
            self._arrays[name] = self.group[name]
        return self._arrays[name]

    # -- creating and opening ------------------------------------------------------------

    @classmethod
    def open(cls, path, plan, *, overwrite: bool = False) -> "SweepStore":
        """The store at `path` for `plan`: made anew if missing (or `overwrite`); an
        existing one must have been written by the same sweep (same runs, same keys)."""
        return cls.existing(path, plan, overwrite=overwrite) or cls.create(path, plan)

    @classmethod
    def create(cls, path, plan) -> "SweepStore":
        """A new store for `plan` at `path` (which must not exist)."""
        cls._create(Path(path), plan)
        return cls(path, plan)

    @classmethod
    def existing(cls, path, plan, *, overwrite: bool = False) -> "SweepStore | None":
        """The store at `path`, checked to be `plan`'s; None where there is none (or
        `overwrite` removed it). Raises ConfigError for a folder that is not a sweep store
        or one written by another sweep."""
        path = Path(path)
        if path.exists() and overwrite:
            if not is_sweep_store(path) and not (path.is_dir() and not any(path.iterdir())):
                raise ConfigError(f"{path}: --overwrite replaces a sweep store only, and this is not "
                                  "one; it is kept: choose another name")
            shutil.rmtree(path) if path.is_dir() else path.unlink()
        if path.exists():
            if not is_sweep_store(path):
                raise ConfigError(f"{path} exists and is not a vedapy sweep store; it is kept: "
                                  "choose another name")
            store = cls(path, plan)
            store._check(plan)
            return store
        return None

    @staticmethod
    def _create(path: Path, plan) -> None:
        import zarr
        shape, dims = plan.shape, plan.dims
        specs = []
        for a in plan.axes:
            names = set()
            for k in a.keys:
                attrs = {"key": k, "long_name": f"swept {k}"}
                if plan.units.get(k):
                    attrs["units"] = plan.units[k]
                values = np.asarray(plan.coords[k])
                specs.append(ArraySpec(a.names[k], (a.dim,), (a.size,), (a.size,), values.dtype, attrs,
                                       values))
                names.add(a.names[k])
            if a.dim not in names:         # a drawn design: points numbered
                specs.append(ArraySpec(a.dim, (a.dim,), (a.size,), (a.size,), np.int64,
                                       {"units": "1", "long_name": "design point"}, np.arange(a.size)))
        keys = np.empty(shape, dtype=object)
        seeds = np.full(shape, -1, dtype=np.int64)
        for run in plan.runs:
            keys[run.position] = run.key
            if run.noise_seed is not None:
                seeds[run.position] = run.noise_seed
        one = (1,) * len(dims)             # one chunk per run
        specs += [
            ArraySpec("run_key", dims, shape, one, object, {"long_name": "hash of the run's resolved "
                                                            "config and the vedapy version"}, keys),
            ArraySpec("run_status", dims, shape, one, np.int8, {
                "long_name": "run status", "units": "1", "flag_values": [0, 1, 2],
                "flag_meanings": "not_run done failed"}),                 # (0: the fill)
            ArraySpec("run_message", dims, shape, one, object, {"long_name": "why the run failed"}),
            ArraySpec("run_seconds", dims, shape, one, np.float64, {"units": "s",
                                                                   "long_name": "wall time of the run"}),
        ]
        if plan.has_noise:
            specs.append(ArraySpec("noise_seed", dims, shape, one, np.int64, {
                "units": "1", "long_name": "noise.seed of the run (-1: noise off)"}, seeds))
        tmp = path.with_name(f".{path.name}.creating")
        if tmp.exists():
            shutil.rmtree(tmp)
        group = zarr.open_group(str(tmp), mode="w", zarr_format=3,
                                attributes={**_sweep_attrs(plan), "has_template": False})
        create_arrays(group, specs)
        tmp.rename(path)           # (a store either exists whole or not at all)

    def _check(self, plan) -> None:
        attrs = dict(self.group.attrs)
        mine = _sweep_attrs(plan)
        stored_keys = self.group["run_key"][...]
        planned = np.empty(plan.shape, dtype=object)
        for run in plan.runs:
            planned[run.position] = run.key
        if tuple(stored_keys.shape) == plan.shape and (np.asarray(stored_keys, dtype=object) == planned).all():
            return
        why = []
        if attrs.get("tool") != mine["tool"]:
            why.append(f"tool {attrs.get('tool')!r}, not {mine['tool']!r}")
        if attrs.get("config") != mine["config"]:
            why.append("another base config")
        if attrs.get("sweep") != mine["sweep"]:
            why.append(f"another design ({json.loads(attrs.get('sweep', '{}')).get('vary')})")
        if attrs.get("vedapy_version") != __version__:
            why.append(f"vedapy {attrs.get('vedapy_version')}, this is {__version__}")
        raise ConfigError(f"{self.path} holds a sweep written by another config "
                          f"({'; '.join(why) or 'other runs'}): resuming it would mix two studies. "
                          "Give another output name, or --overwrite (overwrite=True) to replace it")

    # -- state ---------------------------------------------------------------------------

    def status(self) -> np.ndarray:
        return np.asarray(self._array("run_status")[...])

    def template_dims(self) -> dict:
        if self._template is None:
            self._template = json.loads(self.group.attrs.get("template", "{}"))
        return self._template

    def _add_template(self, ds: xr.Dataset) -> None:
        """Make the run variables from the first done run (all NaN until written)."""
        plan, sweep_dims = self.plan, self.plan.dims
        taken = set(self.group.array_keys())
        clash = [d for d in sweep_dims if d in ds.dims or d in ds.variables]
        if clash:
            raise ConfigError(f"sweep dimension {clash[0]!r} has the name of one of the run's own "
                              f"dimensions or variables; vary it under another key")
        out, template, index = {}, {}, set()
        for name, var in ds.variables.items():
            if name in ds.indexes and var.ndim == 1 and name == var.dims[0]:
                out[name] = var.copy()       # the run's own index coordinate (first run's)
                index.add(name)
                template[name] = {"dims": list(var.dims), "shape": list(var.shape), "index": True}
                if var.dtype.kind == "f":
                    rn = f"run_{name}"
                    out[rn] = self._empty(rn, (name,), var, sweep_dims, plan.shape)
                    template[rn] = {"dims": list(var.dims), "shape": list(var.shape), "of": name}
                continue
            if name in taken:
                continue
            out[name] = self._empty(name, var.dims, var, sweep_dims, plan.shape)
            template[name] = {"dims": list(var.dims), "shape": list(var.shape),
                              "coord": name in ds.coords}
        coords = [n for n, t in template.items() if t.get("coord")]
        new = xr.Dataset({n: v for n, v in out.items()})
        new = new.set_coords([n for n in coords if n in new.data_vars])
        # the attribute "coordinates" where xarray writes it (CF)
        variables, global_attrs = xr.conventions.encode_dataset_coordinates(new)
        run_chunk = (1,) * len(sweep_dims)
        specs = []
        for name, var in variables.items():
            own = var.shape if name in index else var.shape[len(sweep_dims):]
            chunks = (() if name in index else run_chunk) + tuple(max(1, n) for n in own)
            specs.append(ArraySpec(name, var.dims, var.shape, chunks, var.dtype, var.attrs,
                                   np.asarray(var.values) if name in index else None))
        create_arrays(self.group, specs)
        attrs = {"has_template": True, "template": json.dumps(template), **global_attrs}
        x_axis = ds.attrs.get("x_axis")
        if x_axis:
            attrs["x_axis"] = x_axis
        self.group.attrs.update(attrs)
        self.has_template, self._template = True, None

    @staticmethod
    def _empty(name, dims, var, sweep_dims, shape) -> xr.Variable:
        full = np.broadcast_to(np.asarray(_fill(var.dtype), dtype=var.dtype), tuple(shape) + var.shape)
        attrs = dict(var.attrs)
        if name.startswith("run_") and name[4:] in dims:
            attrs["long_name"] = f"{name[4:]} of each run (coordinate {name[4:]}: the first run's)"
        return xr.Variable(tuple(sweep_dims) + tuple(dims), full, attrs)

    # -- writing one run -----------------------------------------------------------------

    def write(self, outcome) -> str:
        """Store one run's outcome; returns its final status word ('done' or 'failed')."""
        return self._write([outcome])[0]

    def expect(self, pending: list) -> None:
        """The runs (indices, in plan order) this call will write with write_many: until
        the run variables exist, their outcomes are written in this order, later ones held
        back, so that the variables' shapes and the runs' own coordinates (``z``...) come
        from the first of them that is done however the workers' batches finish, as in a
        serial sweep (at most the first batch's time; an interrupted sweep reruns what was
        held)."""
        self._order, self._next, self._held = list(pending), 0, {}

    def write_many(self, outcomes: list) -> list:
        """Store the outcomes of some runs (a batch, see expect); the final status words
        ('done' or 'failed') of the runs written now."""
        if self.has_template or self._order is None:
            return self._write(outcomes)
        self._held.update((o.index, o) for o in outcomes)
        ready = []
        while self._next < len(self._order) and self._order[self._next] in self._held:
            ready.append(self._held.pop(self._order[self._next]))
            self._next += 1
            if ready[-1].status == "done":         # it makes the run variables
                ready += list(self._held.values())
                self._held.clear()
                break
        return self._write(ready) if ready else []

    def _write(self, outcomes: list) -> list:
        """Write outcomes: all their data chunks in one go, then their statuses (a run
        counts as done only once its data are on disk); their final status words."""
        writes, statuses, words = [], [], []
        for outcome in outcomes:
            pos = self.plan.runs[outcome.index].position
            status, message = outcome.status, outcome.message
            if status == "done":
                ds = outcome.dataset
                if not self.has_template:
                    self._add_template(ds)
                problem = self._check_shapes(ds)
                if problem:
                    status, message = "failed", problem
                else:
                    variables = ds.variables
                    template = self.template_dims()
                    for name, t in template.items():
                        source = t.get("of", name)
                        if not t.get("index") and source in variables:
                            writes.append((self._array(name), pos, np.asarray(variables[source].values)))
                    extra = [n for n in variables if n not in template]
                    if extra:
                        message = f"not stored (not in the first run): {', '.join(sorted(extra))}"
            writes += [(self._array("run_seconds"), pos, np.float64(outcome.seconds)),
                       (self._array("run_message"), pos, message or "")]
            statuses.append((self._array("run_status"), pos,
                             np.int8(STATUS_DONE if status == "done" else STATUS_FAILED)))
            words.append(status)
        write_chunks(writes)
        write_chunks(statuses)
        return words

    def _check_shapes(self, ds) -> str:
        for name, t in self.template_dims().items():
            source = t.get("of", name)
            var = ds.variables.get(source)
            if var is not None and (list(var.dims) != t["dims"] or list(var.shape) != t["shape"]):
                return (f"this run's {source} has shape {dict(var.sizes)}, the first run's "
                        f"{dict(zip(t['dims'], t['shape']))}: a sweep stores runs of one shape "
                        "(keys that change it, e.g. simulation.points or cantilever.modes, need a "
                        "sweep each)")
        return ""

    def finish(self) -> dict:
        st = self.status()
        counts = {"done": int((st == STATUS_DONE).sum()), "failed": int((st == STATUS_FAILED).sum()),
                  "missing": int((st == STATUS_MISSING).sum())}
        word = "complete" if not counts["missing"] else "incomplete"
        if counts["failed"]:
            word += f" ({counts['failed']} of {st.size} runs failed)"
        self.group.attrs["status"] = word
        return counts

    def load(self) -> xr.Dataset:
        return load_store(self.path)


PER_RUN = ("run_status", "run_message", "run_key", "run_seconds", "noise_seed")


def load_store(path) -> xr.Dataset:
    """A sweep store as an in-memory Dataset: the variables in the runs' order, then the
    per-run ones; strings as Python str; ``run_<dim>`` left out where every finished run
    has the coordinate's own values (nothing to add)."""
    with xr.open_zarr(str(path), consolidated=False, chunks=None) as ds:
        ds = ds.load()
    for name in list(ds.variables):
        if ds[name].dtype.kind == "T":            # numpy StringDType: plain Python strings
            ds[name] = ds[name].astype(object)
    template = json.loads(ds.attrs.pop("template", "{}"))
    ds.attrs.pop("has_template", None)
    done = ds["run_status"] == STATUS_DONE
    for name, t in template.items():
        if "of" in t and name in ds:
            own = ds[name].where(done)
            if bool((own == ds[t["of"]]).where(done, True).all()):
                ds = ds.drop_vars(name)
    order = [n for n in template if n in ds.data_vars] + [n for n in PER_RUN if n in ds.data_vars]
    order += [n for n in ds.data_vars if n not in order]
    return ds[order]
