"""2-D height (and material) maps beyond VEDA's single features: from an array or a file.

A map is a grid of heights ``heights[j, i]`` on square pixels of side ``pixel_size``: pixel
(j, i) is centred at ``x = (i + 1/2) pixel_size``, ``y = (j + 1/2) pixel_size`` (row 0, an
image's top row, at the smallest y), so the map covers 0 to ``nx pixel_size`` in x. Along
a scan line y = const the heights are interpolated linearly between rows, and the
profile is the straight segments through the pixel centres, level beyond the first and
last centre. The material map (optional, same shape) marks the pixels of the feature's
material (``[...sample]``), each pixel a cell of width ``pixel_size``.

Files (``read_map_file``): ``.npy`` (a 2-D numeric array), ``.csv``/``.txt`` (rows of
numbers separated by commas, semicolons, tabs or spaces; ``#`` comments), ``.png``,
``.tif``/``.tiff`` (one grayscale frame). Values times ``height_scale`` are heights; an
integer image is read as the fraction of its full scale (8 bit: 255, 16 bit: 65535), so
white is ``height_scale``; a floating-point TIFF as its values. A colour image is refused
(its colours are a palette, not heights).
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple, NewType, Optional

import numpy as np
from pydantic import Field, field_validator, model_validator

from ..config.fields import Quantity, Strict, quantity
from ..config.sample import SampleSpec
from ..units import format_quantity
from .config import validated_material
from .profile import Profile

__all__ = ["HeightMap", "HeightMapConfig", "LineConvolution", "read_map_file", "load_height_map"]

IMAGE_SUFFIXES = (".png", ".tif", ".tiff")
TABLE_SUFFIXES = (".csv", ".txt")
SUFFIXES = (".npy",) + TABLE_SUFFIXES + IMAGE_SUFFIXES
# a config value that is a 2-D array of numbers (a NumPy array, or nested lists)
Array2D = NewType("2-D array", object)


def _where(name: str, path) -> str:
    """How a message names the map: the key and its file, or the key alone (an array)."""
    return name if path is None else f"{name} = {str(path)!r}"


def _as_grid(array: np.ndarray, name: str, path) -> np.ndarray:
    """A 2-D float array (a 1-D one is one row); refuses other shapes and non-numbers."""
    if array.dtype == bool:
        array = array.astype(float)
    if not (np.issubdtype(array.dtype, np.integer) or np.issubdtype(array.dtype, np.floating)):
        raise ValueError(f"{_where(name, path)}: holds {array.dtype} values; expected real numbers")
    if array.ndim == 1:
        array = array[None, :]
    if array.ndim != 2:
        raise ValueError(f"{_where(name, path)}: has {array.ndim} dimensions {array.shape}; expected "
                         "a 2-D map (rows = y, columns = x)")
    if array.size == 0:
        raise ValueError(f"{_where(name, path)}: is empty")
    array = array.astype(float)
    bad = ~np.isfinite(array)
    if bad.any():
        j, i = np.argwhere(bad)[0]
        raise ValueError(f"{_where(name, path)}: {int(bad.sum())} values are not finite numbers (first "
                         f"at row {j + 1}, column {i + 1}: {float(array[j, i])!r})")
    return array


def _read_table(path: Path, name: str) -> np.ndarray:
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ValueError(f"{_where(name, path)}: is not a text file (not UTF-8)") from None
    lines = [(k, ln) for k, ln in enumerate(text.splitlines(), start=1)
             if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise ValueError(f"{_where(name, path)}: holds no numbers")
    sample = lines[0][1]
    delimiter = next((d for d in (",", ";", "\t") if d in sample), None)
    rows = []
    for k, line in lines:
        fields = next(csv.reader([line], delimiter=delimiter)) if delimiter else line.split()
        fields = [f.strip() for f in fields]
        if delimiter and fields and fields[-1] == "":
            fields = fields[:-1]                      # a trailing delimiter
        try:
            rows.append([float(f) for f in fields])
        except ValueError:
            bad = next(f for f in fields if not _is_number(f))
            raise ValueError(f"{_where(name, path)}: line {k}, column {fields.index(bad) + 1}: "
                             f"{bad!r} is not a number") from None
        if len(rows[-1]) != len(rows[0]):
            raise ValueError(f"{_where(name, path)}: line {k} has {len(rows[-1])} values, the first "
                             f"row {len(rows[0])}: every row of the map must have as many")
    return np.array(rows)


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def _read_image(path: Path, name: str) -> np.ndarray:
    from PIL import Image, UnidentifiedImageError

    try:
        img = Image.open(path)
    except (UnidentifiedImageError, OSError) as exc:
        raise ValueError(f"{_where(name, path)}: is not a readable image ({exc})") from None
    with img:
        frames = getattr(img, "n_frames", 1)
        if frames > 1:
            raise ValueError(f"{_where(name, path)}: has {frames} frames (pages); save one height map "
                             "per file")
        mode = img.mode
        try:
            if mode == "P":
                img, mode = img.convert("RGBA"), "RGBA"
            data = np.asarray(img)
        except OSError as exc:
            raise ValueError(f"{_where(name, path)}: cannot be decoded ({exc})") from None
    if mode in ("RGB", "RGBA", "LA", "RGBX", "CMYK", "YCbCr"):
        if mode == "LA":
            data = data[..., 0]
        else:
            colours = data[..., :3]
            if not (np.array_equal(colours[..., 0], colours[..., 1])
                    and np.array_equal(colours[..., 0], colours[..., 2])):
                raise ValueError(f"{_where(name, path)}: is a colour ({mode}) image; its colours are a "
                                 "palette, not heights: save the map as a grayscale image (8 or 16 bit) "
                                 "or as a .npy or .csv file")
            data = colours[..., 0]
    if mode == "F":
        return data.astype(float)             # floating point: the values themselves
    if mode == "1":
        return data.astype(float)
    full = 65535.0 if (data.dtype.itemsize >= 2 or mode.startswith("I")) else 255.0
    if data.size and data.max() > full:
        raise ValueError(f"{_where(name, path)}: holds values above 65535 ({mode} image); save "
                         "heights beyond 16 bit as a floating-point TIFF, .npy or .csv")
    return data.astype(float) / full


def read_map_file(path, name: str = "file") -> np.ndarray:
    """The values of a map file as a 2-D float array (module docstring for the formats;
    images as fractions of full scale). Errors are ValueErrors naming `name` and the file."""
    p = Path(str(path)).expanduser()
    suffix = p.suffix.lower()
    if suffix not in SUFFIXES:
        raise ValueError(f"{_where(name, path)}: unknown kind of file {suffix or '(no suffix)'!r}; "
                         f"expected one of {', '.join(SUFFIXES)}")
    if not p.exists():
        raise ValueError(f"{_where(name, path)}: no such file")
    if p.is_dir():
        raise ValueError(f"{_where(name, path)}: is a folder, not a map file")
    try:
        if suffix == ".npy":
            try:
                raw = np.load(p, allow_pickle=False)
            except ValueError as exc:
                raise ValueError(f"{_where(name, path)}: is not a plain NumPy array file ({exc})") from None
            if not isinstance(raw, np.ndarray):
                raise ValueError(f"{_where(name, path)}: holds several arrays; expected one 2-D array")
        elif suffix in TABLE_SUFFIXES:
            raw = _read_table(p, name)
        else:
            raw = _read_image(p, name)
    except OSError as exc:
        raise ValueError(f"{_where(name, path)}: cannot be read ({exc.strerror or exc})") from None
    return _as_grid(np.asarray(raw), name, path)


class LineConvolution(NamedTuple):
    """A spherical tip's image along a scan line of a map, where it touches, and whether
    the feature's material is there."""

    height: np.ndarray       # h*(x) [m]
    contact_x: np.ndarray    # x* [m]
    contact_y: np.ndarray    # y* [m]
    material: np.ndarray     # bool


