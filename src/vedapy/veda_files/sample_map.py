"""VEDA's tip-sample tab (phase ``ts``, or a scan feature's ``feature.fp``) as a vedapy
``[sample]`` table.

VEDA's model numbers (``fts_model``, docs/veda-algorithms.md 4) and viscoelastic choices
(``VEchoiceHertz``, ``VEchoiceLinear``, 4.4) map onto vedapy's registered models
(``vedapy models``); the DMT calculation options (``CalcADMT``, 4.2) onto the pair of
Hamaker constant and a0 or adhesion force vedapy's DMT takes.
"""
from __future__ import annotations

from .source import Source, fmt

__all__ = ["map_sample", "MODEL_NAMES"]

# fts_model -> (vedapy model for a paraboloid tip, for a conical tip (TipShape 2) or None)
MODEL_NAMES = {
    "1": ("linear", None), "2": ("hertz", "hertz-cone"), "3": ("dmt", None), "4": ("dmt-dlvo", None),
    "5": ("chadwick", None), "6": ("linear-attractive", None), "7": ("jkr", None), "8": ("morse", None),
    "9": ("lennard-jones", None), "10": ("electrostatic-xu", None), "13": ("electrostatic-gil", None),
    "16": ("magnetic-dipole", None), "18": ("attard", None), "19": ("hertz-bottom-effect", "cone-bottom-effect"),
    "20": ("attard", None),
}
_NO_MODEL = {
    "11": "VEDA's custom force table (custom_filename): vedapy's custom-table model reads a CSV "
          "with columns 'gap [nm]' and 'force [nN]'; convert the file and set sample.model = "
          "'custom-table', sample.table = 'file.csv'",
    "14": "VEDA's non-conservative electrostatics (model 14) has no vedapy model yet",
    "17": "VEDA's custom MD-fit model (model 17, unpublished) has no vedapy model",
}
_TIP = ("Rtip", "Etip", "Poisson_tip", "angle_tip")     # the tip: always the ts tab's
_VISCO_MODELS = ("hertz", "dmt", "dmt-dlvo", "hertz-cone")       # VEchoiceHertz applies
_CONE_HALF_ANGLE = "deg"


