"""xarray-readable Zarr (v3) arrays made and written with plain zarr, many at once.

xarray's ``to_zarr`` costs about a second for a store's few dozen arrays (each array a
round trip to Zarr's event loop, and the fill values written out chunk by chunk); the sweep
store needs only the layout, so it makes the arrays itself, in one round trip, with the
metadata ``xarray.open_zarr`` reads back (xarray's Zarr v3 conventions):

* ``dimension_names`` in the array metadata (the variable's dims);
* the variable's attributes, plus ``coordinates`` on the variables that carry non-index
  coordinates (xarray.conventions.encode_dataset_coordinates: CF);
* floating arrays: Zarr ``fill_value`` NaN and the attribute ``_FillValue`` (NaN, its 8
  bytes base64-encoded, as xarray writes it); other arrays: Zarr's default fill (0, False,
  "") and no ``_FillValue`` (xarray writes none for them either).

Chunks are stored uncompressed: a sweep chunk is one run's values (a few hundred bytes to
a few hundred kB of floats), which compression shrinks little and slows down several times.
Their keys are flat (``c.3.0``, Zarr's default encoding with the separator "."), so that
each run adds files to its arrays' folders, not a folder per array: folders cost several
times what files do to make and to delete (4 ms each to delete on some disks). Writes of many
chunks go out together (asyncio.gather in Zarr's loop: one round trip).
"""
from __future__ import annotations

import asyncio
import base64
from dataclasses import dataclass

import numpy as np

__all__ = ["ArraySpec", "attr_value", "create_arrays", "write_chunks"]

NAN_FILL = base64.standard_b64encode(np.float64(np.nan).tobytes()).decode()


@dataclass
class ArraySpec:
    """One array to make: its name, dims, shape, chunk shape, dtype, attributes and,
    optionally, its values (written whole; None leaves every chunk at the fill)."""

    name: str
    dims: tuple
    shape: tuple
    chunks: tuple
    dtype: object
    attrs: dict
    data: object = None


def attr_value(value):
    """An attribute value as JSON (numpy scalars and arrays as Python numbers and lists)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (list, tuple)):
        return [attr_value(v) for v in value]
    return value


def _zarr_dtype_and_fill(dtype):
    dt = np.dtype(dtype)
    if dt.kind == "O" or dt.kind in "UT":
        return str, "", {}
    if dt.kind == "f":
        return dt, np.nan, {"_FillValue": NAN_FILL}
    if dt.kind == "b":
        return dt, False, {}
    return dt, 0, {}


def _sync(coroutine):
    from zarr.core.sync import sync
    return sync(coroutine)


def create_arrays(group, specs: list) -> None:
    """Make the arrays `specs` (ArraySpec) in zarr Group `group`, then write their values."""
    g = group._async_group

    async def make(spec):
        dtype, fill, extra = _zarr_dtype_and_fill(spec.dtype)
        attrs = {k: attr_value(v) for k, v in spec.attrs.items()}
        attrs.update(extra)
        arr = await g.create_array(spec.name, shape=tuple(spec.shape), chunks=tuple(spec.chunks),
                                   dtype=dtype, fill_value=fill, compressors=None,
                                   chunk_key_encoding={"name": "default", "separator": "."},
                                   attributes=attrs, dimension_names=tuple(spec.dims))
        if spec.data is not None:
            data = np.asarray(spec.data)
            await arr.setitem(Ellipsis, data.astype(str) if dtype is str else data)

    async def make_all():
        await asyncio.gather(*(make(s) for s in specs))
    _sync(make_all())


def write_chunks(writes: list) -> None:
    """Write ``(zarr.Array, selection, value)`` items together."""
    async def put_all():
        await asyncio.gather(*(a._async_array.setitem(sel, v) for a, sel, v in writes))
    _sync(put_all())

