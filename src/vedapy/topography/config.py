"""The ``[feature]`` table: one geometric feature on a flat substrate (manual III B, VIII).

VEDA's feature (manual VIII "Select a geometric feature", "Feature height", "Length of
feature", "Length of trapezoid top") lies centred in the scan, between
``x = (size - width) / 2`` and ``(size + width) / 2``; the substrate is flat at height 0
there and beyond both ends of the scan. ``position`` (the feature's centre) moves it;
``"center"`` is VEDA's layout. Shapes (``features.feature_profile`` draws them):

* ``step``: height ``height`` over the width (a rectangle; negative: a trench);
* ``trapezoid``: flat top of length ``top_width``, straight flanks over (width - top) / 2
  each (``top_width = 0``: a triangle; ``= width``: a step);
* ``sinusoid``: ``height`` is peak to peak, ``h = height (1 - cos(2 pi n u / width)) / 2``
  over ``0 <= u <= width`` (``n = periods``; VEDA: one period);
* ``cylinder``: a circular cylinder of diameter ``width`` lying on the substrate, seen
  from above: ``h = r + sqrt(r^2 - u^2)``, ``r = width / 2`` (its height is its diameter);
* ``none``: a flat sample (no feature).

``[feature.sample]`` is the feature's own material, a complete ``[sample]`` table; without
it the feature is of the substrate's material. ``convolution = true`` (VEDA's "Include
geometric convolution") makes the scan meet the surface a spherical tip images instead
of the true one (``features.feature_surface``; manual IV H).
"""
from __future__ import annotations

from typing import Literal, Optional, Union

from pydantic import Field, field_validator, model_validator

from ..config.errors import ConfigError
from ..config.fields import Quantity, Strict, quantity
from ..config.sample import SampleSpec, build_sample
from ..units import format_quantity

__all__ = ["FeatureConfig", "FEATURE_SHAPES", "check_within", "validated_material"]

FEATURE_SHAPES = ("step", "trapezoid", "sinusoid", "cylinder", "none")

# keys that only some shapes use: key -> the shapes that use it
_SHAPE_KEYS = {
    "height": ("step", "trapezoid", "sinusoid", "cylinder"),
    "width": ("step", "trapezoid", "sinusoid", "cylinder"),
    "position": ("step", "trapezoid", "sinusoid", "cylinder"),
    "top_width": ("trapezoid",),
    "periods": ("sinusoid",),
}
_RELATIVE = 1e-9       # a cylinder's height equals its width to this fraction (rounding)


def _nm(value: float) -> str:
    return format_quantity(value, "nm")


def validated_material(raw: Optional[dict], prefix: str) -> Optional[SampleSpec]:
    """A ``[sample]``-like table validated by ``build_sample`` (None stays None); its
    errors are raised as ValueError naming ``prefix.<key>``, for use inside validators."""
    if raw is None:
        return None
    try:
        return build_sample(raw, prefix=prefix)
    except ConfigError as exc:
        text = str(exc)
        for head in ("invalid configuration:\n  ", "invalid configuration: "):
            if text.startswith(head):
                text = text[len(head):].replace("\n  ", "; ")
        raise ValueError(text) from None


