"""What the GUI's forms show, read from the config schemas (no config rule is restated here).

Every tool's sections (``TOOLS.get(name).sections``), the tip-sample models
(``interactions.MODELS``) and the additive forces (``ADDITIVE_FORCES``) are pydantic
classes; their fields give the key, the default, the GUI unit and bounds
(``json_schema_extra``) and the help text (the field's description, from the manual's
section VIII). The labels, units, bounds and help texts are the rows the reference pages
are generated from (docs_gen.field_rows), so the form and the documentation say the same.
A tool or model registered later gets its form without any GUI code.
"""
from __future__ import annotations

import typing
from dataclasses import dataclass, field

from pydantic import BaseModel
from pydantic_core import PydanticUndefined

from ..docs_gen import _walk, field_rows
from ..units import DISPLAY_CHOICES, si_unit_of

__all__ = ["FieldSpec", "TAB_OF_SECTION", "tab_of", "section_specs", "model_specs", "unit_choices",
           "tool_tabs"]

# VEDA's input tabs; a section not named here gets a tab of its own (a tool added later)
TAB_OF_SECTION = {
    "cantilever": "Operating conditions and cantilever",
    "excitation": "Operating conditions and cantilever",
    "approach": "Operating conditions and cantilever",
    "motion": "Operating conditions and cantilever",
    "curve": "Operating conditions and cantilever",
    "point": "Operating conditions and cantilever",
    "frequency_sweep": "Operating conditions and cantilever",
    "peak_force": "Operating conditions and cantilever",
    "scan": "Scan and feature",
    "feature": "Scan and feature",
    "height_map": "Scan and feature",
    "sample": "Tip-sample interaction",
    "controller": "Controller",
    "fm": "Controller",
    "lockin": "Controller",
    "noise": "Controller",
    "simulation": "Simulation parameters",
    "output": "Output",
}
TAB_ORDER = ("Operating conditions and cantilever", "Tip-sample interaction", "Scan and feature",
             "Controller", "Simulation parameters", "Output")


def tab_of(section: str) -> str:
    return TAB_OF_SECTION.get(section, section.replace("_", " ").capitalize())


@dataclass
class FieldSpec:
    """One key of a form: how to show and edit it."""

    key: str                    # the key within its table ("free_amplitude")
    path: tuple                 # the full key path in the config ("excitation", "free_amplitude")
    kind: str                   # quantity | choice | bool | text | table | variant
    unit: str = ""              # GUI unit (bare numbers are read in it)
    units: tuple = ()           # units the user may pick from (the GUI unit among them)
    choices: tuple = ()         # choice: the allowed values
    default: typing.Any = None  # the schema's default (None: none or required)
    default_text: str = ""      # the default as a config writes it
    allowed: str = ""           # what is allowed: kind, bounds (docs_gen's wording)
    help: str = ""              # the description (manual section VIII)
    children: list = field(default_factory=list)       # table: its fields
    variants: dict = field(default_factory=dict)        # variant: tag -> its fields
    tag_key: str = "model"      # variant: the key that names the variant

    @property
    def dotted(self) -> str:
        return ".".join(self.path)

    @property
    def label(self) -> str:
        return self.key.replace("_", " ")


def unit_choices(unit: str) -> tuple:
    """The units a field of GUI unit `unit` may be entered in: the display choices of its
    dimension (units.DISPLAY_CHOICES), or the unit alone."""
    if not unit:
        return ()
    try:
        si = si_unit_of(unit)
    except Exception:       # (a unit pint cannot read: shown as it is)
        return (unit,)
    for key, (_, choices) in DISPLAY_CHOICES.items():
        if si_unit_of(key) == si:
            return tuple(choices) if unit in choices else (unit, *choices)
    return (unit,)


def _default(f):
    if f.default is PydanticUndefined:
        return None
    return f.default


def _spec(name: str, f, row: dict, path: tuple) -> FieldSpec:
    meta: list = []
    leaves = _walk(f.annotation, meta)
    models = [x for x in leaves if isinstance(x, type) and issubclass(x, BaseModel)]
    common = dict(key=name, path=path + (name,), default=_default(f), default_text=row["default"],
                  allowed=row["allowed"], help=row["description"])
    if len(models) == 1 and len(leaves) == 1:
        return FieldSpec(kind="table", children=section_specs(models[0], path + (name,)), **common)
    if models:       # a discriminated union of tables (viscoelastic = { model = ... })
        variants, tag_key = {}, "model"
        for m in models:
            # the tag: the field whose Literal has one value (model = "maxwell"); other
            # Literal fields are ordinary choices (history = "per-contact" | "continuous")
            tag_field = next((k for k, v in m.model_fields.items()
                              if typing.get_origin(v.annotation) is typing.Literal
                              and len(typing.get_args(v.annotation)) == 1), None)
            if tag_field is None:
                continue
            tag_key = tag_field
            tag = typing.get_args(m.model_fields[tag_field].annotation)[0]
            variants[tag] = [s for s in section_specs(m, path + (name,)) if s.key != tag_field]
        return FieldSpec(kind="variant", variants=variants, tag_key=tag_key, **common)
    if row["unit"] or _has_unit(f):
        return FieldSpec(kind="quantity", unit=row["unit"], units=unit_choices(row["unit"]), **common)
    if len(leaves) == 1 and typing.get_origin(leaves[0]) is typing.Literal:
        return FieldSpec(kind="choice", choices=typing.get_args(leaves[0]), **common)
    if leaves == [bool]:
        return FieldSpec(kind="bool", **common)
    return FieldSpec(kind="text", **common)


def _has_unit(f) -> bool:
    """A dimensionless quantity (Q, ratios): unit '' in its schema extras."""
    extra = f.json_schema_extra if isinstance(f.json_schema_extra, dict) else {}
    if "unit" in extra:
        return True
    meta: list = []
    _walk(f.annotation, meta)
    return any(isinstance(getattr(m, "json_schema_extra", None), dict) and "unit" in m.json_schema_extra
               for m in meta)


def section_specs(cls, path: tuple) -> list[FieldSpec]:
    """The fields of a pydantic config class, under the key path `path`."""
    rows = {r["key"]: r for r in field_rows(cls)}
    return [_spec(name, f, rows[name], path) for name, f in cls.model_fields.items()]


def model_specs(registry, name: str, path: tuple) -> list[FieldSpec]:
    """The parameters of a registered model (MODELS, ADDITIVE_FORCES) under `path`."""
    return section_specs(registry.get(name).params, path)


def tool_tabs(tool_name: str) -> list[tuple[str, list[str]]]:
    """(tab title, section names) of a tool, VEDA's tabs first; 'sample' where the tool
    takes a tip-sample model."""
    from ..tools import TOOLS
    tool = TOOLS.get(tool_name)
    sections = list(tool.sections) + (["sample"] if tool.needs_sample else [])
    tabs: dict[str, list[str]] = {}
    for s in sections:
        tabs.setdefault(tab_of(s), []).append(s)
    order = {t: i for i, t in enumerate(TAB_ORDER)}
    return sorted(tabs.items(), key=lambda kv: order.get(kv[0], len(order)))