def map_sample(src: Source, prefix: str, where: str) -> dict | None:
    """The ``[sample]`` table of the tip-sample inputs under `prefix` (``"ts."`` or
    ``"feature.fp."``); `where` names the vedapy table for the record (``sample``,
    ``feature.sample``). None when the model has no vedapy counterpart (recorded)."""
    P = prefix

    def q(name, unit, key, table, shown_unit=None):
        """table[key] = VEDA's `name` as a quantity string in its GUI unit; the tip's
        inputs are the tip-sample tab's (a scan feature's material has none of its own)."""
        full = ("ts." if name in _TIP else P) + name
        v = src.num(full, unit)
        table[key] = f"{fmt(v)} {shown_unit or unit}".strip() if (shown_unit or unit) else v
        src.maps(full, f"{where}.{key}")
        return v

    code = src.choice(P + "fts_model")
    if code in _NO_MODEL:
        src.cannot(P + "fts_model", _NO_MODEL[code])
        return None
    if code not in MODEL_NAMES:
        src.cannot(P + "fts_model", f"VEDA's tip-sample model number {code} is not one vedapy knows")
        return None
    cone = src.choice("ts.TipShape") == "2"
    name, cone_name = MODEL_NAMES[code]
    if cone and cone_name is None and code not in ("1", "6", "7", "5"):
        src.cannot("ts.TipShape", f"a conical tip with VEDA's model {code} ({name}): vedapy's "
                   f"{name} model takes a spherical tip only (conical: hertz-cone, cone-bottom-effect)")
        return None
    if cone and cone_name:
        name = cone_name
    src.maps(P + "fts_model", f"{where}.model")
    s = {"model": name}

    tip_radius = name not in ("linear", "linear-attractive", "hertz-cone", "cone-bottom-effect")
    if tip_radius:
        q("Rtip", "nm", "tip_radius", s)
    if cone:
        q("angle_tip", "deg", "tip_half_angle", s)
        src.maps("ts.TipShape", f"{where}.model")
    else:
        src.inactive("ts.TipShape")
    if name in ("hertz", "hertz-cone", "dmt", "dmt-dlvo", "jkr", "chadwick"):
        q("Etip", "GPa", "tip_youngs_modulus", s)
        q("Poisson_tip", "", "tip_poisson", s)
    if name in ("hertz", "hertz-cone", "dmt", "dmt-dlvo", "jkr", "chadwick", "hertz-bottom-effect",
                "cone-bottom-effect", "attard"):
        if name != "attard":
            q("Esample", "GPa", "youngs_modulus", s)
        if name not in ("hertz-bottom-effect", "cone-bottom-effect"):
            q("Poisson_sample", "", "poisson", s)
    if name in ("linear", "linear-attractive"):
        q("kts_R", "N/m", "stiffness", s)
    if name == "linear-attractive":
        q("kts_A", "N/m", "attractive_gradient", s)
        q("Fadhesion", "nN", "adhesion_force", s)
    if name == "jkr":
        q("Fadhesion", "nN", "adhesion_force", s)
    if name in ("dmt", "dmt-dlvo"):
        _dmt_adhesion(src, P, where, s, q)
    if name == "dmt-dlvo":
        q("KD", "um", "debye_length", s)
        q("epsilon", "", "dielectric_constant", s)
        q("sigmat", "C/m^2", "tip_charge_density", s)
        q("sigmas", "C/m^2", "sample_charge_density", s)
    if name in ("chadwick", "hertz-bottom-effect", "cone-bottom-effect"):
        q("hs", "nm", "thickness", s)
    if name in ("morse", "lennard-jones", "electrostatic-gil", "attard"):
        q("A_hamaker", "J", "hamaker", s)
    if name == "morse":
        q("MorseRc", "nm", "equilibrium_position", s)
        q("MorseLambda", "nm", "range", s)
        q("MorseU0", "J", "depth", s)
    if name == "lennard-jones":
        q("LJ_r0", "nm", "equilibrium_position", s)
        q("LJ_E0", "J", "binding_energy", s)
    if name in ("electrostatic-xu", "electrostatic-gil"):
        q("epsilon", "", "dielectric_constant", s)
        q("es.surface_pot", "V", "surface_potential", s)
        q("es.dc_bias_voltage", "V", "dc_bias_voltage", s)
        q("es.ac_bias_voltage", "V", "ac_bias_voltage", s)
        q("es.bias_freq", "kHz", "bias_frequency", s)
    if name == "electrostatic-gil":
        q("es.es_l", "um", "cantilever_length", s)
        q("es.es_w", "um", "cantilever_width", s)
        q("es.es_h", "um", "tip_height", s)
        q("es.theta_lever", "deg", "cantilever_angle", s)
        q("es.theta_tip", "deg", "cone_opening_angle", s)
    if name == "magnetic-dipole":
        q("md.mom_sample", "A*m^2", "sample_magnetic_moment", s)
        q("md.mom_tip", "A*m^2", "tip_magnetic_moment", s)
        q("md.mag_dia", "nm", "particle_magnetic_diameter", s)
        q("md.mag_delta", "nm", "nonmagnetic_layer_thickness", s)
    if name == "attard":
        _attard(src, P, where, s, q, code)
    if name in _VISCO_MODELS:
        _hertz_viscoelastic(src, P, where, s, cone)
    elif name in ("linear",):
        _linear_viscoelastic(src, P, where, s)
    _additive(src, P, where, s, name)
    return s


def _dmt_adhesion(src, P, where, s, q):
    """CalcADMT (docs/veda-algorithms.md 4.2): 1 F_ad with a0 = 0.2 nm, 2 F_ad and a0
    (H = 6 F_ad a0^2 / R), 3 F_ad and H, 4 H and a0."""
    option = src.choice(P + "CalcADMT")
    src.maps(P + "CalcADMT", f"{where}.hamaker / adhesion_force / intermolecular_distance")
    if option in ("1", "2"):
        f_ad = src.num(P + "Fadhesion", "nN") * 1e-9
        a0 = 0.2 if option == "1" else src.num(P + "aDMT", "nm")
        radius = src.num("ts.Rtip", "nm") * 1e-9
        s["hamaker"] = f"{fmt(6 * f_ad * (a0 * 1e-9) ** 2 / radius)} J"   # H = 6 F_ad a0^2 / R
        s["intermolecular_distance"] = f"{fmt(a0)} nm"
        src.maps(P + "Fadhesion", f"{where}.hamaker (H = 6 F_ad a0^2 / R)")
        if option == "2":
            src.maps(P + "aDMT", f"{where}.intermolecular_distance")
        src.notes.append(f"{where}: VEDA's DMT option {option} (adhesion force given"
                         f"{', a0 = 0.2 nm' if option == '1' else ' with a0'}): hamaker = 6 F_ad a0^2 / R")
    elif option == "3":
        q("A_hamaker", "J", "hamaker", s)
        q("Fadhesion", "nN", "adhesion_force", s)
    elif option == "4":
        q("A_hamaker", "J", "hamaker", s)
        q("aDMT", "nm", "intermolecular_distance", s)
    else:
        src.cannot(P + "CalcADMT", f"VEDA's DMT calculation option {option} is not one of 1-4")