class FeatureConfig(Strict):
    """One geometric feature on a flat substrate (manual III B, VIII "Select a geometric
    feature"): its shape, height (negative: a hole), width, position and material."""

    shape: Literal["step", "trapezoid", "sinusoid", "cylinder", "none"] = Field(
        "step", description="feature shape: step (rectangle), trapezoid, sinusoid (one raised-cosine "
        "period), cylinder (lying on the substrate), none (a flat sample)")
    height: Quantity("nm") = quantity(
        "1 nm", "feature height (negative: a hole); peak to peak for a sinusoid; a cylinder's "
        "height is its diameter (= width, may be left out)")
    width: Quantity("nm", gt=0) = quantity(
        "10 nm", "length of the feature's base along x (VEDA: Length of feature); a cylinder's "
        "diameter")
    position: Union[Literal["center"], Quantity("nm")] = quantity(
        "center", "x of the feature's centre; 'center' = the middle of the scan (VEDA)")
    top_width: Optional[Quantity("nm", ge=0)] = quantity(
        None, "length of a trapezoid's flat top (VEDA: Length of trapezoid top); 0 = a triangle; "
        "required for shape = trapezoid")
    periods: int = Field(1, ge=1, le=10000, description="number of sinusoid periods across the "
                         "width (VEDA: 1)")
    convolution: bool = Field(
        False, description="image the sample as the tip's sphere (radius sample.tip_radius) rests "
        "on it, not its true height (VEDA: Include geometric convolution; manual IV H)")
    sample: Optional[dict] = Field(
        None, description="the feature's own material: a complete [sample] table "
        "([feature.sample]); none = the substrate's material")

    @model_validator(mode="before")
    @classmethod
    def _shape_defaults(cls, data):
        """A cylinder is as high as it is wide: its height is filled in unless given (a given
        one is checked against the width below)."""
        if isinstance(data, dict) and "height" not in data and data.get("shape") == "cylinder":
            data = {**data, "height": data.get("width", cls.model_fields["width"].default)}
        return data

    @field_validator("sample")
    @classmethod
    def _material(cls, v):
        validated_material(v, "feature.sample")
        return v

    @model_validator(mode="after")
    def _consistent(self):
        given = self.model_fields_set
        unused = [f"{key}: not used by shape = {self.shape!r} (used by shape = "
                  f"{' or '.join(repr(s) for s in shapes)})"
                  for key, shapes in _SHAPE_KEYS.items() if key in given and self.shape not in shapes]
        if unused:
            raise ValueError("; ".join(unused))
        if self.shape == "trapezoid":
            if self.top_width is None:
                raise ValueError("top_width: not given; a trapezoid needs the length of its flat top "
                                 "(0 for a triangle, up to the width)")
            if self.top_width > self.width:
                raise ValueError(f"top_width = {_nm(self.top_width)} is out of range: allowed 0 nm "
                                 f"to the width, {_nm(self.width)}")
        if self.shape == "cylinder":
            if self.height <= 0:
                raise ValueError(f"height = {_nm(self.height)} is out of range for a cylinder lying on "
                                 f"the substrate: its height is its diameter, the width "
                                 f"({_nm(self.width)}); leave height out")
            if abs(self.height - self.width) > _RELATIVE * self.width:
                raise ValueError(f"height = {_nm(self.height)}: a cylinder lying on the substrate is as "
                                 f"high as its diameter, the width ({_nm(self.width)}); leave height "
                                 "out, or set width (the diameter)")
        return self

    # ---- derived geometry ----------------------------------------------------------------
    def center(self, scan_size: float) -> float:
        """x [m] of the feature's centre in a scan from 0 to `scan_size` [m]."""
        return scan_size / 2 if self.position == "center" else float(self.position)

    def extent(self, scan_size: float) -> tuple[float, float]:
        """(start, end) [m]: the feature's footprint on the substrate."""
        c = self.center(scan_size)
        return c - self.width / 2, c + self.width / 2

    def material(self) -> Optional[SampleSpec]:
        """The feature's own validated material, or None (the substrate's)."""
        return validated_material(self.sample, "feature.sample")


def check_within(feature: FeatureConfig, scan_size: float, *, prefix: str = "feature",
                 size_key: str = "scan.size") -> None:
    """Raise ConfigError unless the feature lies within the scan, 0 to `scan_size` [m].

    VEDA refuses a feature longer than the substrate ("Substrate length must be longer than
    feature length"); with a position, the whole footprint must also lie in the scan.
    The message names the key, its value, the allowed range and the unit.
    """
    if feature.shape == "none":
        return
    if feature.width > scan_size:
        raise ConfigError(f"invalid configuration: {prefix}.width = {_nm(feature.width)} is out of "
                          f"range: allowed up to {size_key} = {_nm(scan_size)} (the feature must fit "
                          "in the scan)")
    start, end = feature.extent(scan_size)
    slack = 1e-12 * scan_size       # rounding of positions written in nm
    if start < -slack or end > scan_size + slack:
        lo, hi = feature.width / 2, scan_size - feature.width / 2
        raise ConfigError(f"invalid configuration: {prefix}.position = {_nm(feature.center(scan_size))} "
                          f"is out of range: allowed {_nm(lo)} to {_nm(hi)} (the centre of a feature "
                          f"{_nm(feature.width)} wide in a scan from 0 to {size_key} = {_nm(scan_size)})")
