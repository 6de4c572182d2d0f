"""Raster scanning: lines of a scanning tool strung into an image on (y, x).

A scanning tool supplies a *scanner* (tools.scan.AMScanner and
tools.contact_scan.ContactScanner): an object that
engages once (``engage()``), then runs passes along a line (``scan_pass(seen,
true_height, forward, line, y)`` -> a Dataset on x, in the order scanned; ``line`` the
line's number from 0, at ``y``), says what it did (``attrs()``) and hands over the time
histories it recorded on the way (``histories(taken, image)`` -> a Dataset on history and
time, or None; `taken`: the names of the result's variables). This module decides the
passes and assembles the result:

* VEDA's single line (``scan.lines`` not set): one trace pass, the result on x; with
  ``scan.retrace = true`` the way back follows and is recorded.
* An image (``scan.lines = n``): line j at y_j = (j + 1/2) size_y / n. As on a real AFM,
  the fast axis goes back along each line at the scan speed with the controller on (the
  retrace), then the slow axis steps to the next line (the sample under the tip jumps to
  the next line's height at x = 0, a step the controller follows like any other); the
  last line's way back is scanned only if it is recorded. A pass lasts
  1 / lines_per_second (VEDA's meaning: the time to cross the scan once), so an image
  takes 2 n / lines_per_second less one pass.

Results (SI, ``units`` on every variable): each per-point variable of the single line
becomes 2-D on (y, x) (with ``mode`` last where it has one); ``y`` [m] is a coordinate.
The retrace is stored as ``<name>_retrace`` on the same (y, x) grid, reversed so that it
lies on the trace's x (Gwyddion's and the AFM makers' convention: both images of a pixel
at the same place). The sample is ``[feature]`` (extruded along y) or ``[height_map]``
(topography.ScanSurface).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr

from ..config.errors import ConfigError
from ..engine import clock as C
from ..results.dataset import variable
from ..topography import FeatureSurface, MapSurface, ScanSurface, check_within
from ..units import format_quantity

__all__ = ["RasterPlan", "raster_plan", "scan_surface", "check_raster", "raster_scan", "settle_controller", "pass_table", "RETRACE",
           "retrace_name", "second_material", "sample_name"]

RETRACE = "_retrace"          # suffix of the retrace's variables
_SLACK = 1e-9                 # relative: a scan as large as its map (sizes written in nm)


def retrace_name(name: str) -> str:
    return name + RETRACE


@dataclass(frozen=True)
class RasterPlan:
    """What is scanned: the scan's extent [m], the lines' y [m], image or single line, and
    whether the retrace is recorded."""

    size_x: float
    size_y: float
    ys: np.ndarray
    image: bool
    retrace: bool

    @property
    def passes(self) -> int:
        """Passes along lines: a trace per line, the way back between lines, and after the
        last one if the retrace is recorded."""
        n = len(self.ys)
        return 2 * n - (0 if self.retrace else 1)


def _map(cfg):
    hm = getattr(cfg, "height_map", None)
    return hm if hm is not None and hm.given else None


def _nm(v: float) -> str:
    return format_quantity(v, "nm")


def second_material(cfg):
    """The engine's second material (a SampleSpec or None): the height map's marked pixels'
    (height_map.sample) or the feature's own (feature.sample)."""
    hm = _map(cfg)
    return hm.material_spec() if hm is not None else cfg.feature.material()


def sample_name(cfg) -> str:
    """What is scanned, for a result's title: the height map (and its file) or the feature's shape."""
    hm = _map(cfg)
    if hm is not None:
        return "height map" + (f" {hm.file}" if hm.file else "")
    return cfg.feature.shape


def raster_plan(cfg) -> RasterPlan:
    """The plan of a scanning tool's config (``[scan]``, ``[height_map]``)."""
    scan = cfg.scan
    hm = _map(cfg)
    given = scan.model_fields_set
    if hm is not None:
        mx, my = hm.load().size
        size_x = scan.size if "size" in given else mx
        size_y = scan.size_y if scan.size_y is not None else my
    else:
        size_x = scan.size
        size_y = scan.size_y if scan.size_y is not None else scan.size
    lines = scan.lines if scan.lines is not None else 1
    ys = (np.arange(lines) + 0.5) * size_y / lines
    return RasterPlan(size_x, size_y, ys, scan.lines is not None, bool(scan.retrace))


