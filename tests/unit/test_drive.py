"""The drive block (engine.drive): the phase is continuous through every change of the
frequency (a controller's at its sample, a program's knot), a constant drive's phase is
omega tau exactly as before, and windows ending at phi = 2 pi k follow a chirp cycle by
cycle, tracing the linear transfer function of a slow sweep through resonance."""
import math
from decimal import Decimal
from fractions import Fraction

import numpy as np
import pytest

from vedapy.cantilever import modal_forcing_from_drive, modal_properties
from vedapy.engine import drive as D
from vedapy.engine import system as S
from vedapy.engine.build import ZProgram, build_engine
from vedapy.engine.clock import CK_DRIVE_FREQ, SampleClock, next_sample_time
from vedapy.engine.run import Integrator

F0 = 300e3          # natural frequency [Hz]
K = 2.0             # [N/m]
F = 1e-10           # magnetic drive force [N]
LAM = 1e-9
TWO_PI = Fraction(Decimal("6.28318530717958647692528676655900576839433879875021"))


def free_setup(Q, f_drive, time_scale, clock=None, drive_quadratures=False):
    """One mode, a magnetic (frequency-independent) drive, no sample: a linear oscillator."""
    modes = modal_properties(1, K, F0, Q)
    forcing = modal_forcing_from_drive("magnetic-torque", modes, f_drive, F)
    return build_engine(modes, forcing, None, ZProgram(100e-9), time_scale=time_scale,
                        length_scale=LAM, harmonic_frequencies=[f_drive], clock=clock,
                        drive_quadratures=drive_quadratures)


def wrap(x):
    return (x + math.pi) % (2.0 * math.pi) - math.pi


# ---- the closed form (no integration) ----------------------------------------------

def test_phase_is_continuous_where_the_frequency_changes():
    fp = np.zeros(D.DR_END)
    D.pack_drive(fp, 0, 1.0)
    t1 = 1234.5678
    before = D.phase(fp, 0, t1)
    D.set_frequency(fp, 0, t1, 1.03)
    assert wrap(D.phase(fp, 0, t1) - before) == pytest.approx(0.0, abs=1e-12)
    assert 0.0 <= D.phase(fp, 0, t1) < 2.0 * math.pi        # (wrapped at the change)
    assert D.frequency(fp, 0, t1 + 5.0) == 1.03
    assert wrap(D.phase(fp, 0, t1 + 5.0) - (before + 5.0 * 1.03)) == pytest.approx(0.0, abs=1e-12)
    # a chirp: the phase is the integral of the linear frequency, continuous at its knots
    # (SI -> nondim: tau = Omega t, omega = 2 pi f / Omega, rate = 2 pi (df/dt) / Omega^2)
    segs = D.program_segments(D.ramp(1.0, 2.0, 2000.0, 1000.0), 2.0 * math.pi)
    assert np.allclose(segs, [(0.0, 1.0, 0.0), (2000.0 * 2.0 * math.pi, 1.0, 1e-3 / (2.0 * math.pi)),
                              (3000.0 * 2.0 * math.pi, 2.0, 0.0)])
    D.set_program(fp, 0, t1, [(0.0, 1.0, 0.0), (2000.0, 1.0, 1e-3), (3000.0, 2.0, 0.0)])
    assert D.frequency(fp, 0, t1) == 1.0                      # (the program's hold)
    p0 = D.phase(fp, 0, t1)
    assert D.drive_switch(t1, fp) == pytest.approx(2000.0 - t1)   # the next knot
    assert D.drive_on_event(2000.0, fp) is False          # the ramp starts
    p1 = p0 + (2000.0 - t1)
    assert wrap(D.phase(fp, 0, 2000.0) - p1) == pytest.approx(0.0, abs=1e-11)
    assert D.frequency(fp, 0, 2500.0) == pytest.approx(1.5)
    assert wrap(D.phase(fp, 0, 2500.0) - (p1 + 500.0 * 1.25)) == pytest.approx(0.0, abs=1e-10)
    assert D.drive_on_event(3000.0, fp) is False          # the end of the ramp: f_stop
    assert D.frequency(fp, 0, 3100.0) == pytest.approx(2.0)
    assert wrap(D.phase(fp, 0, 3100.0) - (p1 + 1000.0 * 1.5 + 200.0)) == pytest.approx(0.0, abs=1e-10)
    assert D.drive_switch(3100.0, fp) > 1e299               # nothing pending


