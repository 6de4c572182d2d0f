"""Sample geometry for the scanning tools: features, height maps, tip convolution.

No engine dependency: everything here is plain numpy on SI values.

* ``FeatureConfig`` (``[feature]``), ``check_within``: one feature on a flat substrate;
  ``feature_profile(feature, scan_size)`` its ``Profile``; ``height`` / ``material_at``;
  ``feature_surface(feature, x, scan_size, tip_radius)``: what a scan meets (convolved
  if ``feature.convolution``), with the contact points and the material there.
* ``Profile``: h(x) along a scan line (exact pieces), ``material_at(x)``,
  ``convolved(x, tip_radius)``: the surface a spherical tip images (manual IV H);
  ``surface(x, tip_radius=None)``: height, contact and material together.
* ``HeightMap`` / ``HeightMapConfig`` / ``load_height_map``: a 2-D height (and material)
  map from an array or a .npy, .csv, .png or .tif file; ``line(y)`` gives a scan line's
  profile, ``convolved_line(y, x, tip_radius)`` a sphere's image along it.
* ``ScanSurface`` (``FeatureSurface``, ``MapSurface``): what a raster scan meets at (x, y)
  and the true height there, for a feature (extruded along y) or a map.
"""
from .config import FEATURE_SHAPES, FeatureConfig, check_within
from .convolution import Convolution, convolve
from .features import feature_profile, feature_surface, height, material_at
from .heightmap import HeightMap, HeightMapConfig, LineConvolution, load_height_map, read_map_file
from .profile import Arc, Line, Profile, Surface, Wave
from .scansurface import FeatureSurface, MapSurface, ScanSurface

__all__ = ["FeatureConfig", "FEATURE_SHAPES", "check_within", "feature_profile", "height",
           "material_at", "feature_surface", "Profile", "Surface", "Line", "Arc", "Wave",
           "Convolution", "convolve",
           "HeightMap", "HeightMapConfig", "LineConvolution", "load_height_map", "read_map_file",
           "ScanSurface", "FeatureSurface", "MapSurface"]
