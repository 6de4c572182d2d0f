"""Viscoelastic contact (manual IV B): the ``viscoelastic`` option and its kernels."""
from .options import (KelvinVoigt, Maxwell, Prony, ThreeElement, ViscoelasticOption,  # noqa: F401
                      check_viscoelastic, relaxation_spectrum)
from .contact import RelaxingSample  # noqa: F401
from .kelvin_voigt import pack_hertz_kv, pack_linear_kv  # noqa: F401
