"""Field types for configs: quantities with units, bounds and documentation.

A quantity field stores an SI float. It accepts a string with a unit or a bare
number in the field's GUI unit (manual section VIII); a bare number whose reading in
that unit is outside any physical range (units.DIMENSIONS: 5e9 read as 5e9 GPa) is
refused. Out-of-range values raise an error that names the parameter, the value, the
allowed range and the unit.
"""
from __future__ import annotations

from typing import Annotated, Any, Literal, get_args, get_origin

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, ValidationInfo, model_validator

from ..units import check_range, to_si
from .errors import show_value

__all__ = ["Quantity", "QuantityList", "quantity", "Strict"]


def _scalar_kinds(annotation) -> set:
    """The plain types a field's annotation admits: {int}, {bool}, {int, str} ..."""
    if get_origin(annotation) is Literal:
        return {type(v) for v in get_args(annotation)}
    if isinstance(annotation, type):
        return {annotation}
    return {k for arg in get_args(annotation) for k in _scalar_kinds(arg)}


class Strict(BaseModel):
    """Base of every config model: frozen, unknown keys are errors."""

    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True)

    @model_validator(mode="before")
    @classmethod
    def _true_is_not_one(cls, data):
        """pydantic reads true as the number 1 and "yes" as true; in a config either is a
        mistake (``modes = true``, ``poincare = "yes"``), refused here for every field."""
        if not isinstance(data, dict):
            return data
        for key, value in data.items():
            field = cls.model_fields.get(key)
            extra = field.json_schema_extra if field is not None else None
            if field is None or value is None or (isinstance(extra, dict) and "unit" in extra):
                continue        # unknown keys are reported later; quantities check themselves
            kinds = _scalar_kinds(field.annotation) - {type(None)}
            numbers_only = bool not in kinds and kinds & {int, float}
            if isinstance(value, bool) and numbers_only:
                raise ValueError(f"{key} = {str(value).lower()}: expected a number, not true/false")
            if isinstance(value, (list, tuple)) and numbers_only and any(isinstance(v, bool) for v in value):
                raise ValueError(f"{key} = {show_value(value)}: expected numbers, not true/false")
            if kinds == {bool} and not isinstance(value, bool):
                raise ValueError(f"{key} = {value!r}: expected true or false")
        return data


def _schema(unit: str, gt, ge, lt, le) -> dict:
    """JSON-schema extras of a quantity field: its GUI unit and bounds (in that unit), so
    that generated reference pages and forms can show them."""
    extra = {"unit": unit}
    extra.update({k: v for k, v in dict(gt=gt, ge=ge, lt=lt, le=le).items() if v is not None})
    return extra


def Quantity(unit: str, *, gt=None, ge=None, lt=None, le=None):
    """An annotated float type: parsed from `unit` (GUI unit), bounds in that unit.

    Bounds are given in `unit` (e.g. ``Quantity("nm", gt=0)``) and checked in SI.
    """
    bounds = {k: (None if v is None else to_si(v, unit, plausible=False)) for k, v in
              dict(gt=gt, ge=ge, lt=lt, le=le).items()}

    def parse(value: Any, info: ValidationInfo) -> float:
        name = info.field_name or "value"
        si = to_si(value, unit, name=name)
        return check_range(si, name, unit, **bounds)

    return Annotated[float, BeforeValidator(parse), Field(json_schema_extra=_schema(unit, gt, ge, lt, le))]


def QuantityList(unit: str, *, gt=None, ge=None, lt=None, le=None, max_len: int = 9, min_len: int = 1):
    """A tuple of quantities (per-mode or per-drive values); a scalar becomes a 1-tuple."""
    bounds = {k: (None if v is None else to_si(v, unit, plausible=False)) for k, v in
              dict(gt=gt, ge=ge, lt=lt, le=le).items()}

    def parse(value: Any, info: ValidationInfo) -> tuple:
        name = info.field_name or "value"
        items = list(value) if isinstance(value, (list, tuple)) else [value]
        if not min_len <= len(items) <= max_len:
            raise ValueError(f"{name}: expected {min_len} to {max_len} values (a list, or one value), "
                             f"got {len(items)}")
        out = []
        for i, item in enumerate(items):
            label = name if len(items) == 1 else f"{name}[{i}]"
            out.append(check_range(to_si(item, unit, name=label), label, unit, **bounds))
        return tuple(out)

    return Annotated[tuple[float, ...], BeforeValidator(parse),
                     Field(json_schema_extra=_schema(unit, gt, ge, lt, le))]


def quantity(default: Any, description: str = "", **kwargs) -> Any:
    """A Field with a default (in the GUI unit or a string with unit) and a doc string."""
    return Field(default=default, description=description, **kwargs)
