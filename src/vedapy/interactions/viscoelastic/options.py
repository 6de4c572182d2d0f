"""The ``viscoelastic`` option of contact models (``sample.viscoelastic`` in a config).

Kelvin-Voigt (manual IV B 1-2, VEDA's corrected forms):
``{ model = "kelvin-voigt", viscosity = "500 Pa s" }`` on ``hertz`` and ``dmt``;
``{ model = "kelvin-voigt", damping = "1e-6 N s/m" }`` on ``linear`` (the manual's eta of
eq. 26-27 is a damping coefficient in N s/m there). ``form = "ad-hoc"`` selects VEDA's
older "ad-hoc Kelvin-Voigt" force law instead (eq. 26 and 31: the elastic force plus the
viscous term over the whole contact, which can pull; viscoelastic/kelvin_voigt.py).

Relaxing samples (manual IV B 4-6), on ``linear``, ``hertz``, ``dmt`` and ``hertz-cone``
(any contact history, viscoelastic/mdr.py). All moduli are Young's moduli; the sample's
``youngs_modulus`` is E1 of eq. 43 (= E0, the instantaneous modulus) for the Maxwell and
three-element models and E_inf of eq. 52 for Prony. Viscosities are shear viscosities
as in the manual (T = eta / G, eq. 40; T_sigma = eta / (G1 + G2), eq. 43, with
G = E / (2 (1 + nu))):

* ``{ model = "maxwell", viscosity = "10 Pa s" }`` (spring E in series with a dashpot);
* ``{ model = "three-element", modulus_2 = "0.1 GPa", viscosity = "100 Pa s" }`` (E1 in
  series with a Kelvin-Voigt pair E2, eta: eq. 43-44) or
  ``{ model = "three-element", relaxed_modulus = "0.7 GPa", relaxation_time = "1 us" }``
  (E0 = youngs_modulus, E_inf, tau: eq. 49);
* ``{ model = "prony", moduli = ["1 GPa", ...], relaxation_times = ["1e-7 s", ...] }``
  (eq. 52, E_inf = youngs_modulus, or ``modulus_relaxed`` as ``vedapy fit-prony`` writes).

On ``linear`` contact the same with stiffnesses (the contact stiffness is k1 = k0):
``stiffness2`` + ``damping`` or ``relaxed_stiffness`` + ``relaxation_time`` (three-element),
``damping`` (Maxwell), ``stiffnesses`` (Prony; the contact stiffness is k_inf).

Relaxing samples on a tip profile are discretised into ``elements`` 1D elements out to
the contact radius at ``max_indentation`` (default: the tip radius for a sphere, 20 nm
for a cone); a run that indents deeper stops with a message.

Every relaxing option becomes one generalised Maxwell spectrum (E_inf, E_k, tau_k) in
``relaxation_spectrum``: the one place where the parameterisations are converted.
"""
from __future__ import annotations

from typing import Annotated, Any, Literal, Optional, Union

from pydantic import BeforeValidator, Field, model_validator

from ...config.errors import show_value
from ...config.fields import Quantity, QuantityList, Strict, quantity
from ...registry import did_you_mean

__all__ = ["KelvinVoigt", "ThreeElement", "Maxwell", "Prony", "ViscoelasticOption",
           "RELAXING", "check_viscoelastic", "relaxation_spectrum"]

IMPLEMENTED = ("kelvin-voigt", "three-element", "maxwell", "prony")
RELAXING = ("three-element", "maxwell", "prony")
MAX_PRONY_TERMS = 50


