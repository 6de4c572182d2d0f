"""The measurement noise's part of the lock-in and of the Fourier integrals
(instruments.noise_response) against a direct integration of the same filter with the
same held noise input; also for a second (bimodal) drive's lock-in, which demodulates the
same noise at r times the first drive's phase."""
import math

import numpy as np
import pytest
from scipy import signal
from scipy.integrate import solve_ivp

from vedapy.instruments.noise import NOISE_UNIFORM, noise_fill
from vedapy.instruments.noise_response import noise_response


@pytest.mark.parametrize("order,rate", [(1, 1.0), (2, 1.0), (4, 1.0), (2, 6.4)])
def test_lockin_response_equals_the_filter_driven_by_the_held_noise(order, rate):
    m, t0, rc, seed = 40, 3.0, 5.0, 7           # 40 values per cycle, from tau 3, RC 5
    times = np.array([3.0 + 2.0 * math.pi * 6, 3.0 + 2.0 * math.pi * 10.3])
    edges = 3.0 + 2.0 * math.pi * np.array([0.0, 4.0, 10.5])
    res = noise_response(seed=seed, half_width=0.1, distribution=NOISE_UNIFORM, samples_per_cycle=m,
                         t0=t0, order=order, rc=rc, sample_times=times, window_edges=edges,
                         phase_rate=rate)
    d = 2.0 * math.pi / m
    n = int(math.ceil((max(times[-1], edges[-1]) - t0) / d)) + 2
    noise = np.empty(n)
    noise_fill(noise, seed, 0, 0.1, NOISE_UNIFORM)
    b, a = signal.butter(order, 1.0 / rc, analog=True)
    A, B, Cm, D = signal.tf2ss(b, a)

    def held(t):                    # the input held over each interval, phase at its middle
        k = int((t - t0) // d)
        ph = rate * (t0 + (k + 0.5) * d)
        return 2.0 * noise[k] * math.cos(ph), 2.0 * noise[k] * math.sin(ph)

    for which, got in ((0, res.x_at), (1, res.y_at)):
        state = np.zeros(A.shape[0])
        t = t0
        for i, tk in enumerate(times):
            k_end = int(math.floor((tk - t0) / d))      # the value at the last whole interval's end
            while t < t0 + k_end * d - 1e-12:
                u = held(t + 1e-9)[which]
                sol = solve_ivp(lambda _t, s: A @ s + B[:, 0] * u, (t, t + d), state, rtol=1e-11,
                                atol=1e-14)
                state = sol.y[:, -1]
                t += d
            assert got[i] == pytest.approx(float((Cm @ state)[0]), abs=1e-9)
    # the Fourier integrals per window: int n cos(phase) dtau with the held values
    k = np.arange(n)
    c = noise * np.cos(rate * (t0 + (k + 0.5) * d)) * d
    full = np.cumsum(c)
    w0 = full[int(round(4 * m)) - 1]
    assert res.cos_sums[0] == pytest.approx(w0, abs=1e-12)
    # the second window ends in the middle of an interval: that interval counts pro rata
    j = int(10.5 * m)
    w1 = full[j - 1] + (10.5 * m - j) * c[j] - w0
    assert res.cos_sums[1] == pytest.approx(w1, abs=1e-12)
