"""What the measurement noise does to the lock-in and to the Fourier integrals, exactly.

The noise n(t) of the deflection signal (manual IV D) is added to the observed signal
only where it is measured: at the lock-in's input and in the Fourier integrals; the
forces see the clean deflection. Both measurements are linear in their input, so the
measured values are the clean ones (integrated by the engine) plus the response to the
noise alone, which does not depend on the cantilever's motion and is computed here, once,
without any event in the integration:

* lock-in: the analog Butterworth low-pass (the engine's filter, RC = TC / 2 pi) driven
  by 2 n(t) cos(phi) and 2 n(t) sin(phi), phi the drive phase;
* Fourier integrals: int n cos(phi) dtau and int n sin(phi) dtau over each window.

The noise is white at the rate of ``samples_per_cycle`` values per drive cycle, each held
for its interval (VEDA draws one value per integration step, 750-1000 per cycle; the
lock-in's response to the noise, and so the measurement's scatter, depends on that rate).
The filter is discretised exactly for an input held over each interval (zero-order hold),
with the drive phase at the interval's middle.

Times are nondimensional (tau = omega_d t, so the drive phase is tau) and the noise is in
units of the engine's length scale.
"""
from __future__ import annotations

import math

import numpy as np

from ..numerics.jit import kernel
from .noise import noise_value

__all__ = ["NoiseResponse", "noise_response"]


class NoiseResponse:
    """The noise's part of the measurements: at given sample times, the lock-in's X and Y;
    per window, the Fourier integrals."""

    def __init__(self, x_at, y_at, cos_sums, sin_sums):
        self.x_at, self.y_at = x_at, y_at          # at the requested sample times
        self.cos_sums, self.sin_sums = cos_sums, sin_sums   # per window


def _discrete_filter(order: int, rc: float, dt: float):
    """The engine's Butterworth low-pass (cutoff 1/rc) in state-space form, discretised
    exactly for an input held over each step (zero-order hold): x' = A x + B u, y = C x."""
    from scipy import signal
    b, a = signal.butter(order, 1.0 / rc, analog=True)
    A, B, C, D = signal.tf2ss(b, a)
    Ad, Bd, Cd, _, _ = signal.cont2discrete((A, B, C, D), dt, method="zoh")
    return np.ascontiguousarray(Ad), np.ascontiguousarray(Bd[:, 0]), np.ascontiguousarray(Cd[0])


RENORMALISE = 1024        # steps between exact cos/sin (the rotation recurrence in between)


@kernel(inline=True)
def _filter_step(Ad, Bd, state, u, tmp):
    """state <- Ad state + Bd u (one step of the discretised filter)."""
    m = state.shape[0]
    for i in range(m):
        acc = Bd[i] * u
        for j in range(m):
            acc += Ad[i, j] * state[j]
        tmp[i] = acc
    for i in range(m):
        state[i] = tmp[i]


@kernel
def _respond(seed, half_width, distribution, t0, d, n_total, Ad, Bd, Cd, at, x_out, y_out,
             edges, cos_out, sin_out, sx, sy, tmp):
    """One pass over the noise values: the filter's states sx, sy (X and Y channels) and
    the running Fourier integrals; outputs at the sorted step indices `at` and at the
    sorted window edges (in steps, fractional)."""
    m = sx.shape[0]
    ia = 0
    ie = 0
    cum_c = 0.0
    cum_s = 0.0
    cr = math.cos(d)
    sr = math.sin(d)
    c = 0.0
    s = 0.0
    for k in range(n_total):
        if k % RENORMALISE == 0:
            ph = t0 + (k + 0.5) * d
            c = math.cos(ph)
            s = math.sin(ph)
        while ia < at.shape[0] and at[ia] == k:     # the filter's value at t0 + k d
            vx = 0.0
            vy = 0.0
            for i in range(m):
                vx += Cd[i] * sx[i]
                vy += Cd[i] * sy[i]
            x_out[ia] = vx
            y_out[ia] = vy
            ia += 1
        n = noise_value(seed, k, half_width, distribution)
        nc = n * c
        ns = n * s
        while ie < edges.shape[0] and edges[ie] < k + 1.0:   # an edge inside step k
            frac = edges[ie] - k
            cos_out[ie] = cum_c + frac * nc * d
            sin_out[ie] = cum_s + frac * ns * d
            ie += 1
        cum_c += nc * d
        cum_s += ns * d
        _filter_step(Ad, Bd, sx, 2.0 * nc, tmp)      # the X channel's input: 2 n cos(phase)
        _filter_step(Ad, Bd, sy, 2.0 * ns, tmp)      # the Y channel's: 2 n sin(phase)
        c, s = c * cr - s * sr, s * cr + c * sr   # the phase of the next step's middle


def noise_response(*, seed: int, half_width: float, distribution: int, samples_per_cycle: int,
                   t0: float, order: int, rc: float, sample_times: np.ndarray,
                   window_edges: np.ndarray) -> NoiseResponse:
    """The response to the noise that starts at tau t0 (value k held on
    [t0 + k d, t0 + (k + 1) d), d = 2 pi / samples_per_cycle; value k is sample k of the
    stream `seed`, instruments.noise).

    ``sample_times`` (>= t0): where the lock-in's X and Y are wanted (the value at the
    end of the last whole interval before each time); ``window_edges`` (increasing,
    n_windows + 1 values): the Fourier windows.
    """
    d = 2.0 * math.pi / samples_per_cycle
    times = np.asarray(sample_times, dtype=float)
    edges = (np.asarray(window_edges, dtype=float) - t0) / d
    t_end = max(float(times.max()) if times.size else t0, float(window_edges[-1]))
    n_total = int(math.ceil((t_end - t0) / d)) + 1
    Ad, Bd, Cd = _discrete_filter(order, rc, d)
    steps = np.floor((times - t0) / d).astype(np.int64)
    order_ = np.argsort(steps, kind="stable")
    x_sorted, y_sorted = np.zeros(times.size), np.zeros(times.size)
    cos_cum, sin_cum = np.zeros(edges.size), np.zeros(edges.size)
    m = Ad.shape[0]
    _respond(int(seed), float(half_width), int(distribution), float(t0), d, n_total, Ad, Bd, Cd,
             np.ascontiguousarray(steps[order_]), x_sorted, y_sorted, edges, cos_cum, sin_cum,
             np.zeros(m), np.zeros(m), np.zeros(m))
    x_at, y_at = np.empty(times.size), np.empty(times.size)
    x_at[order_], y_at[order_] = x_sorted, y_sorted
    return NoiseResponse(x_at, y_at, np.diff(cos_cum), np.diff(sin_cum))
