"""The ``viscoelastic`` option of contact models (``sample.viscoelastic`` in a config).

``viscoelastic = { model = "kelvin-voigt", viscosity = "500 Pa s" }`` on ``hertz`` and
``dmt``; ``viscoelastic = { model = "kelvin-voigt", damping = "1e-6 N s/m" }`` on
``linear`` (the manual's eta of eq. 26-27 is a damping coefficient in N s/m there).
On ``linear`` contact also ``{ model = "three-element", stiffness2 = "5 N/m", damping =
"1e-6 N s/m" }`` (manual eq. 29-30) and ``{ model = "maxwell", damping = ... }``. The
option is chosen by its ``model`` key; the constitutive models not built yet are
rejected with a clear message.

References
----------
Manual IV B 1 (linear contact, eq. 27, 29-30) and IV B 2 (Hertz contact, Kelvin-Voigt).
"""
from __future__ import annotations

from typing import Annotated, Any, Literal, Optional, Union

from pydantic import BeforeValidator, Field

from ...config.fields import Quantity, Strict, quantity
from ...registry import did_you_mean

__all__ = ["KelvinVoigt", "ThreeElement", "Maxwell", "ViscoelasticOption", "NOT_IMPLEMENTED",
           "check_viscoelastic"]

IMPLEMENTED = ("kelvin-voigt", "three-element", "maxwell")
NOT_IMPLEMENTED = ("prony",)
LINEAR_ONLY = ("three-element", "maxwell")     # built for linear contact so far


class KelvinVoigt(Strict):
    """Kelvin-Voigt solid: a spring and a dashpot in parallel (manual fig. 88 a).

    ``viscosity`` eta [Pa s] is the sample viscosity of Hertz-based contact
    (manual IV B 2); ``damping`` [N s/m] the dashpot of linear contact (eq. 27).
    Each contact model requires the one that applies to it.
    """

    model: Literal["kelvin-voigt"] = "kelvin-voigt"
    viscosity: Optional[Quantity("Pa s", ge=0)] = quantity(
        None, "sample viscosity eta (Hertz and DMT contact)", json_schema_extra={"unit": "Pa s"})
    damping: Optional[Quantity("N s/m", ge=0)] = quantity(
        None, "dashpot damping coefficient eta (linear contact)",
        json_schema_extra={"unit": "N s/m"})


class ThreeElement(Strict):
    """Standard linear solid on linear contact: the contact spring k1 (the model's
    stiffness) in series with a Kelvin-Voigt pair k2 and eta (manual fig. 88 c, eq. 29)."""

    model: Literal["three-element"] = "three-element"
    stiffness2: Quantity("N/m", ge=0) = quantity("10 N/m", "stiffness k2 of the Kelvin-Voigt pair")
    damping: Quantity("N s/m", gt=0) = quantity("1e-6 N s/m", "dashpot eta of the Kelvin-Voigt pair")


class Maxwell(Strict):
    """Maxwell sample on linear contact: the contact spring in series with a dashpot
    (manual fig. 88 b); the three-element model with k2 = 0."""

    model: Literal["maxwell"] = "maxwell"
    damping: Quantity("N s/m", gt=0) = quantity("1e-6 N s/m", "dashpot eta")


def _select_model(value: Any) -> Any:
    """Reject viscoelastic models other than the implemented ones by name."""
    if isinstance(value, dict):
        name = value.get("model", "kelvin-voigt")
        if name in NOT_IMPLEMENTED:
            raise ValueError(
                f"viscoelastic model {name!r} is not implemented yet "
                f"(implemented: {', '.join(IMPLEMENTED)})")
        if name not in IMPLEMENTED:
            raise ValueError(
                f"unknown viscoelastic model {name!r}"
                f"{did_you_mean(str(name), IMPLEMENTED + NOT_IMPLEMENTED)}; "
                f"implemented: {', '.join(IMPLEMENTED)}")
    return value


ViscoelasticOption = Annotated[
    Optional[Annotated[Union[KelvinVoigt, ThreeElement, Maxwell], Field(discriminator="model")]],
    BeforeValidator(_select_model)]
"""Field type of ``viscoelastic``: None (elastic) or a viscoelastic model table."""


def check_viscoelastic(option, model: str, needs: str) -> None:
    """Check that a viscoelastic option fits contact model `model` (a Kelvin-Voigt
    option must give `needs`).

    Parameters
    ----------
    option : KelvinVoigt or None
    model : str
        The contact model's registered name (for the message).
    needs : {"viscosity", "damping"}
        The parameter this contact model reads; the other one is an error.
    """
    if option is None:
        return
    if option.model in LINEAR_ONLY:
        if model != "linear":
            raise ValueError(f"viscoelastic {option.model} is built for linear contact so far; "
                             f"on model {model!r} use kelvin-voigt")
        return
    other = "damping" if needs == "viscosity" else "viscosity"
    unit = {"viscosity": "Pa s", "damping": "N s/m"}
    if getattr(option, other) is not None:
        raise ValueError(f"viscoelastic kelvin-voigt on model {model!r} takes {needs} "
                         f"(in {unit[needs]}), not {other}")
    if getattr(option, needs) is None:
        raise ValueError(f"viscoelastic kelvin-voigt on model {model!r} needs {needs} "
                         f"(in {unit[needs]})")
