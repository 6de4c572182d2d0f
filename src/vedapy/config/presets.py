"""Named samples: VEDA's material presets, as a ``[sample]`` table to start from.

``[sample] preset = "si-mica-air"`` fills in every key the preset holds; keys given beside
it override the preset's (``preset = "si-mica-air"`` with ``youngs_modulus = "30 GPa"``: the
same tip and adhesion on a softer sample). The values are those of VEDA's preset files
(its Rappture ``examples/si_mica_air.xml``, ``si_mica_dei_water.xml``, ``siN_air_mica.xml``,
as run in ../shared/veda-reference); VEDA's DMT option "enter adhesion force and Hamaker
constant, autocalculate intermolecular distance" is vedapy's ``adhesion_force`` with
``hamaker`` (a0 = sqrt(H R / (6 F_ad)), manual IV A 5).
"""
from __future__ import annotations

from ..registry import did_you_mean
from .errors import ConfigError, show_value

__all__ = ["PRESETS", "apply_preset"]

_SI_TIP = {"tip_radius": "10 nm", "tip_youngs_modulus": "130 GPa", "tip_poisson": 0.3}
_MICA = {"youngs_modulus": "60 GPa", "poisson": 0.3}

PRESETS = {
    "si-mica-air": {
        "title": "Si tip on mica in dry air (DMT)",
        "sample": {"model": "dmt", **_SI_TIP, **_MICA, "adhesion_force": "1.4167 nN",
                   "hamaker": "12.63e-20 J"},
    },
    "si-mica-water": {
        "title": "Si tip on mica in deionised water (DMT + DLVO; the double layer of VEDA's "
                 "defaults: Debye length 1 nm, dielectric constant 80, charge densities "
                 "-0.0025 and -0.032 C/m^2)",
        "sample": {"model": "dmt-dlvo", **_SI_TIP, **_MICA, "adhesion_force": "1.4167 nN",
                   "hamaker": "3.48e-20 J", "debye_length": "0.001 um",
                   "dielectric_constant": 80, "tip_charge_density": "-0.0025 C/m^2",
                   "sample_charge_density": "-0.032 C/m^2"},
    },
    "sin-mica-air": {
        "title": "SiN tip on mica in dry air (DMT)",
        "sample": {"model": "dmt", **_SI_TIP, **_MICA, "adhesion_force": "10 nN",
                   "hamaker": "12.79e-20 J"},
    },
}


def apply_preset(raw: dict, prefix: str = "sample") -> dict:
    """The table with its ``preset`` (if any) filled in: the preset's keys, then the
    table's own. A ``model`` beside the preset must be the preset's (the preset's
    parameters belong to its model)."""
    if "preset" not in raw:
        return raw
    raw = dict(raw)
    name = raw.pop("preset")
    if not isinstance(name, str) or name not in PRESETS:
        raise ConfigError(f"{prefix}.preset = {show_value(name)} is not a known preset"
                          f"{did_you_mean(str(name), list(PRESETS))}; known: {', '.join(PRESETS)}")
    preset = PRESETS[name]["sample"]
    model = raw.get("model", preset["model"])
    if model != preset["model"]:
        raise ConfigError(f"{prefix}.model = {show_value(model)} with {prefix}.preset = {name!r}, "
                          f"a {preset['model']!r} sample: remove {prefix}.model, or the preset")
    return {**preset, **raw}
