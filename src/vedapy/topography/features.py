"""The profile of a ``[feature]`` on its flat substrate (manual III B, VIII; config.py).

The substrate is level at height 0 on both sides of the feature, out to infinity (VEDA:
beyond the ends of the scan the sample is substrate too, so the tip convolution near an
end sees a flat sample). The feature occupies [start, end] = centre -+ width / 2; its
material (``[feature.sample]``) is that of the open interval (start, end), VEDA's
``OnSubstrate`` test.
"""
from __future__ import annotations

import math

import numpy as np

from .config import FeatureConfig
from .profile import Arc, Line, Profile, Surface, Wave

__all__ = ["feature_profile", "feature_surface", "height", "material_at"]

INF = math.inf


def _pieces(f: FeatureConfig, a: float, b: float) -> list:
    """The feature's own pieces on [a, b]."""
    H, w = f.height, f.width
    if f.shape == "step":
        return [Line(a, b, H)]
    if f.shape == "trapezoid":
        ramp = 0.5 * (w - f.top_width)
        if ramp <= 0:                               # top as wide as the base: a step
            return [Line(a, b, H)]
        top_start, top_end = a + ramp, b - ramp
        if not top_end > top_start:                 # no top: a triangle, apex in the middle
            top_start = top_end = 0.5 * (a + b)
        pieces = [Line(a, top_start, 0.0, H / (top_start - a))]
        if top_end > top_start:
            pieces.append(Line(top_start, top_end, H))
        pieces.append(Line(top_end, b, H, -H / (b - top_end)))
        return pieces
    if f.shape == "sinusoid":
        return [Wave(a, b, a, w / f.periods, 0.0, H)]
    if f.shape == "cylinder":
        r = 0.5 * w
        return [Arc(a, b, 0.5 * (a + b), r, r)]
    raise ValueError(f"unknown feature shape {f.shape!r}")


def feature_profile(feature: FeatureConfig, scan_size: float) -> Profile:
    """The sample's height profile for a scan from 0 to `scan_size` [m]."""
    if feature.shape == "none":
        return Profile.flat()
    a, b = feature.extent(scan_size)
    pieces = [Line(-INF, a, 0.0), *_pieces(feature, a, b), Line(b, INF, 0.0)]
    return Profile(tuple(pieces), material=((a, b),))


def height(feature: FeatureConfig, x, scan_size: float) -> np.ndarray:
    """Sample height h(x) [m] at scan positions x [m] (vectorised)."""
    return feature_profile(feature, scan_size).height(x)


def material_at(feature: FeatureConfig, x, scan_size: float) -> np.ndarray:
    """True where x [m] is on the feature (its material), False on the substrate."""
    return feature_profile(feature, scan_size).material_at(x)


def feature_surface(feature: FeatureConfig, x, scan_size: float, tip_radius: float | None) -> Surface:
    """What a scan over the feature meets at x [m]: ``Surface(height, contact, material)``,
    convolved with the tip (radius `tip_radius` [m], the sample's) if ``feature.convolution``
    is set, else the true height at x (and the material there)."""
    profile = feature_profile(feature, scan_size)
    if feature.convolution:
        if tip_radius is None:
            raise ValueError("feature.convolution = true needs the tip radius (sample.tip_radius); "
                             "the sample model has none")
        return profile.surface(x, tip_radius)
    return profile.surface(x)
