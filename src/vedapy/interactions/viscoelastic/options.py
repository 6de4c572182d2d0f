"""The ``viscoelastic`` option of contact models (``sample.viscoelastic`` in a config).

``viscoelastic = { model = "kelvin-voigt", viscosity = "500 Pa s" }`` on ``hertz`` and
``dmt``; ``viscoelastic = { model = "kelvin-voigt", damping = "1e-6 N s/m" }`` on
``linear`` (the manual's eta of eq. 26-27 is a damping coefficient in N s/m there).
The option is chosen by its ``model`` key; only ``kelvin-voigt`` exists so far, the
other constitutive models of manual IV B are rejected with a clear message.

References
----------
Manual IV B 1 (linear contact, eq. 27) and IV B 2 (Hertz contact, Kelvin-Voigt).
"""
from __future__ import annotations

from typing import Annotated, Any, Literal, Optional

from pydantic import BeforeValidator

from ...config.fields import Quantity, Strict, quantity
from ...registry import did_you_mean

__all__ = ["KelvinVoigt", "ViscoelasticOption", "NOT_IMPLEMENTED", "check_viscoelastic"]

IMPLEMENTED = ("kelvin-voigt",)
NOT_IMPLEMENTED = ("maxwell", "three-element", "prony")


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


ViscoelasticOption = Annotated[Optional[KelvinVoigt], BeforeValidator(_select_model)]
"""Field type of ``viscoelastic``: None (elastic) or a viscoelastic model table."""


def check_viscoelastic(option: Optional[KelvinVoigt], model: str, needs: str) -> None:
    """Check that a Kelvin-Voigt option on contact model `model` gives `needs`.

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
    other = "damping" if needs == "viscosity" else "viscosity"
    unit = {"viscosity": "Pa s", "damping": "N s/m"}
    if getattr(option, other) is not None:
        raise ValueError(f"viscoelastic kelvin-voigt on model {model!r} takes {needs} "
                         f"(in {unit[needs]}), not {other}")
    if getattr(option, needs) is None:
        raise ValueError(f"viscoelastic kelvin-voigt on model {model!r} needs {needs} "
                         f"(in {unit[needs]})")