def _attard(src, P, where, s, q, code):
    q("LJ_r0", "nm", "equilibrium_distance", s)
    n = src.integer(P + "nc.N_attard_spatial")
    s["points"] = n
    src.maps(P + "nc.N_attard_spatial", f"{where}.points")
    m = src.integer(P + "nc.N_attard_fourier")
    # 18 (Bahram's Fourier solve) and 20 (least squares) both reduce to M cosine modes
    s["fourier_terms"] = m
    src.maps(P + "nc.N_attard_fourier", f"{where}.fourier_terms")
    s["radial_extent"] = src.num(P + "nc.attard_radial_extent")
    src.maps(P + "nc.attard_radial_extent", f"{where}.radial_extent")
    q("nc.attard_start", "nm", "start_distance", s)
    q("nc.attard_stop", "nm", "stop_distance", s)
    if code == "18":
        src.notes.append(f"{where}: VEDA's Attard model 18 (Bahram's Fourier solve) imported as "
                         "vedapy's attard model, the same reduced solve as VEDA's model 20")
    poisson = src.num(P + "Poisson_sample")
    shear = src.choice(P + "nc.VEAttard.modulus_type") == "2"
    src.maps(P + "nc.VEAttard.modulus_type", f"{where} (moduli as Young's moduli)")
    to_young = 2 * (1 + poisson) if shear else 1.0      # E = 2 (1 + nu) G

    def modulus(name):
        src.maps(P + name, where)
        return src.num(P + name, "GPa") * to_young

    option = src.choice(P + "nc.VEAttard.VEChoiceAttard")
    src.maps(P + "nc.VEAttard.VEChoiceAttard", f"{where}.viscoelastic")
    if option == "7":       # E0, E_inf, tau
        s["youngs_modulus"] = f"{fmt(modulus('nc.VEAttard.threeelm_e0'))} GPa"
        s["viscoelastic"] = {"model": "three-element",
                             "relaxed_modulus": f"{fmt(modulus('nc.VEAttard.threeelm_einf'))} GPa",
                             "relaxation_time": f"{fmt(src.num(P + 'nc.VEAttard.threeelm_tau_stress', 's'))} s"}
        src.maps(P + "nc.VEAttard.threeelm_tau_stress", f"{where}.viscoelastic.relaxation_time")
    elif option == "5":     # E1, E2, eta
        s["youngs_modulus"] = f"{fmt(modulus('nc.VEAttard.threeelm_e1'))} GPa"
        s["viscoelastic"] = {"model": "three-element",
                             "modulus_2": f"{fmt(modulus('nc.VEAttard.threeelm_e2'))} GPa",
                             "viscosity": f"{fmt(src.num(P + 'nc.VEAttard.etasampleHertz', 'Pa*s'))} Pa s"}
        src.maps(P + "nc.VEAttard.etasampleHertz", f"{where}.viscoelastic.viscosity")
    else:
        src.cannot(P + "nc.VEAttard.VEChoiceAttard", f"VEDA's Attard viscoelastic option {option}: "
                   "vedapy's attard model takes the three-element forms (5: E1, E2, eta; 7: E0, E_inf, tau)")


