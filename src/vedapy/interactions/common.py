"""Parameter groups shared by several tip-sample models (tip geometry, elasticity,
van der Waals adhesion, thin sample layers)."""
from __future__ import annotations

import math
from typing import Optional

from pydantic import model_validator

from ..config.fields import Quantity, Strict, quantity
from .base import effective_modulus

__all__ = ["SphericalTip", "ConicalTip", "ElasticContact", "VanDerWaalsAdhesion",
           "IncompressibleLayer", "LayerThickness"]


class SphericalTip(Strict):
    """A spherical (paraboloidal) tip."""

    tip_radius: Quantity("nm", gt=0) = quantity("10 nm", "tip radius R")


class ElasticContact(Strict):
    """Elastic constants of tip and sample; E* from manual eq. 5."""

    tip_youngs_modulus: Quantity("GPa", gt=0) = quantity("130 GPa", "Young's modulus of the tip")
    tip_poisson: Quantity("", gt=-1, lt=0.5) = quantity(0.3, "Poisson's ratio of the tip")
    youngs_modulus: Quantity("GPa", gt=0) = quantity("1 GPa", "Young's modulus of the sample")
    poisson: Quantity("", gt=-1, lt=0.5) = quantity(0.3, "Poisson's ratio of the sample")

    def e_star(self) -> float:
        """Effective modulus E* [Pa] (manual eq. 5)."""
        return effective_modulus(self.tip_youngs_modulus, self.tip_poisson,
                                 self.youngs_modulus, self.poisson)

    def e_star_rigid_tip(self) -> float:
        """E* [Pa] of a rigid tip, E/(1 - nu^2): what VEDA's viscoelastic models use.

        References
        ----------
        Manual IV B 2 ("the tip is assumed to be rigid"); eq. 5 with E_tip -> infinity.
        """
        return self.youngs_modulus / (1.0 - self.poisson**2)

    def shear_modulus(self) -> float:
        """Shear modulus G = E / (2 (1 + nu)) [Pa] of the sample (manual IV A 3)."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson))


class ConicalTip(Strict):
    """A conical tip, characterised by its half opening angle.

    The angle is measured between the cone axis and its surface (VEDA's GUI "cone
    half-angle"; the manual's "interior" angle), so tan(theta) is in the numerator of
    the force (manual eq. 7, 14).
    """

    tip_half_angle: Quantity("deg", gt=0, lt=90) = quantity(
        "45 deg", "half opening angle theta of the cone (axis to surface)")


class VanDerWaalsAdhesion(Strict):
    """Saturated van der Waals attraction of DMT-type models (needs ``tip_radius``).

    References
    ----------
    Manual IV A 5, eq. 8 and section VIII "Auto calculate intermolecular distance":
    F_ad = H R / (6 a0^2); either a0 or F_ad may be given.
    """

    hamaker: Quantity("J", gt=0) = quantity("7.1e-20 J", "Hamaker constant H")
    intermolecular_distance: Optional[Quantity("nm", gt=0)] = quantity(
        None, "intermolecular distance a0 (give this or adhesion_force; neither: a0 = 0.164 nm)",
        json_schema_extra={"unit": "nm"})
    adhesion_force: Optional[Quantity("nN", gt=0)] = quantity(
        None, "van der Waals adhesion force F_ad = H R / (6 a0^2) (instead of a0)",
        json_schema_extra={"unit": "nN"})

    @model_validator(mode="after")
    def _one_of_a0_or_fad(self):
        if self.intermolecular_distance is not None and self.adhesion_force is not None:
            raise ValueError("give either intermolecular_distance or adhesion_force, not both")
        return self

    def a0(self) -> float:
        """Intermolecular distance a0 [m]; from F_ad = H R / (6 a0^2) when F_ad is given."""
        if self.adhesion_force is not None:
            return math.sqrt(self.hamaker * self.tip_radius / (6.0 * self.adhesion_force))
        if self.intermolecular_distance is not None:
            return self.intermolecular_distance
        return 0.164e-9

    def hr6(self) -> float:
        """The van der Waals constant H R / 6 [N m]."""
        return self.hamaker * self.tip_radius / 6.0


class IncompressibleLayer(Strict):
    """Young's modulus of an incompressible (nu = 0.5) sample indented by a rigid tip.

    References
    ----------
    Manual IV A 9 (Dimitriadis et al., Gavara & Chadwick).
    """

    youngs_modulus: Quantity("GPa", gt=0) = quantity(
        "1 GPa", "Young's modulus E of the (incompressible) sample layer")


class LayerThickness(Strict):
    """Thickness of a thin sample layer (membrane, cell) on a rigid substrate."""

    thickness: Quantity("nm", gt=0) = quantity("6 nm", "thickness h of the sample layer")
