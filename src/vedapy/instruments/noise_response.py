"""What the measurement noise does to the lock-in and to the Fourier integrals, exactly.

The noise n(t) of the deflection signal (manual IV D) is added to the observed signal
only where it is measured: at the lock-in's input and in the Fourier integrals; the
forces see the clean deflection. Both measurements are linear in their input, so the
measured values are the clean ones (integrated by the engine) plus the response to the
noise alone, which does not depend on the cantilever's motion and is computed here, once,
without any event in the integration:

* lock-in: the analog Butterworth low-pass (the engine's filter, RC = TC / 2 pi) driven
  by 2 n(t) cos(phi) and 2 n(t) sin(phi), phi the phase of the drive it demodulates
  (phi = r tau for a drive at r times the first drive's frequency: a bimodal drive's
  second lock-in sees the same noise at its own phase);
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
MAX_ORDER = 4             # filter states per channel (the engine's orders: 1, 2, 4)


@kernel
def _respond(seed, half_width, distribution, t0, d, rate, n_total, m, Ad, Bd, Cd, at, x_out, y_out,
             edges, cos_out, sin_out):
    """One pass over the noise values: the filter's states (X and Y channels) and the
    running Fourier integrals; outputs at the sorted step indices `at` and at the sorted
    window edges (in steps, fractional); the demodulating phase is rate * tau.

    Ad, Bd, Cd: the discretised filter of order m (1, 2 or 4), padded with zeros to
    MAX_ORDER states, so that the states live in registers: am-scan-basic/4's scan draws
    4.5 M values, about 9 ns each here (19 ns with the states in arrays).
    The sums are formed in the same order as a matrix-vector product would."""
    a00, a01, a02, a03 = Ad[0, 0], Ad[0, 1], Ad[0, 2], Ad[0, 3]
    a10, a11, a12, a13 = Ad[1, 0], Ad[1, 1], Ad[1, 2], Ad[1, 3]
    a20, a21, a22, a23 = Ad[2, 0], Ad[2, 1], Ad[2, 2], Ad[2, 3]
    a30, a31, a32, a33 = Ad[3, 0], Ad[3, 1], Ad[3, 2], Ad[3, 3]
    b0, b1, b2, b3 = Bd[0], Bd[1], Bd[2], Bd[3]
    c0, c1, c2, c3 = Cd[0], Cd[1], Cd[2], Cd[3]
    x0 = x1 = x2 = x3 = 0.0       # the X channel's states
    y0 = y1 = y2 = y3 = 0.0       # the Y channel's
    ia = 0
    ie = 0
    n_at = at.shape[0]
    n_edges = edges.shape[0]
    next_at = at[0] if n_at > 0 else -1
    next_edge = edges[0] if n_edges > 0 else np.inf
    cum_c = 0.0
    cum_s = 0.0
    cr = math.cos(rate * d)
    sr = math.sin(rate * d)
    c = 0.0
    s = 0.0
    for k in range(n_total):
        if k % RENORMALISE == 0:
            ph = rate * (t0 + (k + 0.5) * d)
            c = math.cos(ph)
            s = math.sin(ph)
        if k == next_at:               # the filter's value at t0 + k d
            vx = c0 * x0 + c1 * x1 + c2 * x2 + c3 * x3
            vy = c0 * y0 + c1 * y1 + c2 * y2 + c3 * y3
            while ia < n_at and at[ia] == k:
                x_out[ia] = vx
                y_out[ia] = vy
                ia += 1
            next_at = at[ia] if ia < n_at else -1
        n = noise_value(seed, k, half_width, distribution)
        nc = n * c
        ns = n * s
        if next_edge < k + 1.0:        # an edge inside step k
            while ie < n_edges and edges[ie] < k + 1.0:
                frac = edges[ie] - k
                cos_out[ie] = cum_c + frac * nc * d
                sin_out[ie] = cum_s + frac * ns * d
                ie += 1
            next_edge = edges[ie] if ie < n_edges else np.inf
        cum_c += nc * d
        cum_s += ns * d
        ux = 2.0 * nc                  # the X channel's input: 2 n cos(phase)
        uy = 2.0 * ns                  # the Y channel's: 2 n sin(phase)
        if m == 2:      # (each order its own sums: the states' chain of additions is the cost)
            x0, x1 = b0 * ux + a00 * x0 + a01 * x1, b1 * ux + a10 * x0 + a11 * x1
            y0, y1 = b0 * uy + a00 * y0 + a01 * y1, b1 * uy + a10 * y0 + a11 * y1
        elif m == 1:
            x0 = b0 * ux + a00 * x0
            y0 = b0 * uy + a00 * y0
        else:
            x0, x1, x2, x3 = (b0 * ux + a00 * x0 + a01 * x1 + a02 * x2 + a03 * x3,
                              b1 * ux + a10 * x0 + a11 * x1 + a12 * x2 + a13 * x3,
                              b2 * ux + a20 * x0 + a21 * x1 + a22 * x2 + a23 * x3,
                              b3 * ux + a30 * x0 + a31 * x1 + a32 * x2 + a33 * x3)
            y0, y1, y2, y3 = (b0 * uy + a00 * y0 + a01 * y1 + a02 * y2 + a03 * y3,
                              b1 * uy + a10 * y0 + a11 * y1 + a12 * y2 + a13 * y3,
                              b2 * uy + a20 * y0 + a21 * y1 + a22 * y2 + a23 * y3,
                              b3 * uy + a30 * y0 + a31 * y1 + a32 * y2 + a33 * y3)
        c, s = c * cr - s * sr, s * cr + c * sr   # the phase of the next step's middle


def noise_response(*, seed: int, half_width: float, distribution: int, samples_per_cycle: int,
                   t0: float, order: int, rc: float, sample_times: np.ndarray,
                   window_edges: np.ndarray, phase_rate: float = 1.0) -> NoiseResponse:
    """The response to the noise that starts at tau t0 (value k held on
    [t0 + k d, t0 + (k + 1) d), d = 2 pi / samples_per_cycle; value k is sample k of the
    stream `seed`, instruments.noise).

    ``sample_times`` (>= t0): where the lock-in's X and Y are wanted (the value at the
    end of the last whole interval before each time); ``window_edges`` (increasing,
    n_windows + 1 values): the Fourier windows; ``phase_rate``: the demodulating phase
    is phase_rate * tau (a drive at phase_rate times the first drive's frequency).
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
    if m not in (1, 2, MAX_ORDER):
        raise ValueError(f"lock-in filter order {m}: allowed 1, 2 or {MAX_ORDER}")
    A4, B4, C4 = np.zeros((MAX_ORDER, MAX_ORDER)), np.zeros(MAX_ORDER), np.zeros(MAX_ORDER)
    A4[:m, :m], B4[:m], C4[:m] = Ad, Bd, Cd
    _respond(int(seed), float(half_width), int(distribution), float(t0), d, float(phase_rate), n_total, m,
             A4, B4, C4, np.ascontiguousarray(steps[order_]), x_sorted, y_sorted, edges, cos_cum, sin_cum)
    x_at, y_at = np.empty(times.size), np.empty(times.size)
    x_at[order_], y_at[order_] = x_sorted, y_sorted
    return NoiseResponse(x_at, y_at, np.diff(cos_cum), np.diff(sin_cum))
