"""Configuration errors with messages that name the key, the value and the fix.

pydantic reports errors in its own terms ("Input should be a valid integer", "Unable to
extract tag using discriminator 'model'", locations such as
``viscoelastic.prony.function-before[parse(), float]``). ``from_validation_error`` says
the same in the config's terms: the dotted key as the user writes it, the value as
written, and what is allowed (the choices, the range, the unit).
"""
from __future__ import annotations

import re
from typing import Any, Literal, get_args, get_origin

from pydantic import BaseModel, ValidationError

from ..registry import did_you_mean

__all__ = ["ConfigError", "from_validation_error", "show_value"]


class ConfigError(ValueError):
    """An invalid configuration; the message names every offending key."""

    @classmethod
    def listing(cls, problems) -> "ConfigError":
        """One error for several problems, a line each (one problem: one line)."""
        problems = list(problems)
        if len(problems) == 1:
            return cls(f"invalid configuration: {problems[0]}")
        return cls("invalid configuration:\n  " + "\n  ".join(problems))


def show_value(value: Any) -> str:
    """A value as a config writes it (true/false, quoted strings), long ones cut short."""
    if isinstance(value, bool):
        return "true" if value else "false"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _models_in(annotation) -> list:
    """The config models an annotation can hold (through Optional, Union, Annotated)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [m for arg in get_args(annotation) for m in _models_in(arg)]


def _tags(model) -> list:
    """The values of the Literal fields of `model` (a discriminated union's tags)."""
    return [v for f in model.model_fields.values() if get_origin(f.annotation) is Literal
            for v in get_args(f.annotation)]


def _locate(loc: tuple, model_cls, unknown_key: bool):
    """(dotted key, model that owns the last key, FieldInfo of the last key or None,
    the model the location ends in or None: a model validator's errors stop there).

    pydantic's location also holds union branches (``function-before[...]``,
    ``literal['auto']``) and discriminator tags (``prony``): they are not keys the user
    wrote, and are skipped; a tag narrows the model to its branch. List indices are
    shown as ``[i]``.
    """
    parts: list[str] = []
    models = [model_cls] if model_cls is not None else []
    owner, field = model_cls, None
    for i, p in enumerate(loc):
        if isinstance(p, int):
            if parts:
                parts[-1] += f"[{p}]"
            continue
        holder = next((m for m in models if p in m.model_fields), None)
        if holder is not None:
            parts.append(p)
            owner, field = holder, holder.model_fields[p]
            models = _models_in(field.annotation)
        elif model_cls is None or (unknown_key and i == len(loc) - 1):
            parts.append(p)
            owner = models[0] if len(models) == 1 else owner
            field = None
        else:   # a union branch or a discriminator's tag, which narrows the models
            models = [m for m in models if p in _tags(m)] or models
    return ".".join(parts), owner, field, (models[0] if len(models) == 1 else None)


def _bounds(field) -> str:
    """The bounds of a number field, as ``>= 1 and <= 9`` ('' if none)."""
    out = []
    for m in getattr(field, "metadata", ()) or ():
        for attr, op in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
            v = getattr(m, attr, None)
            if v is not None:
                out.append(f"{op} {v}")
    return " and ".join(out)


def _with_bounds(what: str, field) -> str:
    b = _bounds(field)
    return f"{what} ({b})" if b else what


_NAMED = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)(?=\[\d+\]| =|:|\.[A-Za-z_])")


def _placed(key: str, msg: str, inner) -> str:
    """A validator's own message with the dotted key in place of the bare name it uses.

    Validators name their parameter by its field name (``k = -40 N/m is out of range``,
    ``k[1] = ...``; a model validator of `inner` names one of its fields: ``k: give ...``);
    the message is shown under the full key (``cantilever.k = -40 N/m ...``).
    """
    leaf = re.sub(r"\[\d+\]$", "", key.rsplit(".", 1)[-1])
    if msg.startswith(key + ".") or msg.startswith(key + ":") or msg.startswith(key + " "):
        return msg
    m = _NAMED.match(msg)
    if m and m.group(1) == leaf:
        return key + msg[len(leaf):]
    if m and inner is not None and m.group(1) in inner.model_fields:
        return f"{key}.{msg}" if key else msg
    return f"{key}: {msg}" if key else msg


def _choices(expected: str) -> list[str]:
    return re.findall(r"'([^']*)'", expected)


