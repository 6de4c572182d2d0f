"""The VEDA tools' defaults: what VEDA 2.2's GUI sends for an input its file is silent on.

Values as VEDA writes them (GUI units, "yes"/"no", choice values), by tool (the rappture folder
name) and input name (ids joined by dots; ``:kind`` where two inputs share a name). Facts taken
from the tool definitions' defaults as VEDA's reference runs of the manual's examples recorded them
("tool_default"), the tip-sample and simulation tabs being shared fragments
of every tool (docs/veda-algorithms.md 6.2-6.3), and docs/veda-algorithms.md 6.1 for the
operating conditions the runs always set. An input with no entry here and none in the file
stops the import with a message naming it.
"""

# the tip-sample tab's defaults where every tool has the same (a fragment VEDA's tools share)
_TIP_SAMPLE = {
    'ts.KD': '0.001', 'ts.LJ_E0': '4.806e-19', 'ts.LJ_r0': '.3', 'ts.MorseLambda': '.12',
    'ts.MorseRc': '.2357', 'ts.MorseU0': '3.641e-19', 'ts.TipShape': '1', 'ts.WantWLC': 'no',
    'ts.aDMT': '0.2', 'ts.angle_tip': '45', 'ts.custom_filename': 'fts.txt', 'ts.epsilon': '80',
    'ts.es.ac_bias_voltage': '0', 'ts.es.bias_freq': '5', 'ts.es.dc_bias_voltage': '5',
    'ts.es.es_h': '10', 'ts.es.es_l': '100', 'ts.es.es_w': '30', 'ts.es.surface_pot': '0',
    'ts.es.theta_lever': '10', 'ts.es.theta_tip': '10', 'ts.hs': '6', 'ts.kts_A': '10',
    'ts.kts_R': '10', 'ts.md.mag_delta': '1', 'ts.md.mag_dia': '10', 'ts.md.mom_sample': '8e-20',
    'ts.md.mom_tip': '5e-17', 'ts.nc.D_0': '0.6', 'ts.nc.N_attard_fourier': '10',
    'ts.nc.N_attard_spatial': '200', 'ts.nc.SurfHystGamma': '20e-3',
    'ts.nc.VEAttard.VEChoiceAttard': '7', 'ts.nc.VEAttard.etasampleHertz': '1',
    'ts.nc.VEAttard.modulus_type': '2', 'ts.nc.VEAttard.threeelm_e0': '1',
    'ts.nc.VEAttard.threeelm_e1': '1', 'ts.nc.VEAttard.threeelm_e2': '1',
    'ts.nc.VEAttard.threeelm_einf': '0.7', 'ts.nc.VEAttard.threeelm_tau_stress': '1e-6',
    'ts.nc.VEHertz.etasampleHertz': '1', 'ts.nc.VEHertz.gen_max_E': '1',
    'ts.nc.VEHertz.gen_max_N': '3', 'ts.nc.VEHertz.gen_max_tau': '1',
    'ts.nc.VEHertz.modulus_type': '2', 'ts.nc.VEHertz.threeelm_e2': '1',
    'ts.nc.VEchoiceHertz': '1', 'ts.nc.VEchoiceLinear': '1', 'ts.nc.WantSurfHyst': 'no',
    'ts.nc.WantTipSqueeze': 'no', 'ts.nc.attard_radial_extent': '2', 'ts.nc.attard_start': '4',
    'ts.nc.attard_stop': '4', 'ts.nc.deltaE': '5', 'ts.nc.etaliquid': '1e-5',
    'ts.nc.etasampleLin': '1e-6', 'ts.nc.k2Lin': '0', 'ts.sigmas': '-0.032',
    'ts.sigmat': '-0.0025', 'ts.solvation.App_decay': '0.25', 'ts.solvation.Ret_decay': '0.125',
    'ts.solvation.WantHydration': 'of', 'ts.solvation.WantOscillatory': 'no',
    'ts.solvation.Want_exp_dashpot': 'no', 'ts.solvation.Want_hysteretic_hydration': 'no',
    'ts.solvation.app_scaling': '5', 'ts.solvation.cont_grad': 'no',
    'ts.solvation.cutoff_dist': '1.5', 'ts.solvation.exp_dashpot_decay': '0.25',
    'ts.solvation.exp_dashpot_scale': '1e-5', 'ts.solvation.lambda_solvation': '2.45e-1',
    'ts.solvation.nside': '50', 'ts.solvation.p_h': '2e7',
    'ts.solvation.rho_solvation': '3.33e28', 'ts.solvation.rtip_solv': '10',
    'ts.solvation.sigma_solvation': '2.56e-1', 'ts.temperature': '300', 'ts.wlc.wlc_Fr': '10',
    'ts.wlc.wlc_L0': '1', 'ts.wlc.wlc_Lp': '1',
}