class KelvinVoigt(Strict):
    """Kelvin-Voigt solid: a spring and a dashpot in parallel (manual fig. 88 a).

    ``viscosity`` eta [Pa s] is the sample viscosity of Hertz-based contact
    (manual IV B 2); ``damping`` [N s/m] the dashpot of linear contact (eq. 27).
    Each contact model requires the one that applies to it. ``form`` chooses between
    VEDA's corrected model (eq. 27; IV B 2, final force model: the sample lets go of a
    tip that withdraws faster than it relaxes) and its "ad-hoc" one (eq. 26, 31: the
    viscous force over the whole contact, attractive while the tip withdraws; VEDA's
    default before 2.0.22, kept in VEDA as "Ad-hoc Kelvin-Voigt (not recommended)").
    """

    model: Literal["kelvin-voigt"] = "kelvin-voigt"
    viscosity: Optional[Quantity("Pa s", ge=0)] = quantity(
        None, "sample viscosity eta (Hertz and DMT contact)", json_schema_extra={"unit": "Pa s"})
    damping: Optional[Quantity("N s/m", ge=0)] = quantity(
        None, "dashpot damping coefficient eta (linear contact)",
        json_schema_extra={"unit": "N s/m"})
    form: Literal["corrected", "ad-hoc"] = Field(
        "corrected", description="corrected: VEDA's Kelvin-Voigt (manual eq. 27, IV B 2); "
        "ad-hoc: the elastic force plus the viscous term over the whole contact (eq. 26, 31), "
        "which can pull the tip (VEDA's 'Ad-hoc Kelvin-Voigt')")


class _Mesh(Strict):
    """Discretisation of a relaxing sample under a tip profile (viscoelastic/mdr.py)."""

    elements: int = Field(64, ge=4, le=4000, description="number of 1D elements of the "
                          "method of dimensionality reduction (profile contacts only)")
    max_indentation: Optional[Quantity("nm", gt=0)] = quantity(
        None, "deepest indentation the element mesh covers (default: the tip radius for a "
              "sphere, 20 nm for a cone)", json_schema_extra={"unit": "nm"})
    history: Literal["per-contact", "continuous"] = Field(
        "per-contact", description="per-contact: each contact starts from an undeformed "
        "surface (VEDA's Lee-Radok/Ting solution per tap); continuous: the sample keeps its "
        "whole history, so a dent relaxes only at the sample's own rates (a Maxwell fluid "
        "never recovers)")


class Maxwell(_Mesh):
    """Maxwell sample: a spring (the sample's modulus or stiffness) in series with a
    dashpot (manual fig. 88 b, eq. 40)."""

    model: Literal["maxwell"] = "maxwell"
    viscosity: Optional[Quantity("Pa s", gt=0)] = quantity(
        None, "shear viscosity eta of the dashpot (profile contacts), T = eta / G",
        json_schema_extra={"unit": "Pa s"})
    damping: Optional[Quantity("N s/m", gt=0)] = quantity(
        None, "dashpot eta (linear contact), T = eta / k", json_schema_extra={"unit": "N s/m"})


class ThreeElement(_Mesh):
    """Standard linear solid: E1 (the sample's modulus or stiffness) in series with a
    Kelvin-Voigt pair (manual fig. 88 c, eq. 43-51), in either of the manual's forms."""

    model: Literal["three-element"] = "three-element"
    modulus_2: Optional[Quantity("GPa", gt=0)] = quantity(
        None, "modulus E2 of the Kelvin-Voigt pair (with viscosity)", json_schema_extra={"unit": "GPa"})
    viscosity: Optional[Quantity("Pa s", gt=0)] = quantity(
        None, "shear viscosity eta of the pair; T_sigma = eta / (G1 + G2)",
        json_schema_extra={"unit": "Pa s"})
    relaxed_modulus: Optional[Quantity("GPa", gt=0)] = quantity(
        None, "relaxed modulus E_inf (with relaxation_time; youngs_modulus is E0)",
        json_schema_extra={"unit": "GPa"})
    stiffness2: Optional[Quantity("N/m", gt=0)] = quantity(
        None, "linear contact: stiffness k2 of the pair (with damping)", json_schema_extra={"unit": "N/m"})
    damping: Optional[Quantity("N s/m", gt=0)] = quantity(
        None, "linear contact: dashpot eta of the pair; T_sigma = eta / (k1 + k2)",
        json_schema_extra={"unit": "N s/m"})
    relaxed_stiffness: Optional[Quantity("N/m", gt=0)] = quantity(
        None, "linear contact: relaxed stiffness k_inf (with relaxation_time)",
        json_schema_extra={"unit": "N/m"})
    relaxation_time: Optional[Quantity("s", gt=0)] = quantity(
        None, "stress relaxation time T_sigma (with relaxed_modulus or relaxed_stiffness)",
        json_schema_extra={"unit": "s"})