def scan_surface(cfg, plan: RasterPlan) -> ScanSurface:
    """What the scan meets: the height map, or the feature in a scan of plan.size_x."""
    hm = _map(cfg)
    tip = cfg.sample.tip_radius()
    if hm is None:
        return FeatureSurface(cfg.feature, plan.size_x, tip)
    if hm.convolution and tip is None:
        raise ConfigError(f"height_map.convolution = true needs the tip radius (sample.tip_radius); "
                          f"sample.model = {cfg.sample.model!r} has none")
    return MapSurface(hm.load(), tip if hm.convolution else None, hm.sample is not None)


def check_raster(cfg) -> None:
    """ConfigErrors for a raster that cannot be scanned: a key without what it needs, a
    feature larger than the scan, a scan larger than its map (each naming the key, its
    value, the allowed range and the unit)."""
    scan, hm = cfg.scan, _map(cfg)
    if scan.size_y is not None and scan.lines is None:
        raise ConfigError(f"invalid configuration: scan.size_y = {_nm(scan.size_y)} is used by an image "
                          "only: set scan.lines (the number of lines along y) too, or leave size_y out")
    if hm is None:
        check_within(cfg.feature, scan.size)
        return
    if cfg.raw.get("feature"):
        raise ConfigError("invalid configuration: [feature] and [height_map] are both given: the map "
                          "is the sample's topography; leave [feature] out (a feature's material is "
                          "height_map.sample, its pixels height_map.material)")
    if scan.lines is None:
        raise ConfigError("invalid configuration: scan.lines is not set: a height map is scanned as an "
                          "image; set scan.lines (the number of lines along y, e.g. 32)")
    has_map = hm.material_file is not None or hm.material is not None
    if has_map and hm.sample is None:
        key = "material_file" if hm.material_file is not None else "material"
        raise ConfigError(f"invalid configuration: height_map.{key} marks pixels of a second material, "
                          "but height_map.sample (that material, a [sample] table) is not given")
    if hm.sample is not None and not has_map:
        raise ConfigError("invalid configuration: height_map.sample is given, but no material map says "
                          "where it is: give height_map.material_file or height_map.material")
    plan = raster_plan(cfg)
    mx, my = hm.load().size
    for key, value, limit, axis in (("scan.size", plan.size_x, mx, "x"),
                                    ("scan.size_y", plan.size_y, my, "y")):
        if value > limit * (1.0 + _SLACK):
            raise ConfigError(f"invalid configuration: {key} = {_nm(value)} is out of range: allowed up "
                              f"to the height map's length along {axis}, {_nm(limit)} (the scan from 0 "
                              "must lie on the map)")


def _same_x(line: xr.Dataset, x: np.ndarray, what: str) -> xr.Dataset:
    """`line` on the coordinate x (its own x agrees to rounding: the passes' windows are
    the same whole numbers of drive cycles)."""
    own = line["x"].values
    spacing = float(x[1] - x[0]) if x.size > 1 else 1.0
    if own.shape != x.shape or not np.allclose(own, x, rtol=0.0, atol=1e-6 * abs(spacing)):
        raise RuntimeError(f"{what}: its points do not lie on the trace's x")   # (a bug, not input)
    return line.assign_coords(x=line["x"].copy(data=x))


def _as_retrace(line: xr.Dataset, x: np.ndarray) -> xr.Dataset:
    """A retrace pass, reversed onto the trace's x, its variables renamed <name>_retrace."""
    line = _same_x(line.isel(x=slice(None, None, -1)), x, "a retrace")
    out = line.rename({n: retrace_name(n) for n in line.data_vars})
    for n in out.data_vars:
        out[n].attrs["long_name"] = out[n].attrs.get("long_name", n) + " (retrace)"
    return out


