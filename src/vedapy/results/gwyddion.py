"""Images for Gwyddion (gwyddion.net), the program AFM users analyse images with.

* ``.gsf`` (Gwyddion Simple Field, one channel a file; written here, no dependency): the
  line ``Gwyddion Simple Field 1.0``, ``name = value`` header lines (XRes, YRes, XReal,
  YReal, XOffset, YOffset, XYUnits, ZUnits, Title), one to four NUL bytes that align the
  data to a multiple of 4, then XRes x YRes little-endian float32 values, row by row from
  the top row, each row from left to right.
* ``.gwy`` (Gwyddion's own format, every channel in one file), written with the optional
  package ``gwyfile`` (``pip install "vedapy[gwyddion]"``).

Rows are the result's y (row 0, the first line, at the top, as Gwyddion shows it and as
the map files are read: topography.heightmap), columns its x; the pixel (j, i) is centred
at (x_i, y_j), so the field spans x_0 - dx/2 to x_-1 + dx/2 (XOffset, XReal) and likewise
in y. Values are SI, as in the result; units are the variables' ``units`` ("1":
dimensionless, written as no unit).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .atomic import atomic_path

__all__ = ["MAGIC", "Field", "fields", "write_gsf", "read_gsf", "write_gwy", "export_images"]

MAGIC = b"Gwyddion Simple Field 1.0\n"


class Field:
    """One channel: values (rows = y), its pixel grid and units (SI)."""

    def __init__(self, name: str, data, x, y, units: str, title: str = ""):
        self.name, self.units, self.title = name, ("" if units == "1" else units), title or name
        self.data = np.asarray(data, dtype=float)
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        self.dx = float(x[1] - x[0]) if x.size > 1 else 1.0
        self.dy = float(y[1] - y[0]) if y.size > 1 else self.dx
        self.xoff, self.yoff = _offset(x[0], self.dx), _offset(y[0], self.dy)
        self.xreal, self.yreal = self.dx * x.size, self.dy * y.size


def _offset(first: float, spacing: float) -> float:
    """The field's edge: half a pixel before its first centre (0 when that is rounding)."""
    edge = float(first) - spacing / 2
    return 0.0 if abs(edge) < 1e-9 * abs(spacing) else edge


def fields(ds, names) -> list[Field]:
    """The Fields of the (y, x) variables `names` of a result."""
    out = []
    for n in names:
        var = ds[n]
        if var.dims != ("y", "x"):
            raise ValueError(f"{n} is not an image (its dimensions are {var.dims}, not (y, x))")
        out.append(Field(n, var.values, ds["x"].values, ds["y"].values, var.attrs.get("units", "")))
    return out


def _header_value(text: str) -> str:
    """A header value: one line, no NUL (the format's rules)."""
    return " ".join(str(text).replace("\x00", " ").split())


def write_gsf(path, field: Field) -> Path:
    """Write one channel as a .gsf file (atomically)."""
    path = Path(path)
    rows, cols = field.data.shape
    head = [f"XRes = {cols}", f"YRes = {rows}", f"XReal = {field.xreal!r}", f"YReal = {field.yreal!r}",
            f"XOffset = {field.xoff!r}", f"YOffset = {field.yoff!r}", "XYUnits = m",
            f"ZUnits = {_header_value(field.units)}", f"Title = {_header_value(field.title)}"]
    text = MAGIC + "".join(line + "\n" for line in head).encode("utf-8")
    text += b"\x00" * (4 - len(text) % 4)
    with atomic_path(path, suffix=".gsf") as tmp:
        tmp.write_bytes(text + field.data.astype("<f4").tobytes())
    return path


def read_gsf(path) -> tuple[np.ndarray, dict]:
    """(values (YRes, XRes) float32, header dict) of a .gsf file; a malformed file is a
    ValueError naming it."""
    raw = Path(path).read_bytes()
    if not raw.startswith(MAGIC):
        raise ValueError(f"{path}: not a Gwyddion Simple Field file (no '{MAGIC.decode().strip()}' line)")
    end = raw.find(b"\x00")
    if end < 0:
        raise ValueError(f"{path}: the header has no NUL terminator")
    header = {}
    for line in raw[len(MAGIC):end].decode("utf-8").splitlines():
        if line.strip():
            name, _, value = line.partition("=")
            header[name.strip()] = value.strip()
    start = (end // 4 + 1) * 4
    try:
        cols, rows = int(header["XRes"]), int(header["YRes"])
    except (KeyError, ValueError):
        raise ValueError(f"{path}: XRes or YRes missing or not a number") from None
    size = max(len(raw) - start, 0)
    if size != 4 * rows * cols:
        raise ValueError(f"{path}: {size / 4:g} values, the header says {rows} x {cols}")
    data = np.frombuffer(raw, dtype="<f4", offset=start)
    for key in ("XReal", "YReal", "XOffset", "YOffset"):
        if key in header:
            header[key] = float(header[key])
    return data.reshape(rows, cols), header


def write_gwy(path, chans: list[Field]) -> Path:
    """Write channels into one .gwy file (needs the optional package gwyfile)."""
    try:
        from gwyfile.objects import GwyContainer, GwyDataField
    except ImportError:
        raise ValueError("writing .gwy needs the package gwyfile: pip install \"vedapy[gwyddion]\" "
                         "(or pip install gwyfile); .gsf needs nothing") from None
    container = GwyContainer()
    for i, f in enumerate(chans):
        container[f"/{i}/data/title"] = f.name
        container[f"/{i}/data"] = GwyDataField(np.ascontiguousarray(f.data, dtype=float), xreal=f.xreal,
                                               yreal=f.yreal, xoff=f.xoff, yoff=f.yoff,
                                               si_unit_xy="m", si_unit_z=f.units)
    path = Path(path)
    with atomic_path(path, suffix=".gwy") as tmp:
        container.tofile(str(tmp))
    return path


def export_images(ds, path, names, kind: str) -> list[Path]:
    """Write the image channels `names` of a result: ``kind`` "gwy" (one file) or "gsf"
    (one file a channel: `path` itself for one channel, else ``<stem>_<name>.gsf``)."""
    chans = fields(ds, names)
    path = Path(path)
    if kind == "gwy":
        return [write_gwy(path, chans)]
    if len(chans) == 1:
        return [write_gsf(path, chans[0])]
    return [write_gsf(path.with_name(f"{path.stem}_{f.name}{path.suffix or '.gsf'}"), f) for f in chans]
