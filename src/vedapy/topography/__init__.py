"""Sample geometry for the scanning tools: features, height maps, tip convolution.

No engine dependency: everything here is plain numpy on SI values.

* ``FeatureConfig`` (``[feature]``), ``check_within``: one feature on a flat substrate;
  ``feature_profile(feature, scan_size)`` its ``Profile``; ``height`` / ``material_at``.
* ``Profile``: h(x) along a scan line (exact pieces), ``material_at(x)``,
  ``convolved(x, tip_radius)``: the surface a spherical tip images (manual IV H).
* ``HeightMap`` / ``HeightMapConfig`` / ``load_height_map``: a 2-D height (and material)
  map from an array or a .npy, .csv, .png or .tif file; ``line(y)`` gives a scan line's
  profile, ``convolved_line(y, x, tip_radius)`` a sphere's image along it.
"""
from .config import FEATURE_SHAPES, FeatureConfig, check_within
from .convolution import Convolution, convolve
from .features import feature_profile, height, material_at
from .heightmap import HeightMap, HeightMapConfig, LineConvolution, load_height_map, read_map_file
from .profile import Arc, Line, Profile, Wave

__all__ = ["FeatureConfig", "FEATURE_SHAPES", "check_within", "feature_profile", "height",
           "material_at", "Profile", "Line", "Arc", "Wave", "Convolution", "convolve",
           "HeightMap", "HeightMapConfig", "LineConvolution", "load_height_map", "read_map_file"]
