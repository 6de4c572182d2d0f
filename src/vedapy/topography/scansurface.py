"""What a raster scan meets at (x, y): a ``[feature]`` (extruded along y) or a height map.

A scanning tool asks two things of the sample along each line y = const:

* ``seen(x, y)``: ``Surface(height, contact, material)``, the surface the tip meets (the
  true one, or the one a spherical tip images when convolution is asked: manual IV H), the
  contact points and whether the second material is there;
* ``height(x, y)``: the true sample height (``sample_height`` of the results).

``FeatureSurface``: VEDA's single feature on a flat substrate, the same on every line;
the material is the feature's where the tip's centre is over it (VEDA's rule), also with
convolution. ``MapSurface``: a ``HeightMap``; with convolution the sphere rests on the
map in 2-D (``HeightMap.convolved_line``: the rows within the tip's radius beside the line
count too), and the material is that of the pixel the sphere touches.

Units: SI (m).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from .config import FeatureConfig
from .features import feature_surface, height, material_at
from .heightmap import HeightMap
from .profile import Surface

__all__ = ["ScanSurface", "FeatureSurface", "MapSurface"]


class ScanSurface:
    """The interface the scanning tools use (module docstring)."""

    two_materials: bool = False

    def seen(self, x, y: float) -> Surface:     # pragma: no cover - interface
        raise NotImplementedError

    def height(self, x, y: float) -> np.ndarray:   # pragma: no cover - interface
        raise NotImplementedError

    def relief(self) -> float:                  # pragma: no cover - interface
        """The signed height of the sample's relief [m] (VEDA's engage tolerance reads it)."""
        raise NotImplementedError


@dataclass(frozen=True)
class FeatureSurface(ScanSurface):
    """A ``[feature]`` in a scan from x = 0 to `scan_size` [m], the same on every line;
    `tip_radius` [m] is used where ``feature.convolution`` is set."""

    feature: FeatureConfig
    scan_size: float
    tip_radius: Optional[float]

    @property
    def two_materials(self) -> bool:
        return self.feature.sample is not None

    def seen(self, x, y: float = 0.0) -> Surface:
        s = feature_surface(self.feature, x, self.scan_size, self.tip_radius)
        # VEDA's rule: the feature's material where the tip's centre is over it
        mat = (material_at(self.feature, x, self.scan_size) if self.two_materials
               else np.zeros(np.shape(x), dtype=bool))
        return Surface(s.height, s.contact, mat)

    def height(self, x, y: float = 0.0) -> np.ndarray:
        return height(self.feature, x, self.scan_size)

    def relief(self) -> float:
        return float(self.feature.height)     # (shape 'none' keeps its default, as before)


@dataclass(frozen=True)
class MapSurface(ScanSurface):
    """A height map; `tip_radius` [m]: image it as that sphere rests on it (None: the
    true heights); `two_materials`: the map's material pixels are a second material."""

    map: HeightMap
    tip_radius: Optional[float] = None
    two_materials: bool = False

    def seen(self, x, y: float) -> Surface:
        x = np.asarray(x, dtype=float)
        if self.tip_radius is None:
            s = self.map.line(y).surface(x)
        else:
            c = self.map.convolved_line(y, x, self.tip_radius)
            s = Surface(c.height, c.contact_x, c.material)
        mat = s.material if self.two_materials else np.zeros(x.shape, dtype=bool)
        return Surface(s.height, s.contact, mat)

    def height(self, x, y: float) -> np.ndarray:
        return self.map.line(y).height(np.asarray(x, dtype=float))

    def relief(self) -> float:
        return float(np.ptp(self.map.heights))
