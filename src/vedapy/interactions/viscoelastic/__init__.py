"""Viscoelastic contact (manual IV B): the ``viscoelastic`` option and its kernels."""
from .options import KelvinVoigt, Maxwell, ThreeElement, ViscoelasticOption, check_viscoelastic  # noqa: F401
from .linear_sls import pack_linear_sls  # noqa: F401
from .kelvin_voigt import pack_hertz_kv, pack_linear_kv  # noqa: F401