# the simulation tab's defaults shared by the tools that have them
_SIMULATION = {
    'sim.NHH1': '7,9', 'sim.WantHH': 'no', 'sim.Want_ContTrans': 'no', 'sim.numHH': '2',
    'sim.numincycle:choice': '750', 'sim.numincycle:integer': '1000',
    'sim.openmp_num_threads': '4', 'sim.plotpnts': '1000', 'sim.plots.Want_A2': 'yes',
    'sim.plots.Want_AZ': 'yes', 'sim.plots.Want_CT': 'yes', 'sim.plots.Want_ED': 'yes',
    'sim.plots.Want_EP': 'no', 'sim.plots.Want_E_Anc': 'no', 'sim.plots.Want_ForceFourier': 'no',
    'sim.plots.Want_Fourier': 'yes', 'sim.plots.Want_I': 'yes', 'sim.plots.Want_MF': 'yes',
    'sim.plots.Want_P1': 'yes', 'sim.plots.Want_P2': 'yes', 'sim.plots.Want_PF': 'yes',
    'sim.plots.Want_RMS': 'no', 'sim.plots.Want_ev': 'yes', 'sim.plots.Want_virial': 'yes',
    'sim.poinc.Want_Impact': 'no', 'sim.poinc.Want_Strob': 'no',
    'sim.timehist.Ahist1': '0.95,0.9,0.5', 'sim.timehist.Nhist': '5',
    'sim.timehist.Want_TH_acceleration': 'no', 'sim.timehist.Want_TH_force_gap': 'no',
    'sim.timehist.Want_TH_obs_defl': 'yes', 'sim.timehist.Wanthist': 'no',
    'sim.timehist.Wanthist_byA': 'yes', 'sim.timehist.do_fft': 'no', 'sim.timehist.numHist': '3',
    'sim.xchoice': '2',
}

# the scanning tools' shared defaults: the feature's own material's options (VEDA's
# feature.fp inputs) and the Z feedback
_SCAN = {
    'feature.fp.nc.N_attard_fourier': '10', 'feature.fp.nc.N_attard_spatial': '200',
    'feature.fp.nc.SurfHystGamma': '20e-3', 'feature.fp.nc.VEAttard.VEChoiceAttard': '7',
    'feature.fp.nc.VEAttard.etasampleHertz': '1', 'feature.fp.nc.VEAttard.modulus_type': '2',
    'feature.fp.nc.VEAttard.threeelm_e0': '1', 'feature.fp.nc.VEAttard.threeelm_e1': '1',
    'feature.fp.nc.VEAttard.threeelm_e2': '1', 'feature.fp.nc.VEAttard.threeelm_einf': '0.7',
    'feature.fp.nc.VEAttard.threeelm_tau_stress': '1e-6', 'feature.fp.nc.WantSurfHyst': 'no',
    'feature.fp.nc.attard_radial_extent': '2', 'feature.fp.nc.attard_start': '4',
    'feature.fp.nc.attard_stop': '4', 'feature.fp.solvation.App_decay': '0.25',
    'feature.fp.solvation.Ret_decay': '0.125',
    'feature.fp.solvation.Want_hysteretic_hydration': 'no',
    'feature.fp.solvation.app_scaling': '5', 'feature.fp.solvation.cutoff_dist': '1.5',
    'feature.fp.solvation.nside': '50', 'op.WantSampleExc': 'no', 'op.Z_feedback_choice': '1',
}