@dataclass(frozen=True)
class HeightMap:
    """A 2-D height map [m] on square pixels, with an optional material map (module
    docstring for the geometry). Build with ``from_array`` or ``load_height_map``."""

    heights: np.ndarray                 # (ny, nx) [m]
    pixel_size: float                   # [m]
    material: Optional[np.ndarray] = None    # (ny, nx) bool: the feature's material

    @classmethod
    def from_array(cls, heights, *, pixel_size: float | None = None, size: float | None = None,
                   height_scale: float = 1.0, material=None) -> "HeightMap":
        """A map from an array of values: heights = values x `height_scale` [m]; give the
        pixel size [m] or the map's size along x [m] (= nx pixel_size); `material`, an
        array of the same shape, marks the feature's pixels (nonzero, or above one half)."""
        grid = _as_grid(np.asarray(heights), "heights", None)
        dx = _pixel(pixel_size, size, grid.shape[1])
        if not math.isfinite(height_scale):
            raise ValueError(f"height_scale = {height_scale!r}: expected a finite number")
        mask = None
        if material is not None:
            m = _as_grid(np.asarray(material), "material", None)
            if m.shape != grid.shape:
                raise ValueError(f"material: shape {m.shape} differs from the height map's {grid.shape}")
            mask = m > 0.5
        return cls(grid * float(height_scale), dx, mask)

    @property
    def shape(self) -> tuple[int, int]:
        return self.heights.shape

    @property
    def x(self) -> np.ndarray:
        """Pixel centres along x [m]."""
        return (np.arange(self.shape[1]) + 0.5) * self.pixel_size

    @property
    def y(self) -> np.ndarray:
        """Row centres along y [m]."""
        return (np.arange(self.shape[0]) + 0.5) * self.pixel_size

    @property
    def size(self) -> tuple[float, float]:
        """(x, y) extent [m]."""
        return self.shape[1] * self.pixel_size, self.shape[0] * self.pixel_size

    def _row_of(self, y: float) -> float:
        """The fractional row index of y (within the map)."""
        y = float(y)
        top = self.size[1]
        if not (0.0 <= y <= top) or not math.isfinite(y):
            raise ValueError(f"y = {format_quantity(y, 'nm')} is outside the map (0 to "
                             f"{format_quantity(top, 'nm')})")
        return min(max(y / self.pixel_size - 0.5, 0.0), self.shape[0] - 1.0)

    def _profile(self, z_row: np.ndarray, material_row) -> Profile:
        intervals = ()
        if material_row is not None and material_row.any():
            edges = np.flatnonzero(np.diff(np.concatenate(([0], material_row.astype(int), [0]))))
            intervals = tuple((a * self.pixel_size, b * self.pixel_size)
                              for a, b in zip(edges[::2], edges[1::2]))
        return Profile.polyline(self.x, z_row, intervals)

    def line(self, y: float) -> Profile:
        """The height profile along the scan line at `y` [m] (rows interpolated linearly)."""
        f = self._row_of(y)
        j0 = int(math.floor(f))
        j1 = min(j0 + 1, self.shape[0] - 1)
        w = f - j0
        z = (1.0 - w) * self.heights[j0] + w * self.heights[j1]
        mat = None if self.material is None else self.material[int(round(f))]
        return self._profile(z, mat)

    def convolved_line(self, y: float, x, tip_radius: float) -> LineConvolution:
        """The surface a sphere of radius `tip_radius` [m] images along the line `y`, at
        positions x [m]: the 3-D version of manual IV H over the map,

            h*(x, y) = max over rows j within R of [ h*_j(x; R_j) + R_j - R ],
            R_j = sqrt(R^2 - (y_j - y)^2),

        each row's profile convolved (exactly) with the circle the sphere cuts at y_j, and
        the interpolated line at y itself (topography.mapconv). The map is resolved in y
        at its rows: between rows the image may lie low by about pixel_size^2 / (8 R).
        Beyond the map's edges the edge pixels continue, heights and material (the edge
        row then dominates, so nothing is lost). The material is that of the pixel the
        sphere touches."""
        from .mapconv import rest_on_rows
        R = float(tip_radius)
        if not (R > 0 and math.isfinite(R)):
            raise ValueError(f"tip_radius = {tip_radius!r} m: expected a positive, finite radius")
        x = np.asarray(x, dtype=float)
        f = self._row_of(y)
        j0 = int(math.floor(f))
        j1 = min(j0 + 1, self.shape[0] - 1)
        w = f - j0
        here = (1.0 - w) * self.heights[j0] + w * self.heights[j1]
        dy = self.y - float(y)
        rows = np.flatnonzero((np.abs(dy) < R) & (dy != 0.0))
        profiles = np.vstack([here[None, :], self.heights[rows]])
        radii = np.concatenate([[R], np.sqrt(R * R - dy[rows] ** 2)])
        row_of = np.concatenate([[int(round(f))], rows])
        ys = np.concatenate([[float(y)], self.y[rows]])
        height, cx, k = rest_on_rows(x.ravel(), profiles, radii, self.pixel_size, R)
        if self.material is None:
            mat = np.zeros(x.size, dtype=bool)
        else:
            cell = np.clip(np.floor(cx / self.pixel_size).astype(np.int64), 0, self.shape[1] - 1)
            mat = self.material[row_of[k], cell]
        shape = x.shape
        return LineConvolution(height.reshape(shape), cx.reshape(shape), ys[k].reshape(shape),
                               mat.reshape(shape))