def test_windows_end_at_whole_cycles():
    fp = np.zeros(D.DR_END)
    D.pack_drive(fp, 0, 0.5)
    D.end_periods_at_cycles(fp, 3.0)                          # phase 1.5 rad: ends at 2 pi
    assert D.drive_switch(3.0, fp) == pytest.approx(2.0 * math.pi - 1.5)
    assert D.drive_on_event(4.0 * math.pi, fp) is True     # a window's end
    assert D.drive_switch(4.0 * math.pi, fp) == pytest.approx(2.0 * math.pi)
    D.set_frequency(fp, 0, 5.0 * math.pi, 0.25)               # the target moves with the wrap
    assert D.drive_switch(5.0 * math.pi, fp) == pytest.approx(4.0 * math.pi - 2.5 * math.pi)


def test_bad_programs_are_refused():
    fp = np.zeros(D.DR_END)
    with pytest.raises(ValueError, match="knots must increase"):
        D.set_program(fp, 0, 0.0, [(0.0, 1.0, 0.0), (0.0, 2.0, 0.0)])
    with pytest.raises(ValueError, match="1 to 8 segments"):
        D.set_program(fp, 0, 0.0, [(float(k), 1.0, 0.0) for k in range(9)])
    with pytest.raises(ValueError, match="at or before now"):
        D.set_program(fp, 0, 0.0, [(1.0, 1.0, 0.0)])
    with pytest.raises(ValueError, match="must be finite"):
        D.set_program(fp, 0, 0.0, [(0.0, float("nan"), 0.0)])
    with pytest.raises(ValueError, match="must stay > 0"):
        D.set_program(fp, 0, 0.0, [(0.0, 1.0, -0.1), (20.0, 1.0, 0.0)])      # 1 - 0.1 * 20 < 0
    with pytest.raises(ValueError, match="must stay > 0"):
        D.set_program(fp, 0, 0.0, [(0.0, 1.0, -1e-3)])                        # for ever down
    with pytest.raises(ValueError, match="lasts > 0 s"):
        D.ramp(1.0, 2.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="drives 0 to 1"):
        D.pack_drive(fp, 2, 1.0)


# ---- the engine ------------------------------------------------------------------

def linear_response(setup, t_end, law):
    """The exact state (q, v) at t_end of the engine's linear oscillator driven by
    F cos(phi), phi continuous with the frequency `law`: [(tau_k, omega_k)] from tau_k on
    (law[0] from tau 0): at each change, the new steady state plus the free decay of
    the mismatch (q, v continuous)."""
    m = S.FP_MODES
    om_n, gam, gain = setup.fp[m + S.M_OMEGA], setup.fp[m + S.M_DAMP], setup.fp[m + S.M_GAIN]
    wd = math.sqrt(om_n**2 - 0.25 * gam**2)

    def particular(w, phi):
        z = gain * F / (om_n**2 - w**2 + 1j * w * gam) * complex(math.cos(phi), math.sin(phi))
        return z.real, (1j * w * z).real

    def decay(x0, v0, s):
        e = math.exp(-0.5 * gam * s)
        c, sn = math.cos(wd * s), math.sin(wd * s)
        return (e * (x0 * c + (v0 + 0.5 * gam * x0) / wd * sn),
                e * (v0 * c - (om_n**2 * x0 + 0.5 * gam * v0) / wd * sn))

    q, v = setup.y0[0], setup.y0[1]
    phi = 0.0
    knots = [k for k, _ in law] + [t_end]
    for (t0, w), t1 in zip(law, knots[1:]):
        qp, vp = particular(w, phi)
        x0, v0 = q - qp, v - vp
        phi1 = float(Fraction(phi) + Fraction(w) * (Fraction(t1) - Fraction(t0)))
        qp1, vp1 = particular(w, phi1)
        xh, vh = decay(x0, v0, t1 - t0)
        q, v, phi = qp1 + xh, vp1 + vh, phi1 % (2.0 * math.pi)
    return q, v


