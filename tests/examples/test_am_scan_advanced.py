"""am-scan-advanced (manual III D 1) against VEDA's own curves for example 1 and the
manual's variants: single frequency and a feature of 5 GPa.

The manual's point: with a stiffer feature (5 GPa on 1 GPa), conventional tapping shows a
topography error and no first-mode phase contrast (no dissipation on either material);
bimodal, the second drive's phase and amplitude show the material clearly.

Four runs of about 7 s each (module-scoped). VEDA's noise is one realisation of gfortran's
RAND, vedapy's another at the same bandwidth (1020 values per cycle): the noise-free
quantities are compared in value over the substrate and over the feature's top, the
scatter statistically.

Tolerances. The Fourier observables and the forces are exact window integrals in both
programs. The lock-ins are read at a window's end (both programs), so they carry the
residual ripple of their low-pass at that instant, frozen because every window (5 drive-1
cycles = 32 drive-2 cycles) ends at the same phase of every component. For lock-in 2 that
ripple is dominated by the beats of the drive-1 harmonics nearest f2 (6 f1 = 300 kHz and
7 f1 = 350 kHz, 20 and 30 kHz away) with f2; VEDA's windows end at another phase of them
(its engage ends at any step, vedapy's at a whole drive cycle): lock-in 2 differs by up to
0.015 nm and 0.6 deg on the substrate, and their contrast over the 5 GPa feature by 0.017 nm
and 0.8 deg (the harmonics change with the material), while the exact Fourier contrast
agrees with VEDA's lock-in contrast within 0.005 nm and 0.2 deg.
"""
import numpy as np
import pytest

import vedapy
from tests.conftest import interp_on, veda_curve

NM = 1e9
VARIANTS = {
    "AMS_adv_Ex1": {},
    "AMS_adv_Ex1_bimodal_featE5": {"E": "5 GPa"},
    "AMS_adv_Ex1_single": {"single": True},
    "AMS_adv_Ex1_single_featE5": {"single": True, "E": "5 GPa"},
}


def config(single=False, E=None):
    cfg = vedapy.examples.load("am-scan-advanced/1")
    if single:              # the manual's "single frequency (conventional)": modes stay 2
        cfg["excitation"].update(frequency="50 kHz", free_amplitude="30 nm")
    if E is not None:
        cfg["feature"]["sample"]["youngs_modulus"] = E
    return cfg


@pytest.fixture(scope="module")
def runs():
    cache = {}

    def get(folder):
        if folder not in cache:
            cache[folder] = vedapy.run(config(**VARIANTS[folder]))
        return cache[folder]
    return get


def regions(x):
    """Substrate (2 nm away from the step's edges at 10 and 20 nm) and the step's top."""
    return ((x > 2) & (x < 8)) | ((x > 22) & (x < 28)), (x > 12) & (x < 18)


def means(x, y):
    sub, top = regions(x)
    return y[sub].mean(), y[top].mean()


# (VEDA curve, vedapy variable, scale, tolerance on the substrate's and the top's means)
CLEAN = [("Topog", "topography", NM, 0.005), ("LockinR", "lockin_amplitude", NM, 0.03),
         ("LockinPhase", "lockin_phase", 1.0, 0.1), ("MeanForce", "mean_force", NM, 2e-4),
         ("FPeakRep", "peak_force_repulsive", NM, 0.01), ("Indent", "indentation", NM, 1e-3),
         # (VEDA's contact time comes from its samples, 1020 per cycle: 0.0196 us apart)
         ("tcontact", "contact_time", 1e6, 0.01), ("NumImpact", "impacts", 1.0, 1e-3)]
BIMODAL = [("LockinAmp2", "lockin_amplitude_2", NM, 0.02), ("LockinPhase2", "lockin_phase_2", 1.0, 0.8)]


def mine_on_veda(ds, folder, name, var, scale):
    vx, vy = veda_curve(folder, name)
    m = interp_on(vx, ds.x.values * NM, ds[var].values * scale)
    if var == "lockin_phase_2":     # VEDA's lock-in 2 phase is not wrapped: (-90, 270] deg
        m = np.mod(m, 360.0)
    return vx, vy, m


@pytest.mark.parametrize("folder", list(VARIANTS))
def test_matches_veda(runs, folder):
    ds = runs(folder)
    curves = CLEAN + (BIMODAL if "single" not in folder else [])
    for name, var, scale, tol in curves:
        vx, vy, m = mine_on_veda(ds, folder, name, var, scale)
        for mine, veda, where in zip(means(vx, m), means(vx, vy), ("substrate", "top")):
            assert mine == pytest.approx(veda, abs=tol), (name, where)
    # the controller holds the first drive's lock-in, and so its Fourier amplitude, at Asp A0
    sub, top = regions(ds.x.values * NM)
    assert ds.amplitude.values[sub | top].mean() == pytest.approx(0.7 * 30e-9, rel=2e-4)
    assert ("amplitude_2" in ds) == ("single" not in folder)


def test_windows_hold_whole_periods_of_both_drives(runs):
    """VEDA's 5-cycle windows (5000 cycles / 1000 points) hold 32 periods of the 320 kHz
    drive: vedapy keeps them (no leakage)."""
    ds = runs("AMS_adv_Ex1")
    assert ds.attrs["cycles_per_point"] == 5 and ds.sizes["x"] == 1000
    assert ds.attrs["drive_2_periods_per_point"] == pytest.approx(32.0, abs=1e-9)
    assert ds.attrs["drive_2_leakage_periods"] == pytest.approx(0.0, abs=1e-9)