def _sentence(key: str, err: dict, owner, field, inner) -> str:
    """One error in the config's terms."""
    kind, ctx, value = err["type"], err.get("ctx") or {}, err.get("input")
    shown = f"{key} = {show_value(value)}"
    if kind in ("value_error", "assertion_error"):
        msg = err["msg"]
        for head in ("Value error, ", "Assertion failed, "):
            if msg.startswith(head):
                msg = msg[len(head):]
        return _placed(key, msg, inner)
    if kind == "extra_forbidden":
        name = key.rsplit(".", 1)[-1]
        known = list(getattr(owner, "model_fields", {}) or {})
        tags = _tags(owner) if owner is not None and "model" in owner.model_fields else []
        of = f" of model {tags[0]!r}" if len(tags) == 1 else ""
        allowed = f"; allowed keys: {', '.join(known)}" if known else ""
        return f"{key}: unknown key{of}{did_you_mean(name, known)}{allowed}"
    if kind == "missing":
        desc = getattr(field, "description", None)
        extra = getattr(field, "json_schema_extra", None)
        unit = extra.get("unit") if isinstance(extra, dict) else None
        return (f"{key} is missing" + (f": give {desc}" if desc else "")
                + (f" (in {unit})" if unit else ""))
    if kind == "literal_error":
        expected = ctx.get("expected", "")
        return f"{shown}: expected {expected}{did_you_mean(str(value), _choices(expected))}"
    if kind in ("union_tag_not_found", "union_tag_invalid"):
        disc = str(ctx.get("discriminator", "'model'")).strip("'")
        tags = ctx.get("expected_tags") or ", ".join(
            f"'{t}'" for m in _models_in(getattr(field, "annotation", None)) for t in _tags(m))
        if kind == "union_tag_not_found":
            return f"{key}: the table names no {disc}; set {disc} = one of: {tags}"
        tag = ctx.get("tag")
        return f"{key}.{disc} = {tag!r} is not one of: {tags}{did_you_mean(str(tag), _choices(tags))}"
    if kind in ("int_type", "int_parsing", "int_from_float", "int_parsing_size"):
        return f"{shown}: expected {_with_bounds('a whole number', field)}"
    if kind in ("float_type", "float_parsing"):
        return f"{shown}: expected {_with_bounds('a number', field)}"
    if kind == "finite_number":
        return f"{shown} is not a finite number"
    if kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        return f"{shown} is out of range: allowed {_bounds(field) or err['msg']}"
    if kind in ("bool_type", "bool_parsing"):
        return f"{shown}: expected true or false"
    if kind in ("string_type",):
        return f"{shown}: expected a string"
    if kind in ("list_type", "tuple_type", "set_type", "iterable_type"):
        return f"{shown}: expected a list [ ... ]"
    if kind in ("too_short", "too_long"):
        return f"{shown}: expected {ctx.get('min_length', 0)} to {ctx.get('max_length', '')} values"
    if kind in ("model_type", "model_attributes_type", "dict_type", "dataclass_type"):
        return f"{shown}: expected a table {{ key = value, ... }}"
    # anything else: pydantic's sentence, in the config's words
    msg = err["msg"].replace("Input should be", "expected")
    return f"{shown}: {msg}"


def _group(key: str, errs: list, owner, field, inner) -> str:
    """The errors of one key: one, or one per branch of a union (``'auto'`` or a number)."""
    if len(errs) == 1:
        return _sentence(key, errs[0], owner, field, inner)
    literals = [e["ctx"]["expected"] for e in errs if e["type"] == "literal_error" and e.get("ctx")]
    others = [e for e in errs if e["type"] != "literal_error"]
    if not others:
        return f"{key} = {show_value(errs[0].get('input'))}: expected {' or '.join(literals)}"
    head = _sentence(key, others[0], owner, field, inner)
    return head + (f", or {' or '.join(literals)}" if literals else "")


def from_validation_error(exc: ValidationError, prefix: str, model_cls=None) -> ConfigError:
    """Turn a pydantic ValidationError into a ConfigError in the config's terms.

    Parameters
    ----------
    exc : pydantic.ValidationError
    prefix : str
        The dotted key of the validated table (``"cantilever"``, ``"sample.capillary"``).
    model_cls : the config model that was validated; its fields tell keys from union
        branches and give the allowed ranges and known keys.
    """
    groups: dict[str, tuple] = {}
    for err in exc.errors():
        loc, owner, field, inner = _locate(tuple(err["loc"]), model_cls, err["type"] == "extra_forbidden")
        key = f"{prefix}.{loc}" if prefix and loc else (prefix or loc)
        groups.setdefault(key, (owner, field, inner, []))[3].append(err)
    lines = [_group(key, errs, owner, field, inner) for key, (owner, field, inner, errs) in groups.items()]
    return ConfigError.listing(lines)
