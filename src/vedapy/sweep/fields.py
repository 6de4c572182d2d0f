"""What a dotted config key holds once parsed: its value (SI) and its GUI unit.

A sweep's coordinates are the parsed values (SI floats, like every result variable), and
its ranges are computed in SI; both need to know which field a key names. The key is
followed through the parsed config as the config's tables nest: a section's model
(``cantilever.Q``), the sample's contact model or an additive force
(``sample.youngs_modulus``, ``sample.capillary.humidity``), a nested table
(``feature.sample.youngs_modulus``).
"""
from __future__ import annotations

from typing import Annotated, Any, get_args, get_origin

from pydantic import BaseModel
from pydantic.fields import FieldInfo

from ..config.sample import SampleSpec, build_sample

__all__ = ["resolve", "field_unit", "NOT_FOUND"]

NOT_FOUND = object()


def _unit_in(annotation) -> str | None:
    """The GUI unit a (possibly Optional / Union / Annotated) field type declares."""
    if get_origin(annotation) is Annotated:
        for meta in get_args(annotation)[1:]:
            extra = getattr(meta, "json_schema_extra", None)
            if isinstance(extra, dict) and "unit" in extra:
                return extra["unit"]
    for arg in get_args(annotation):
        unit = _unit_in(arg)
        if unit is not None:
            return unit
    return None


def field_unit(field: FieldInfo | None) -> str | None:
    """The GUI unit of a quantity field ('' for a dimensionless one), None if the field
    is not a quantity (an integer, a choice, a flag)."""
    if field is None:
        return None
    extra = field.json_schema_extra
    if isinstance(extra, dict) and "unit" in extra:
        return extra["unit"]
    for meta in field.metadata or ():
        extra = getattr(meta, "json_schema_extra", None)
        if isinstance(extra, dict) and "unit" in extra:
            return extra["unit"]
    return _unit_in(field.annotation)


def resolve(parsed, key: str) -> tuple[Any, FieldInfo | None]:
    """(parsed value, FieldInfo) of dotted `key` in a ParsedConfig; (NOT_FOUND, None)
    where the key does not lead to a field (a value inside a table the models keep as a
    whole, e.g. a list)."""
    parts = key.split(".")
    head, rest = parts[0], parts[1:]
    obj: Any = parsed.sample if head == "sample" else parsed.sections.get(head, NOT_FOUND)
    field = None
    for part in rest:
        if isinstance(obj, dict) and "model" in obj:     # a material table kept raw
            obj = build_sample(obj)                     # ([feature.sample])
        if isinstance(obj, SampleSpec):
            extra = dict(obj.additive)
            if part in extra:
                obj, field = extra[part], None
                continue
            obj = obj.params
        if isinstance(obj, BaseModel):
            field = type(obj).model_fields.get(part)
            if field is None:
                return NOT_FOUND, None
            obj = getattr(obj, part)
        elif isinstance(obj, dict) and part in obj:
            obj, field = obj[part], None
        else:
            return NOT_FOUND, None
    if isinstance(obj, SampleSpec):
        return NOT_FOUND, None
    return obj, field
