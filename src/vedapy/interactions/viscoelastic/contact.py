"""What a contact model with a relaxing ``viscoelastic`` option needs (Maxwell,
three-element, Prony): the spectrum in contact units, the packed parameters of the
method-of-dimensionality-reduction kernel (mdr.py), its internal states and the mesh's
depth limit. Mixed into ``linear``, ``hertz``, ``dmt`` and ``hertz-cone``; each host says
its tip profile (``tip_profile()``: None for linear contact)."""
from __future__ import annotations

import numpy as np

from .mdr import pack_mdr
from .options import RELAXING, mesh_indentation, relaxation_spectrum

__all__ = ["RelaxingSample"]

CLOCK_SCALE = 1e-6      # [s] typical size of the clock state (its error is zero anyway)
LOWPASS_SCALE = 1e-9    # [m] typical size of the low-passed indentations A_k


class RelaxingSample:
    """Mixin: the relaxing-sample side of a contact model's ``viscoelastic`` option."""

    def relaxing(self) -> bool:
        ve = getattr(self, "viscoelastic", None)
        return ve is not None and ve.model in RELAXING

    def tip_profile(self):
        """(g(x), x(delta), default mesh depth [m]) of the MDR profile; None: linear contact."""
        return None

    def spectrum(self):
        """(E*_inf, [E*_k], [tau_k]): contact moduli E / (1 - nu^2) [Pa] (rigid tip, as
        VEDA), or stiffnesses [N/m] for linear contact."""
        ve = self.viscoelastic
        if self.tip_profile() is None:
            return relaxation_spectrum(ve, self.stiffness)
        if ve.model == "prony" and ve.modulus_relaxed is not None and \
                "youngs_modulus" in self.model_fields_set:
            raise ValueError("viscoelastic: prony takes the relaxed modulus E_inf either as "
                             "youngs_modulus or as modulus_relaxed, not both")
        e_inf, arms, times = relaxation_spectrum(ve, self.youngs_modulus, self.poisson)
        c = 1.0 / (1.0 - self.poisson**2)
        return e_inf * c, [e * c for e in arms], times

    def check_relaxing(self) -> None:
        """Errors of the spectrum (a relaxed modulus above the instantaneous one, E_inf
        given twice) at validation, not at packing."""
        if self.relaxing():
            self.spectrum()

    def pack_relaxing(self, a0: float = 0.0, hr6: float = 0.0) -> np.ndarray:
        e_inf, arms, times = self.spectrum()
        profile = self.tip_profile()
        ve = self.viscoelastic
        per_contact = ve.history == "per-contact"
        if profile is None:
            return pack_mdr(e_inf, arms, times, per_contact=per_contact)
        g, x_of_delta, depth = profile
        return pack_mdr(e_inf, arms, times, g, x_of_delta(mesh_indentation(ve, depth)),
                        ve.elements, a0=a0, hr6=hr6, per_contact=per_contact)

    def max_indentation(self):
        """Deepest indentation [m] the mesh covers (None: no limit of the model's own)."""
        profile = self.tip_profile()
        if not self.relaxing() or profile is None:
            return None
        return mesh_indentation(self.viscoelastic, profile[2])

    # internal states: the indentation low-passed with each tau_k, and a clock (mdr.py)
    def n_aux(self) -> int:
        return len(self.spectrum()[2]) + 1 if self.relaxing() else 0

    def aux_initial(self):
        return [0.0] * self.n_aux()

    def aux_scales(self):
        n = self.n_aux()
        return [LOWPASS_SCALE] * (n - 1) + [CLOCK_SCALE] if n else []
