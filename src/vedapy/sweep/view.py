"""A sweep's results as one result per run, for figures that draw runs side by side
(``vedapy plot sweep.nc``: a line per sweep value)."""
from __future__ import annotations

import json

import numpy as np

from .store import PER_RUN, STATUS_DONE

__all__ = ["is_sweep", "split_runs", "run_label", "MAX_RUNS_DRAWN"]

MAX_RUNS_DRAWN = 24


def is_sweep(ds) -> bool:
    return "sweep" in ds.attrs and "run_status" in ds


def _shown(value, units: str) -> str:
    from ..units import display_unit
    if isinstance(value, (float, np.floating)):
        unit, factor = display_unit(units or "1", abs(float(value)))
        return f"{float(value) * factor:.4g}" + (f" {unit}" if unit else "")
    return str(value)


def run_label(ds, position, names=None) -> str:
    """The swept values of the run at `position` (indices along the sweep dimensions),
    in display units: ``youngs_modulus = 5 GPa, Q = 300`` (only `names`, if given). A key
    that is not a dimension's own coordinate (a zipped key, a drawn design's keys) may be
    stored as a variable on its axis: it is read there too."""
    one = ds.isel(dict(zip(ds["run_status"].dims, position)))
    return ", ".join(f"{n} = {_shown(one[n].values.item(), ds[n].attrs.get('units', ''))}"
                     for n in json.loads(ds.attrs["sweep"])["keys"].values()
                     if n in one.variables and (names is None or n in names))


def split_runs(ds, label: str = "") -> tuple[list, list]:
    """(one Dataset per finished run, a label each: the run's swept values)."""
    info = json.loads(ds.attrs["sweep"])
    dims = list(info["dims"])
    names = list(info["keys"].values())
    status = ds["run_status"]
    positions = [p for p in np.ndindex(*status.shape) if status.values[p] == STATUS_DONE]
    if len(positions) > MAX_RUNS_DRAWN:
        raise ValueError(f"{label or 'the sweep'}: {len(positions)} finished runs are too many to draw a "
                         f"line each (at most {MAX_RUNS_DRAWN}); draw a slice in Python, e.g. "
                         f"ds.sel({dims[0]}=...), or plot fewer runs")
    runs, labels = [], []
    drop = [n for n in PER_RUN if n in ds] + [n for n in names if n in ds.variables and n not in dims]
    for p in positions:
        one = ds.isel(dict(zip(status.dims, p)))
        text = run_label(ds, p)
        for n in [v for v in one.data_vars if v.startswith("run_") and v[4:] in one.dims]:
            d = n[4:]
            one = one.assign_coords({d: (d, one[n].values, one[d].attrs)}).drop_vars(n)
        one = one.drop_vars([n for n in drop if n in one.variables] + [d for d in dims if d in one.variables])
        runs.append(one)
        labels.append(f"{label}: {text}" if label else text)
    return runs, labels