class Prony(_Mesh):
    """Generalised Maxwell solid (manual eq. 52): the sample's modulus (or stiffness) is
    E_inf, in parallel with Maxwell arms E_j, tau_j."""

    model: Literal["prony"] = "prony"
    moduli: Optional[QuantityList("GPa", gt=0, max_len=MAX_PRONY_TERMS)] = quantity(
        None, "moduli E_j of the Maxwell arms (profile contacts)", json_schema_extra={"unit": "GPa"})
    stiffnesses: Optional[QuantityList("N/m", gt=0, max_len=MAX_PRONY_TERMS)] = quantity(
        None, "stiffnesses k_j of the Maxwell arms (linear contact)", json_schema_extra={"unit": "N/m"})
    relaxation_times: QuantityList("s", gt=0, max_len=MAX_PRONY_TERMS) = quantity(
        ..., "relaxation times tau_j, one per arm", json_schema_extra={"unit": "s"})
    modulus_relaxed: Optional[Quantity("GPa", ge=0)] = quantity(
        None, "E_inf, if not given as the sample's youngs_modulus (what fit-prony writes)",
        json_schema_extra={"unit": "GPa"})

    @model_validator(mode="after")
    def _one_time_per_arm(self):
        arms = self.moduli if self.moduli is not None else self.stiffnesses
        if arms is not None and len(arms) != len(self.relaxation_times):
            name = "moduli" if self.moduli is not None else "stiffnesses"
            raise ValueError(f"{name}: {len(arms)} {name} but {len(self.relaxation_times)} "
                             "relaxation_times; give one relaxation time per arm")
        return self


def _select_model(value: Any) -> Any:
    """Reject a table that names no model or an unknown one (with a suggestion), in the
    config's terms rather than the discriminated union's."""
    example = '{ model = "kelvin-voigt", viscosity = "500 Pa s" }'
    if value is None:
        return value
    if not isinstance(value, dict):
        raise ValueError(f"viscoelastic = {show_value(value)}: expected a table such as {example}")
    if "model" not in value:
        raise ValueError(f"viscoelastic: the table names no model; set model = one of: "
                         f"{', '.join(IMPLEMENTED)} (e.g. {example})")
    name = value["model"]
    if name not in IMPLEMENTED:
        raise ValueError(f"viscoelastic.model = {show_value(name)} is not a viscoelastic model"
                         f"{did_you_mean(str(name), IMPLEMENTED)}; "
                         f"implemented: {', '.join(IMPLEMENTED)}")
    return value


ViscoelasticOption = Annotated[
    Optional[Annotated[Union[KelvinVoigt, ThreeElement, Maxwell, Prony], Field(discriminator="model")]],
    BeforeValidator(_select_model)]
"""Field type of ``viscoelastic``: None (elastic) or a viscoelastic model table."""

_UNITS = {"viscosity": "Pa s", "damping": "N s/m", "modulus_2": "GPa", "relaxed_modulus": "GPa",
          "stiffness2": "N/m", "relaxed_stiffness": "N/m", "relaxation_time": "s",
          "moduli": "GPa", "stiffnesses": "N/m"}

# the parameterisations each relaxing model accepts, on profile and on linear contact
_FORMS = {
    ("maxwell", False): [("viscosity",)],
    ("maxwell", True): [("damping",)],
    ("three-element", False): [("modulus_2", "viscosity"), ("relaxed_modulus", "relaxation_time")],
    ("three-element", True): [("stiffness2", "damping"), ("relaxed_stiffness", "relaxation_time")],
    ("prony", False): [("moduli",)],
    ("prony", True): [("stiffnesses",)],
}
_OPTIONAL = {"model", "elements", "max_indentation", "history", "relaxation_times", "modulus_relaxed"}


def _given(option) -> set:
    return {name for name in type(option).model_fields
            if name not in _OPTIONAL and getattr(option, name) is not None}