def test_second_mode_noise_scatter_is_veda_like(runs):
    """40 dB of noise at 1020 values per cycle through lock-in 2 (the same signal as lock-in
    1, demodulated at f2): its scatter on the substrate within a factor 2 of VEDA's."""
    ds = runs("AMS_adv_Ex1")
    for name, var, scale in (("LockinAmp2", "lockin_amplitude_2", NM), ("LockinPhase2", "lockin_phase_2", 1.0),
                             ("LockinR", "lockin_amplitude", NM), ("Topog", "topography", NM)):
        vx, vy, m = mine_on_veda(ds, "AMS_adv_Ex1", name, var, scale)
        sub, _ = regions(vx)
        ratio = m[sub].std() / vy[sub].std()
        assert 0.5 < ratio < 2.0, (name, ratio)


def contrast(ds, var, scale=1.0):
    """Feature top minus substrate of a variable (mean over each region)."""
    sub, top = means(ds.x.values * NM, ds[var].values * scale)
    return top - sub


def test_single_frequency_stiffer_feature_errs_in_topography_without_phase_contrast(runs):
    """Manual III D 1, first two runs: the 2 nm step of 5 GPa is imaged 0.79 nm too high (the
    tip indents it less: 0.60 nm against 1.38 nm on the substrate), as in VEDA, and the
    first-mode phase shows no contrast; with the feature of the substrate's material neither
    appears."""
    same, stiff = runs("AMS_adv_Ex1_single"), runs("AMS_adv_Ex1_single_featE5")
    vx, vy = veda_curve("AMS_adv_Ex1_single_featE5", "Topog")
    sub, top = means(vx, vy)
    assert contrast(stiff, "measurement_error", NM) == pytest.approx(top - sub - 2.0, abs=0.01)   # 0.794
    assert contrast(stiff, "indentation", NM) == pytest.approx(-0.78, abs=0.01)
    assert contrast(same, "measurement_error", NM) == pytest.approx(0.0, abs=0.005)
    for ds in (same, stiff):
        assert abs(contrast(ds, "phase")) < 0.02 and abs(contrast(ds, "lockin_phase")) < 0.02
    vx, vy = veda_curve("AMS_adv_Ex1_single_featE5", "LockinPhase")
    sub, top = means(vx, vy)
    assert abs(top - sub) < 0.02                                   # VEDA's: 0.003 deg


def test_bimodal_second_mode_shows_the_stiffer_feature(runs):
    """Manual III D 1, last run: bimodal, the 5 GPa feature lowers the second drive's phase
    by 15.1 deg and its amplitude by 0.70 nm (VEDA: -14.9 deg, -0.704 nm), far beyond the
    noise (0.1 deg, 0.003 nm); the first mode still shows no phase contrast, and with the
    feature of the substrate's material the second mode shows none either."""
    same, stiff = runs("AMS_adv_Ex1"), runs("AMS_adv_Ex1_bimodal_featE5")
    folder = "AMS_adv_Ex1_bimodal_featE5"
    for name, var, scale, tol in (("LockinPhase2", "lockin_phase_2", 1.0, 1.0),
                                  ("LockinAmp2", "lockin_amplitude_2", NM, 0.025)):
        vx, vy, m = mine_on_veda(stiff, folder, name, var, scale)
        sub_v, top_v = means(vx, vy)
        sub_m, top_m = means(vx, m)
        assert top_m - sub_m == pytest.approx(top_v - sub_v, abs=tol), name
    # the exact (Fourier) contrast agrees with VEDA's lock-in contrast as well
    vx, vy = veda_curve(folder, "LockinPhase2")
    assert contrast(stiff, "phase_2") == pytest.approx(np.subtract(*means(vx, vy)[::-1]), abs=0.3)
    vx, vy = veda_curve(folder, "LockinAmp2")
    assert contrast(stiff, "amplitude_2", NM) == pytest.approx(np.subtract(*means(vx, vy)[::-1]), abs=0.008)
    assert abs(contrast(stiff, "phase")) < 0.03
    assert abs(contrast(same, "phase_2")) < 0.05 and abs(contrast(same, "amplitude_2", NM)) < 0.002


def test_the_advanced_tool_takes_what_the_basic_one_refuses():
    cfg = config()
    cfg["tool"] = "am-scan-basic"
    with pytest.raises(vedapy.ConfigError, match="am-scan-advanced"):
        vedapy.parse(cfg)
    parsed = vedapy.parse(config())
    assert parsed.cantilever.modes == 2 and len(parsed.excitation.frequency) == 2


@pytest.mark.parametrize("section,key,value,needle", [
    ("excitation", "frequency", ["50 kHz", "320 kHz", "500 kHz"], "excitation.frequency"),
    ("excitation", "free_amplitude", ["30 nm"], "excitation.free_amplitude"),
    ("cantilever", "Q", [100, 300, 500], "cantilever.Q"),
])
def test_bad_bimodal_inputs_are_named(section, key, value, needle):
    cfg = config()
    cfg[section][key] = value
    with pytest.raises(vedapy.ConfigError, match=needle.replace(".", r"\.")):
        vedapy.parse(cfg)