def raster_scan(scanner, surface: ScanSurface, plan: RasterPlan) -> xr.Dataset:
    """Engage, scan the plan's passes with `scanner` over `surface`, assemble the result
    (module docstring)."""
    scanner.engage()
    traces, retraces = [], []
    for j, y in enumerate(plan.ys):
        y = float(y)

        def seen(x, y=y):
            return surface.seen(x, y)

        def true_height(x, y=y):
            return surface.height(x, y)
        traces.append(scanner.scan_pass(seen, true_height, forward=True, line=j, y=y))
        if plan.retrace or j < len(plan.ys) - 1:      # the way back
            back = scanner.scan_pass(seen, true_height, forward=False, line=j, y=y)
            if plan.retrace:
                retraces.append(back)
    x = traces[0]["x"].values
    if plan.image:
        ds = xr.concat([_same_x(t, x, f"line {j}") for j, t in enumerate(traces)], dim="y",
                       data_vars="all", coords="minimal", compat="override", join="override")
        ds = ds.assign_coords(y=variable("y", "y", plan.ys))
        if retraces:
            back = xr.concat([_as_retrace(r, x) for r in retraces], dim="y", data_vars="all",
                             coords="minimal", compat="override", join="override")
            ds = ds.merge(back.assign_coords(y=ds["y"]), compat="override", join="override")
        ds = ds.transpose("y", "x", ...)
    else:
        ds = traces[0]
        if retraces:
            ds = ds.merge(_as_retrace(retraces[0], x), compat="override", join="override")
    histories = scanner.histories(set(ds.data_vars), plan.image)
    if histories is not None:
        ds = ds.merge(histories, combine_attrs="drop_conflicts")
    ds.attrs.update(scanner.attrs())
    if plan.image or plan.retrace:
        ds.attrs.update({"lines": len(plan.ys), "retrace": int(plan.retrace), "size_x_m": plan.size_x,
                         "size_y_m": plan.size_y, "passes": plan.passes})
        if plan.image:
            ds.attrs["title"] = ds.attrs.get("title", "") + f", {len(plan.ys)} lines"
    return ds


def settle_controller(integ, tol: float, dwell: float, timeout: float, chunk: int, failure) -> int:
    """A scanner's engage (VEDA's rule, every scan tool): advance `chunk` periods at a time
    until the controller's error (the per-period monitor controller_error) has stayed
    below `tol` for `dwell` periods in a row; past `timeout` periods raise
    ``failure(periods)`` (an EngageFailure with the tool's hints). Returns the periods
    advanced."""
    done, held = 0, 0.0
    while held < dwell:
        if done > timeout:
            raise failure(done)
        rec = integ.advance(chunk)
        done += chunk
        for err in integ.setup.layout.get("monitor", rec.mon, "controller_error"):
            held = held + 1.0 if err < tol else 0.0
    return done


def pass_table(setup, n_samples: int, seen, *, t_pass: float, speed: float, omega: float,
               x_end: float, size: float, forward: bool):
    """The clock's table for a pass that starts now (engine.clock): the tip's x at each of
    the next `n_samples` controller samples (at `speed` [m/s] from 0 at nondim time
    `t_pass` (time scale `omega` [rad/s]), or back from `x_end`),
    and there the surface `seen(x)` meets (height, material). Returns (the index of the
    table's first sample, the table); the caller may add noise columns, then writes it
    (engine.clock.write_table)."""
    first = C.samples_taken(setup.fp)
    tau = C.next_sample_time(setup.fp) + C.sample_period(setup.fp) * np.arange(n_samples)
    run = speed * (tau - t_pass) / omega
    x = np.clip(run if forward else x_end - run, 0.0, size)
    table = np.zeros((n_samples, C.TABLE_WIDTH))
    surface = seen(x)
    table[:, 0] = surface.height
    table[:, 3] = surface.material     # (a feature's: where the tip's centre is, VEDA's rule)
    return first, table