def check_viscoelastic(option, model: str, needs: str, kelvin_voigt: bool = True) -> None:
    """Check that a viscoelastic option fits contact model `model`.

    Parameters
    ----------
    option : KelvinVoigt, Maxwell, ThreeElement, Prony or None
    model : str
        The contact model's registered name (for the messages).
    needs : {"viscosity", "damping"}
        What a Kelvin-Voigt option must give here ("damping": linear contact, whose
        relaxing options also take stiffnesses).
    kelvin_voigt : bool
        Whether this contact model takes the Kelvin-Voigt option (every one takes the
        relaxing options).
    """
    if option is None:
        return
    linear = needs == "damping"
    if option.model in RELAXING:
        forms = _FORMS[(option.model, linear)]
        given = _given(option)
        for form in forms:
            if given == set(form):
                return
        want = " or ".join(" + ".join(f"{f} (in {_UNITS[f]})" for f in form) for form in forms)
        raise ValueError(f"viscoelastic: {option.model} on model {model!r} takes {want}; "
                         f"got {', '.join(sorted(given)) or 'none of them'}")
    if not kelvin_voigt:
        raise ValueError(f"viscoelastic: kelvin-voigt is not available on model {model!r} "
                         f"(the relaxing options are: {', '.join(RELAXING)})")
    other = "damping" if needs == "viscosity" else "viscosity"
    unit = {"viscosity": "Pa s", "damping": "N s/m"}
    if getattr(option, other) is not None:
        raise ValueError(f"viscoelastic: kelvin-voigt on model {model!r} takes {needs} "
                         f"(in {unit[needs]}), not {other}")
    if getattr(option, needs) is None:
        raise ValueError(f"viscoelastic: kelvin-voigt on model {model!r} needs {needs} "
                         f"(in {unit[needs]})")


def relaxation_spectrum(option, modulus: float, poisson: float | None = None):
    """The generalised Maxwell spectrum (E_inf, [E_k], [tau_k]) of a relaxing option.

    Parameters
    ----------
    option : Maxwell, ThreeElement or Prony (checked by ``check_viscoelastic``)
    modulus : float
        The contact model's modulus: Young's modulus [Pa] (E1 = E0 for Maxwell and
        three-element, E_inf for Prony), or the contact stiffness [N/m] of linear contact.
    poisson : float or None
        The sample's Poisson ratio (shear viscosities: G = E / (2 (1 + nu))); None for
        linear contact (dampings in N s/m: T = eta / k).

    Returns moduli (or stiffnesses) in the input's units and times [s]:
    Maxwell E(t) = E exp(-t/T); three-element eq. 49 with E0 = E1, E_inf = E1 E2/(E1 + E2),
    T = eta / (G1 + G2); Prony eq. 52.
    """
    to_shear = 1.0 if poisson is None else 1.0 / (2.0 * (1.0 + poisson))
    if option.model == "maxwell":
        eta = option.damping if poisson is None else option.viscosity
        return 0.0, [modulus], [eta / (modulus * to_shear)]
    if option.model == "three-element":
        second = option.stiffness2 if poisson is None else option.modulus_2
        if second is not None:
            eta = option.damping if poisson is None else option.viscosity
            e_inf = modulus * second / (modulus + second)
            return e_inf, [modulus - e_inf], [eta / ((modulus + second) * to_shear)]
        e_inf = option.relaxed_stiffness if poisson is None else option.relaxed_modulus
        if not e_inf < modulus:
            kind = "relaxed_stiffness" if poisson is None else "relaxed_modulus"
            raise ValueError(f"viscoelastic: three-element {kind} must be below the instantaneous "
                             f"{'stiffness' if poisson is None else 'youngs_modulus'} "
                             f"({e_inf:.6g} >= {modulus:.6g} in SI)")
        return e_inf, [modulus - e_inf], [option.relaxation_time]
    arms = option.stiffnesses if poisson is None else option.moduli
    e_inf = modulus if option.modulus_relaxed is None else option.modulus_relaxed
    return e_inf, list(arms), list(option.relaxation_times)


def mesh_indentation(option, default: float) -> float:
    """The deepest indentation [m] the element mesh covers."""
    return option.max_indentation if option.max_indentation is not None else default