def _hertz_viscoelastic(src, P, where, s, cone):
    """VEchoiceHertz (docs/veda-algorithms.md 4.4, the table 'VEDA's choices in vedapy')."""
    option = src.choice(P + "nc.VEchoiceHertz")
    src.inactive(P + "nc.VEchoiceLinear")
    if option == "1":
        src.maps(P + "nc.VEchoiceHertz", f"{where} (elastic: no viscoelastic key)")
        return
    src.maps(P + "nc.VEchoiceHertz", f"{where}.viscoelastic")
    poisson = src.num(P + "Poisson_sample")
    shear = src.choice(P + "nc.VEHertz.modulus_type") == "2"
    src.maps(P + "nc.VEHertz.modulus_type", f"{where} (moduli as Young's moduli)")
    to_young = 2 * (1 + poisson) if shear else 1.0
    if shear:
        e = src.num(P + "Esample", "GPa") * to_young
        s["youngs_modulus"] = f"{fmt(e)} GPa"
        src.notes.append(f"{where}: VEDA's moduli were entered as shear moduli G (modulus_type 2); "
                         "written as Young's moduli E = 2 (1 + nu) G")
    eta = lambda: f"{fmt(src.num(P + 'nc.VEHertz.etasampleHertz', 'Pa*s'))} Pa s"  # noqa: E731
    if option in ("2", "4"):
        if cone and option == "2":
            src.cannot(P + "nc.VEchoiceHertz", "Kelvin-Voigt with a conical tip: VEDA stops ('not "
                       "implemented'); vedapy's hertz-cone takes maxwell, three-element or prony")
            return
        ve = {"model": "kelvin-voigt", "viscosity": eta()}
        if option == "4":
            ve["form"] = "ad-hoc"
        if shear and option == "2":
            src.notes.append(f"{where}: VEDA's Kelvin-Voigt with shear-modulus input computes its "
                             "unloading G from the entered number as if it were E (a VEDA quirk, "
                             "docs/veda-algorithms.md 4.4); vedapy uses G of the Young's modulus written")
    elif option == "3":
        ve = {"model": "maxwell", "viscosity": eta()}
    elif option == "5":
        ve = {"model": "three-element",
              "modulus_2": f"{fmt(src.num(P + 'nc.VEHertz.threeelm_e2', 'GPa') * to_young)} GPa",
              "viscosity": eta()}
        src.maps(P + "nc.VEHertz.threeelm_e2", f"{where}.viscoelastic.modulus_2")
    elif option == "6":
        n = src.integer(P + "nc.VEHertz.gen_max_N")
        moduli = src.numlist(P + "nc.VEHertz.gen_max_E", "GPa")
        taus = src.numlist(P + "nc.VEHertz.gen_max_tau", "s")
        if len(moduli) < n or len(taus) < n:
            src.cannot(P + "nc.VEHertz.gen_max_N", f"{n} Maxwell elements but {len(moduli)} moduli "
                       f"and {len(taus)} relaxation times given")
            return
        ve = {"model": "prony", "moduli": [f"{fmt(m * to_young)} GPa" for m in moduli[:n]],
              "relaxation_times": [f"{fmt(t)} s" for t in taus[:n]]}
        for k in ("gen_max_N", "gen_max_E", "gen_max_tau"):
            src.maps(P + "nc.VEHertz." + k, f"{where}.viscoelastic")
    else:
        src.cannot(P + "nc.VEchoiceHertz", f"VEDA's viscoelastic option {option} is not one of 1-6")
        return
    if "viscosity" in ve:
        src.maps(P + "nc.VEHertz.etasampleHertz", f"{where}.viscoelastic.viscosity")
    s["viscoelastic"] = ve


def _linear_viscoelastic(src, P, where, s):
    option = src.choice(P + "nc.VEchoiceLinear")
    src.inactive(P + "nc.VEchoiceHertz")
    if option == "1":
        src.maps(P + "nc.VEchoiceLinear", f"{where} (elastic)")
        return
    src.maps(P + "nc.VEchoiceLinear", f"{where}.viscoelastic")
    damping = f"{fmt(src.num(P + 'nc.etasampleLin', 'N*s/m'))} N s/m"
    src.maps(P + "nc.etasampleLin", f"{where}.viscoelastic.damping")
    if option in ("2", "4"):
        ve = {"model": "kelvin-voigt", "damping": damping}
        if option == "4":
            ve["form"] = "ad-hoc"
    elif option == "3":
        ve = {"model": "maxwell", "damping": damping}
    elif option == "5":
        ve = {"model": "three-element", "stiffness2": f"{fmt(src.num(P + 'nc.k2Lin', 'N/m'))} N/m",
              "damping": damping}
        src.maps(P + "nc.k2Lin", f"{where}.viscoelastic.stiffness2")
    else:
        src.cannot(P + "nc.VEchoiceLinear", f"VEDA's linear viscoelastic option {option} is not one of 1-5")
        return
    s["viscoelastic"] = ve


