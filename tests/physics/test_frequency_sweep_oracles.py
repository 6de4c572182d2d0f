"""frequency-sweep against closed forms and an independent solve, far from the sample
(20 um: its van der Waals force there, 1e-18 N, deflects the lever by 1e-18 m: the
cantilever is linear).

* A slow stair sweep measures the linear transfer function of the modes: in steady state
  the observed amplitude is |H(f)| A_drive and the phase -arg H(f) (manual eqs. 105-112,
  written out here: H = sum_i N_i / (1 - W_i^2 + i W_i / Q_i), N_i = W_i^2 beta_i/mu_i
  - i W_i beta_i / (mu_i Q_i) for an acoustic base of amplitude A_base, B_i/k_i instead of
  N_i for a magnetic force), with two eigenmodes.
* A fast ramp through resonance is not quasi-static: the cantilever rings (beats between
  its free and its forced oscillation after the resonance). Its amplitude per window is
  compared with scipy's solve of the chirped linear oscillator, the acoustic drive's
  modal force written as the base's inertia and drag, -k (a y''/w^2 + b y'/w) with
  y = A_base cos(phi(t)) (eqs. 109-111), from the steady state at the start frequency.
"""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import vedapy
from vedapy.cantilever import modal_properties

FAR = {"model": "dmt", "tip_radius": "10 nm", "hamaker": "2.96e-19 J", "youngs_modulus": "10 GPa"}


def config(source, program, start, stop, duration, points, modes=1, Q=10, settle=0.0):
    return {"tool": "frequency-sweep",
            "cantilever": {"modes": modes, "k": "1 N/m", "f": "50 kHz", "Q": Q, "observed": "deflection"},
            "excitation": {"source": source, "free_amplitude": "10 nm"},
            "frequency_sweep": {"start": f"{start} Hz", "stop": f"{stop} Hz", "duration": f"{duration} s",
                                "program": program, "z": "20000 nm",
                                **({"settle": settle} if program == "stair" else {})},
            "sample": FAR,
            "simulation": {"points": points, "rtol": 1e-10, "transient_cycles": 0}}


def transfer(source, modes, f, drive):
    """Observed (true deflection) complex amplitude per drive: base amplitude [m] or
    magnetic force [N], written out from the manual's eqs. 105-112."""
    w = f / modes.natural_frequency
    g = 1.0 / (1.0 - w**2 + 1j * w / modes.quality_factor)
    if source == "acoustic":
        n = w**2 * modes.beta / modes.mu - 1j * w * modes.beta / (modes.mu * modes.quality_factor)
    else:
        n = (modes.beta if source == "magnetic-lorentz" else np.ones(modes.n_modes)) / modes.stiffness
    return np.sum(n * g) * drive


def drive_amplitude(source, modes, a0):
    """The drive that gives the free amplitude a0 at the first natural frequency."""
    return a0 / abs(transfer(source, modes, modes.natural_frequency[0], 1.0))


@pytest.mark.parametrize("source", ["acoustic", "magnetic-lorentz"])
def test_slow_stair_measures_the_linear_transfer_function(source):
    """11 levels 40-60 kHz across the resonance of a Q = 10 cantilever with a second mode
    (313 kHz), ~230 cycles each, the first 80 % let settle (a transient decays by
    exp(-pi N / Q) = 1e-25 over them): amplitude within 1e-7 relative, phase 1e-4 deg."""
    cfg = config(source, "stair", 40e3, 60e3, 0.05, 11, modes=2, settle=0.8)
    ds = vedapy.run(cfg)
    modes = modal_properties(2, 1.0, 50e3, 10.0)
    drive = drive_amplitude(source, modes, 10e-9)
    f = ds.frequency.values
    assert np.allclose(f, np.linspace(40e3, 60e3, 11), rtol=1e-12)
    h = np.array([transfer(source, modes, fk, drive) for fk in f])
    assert np.max(np.abs(ds.amplitude.values / np.abs(h) - 1)) < 1e-7
    assert np.max(np.abs(ds.phase.values + np.degrees(np.angle(h)))) < 1e-4
    assert abs(ds.amplitude.values[5] - abs(h[5])) < 1e-15     # (50 kHz: 10 nm by calibration)