@pytest.fixture(scope="module")
def controller_run():
    """1e4 drive cycles of a free cantilever near resonance; every 250 cycles a
    controller's frequency (+-2 %, alternating) takes over at the clock's next sample."""
    om = 2.0 * math.pi * F0
    clock = SampleClock(sampling_frequency=F0 / 3.7, first_sample=0.123 / F0, input="deflection")
    setup = free_setup(50.0, F0, om, clock)
    integ = Integrator(setup, 2.0 * math.pi, rtol=1e-11)
    law = [(0.0, 1.0)]
    trig_err = []
    for block in range(40):
        w = 1.0 + 0.02 * (1 if block % 2 == 0 else -1)
        setup.fp[CK_DRIVE_FREQ] = w
        law.append((next_sample_time(setup.fp), w))
        integ.advance(250)
        trig_err.append(D.trig_correction(setup.fp))
    return setup, integ, law, trig_err


def test_phase_stays_exact_through_a_controllers_frequency_changes(controller_run):
    setup, integ, law, trig_err = controller_run
    assert integ.periods_done == 10_000
    # the exact phase at the end, from the changes' sample times, in rational arithmetic
    exact = Fraction(0)
    for (t0, w), (t1, _) in zip(law, law[1:] + [(integ.t, None)]):
        exact += Fraction(w) * (Fraction(t1) - Fraction(t0))
    exact_mod = float(exact - TWO_PI * round(exact / TWO_PI))
    assert abs(wrap(D.phase(setup.fp, 0, integ.t) - exact_mod)) < 1e-12
    # the carried cos/sin states followed it: the largest reset at a period end over all
    # 1e4 cycles and the 40 changes was 4e-11 (rtol 1e-11), as at a constant frequency:
    # at tau ~ 6e4 a step's end time t + h rounds by up to ulp(tau) / 2 = 3.6e-12, which
    # the closed-form phase sees and the integrated states do not. A change handled at the
    # wrong time or with a phase jump would show as |delta omega| dt or ~1.
    assert max(trig_err) < 1e-10
    # and each change held the phase: the oscillator's state is the exact response to
    # F cos(phi) with phi continuous (a phase jump of the drive would ring at ~A0);
    # measured 2.7e-11 of the amplitude
    q, v = linear_response(setup, integ.t, law)
    amp = math.hypot(q, v)
    assert abs(integ.y[0] - q) < 1e-9 * amp
    assert abs(integ.y[1] - v) < 1e-9 * amp


def test_a_constant_drive_keeps_the_phase_omega_tau():
    """Without changes the anchor never moves: the period-end states are cos(omega tau),
    sin(omega tau), exactly as the engine computed them before the drive block."""
    om = 2.0 * math.pi * F0
    setup = free_setup(50.0, 0.99 * F0, om)
    integ = Integrator(setup, 2.0 * math.pi / 0.99)
    integ.advance(37)
    w = D.frequency(setup.fp, 0, 0.0)
    trig = setup.layout.get("state", integ.y, "drive_trig")
    assert trig[0] == math.cos(w * integ.t) and trig[1] == math.sin(w * integ.t)
    assert D.phase(setup.fp, 0, integ.t) == w * integ.t