def _pixel(pixel_size, size, nx: int) -> float:
    if (pixel_size is None) == (size is None):
        raise ValueError("give either pixel_size or size (the map's length along x), not "
                         + ("both" if pixel_size is not None else "neither"))
    dx = float(pixel_size) if pixel_size is not None else float(size) / nx
    if not (dx > 0 and math.isfinite(dx)):
        raise ValueError(f"pixel size {dx!r} m: expected a positive length")
    return dx


class HeightMapConfig(Strict):
    """``[height_map]``: a 2-D height map to scan (beyond VEDA's single features), from a
    file (.npy, .csv, .png, .tif) or an array, with its pixel size and height scale, an
    optional material map and that material. Without ``file`` or ``heights``: no map."""

    file: Optional[str] = Field(
        None, description="the height map: .npy, .csv/.txt, .png or .tif/.tiff (grayscale); rows "
        "are y (the first row at y = 0), columns x; or give heights")
    heights: Optional[Array2D] = Field(
        None, description="the height map as a 2-D array of numbers (rows = y): a NumPy array given "
        "to vedapy.run, or an array of arrays in TOML; or give file")
    pixel_size: Optional[Quantity("nm", gt=0)] = quantity(
        None, "side of a (square) pixel; give this or size")
    size: Optional[Quantity("nm", gt=0)] = quantity(
        None, "length of the map along x (columns x pixel size); give this or pixel_size")
    height_scale: Quantity("nm") = quantity(
        "1 nm", "height of one unit of the map's values (an integer image: of full white)")
    material_file: Optional[str] = Field(
        None, description="a map of the same shape marking the pixels of the material "
        "height_map.sample (nonzero; an image: above half scale)")
    material: Optional[Array2D] = Field(
        None, description="the material map as a 2-D array of the heights' shape (nonzero or true: "
        "height_map.sample); or give material_file")
    sample: Optional[dict] = Field(
        None, description="the material of the marked pixels: a complete [sample] table "
        "([height_map.sample]); the other pixels are [sample]'s")
    convolution: bool = Field(
        False, description="image the map as the tip's sphere (radius sample.tip_radius) rests on it "
        "in 2-D (rows within the radius beside the line included), not its true height (manual IV H)")

    @field_validator("file")
    @classmethod
    def _heights_file(cls, v):
        if v is not None:
            read_map_file(v, "file")
        return v

    @field_validator("material_file")
    @classmethod
    def _material_map(cls, v):
        if v is not None:
            read_map_file(v, "material_file")
        return v

    @field_validator("heights", "material")
    @classmethod
    def _array(cls, v, info):
        if v is None:
            return None
        try:
            array = np.asarray(v)
        except ValueError:      # (ragged nested lists)
            raise ValueError(f"{info.field_name}: rows of different lengths; every row of the map "
                             "must have as many values") from None
        if array.dtype == object:
            raise ValueError(f"{info.field_name}: rows of different lengths or values that are not "
                             "numbers; expected a 2-D array of numbers")
        grid = _as_grid(array, info.field_name, None)
        grid.setflags(write=False)
        return grid

    @field_validator("sample")
    @classmethod
    def _material(cls, v):
        validated_material(v, "height_map.sample")
        return v

    @model_validator(mode="after")
    def _consistent(self):
        if self.file is not None and self.heights is not None:
            raise ValueError("file: give file or heights, not both")
        if not self.given:
            extra = sorted(k for k in self.model_fields_set if getattr(self, k) is not None)
            if extra:
                raise ValueError(f"{extra[0]}: a height map needs file or heights (the map itself)")
            return self
        if self.material_file is not None and self.material is not None:
            raise ValueError("material_file: give material_file or material, not both")
        if (self.pixel_size is None) == (self.size is None):
            which = "both are given" if self.pixel_size is not None else "neither is given"
            raise ValueError(f"pixel_size: give either pixel_size or size (the map's length along x); "
                             f"{which}")
        mat = self._material_values()
        if mat is not None:
            a, b = self._height_values().shape, mat.shape
            key = "material_file" if self.material_file is not None else "material"
            if a != b:
                raise ValueError(f"{key}: its shape {b} (rows, columns) differs from the height "
                                 f"map's {a}")
        return self

    @property
    def given(self) -> bool:
        """Whether the section gives a map."""
        return self.file is not None or self.heights is not None

    def _height_values(self) -> np.ndarray:
        return read_map_file(self.file, "file") if self.file is not None else self.heights

    def _material_values(self):
        if self.material_file is not None:
            return read_map_file(self.material_file, "material_file")
        return self.material

    def load(self) -> HeightMap:
        """The map, heights in m."""
        return HeightMap.from_array(self._height_values(), pixel_size=self.pixel_size, size=self.size,
                                    height_scale=self.height_scale, material=self._material_values())

    def material_spec(self) -> Optional[SampleSpec]:
        """The validated material of the marked pixels, or None."""
        return validated_material(self.sample, "height_map.sample")


def load_height_map(path, *, pixel_size: float | None = None, size: float | None = None,
                    height_scale: float = 1e-9, material_file=None) -> HeightMap:
    """A ``HeightMap`` from a file: heights = file values x `height_scale` [m] (default:
    the file is in nm); `pixel_size` or `size` (along x) [m]; `material_file` optional."""
    values = read_map_file(path, "file")
    material = None if material_file is None else read_map_file(material_file, "material_file")
    if material is not None and material.shape != values.shape:
        raise ValueError(f"material_file = {str(material_file)!r}: its shape {material.shape} differs "
                         f"from the height map's {values.shape}")
    return HeightMap.from_array(values, pixel_size=pixel_size, size=size, height_scale=height_scale,
                                material=material)