def _additive(src, P, where, s, model):
    """The forces VEDA adds to any model (4.3 solvation, 4.4 squeeze film and dashpot,
    4.5 capillary, WLC, surface-energy hysteresis) as vedapy's additive-force tables."""
    def on(name):
        return src.flag(P + name)

    def q(name, unit, key, table):
        full = ("ts." if name in _TIP else P) + name
        v = src.num(full, unit)
        table[key] = f"{fmt(v)} {unit}".strip() if unit else v
        src.maps(full, f"{where}.{key}")

    if on("nc.WantHYST"):
        if model in ("jkr", "dmt-dlvo", "morse", "lennard-jones"):
            src.cannot(P + "nc.WantHYST", f"VEDA switches capillary forces off with model {model}")
        else:
            t = {}
            q("nc.D_0", "nm", "critical_gap", t)
            q("nc.deltaE", "eV", "energy", t)
            s["capillary"] = t
            src.maps(P + "nc.WantHYST", f"{where}.capillary")
    if on("WantWLC"):
        t = {}
        q("wlc.wlc_L0", "nm", "contour_length", t)
        q("wlc.wlc_Lp", "nm", "persistence_length", t)
        q("wlc.wlc_Fr", "nN", "rupture_force", t)
        q("temperature", "K", "temperature", t)
        s["wlc"] = t
        src.maps(P + "WantWLC", f"{where}.wlc")
    if on("solvation.WantOscillatory"):
        t = {}
        q("solvation.rtip_solv", "nm", "solvation_tip_radius", t)
        t["continuous_gradient"] = src.flag(P + "solvation.cont_grad")
        q("solvation.sigma_solvation", "nm", "sigma", t)
        q("solvation.rho_solvation", "1/m^3", "density", t)
        q("temperature", "K", "temperature", t)
        s["solvation"] = t
        src.maps(P + "solvation.WantOscillatory", f"{where}.solvation")
    if on("solvation.WantHydration"):
        t = {}
        q("solvation.rtip_solv", "nm", "solvation_tip_radius", t)
        t["continuous_gradient"] = src.flag(P + "solvation.cont_grad")
        q("solvation.lambda_solvation", "nm", "decay_length", t)
        q("solvation.p_h", "Pa", "scaling", t)
        s["hydration"] = t
        src.maps(P + "solvation.WantHydration", f"{where}.hydration")
    if src.present(P + "solvation.Want_hysteretic_hydration") and on("solvation.Want_hysteretic_hydration"):
        src.cannot(P + "solvation.Want_hysteretic_hydration", "VEDA's hysteretic (Preisach) hydration "
                   "forces are unpublished/experimental; vedapy has no model of them")
    if on("solvation.Want_exp_dashpot"):
        t = {}
        q("solvation.exp_dashpot_scale", "kg/s", "scale", t)
        q("solvation.exp_dashpot_decay", "nm", "decay_length", t)
        s["solvation-damping"] = t
        src.maps(P + "solvation.Want_exp_dashpot", f"{where}.solvation-damping")
    if on("nc.WantTipSqueeze"):
        t = {}
        q("nc.etaliquid", "Pa*s", "viscosity", t)
        t["viscosity"] = t["viscosity"].replace("Pa*s", "Pa s")
        q("Rtip", "nm", "tip_radius", t)
        s["squeeze-film"] = t
        src.maps(P + "nc.WantTipSqueeze", f"{where}.squeeze-film")
    if src.present(P + "nc.WantSurfHyst") and on("nc.WantSurfHyst"):
        if model == "dmt":
            s["model"] = "dmt-seh"
            v = src.num(P + "nc.SurfHystGamma", "J/m^2")
            s["surface_energy_change"] = f"{fmt(v)} J/m^2"
            src.maps(P + "nc.SurfHystGamma", f"{where}.surface_energy_change")
            src.maps(P + "nc.WantSurfHyst", f"{where}.model = 'dmt-seh'")
            if "viscoelastic" in s:
                src.cannot(P + "nc.WantSurfHyst", "surface-energy hysteresis with a viscoelastic "
                           "DMT sample: vedapy's dmt-seh model is elastic")
        else:
            src.cannot(P + "nc.WantSurfHyst", f"surface-energy hysteresis is VEDA's DMT-only option "
                       f"(model here: {model})")
