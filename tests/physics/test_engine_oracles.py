"""The engine against closed forms: linear response, energy balance, sin(phase) = A/A0."""
import math

import numpy as np
import pytest

import vedapy
from vedapy.cantilever import modal_forcing_from_drive, modal_properties
from vedapy.engine.build import ZProgram, build_engine
from vedapy.engine.run import Integrator
from vedapy.observables import window_observables

F0 = 350e3
K = 40.0


def base_point(**over):
    cfg = {
        "tool": "single-point",
        "cantilever": {"k": "40 N/m", "Q": 100, "f": "350 kHz"},
        "excitation": {"source": "acoustic", "frequency": "350 kHz", "free_amplitude": "30 nm"},
        "point": {"z": "25 nm", "cycles": 60, "history_cycles": 0},
        "sample": {"model": "dmt", "tip_radius": "20 nm", "youngs_modulus": "1.2 GPa",
                   "intermolecular_distance": "0.164 nm", "hamaker": "7.1e-20 J"},
        "simulation": {"transient_cycles": 600},
    }
    for key, value in over.items():
        sec, k = key.split("__")
        cfg[sec][k] = value
    return cfg


@pytest.mark.parametrize("ratio", [0.9, 0.99, 1.0, 1.01, 1.1])
def test_free_linear_response_is_the_driven_damped_oscillator(ratio):
    """No sample, magnetic torque drive of given force F: u = F/k / (1 - r^2 + i r/Q)."""
    Q = 50.0
    F = 1e-9
    modes = modal_properties(1, K, F0, Q)
    fd = ratio * F0
    forcing = modal_forcing_from_drive("magnetic-torque", modes, fd, F)
    setup = build_engine(modes, forcing, None, ZProgram(100e-9), time_scale=2 * math.pi * fd,
                         length_scale=30e-9, harmonic_frequencies=[fd])
    integ = Integrator(setup, 2 * math.pi, rtol=1e-11)
    rec = integ.advance(20)
    obs = window_observables(setup, rec.quad, rec.mon, 2 * math.pi)
    amp, phase = obs["harmonics"][0]
    G = 1.0 / (1 - ratio**2 + 1j * ratio / Q)
    assert amp == pytest.approx(F / K * abs(G), rel=1e-8)
    # phase lag of the response behind the drive (90 deg at resonance)
    assert phase == pytest.approx(-math.degrees(np.angle(G)), abs=1e-6)


@pytest.mark.parametrize("source", ["magnetic-lorentz", "acoustic"])
def test_energy_balance_per_cycle(source):
    """Steady state with a dissipative (Kelvin-Voigt Hertz) sample: E_med + E_ts (+ E_bs for
    acoustic drive) = E_drive per cycle (manual eq. 121-122); E_prop = -(E_ts + E_bs)."""
    cfg = base_point(excitation__source=source, point__z="27 nm")
    cfg["sample"] = {"model": "hertz", "tip_radius": "10 nm", "youngs_modulus": "1 GPa",
                     "viscoelastic": {"model": "kelvin-voigt", "viscosity": "500 Pa s"}}
    ds = vedapy.run(cfg)
    e_med = float(ds.energy_medium.sum())
    e_drive = float(ds.energy_drive.sum())
    e_ts = float(ds.dissipated_energy)
    e_bs = float(ds.energy_base)
    assert e_ts > 1e-3 * e_drive          # the sample does dissipate
    assert e_med + e_ts + e_bs == pytest.approx(e_drive, rel=1e-5)
    assert float(ds.energy_propagated.sum()) == pytest.approx(-(e_ts + e_bs), rel=1e-6)
    if source == "magnetic-lorentz":
        assert e_bs == 0.0


@pytest.mark.parametrize("z", ["29 nm", "26 nm", "20 nm"])
def test_conservative_interaction_at_resonance_sin_phase_equals_amplitude_ratio(z):
    """For a conservative force, energy balance of the first harmonic at resonance gives
    sin(phase) = A/A0 (magnetic drive, one mode). The identity neglects the energy the
    medium takes from higher harmonics (sum n A_n^2 / (A0 A1), ~3e-5 at Z = 20 nm), hence
    the 1e-4 tolerance; the full balance E_drive = E_med holds to the integration error."""
    cfg = base_point(point__z=z, excitation__source="magnetic-torque")
    ds = vedapy.run(cfg)
    ratio = float(ds.amplitude_ratio)
    assert ratio < 0.999
    assert math.sin(math.radians(float(ds.phase))) == pytest.approx(ratio, abs=1e-4)
    assert float(ds.energy_medium.sum()) == pytest.approx(float(ds.energy_drive.sum()), rel=1e-6)
    # a conservative force dissipates nothing: residual from the slow approach to steady state
    assert abs(float(ds.dissipated_energy)) < 1e-6 * float(ds.energy_drive.sum())


@pytest.mark.parametrize("z", ["28 nm", "20 nm"])
def test_implicit_method_reproduces_the_explicit_one_in_intermittent_contact(z):
    """simulation.method = radau on the DMT tapping of am-approach-basic/1's sample (an
    event-driven, non-stiff case): amplitude, phase, peak force and contact time equal
    DOP853's (measured 3e-6 nm, 2e-5 deg, 1e-4 nN at 1e-8)."""
    out = {}
    for method in ("dop853", "radau"):
        cfg = base_point(point__z=z, simulation__method=method, simulation__rtol=1e-9)
        out[method] = vedapy.run(cfg)
    e, i = out["dop853"], out["radau"]
    assert abs(float(e.amplitude - i.amplitude)) < 2e-5 * 1e-9
    assert abs(float(e.phase - i.phase)) < 2e-3
    assert abs(float(e.peak_force_repulsive - i.peak_force_repulsive)) < 2e-3 * 1e-9
    assert abs(float(e.contact_time - i.contact_time)) < 1e-4 * float(e.contact_time) + 1e-12