def test_a_programs_stair_keeps_the_phase_continuous():
    """A stair program (the knots at times between samples and period ends) gives the
    exact response to a continuous-phase drive as well."""
    om = 2.0 * math.pi * F0
    setup = free_setup(30.0, F0, om)
    law = [(0.0, 1.0), (300.7, 0.97), (611.1, 1.015)]
    D.set_program(setup.fp, 0, 0.0, [(t, w, 0.0) for t, w in law])
    integ = Integrator(setup, 2.0 * math.pi, rtol=1e-11)
    integ.advance(150)
    q, v = linear_response(setup, integ.t, law)
    amp = math.hypot(q, v)
    assert abs(integ.y[0] - q) < 1e-8 * amp and abs(integ.y[1] - v) < 1e-8 * amp


SWEEP_Q = 20.0
SWEEP_CYCLES = 20_000


@pytest.fixture(scope="module")
def chirp_windows():
    """A linear chirp 0.9 f0 -> 1.1 f0 over SWEEP_CYCLES cycles, the windows ending at the
    drive's cycles."""
    f1, f2 = 0.9 * F0, 1.1 * F0
    duration = SWEEP_CYCLES / F0           # (mean frequency F0: whole cycles)
    om = 2.0 * math.pi * F0
    setup = free_setup(SWEEP_Q, f1, om, drive_quadratures=True)
    D.set_program(setup.fp, 0, 0.0, D.program_segments(D.ramp(f1, f2, 0.0, duration), om))
    D.end_periods_at_cycles(setup.fp, 0.0)
    longest = 2.0 * math.pi * F0 / f1
    integ = Integrator(setup, 1.25 * longest)
    rec = integ.advance(SWEEP_CYCLES)
    return setup, integ, rec, duration * om


def test_windows_are_the_chirps_cycles(chirp_windows):
    setup, integ, rec, tau_end = chirp_windows
    lay = setup.layout
    # as many windows as drive cycles: the last one ends where the sweep does
    assert integ.t == pytest.approx(tau_end, rel=1e-12)
    assert np.allclose(lay.get("quad", rec.quad, "drive_phase")[:, 0], 2.0 * math.pi, rtol=0, atol=1e-9)
    span = lay.get("quad", rec.quad, "duration")
    assert span.sum() == pytest.approx(tau_end, rel=1e-12)
    assert span[0] == pytest.approx(1.0 / 0.9 * 2.0 * math.pi, rel=1e-4)     # slowest first
    assert span[-1] == pytest.approx(1.0 / 1.1 * 2.0 * math.pi, rel=1e-4)


def test_a_slow_sweep_traces_the_linear_transfer_function(chirp_windows):
    """Quasi-static: the response lags the sweep by about its group delay (Q / pi cycles
    at resonance), i.e. by 0.2 f0 / N x Q / pi = 6.4e-5 f0, 0.25 % of the half-width
    f0 / 2Q; on the flanks (slope of |G| up to 0.65 per half-width) that moves the
    amplitude by up to ~0.2 % of the peak. Tolerance: 0.3 % of the peak, 0.3 deg."""
    setup, integ, rec, _ = chirp_windows
    lay = setup.layout
    span = lay.get("quad", rec.quad, "duration")
    f = lay.get("quad", rec.quad, "drive_phase")[:, 0] / span * F0      # each window's mean [Hz]
    a = lay.get("quad", rec.quad, "fourier_cos")[:, 0]
    b = lay.get("quad", rec.quad, "fourier_sin")[:, 0]
    amp = 2.0 * np.hypot(a, b) / span * LAM
    phase = np.degrees(np.arctan2(b, a))
    r = f / F0
    G = 1.0 / (1.0 - r**2 + 1j * r / SWEEP_Q)
    peak = F / K * SWEEP_Q
    assert np.max(np.abs(amp - F / K * np.abs(G))) < 3e-3 * peak
    assert np.max(np.abs(phase + np.degrees(np.angle(G)))) < 0.3
    assert np.max(amp) == pytest.approx(peak, rel=3e-3)      # the sweep crossed resonance