def chirp_reference(source, cfg, ds):
    """scipy's DOP853 solve of the one-mode chirped oscillator, and the Fourier amplitude
    of each window of whole drive cycles (the windows' ends: phi = 2 pi k, k per point)."""
    sw = cfg["frequency_sweep"]
    f0, f1, T = (float(sw[k].split()[0]) for k in ("start", "stop", "duration"))
    modes = modal_properties(1, 1.0, 50e3, float(cfg["cantilever"]["Q"]))
    w1, k1, q1 = 2 * math.pi * modes.natural_frequency[0], modes.stiffness[0], modes.quality_factor[0]
    a, b = modes.beta[0] / modes.mu[0], modes.beta[0] / (modes.mu[0] * q1)
    drive = drive_amplitude(source, modes, 10e-9)
    rate = (f1 - f0) / T

    def force(t):
        phi = 2 * math.pi * (f0 * t + 0.5 * rate * t * t)
        om, dom = 2 * math.pi * (f0 + rate * t), 2 * math.pi * rate
        if source != "acoustic":
            return modes.beta[0] * drive * math.cos(phi), phi
        yd = -drive * om * math.sin(phi)
        ydd = -drive * (om * om * math.cos(phi) + dom * math.sin(phi))
        return -k1 * (a * ydd / w1**2 + b * yd / w1), phi

    def rhs(t, y):
        f, phi = force(t)
        q, v = y[0], y[1]
        acc = -w1 / q1 * v - w1 * w1 * q + w1 * w1 / k1 * f
        return [v, acc, q * math.cos(phi), q * math.sin(phi)]

    c0 = transfer(source, modes, f0, drive)                 # the steady state at f0
    y0 = [c0.real, -2 * math.pi * f0 * c0.imag, 0.0, 0.0]
    per = ds.attrs["cycles_per_point"]
    kk = per * np.arange(ds.frequency.size + 1)
    # phi(t) = 2 pi k: f0 t + rate t^2 / 2 = k
    t_k = (-f0 + np.sqrt(f0 * f0 + 2 * rate * kk)) / rate if rate > 0 else \
        (-f0 + np.sqrt(np.maximum(f0 * f0 + 2 * rate * kk, 0))) / rate
    sol = solve_ivp(rhs, (0, t_k[-1]), y0, method="DOP853", rtol=1e-11, atol=1e-22, dense_output=True)
    ys = sol.sol(t_k)
    ca, sa = np.diff(ys[2]), np.diff(ys[3])
    return 2 * np.hypot(ca, sa) / np.diff(t_k), t_k, modes, drive


@pytest.mark.parametrize("source", ["acoustic", "magnetic-lorentz"])
def test_fast_ramp_rings_as_the_chirped_oscillator(source):
    """40 -> 60 kHz in 5 ms (250 cycles) through the resonance of a Q = 100 cantilever: it
    takes 0.13 ms to cross the resonance's width, against a ring time Q / (pi f) = 0.64 ms.
    The amplitude per 2-cycle window equals scipy's within 2e-8 relative (the drive
    law's rate term, w' / w^2 = 4e-4 here, included); it overshoots the
    quasi-static |H| after the resonance and beats (rises again) where |H| only falls."""
    cfg = config(source, "ramp", 40e3, 60e3, 5e-3, 125, Q=100)
    ds = vedapy.run(cfg)
    ref, t_k, modes, drive = chirp_reference(source, cfg, ds)
    amp = ds.amplitude.values
    assert np.max(np.abs(amp / ref - 1)) < 2e-8
    f = ds.frequency.values
    quasi = np.abs([transfer(source, modes, fk, drive) for fk in f])
    after = f > 51.5e3
    assert np.all(np.diff(quasi[after]) < 0)                 # |H| falls past the resonance
    rises = np.diff(amp[after]) > 0
    assert rises.sum() >= 3                                   # the ringing beats
    assert np.max(amp[after] / quasi[after]) > 1.5
    # the windows' mean frequency is the chirp's at the window's middle time
    t_mid = 0.5 * (t_k[1:] + t_k[:-1])
    assert np.max(np.abs(f - (40e3 + 20e3 / 5e-3 * t_mid))) < 1e-6
