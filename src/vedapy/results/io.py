"""Result files: NetCDF4 (h5netcdf) written atomically, with the config inside; CSV export."""
from __future__ import annotations

from pathlib import Path

import xarray as xr

from .. import __version__
from .atomic import atomic_path

__all__ = ["write_netcdf", "read_result", "read_config_from_result", "write_csv"]


def write_netcdf(ds: xr.Dataset, path, config_toml: str, status: str = "complete") -> Path:
    """Write `ds` to `path` via a temporary file and a rename, so that an interrupted
    write never leaves a half file under the final name (an existing file is kept
    until the new one is complete)."""
    path = Path(path)
    ds = ds.copy()
    ds.attrs.update({"config": config_toml, "vedapy_version": __version__, "status": status})
    # NetCDF has no boolean attributes (a sweep store's bookkeeping has one): 0 / 1
    ds.attrs = {k: int(v) if isinstance(v, bool) else v for k, v in ds.attrs.items()}
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="h5netcdf", invalid_netcdf=False)
    return path


def read_result(path) -> xr.Dataset:
    """Open a vedapy result file (loaded into memory).

    Raises
    ------
    ValueError
        Naming the file, if it does not exist, is not a NetCDF4/HDF5 file (a TOML config,
        a damaged or truncated file) or is not a vedapy result (no ``tool`` attribute).
    """
    path = Path(path)
    hint = (" (a config: run it first, `vedapy run " + str(path) + " -o result.nc`)"
            if path.suffix == ".toml" else "")
    if path.is_dir():
        if (path / "zarr.json").is_file():         # a Zarr store (vedapy sweep -o x.zarr)
            return _read_zarr(path)
        raise ValueError(f"{str(path)!r} is a directory, not a result file (nor a vedapy sweep's "
                         "Zarr store)")
    if not path.exists():
        raise ValueError(f"result file {str(path)!r} does not exist")
    try:
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            ds = ds.load()
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"{path}: not a readable NetCDF4 result file{hint} "
                         f"({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''})") from None
    if "tool" not in ds.attrs:
        raise ValueError(f"{path}: a NetCDF file but not a vedapy result (no 'tool' attribute)")
    return ds


def _read_zarr(path: Path) -> xr.Dataset:
    """A vedapy result kept as a Zarr store (loaded; strings as Python str)."""
    try:
        with xr.open_zarr(str(path), consolidated=False, chunks=None) as ds:
            ds = ds.load()
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"{path}: not a readable Zarr store ({type(exc).__name__}: {exc})") from None
    for name in list(ds.variables):
        if ds[name].dtype.kind == "T":            # numpy StringDType
            ds[name] = ds[name].astype(object)
    if "tool" not in ds.attrs:
        raise ValueError(f"{path}: a Zarr store but not a vedapy result (no 'tool' attribute)")
    return ds


def read_config_from_result(path) -> dict:
    """The raw config stored in a result file (so ``vedapy run out.nc`` reruns it)."""
    import tomllib
    ds = read_result(path)
    if "config" not in ds.attrs:
        from ..config.errors import ConfigError
        raise ConfigError(f"{path}: not a vedapy result (no 'config' attribute)")
    return tomllib.loads(ds.attrs["config"])


def write_csv(ds: xr.Dataset, path) -> list[Path]:
    """CSV files for spreadsheet users: one per dimension group (points, histories).

    Column headers carry the units, e.g. ``amplitude [m]``.
    """
    path = Path(path)
    written = []
    groups: dict[tuple, list[str]] = {}
    for name, var in ds.data_vars.items():
        groups.setdefault(var.dims, []).append(name)
    for dims, names in groups.items():
        sub = ds[names]
        if not dims:   # scalars (single-point, force-viewer summaries): one row
            import pandas as pd
            df = pd.DataFrame({n: [float(sub[n].values)] for n in names})
            df.index.name = "row"
        else:
            df = sub.to_dataframe()
        df.columns = [f"{c} [{ds[c].attrs.get('units', '')}]" for c in df.columns]
        df.index.names = [f"{n} [{ds[n].attrs.get('units', '')}]" if n in ds.coords else n
                          for n in df.index.names]
        tag = "_".join(dims) or "scalars"
        target = path if len(groups) == 1 else path.with_name(f"{path.stem}_{tag}{path.suffix}")
        with atomic_path(target) as tmp:
            df.to_csv(tmp)
        written.append(target)
    return written