DEFAULTS = {
    'dac': {
        **_TIP_SAMPLE,
        **_SIMULATION,
        'op.Abase_direct': '0.1', 'op.Ainitial': '10', 'op.Ainitial2': '0', 'op.AprchS': '200',
        'op.Asp_f': '0', 'op.AutoCalcAlpha': 'yes', 'op.AutoCalcChi': 'yes',
        'op.AutoCalcOmega': 'yes', 'op.CalcInputK': 'no', 'op.Chi2_n': '3.47',
        'op.InputChi': 'yes', 'op.Keq1': '0.6', 'op.LockInOrder': '0', 'op.Quality1': '100',
        'op.WantSampleExc': 'no', 'op.Want_AutoCalcTC': 'no', 'op.Z0': '12', 'op.Zf': '0',
        'op.Zrange': '1', 'op.fexcite': '1', 'op.freqchoice': '1', 'op.gamma_drag': '0',
        'op.modulation_type': '1', 'op.mtip': '0', 'op.numModes': '1', 'op.omega1': '100',
        'op.omegad_string': '100', 'op.operating_mode': '1', 'op.want_Abase_direct': 'no',
        'op.want_Afluid': 'no', 'ts.fts_model': '3',
    },
    'adac': {
        **_TIP_SAMPLE,
        **_SIMULATION,
        'op.Ainitial': '10', 'op.Ainitial2': '1', 'op.AprchS': '20', 'op.Asp_f': '0',
        'op.AutoCalcOmega': 'no', 'op.B_input': '1,1,1', 'op.CalcInputK': 'no',
        'op.Chi2_n': '1,3.47', 'op.Keq1': '0.6,24', 'op.LockInOrder': '2', 'op.LockInTC': '2000',
        'op.Quality1': '2.0, 3.0', 'op.WantSampleExc': 'no', 'op.Want_AutoCalcTC': 'yes',
        'op.Z0': '12', 'op.Zf': '0', 'op.Zrange': '1', 'op.fexcite': '7', 'op.freqchoice': '1',
        'op.gamma_drag': '0', 'op.modulation_type': '1', 'op.mtip': '0', 'op.numModes': '2',
        'op.omega1': '10,71', 'op.omegad_string': '10', 'op.operating_mode': '1',
        'op.output_type': '1', 'op.want_custom_B': 'no', 'ts.fts_model': '2',
    },
    'scanbasic': {
        **_TIP_SAMPLE,
        **_SIMULATION,
        **_SCAN,
    },
    'scanning': {
        **_TIP_SAMPLE,
        **_SIMULATION,
        **_SCAN,
    },
    'amp_red_avg': {
        **_TIP_SAMPLE,
        **_SIMULATION,
        'op.WantSampleExc': 'no', 'op.omega1_omega2_rounding': '10',
        'op.omega2_omega1_ratio': '6.5', 'op.want_Afluid': 'no', 'op.want_custom_B': 'no',
        'op.want_nonideal_magnetic': 'no', 'sim.backwards_compat.debug_A2_nm': '',
        'sim.backwards_compat.debug_z_nm': '', 'sim.backwards_compat.iteration_method': '2',
        'sim.backwards_compat.ode_solver': '2',
    },
    'fmac': {
        **_TIP_SAMPLE,
        **_SIMULATION,
        'fm.Want_NormFreqShift': 'yes', 'op.B_input': '1,1,1', 'op.WantSampleExc': 'no',
        'op.cant_len': '225', 'op.cant_width': '30', 'op.efficiency_slope': '-2',
        'op.fluid_eta': '1e-3', 'op.fluid_rho': '998', 'op.phase_slope': '1',
        'op.want_custom_B': 'no', 'op.want_nonideal_magnetic': 'no',
    },
    'fzcurves_new': {
        **_TIP_SAMPLE,
        **_SIMULATION,
        'op.Ainitial': '1', 'op.AprchS': '200', 'op.AutoCalcOmega': 'no', 'op.CalcInputK': 'no',
        'op.Chi2_n': '1,3.47', 'op.CurveRate': '2', 'op.Keq1': '0.6,24', 'op.LockInOrder': '0',
        'op.PiezoReverseTime_pct': '1', 'op.Quality1': '33', 'op.Want_AutoCalcTC': 'no',
        'op.Z0': '6', 'op.Zf': '-1', 'op.Zrange': '2', 'op.fexcite': '3', 'op.fzshape': '1',
        'op.gamma_drag': '3.77e-6', 'op.jumpDeflLim': '10', 'op.mtip': '0', 'op.numModes': '1',
        'op.omega1': '44', 'op.omegad_string': '44', 'op.operating_mode': '4',
        'op.output_type': '1', 'sim.plots.Want_FzEig': 'yes', 'ts.fts_model': '3',
    },
    'forceViewer': {
        **_TIP_SAMPLE,
        **_SIMULATION,
        'op.Z0': '3', 'op.Zf': '-1', 'op.moving_avg_len': '1', 'op.plotpnts': '1000', 'op.t': '1',
        'op.vel_model': '1', 'ts.fts_model': '3',
    },
    'freqsweep': {
        **_TIP_SAMPLE,
        **_SIMULATION,
        'op.cant_len': '225', 'op.cant_width': '30', 'op.fluid_eta': '1e-3',
        'op.fluid_rho': '998',
    },
    'peakforcebasic': {
        **_TIP_SAMPLE,
        **_SIMULATION,
        'op.AutoCalcChi': 'yes', 'sim.Transient_timeout': '0', 'sim.timehist.Want_FZ': 'no',
    },
    'scan_contact': {
        **_TIP_SAMPLE,
        **_SIMULATION,
        'feature.fp.nc.N_attard_fourier': '10', 'feature.fp.nc.N_attard_spatial': '200',
        'feature.fp.nc.SurfHystGamma': '20e-3', 'feature.fp.nc.VEAttard.VEChoiceAttard': '7',
        'feature.fp.nc.VEAttard.etasampleHertz': '1', 'feature.fp.nc.VEAttard.modulus_type': '2',
        'feature.fp.nc.VEAttard.threeelm_e0': '1', 'feature.fp.nc.VEAttard.threeelm_e1': '1',
        'feature.fp.nc.VEAttard.threeelm_e2': '1', 'feature.fp.nc.VEAttard.threeelm_einf': '0.7',
        'feature.fp.nc.VEAttard.threeelm_tau_stress': '1e-6', 'feature.fp.nc.WantSurfHyst': 'no',
        'feature.fp.nc.attard_radial_extent': '2', 'feature.fp.nc.attard_start': '4',
        'feature.fp.nc.attard_stop': '4', 'feature.fp.solvation.App_decay': '0.25',
        'feature.fp.solvation.Ret_decay': '0.125',
        'feature.fp.solvation.Want_hysteretic_hydration': 'no',
        'feature.fp.solvation.app_scaling': '5', 'feature.fp.solvation.cutoff_dist': '1.5',
        'feature.fp.solvation.nside': '50', 'op.Z_feedback_choice': '4',
    },
}

# The modulus-type choice of the Hertz-based viscoelastic options is shear (2) by default
# (docs/veda-algorithms.md 6.2); the reference runs always set it (their example files
# predate it and entered Young's moduli)
for _tool, _table in DEFAULTS.items():
    _table.setdefault("ts.nc.VEHertz.modulus_type", "2")
    if _tool in ("scanbasic", "scanning", "scan_contact", "peakforcebasic"):
        _table.setdefault("feature.fp.nc.VEHertz.modulus_type", "2")
