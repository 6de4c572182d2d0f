"""The ``[sample]`` table: a registered tip-sample model plus additive forces.

``model`` names the contact model (``vedapy models`` lists them); every other key is a
parameter of that model, except the tables named after registered additive forces
(``capillary = {...}``), which are added on top, and ``preset``, a named sample to start
from (config.presets: VEDA's material presets).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pydantic import ValidationError

from ..interactions import ADDITIVE_FORCES, MODELS
from ..interactions.base import n_internal_states
from ..registry import did_you_mean
from .errors import ConfigError, from_validation_error, show_value
from .presets import apply_preset

__all__ = ["SampleSpec", "build_sample", "Component"]


@dataclass(frozen=True)
class Component:
    """One force component as the engine sees it."""

    name: str
    kernel_id: int
    params: np.ndarray
    aux_initial: tuple = ()     # internal states of the model (SI) at the start
    aux_scales: tuple = ()      # their typical sizes (SI): absolute tolerances scale with them


def _component(name: str, params, packed) -> Component:
    n_aux = n_internal_states(params)
    return Component(name, int(params.kernel_id()), np.asarray(packed),
                     tuple(params.aux_initial()) if n_aux else (),
                     tuple(params.aux_scales()) if n_aux else ())


@dataclass(frozen=True)
class SampleSpec:
    """A validated sample: the contact model's parameters and the additive forces."""

    model: str
    params: Any
    additive: tuple = field(default_factory=tuple)   # ((name, params), ...)

    def contact_gap(self) -> float:
        """Gap [m] at which the tip touches the sample surface."""
        return float(self.params.contact_gap())

    def has_contact(self) -> bool:
        """Whether the contact model has a contact branch (branch >= 1, interactions/base.py).
        A model without one (Attard's, which resolves the surface under a pressure acting at
        every gap) declares ``has_contact() -> False``; its contact-based outputs (contact
        time, indentation, impacts, snap-in and pull-off Z) are then undefined: NaN."""
        declared = getattr(self.params, "has_contact", None)
        return bool(declared()) if declared is not None else True

    def components(self) -> list[Component]:
        comps = [_component(self.model, self.params, self.params.pack())]
        a0 = self.contact_gap()
        for name, p in self.additive:
            comps.append(_component(name, p, p.pack(a0)))
        return comps

    def tip_radius(self) -> float | None:
        return getattr(self.params, "tip_radius", None)

    def max_indentation(self) -> float | None:
        """Deepest indentation [m] the contact model can represent (a relaxing sample's
        element mesh), or None."""
        limit = getattr(self.params, "max_indentation", None)
        return limit() if limit is not None else None


def build_sample(raw: dict, prefix: str = "sample") -> SampleSpec:
    """Validate a ``[sample]`` table."""
    if not isinstance(raw, dict):
        raise ConfigError(f"{prefix}: expected a table, got {raw!r}")
    raw = dict(apply_preset(raw, prefix))
    name = raw.pop("model", None)
    if name is None:
        raise ConfigError(f"{prefix}.model is missing; choose one of: {', '.join(MODELS.names())}")
    if not isinstance(name, str) or name not in MODELS:
        raise ConfigError(f"{prefix}.model = {show_value(name)} is not a known model"
                          f"{did_you_mean(str(name), MODELS.names())}; known: {', '.join(MODELS.names())}")
    additive = []
    for key in list(raw):
        if key in ADDITIVE_FORCES:
            table = raw.pop(key)
            if table is False or table is None:
                continue
            if not isinstance(table, dict) and table is not True:
                raise ConfigError(f"{prefix}.{key} = {show_value(table)}: expected a table such as "
                                  f"{key} = {{ ... }} (its parameters, or {{}} for the defaults), "
                                  "or false to leave it out")
            cls = ADDITIVE_FORCES.get(key).params
            try:
                additive.append((key, cls(**(table if isinstance(table, dict) else {}))))
            except ValidationError as exc:
                raise from_validation_error(exc, f"{prefix}.{key}", cls) from None
    cls = MODELS.get(name).params
    unknown = [k for k in raw if k not in cls.model_fields]
    if unknown:
        known = list(cls.model_fields) + ADDITIVE_FORCES.names()
        hints = "; ".join(f"{prefix}.{k}: not a parameter of model {name!r}{did_you_mean(k, known)}"
                          for k in unknown)
        raise ConfigError.listing([f"{hints}; parameters of {name!r}: {', '.join(cls.model_fields)}; "
                                   f"additive forces: {', '.join(ADDITIVE_FORCES.names())}"])
    try:
        params = cls(**raw)
    except ValidationError as exc:
        raise from_validation_error(exc, prefix, cls) from None
    return SampleSpec(name, params, tuple(additive))
