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

from .noise import noise_fill

__all__ = ["NoiseResponse", "noise_response"]

CHUNK = 1 << 20           # noise values per chunk (memory stays bounded on long scans)


class NoiseResponse:
    """The noise's part of the measurements: at given sample times, the lock-in's X and Y;
    per window, the Fourier integrals."""

    def __init__(self, x_at, y_at, cos_sums, sin_sums):
        self.x_at, self.y_at = x_at, y_at          # at the requested sample times
        self.cos_sums, self.sin_sums = cos_sums, sin_sums   # per window


def _discrete_filter(order: int, rc: float, dt: float):
    """The engine's Butterworth low-pass (cutoff 1/rc) discretised by zero-order hold."""
    from scipy import signal
    b, a = signal.butter(order, 1.0 / rc, analog=True)
    bd, ad, _ = signal.cont2discrete((b, a), dt, method="zoh")
    return np.ravel(bd), np.ravel(ad)


def noise_response(*, seed: int, half_width: float, distribution: int, samples_per_cycle: int,
                   t0: float, order: int, rc: float, sample_times: np.ndarray,
                   window_edges: np.ndarray) -> NoiseResponse:
    """The response to the noise that starts at tau t0 (value k held on
    [t0 + k d, t0 + (k + 1) d), d = 2 pi / samples_per_cycle; value k is sample k of the
    stream `seed`, instruments.noise).

    ``sample_times`` (>= t0): where the lock-in's X and Y are wanted (the value at the
    end of the last whole interval before each time); ``window_edges``
    (increasing, n_windows + 1 values): the Fourier windows.
    """
    from scipy import signal
    d = 2.0 * math.pi / samples_per_cycle
    t_end = max(float(sample_times[-1]) if len(sample_times) else t0, float(window_edges[-1]))
    n_total = int(math.ceil((t_end - t0) / d)) + 1
    bd, ad = _discrete_filter(order, rc, d)
    zx = np.zeros(max(len(ad), len(bd)) - 1)
    zy = zx.copy()
    # the filter's output k is its value at t0 + k d (the discretised filter is strictly
    # proper: output k has seen the values before interval k), the last one at or before
    # each sample time; the interval each window edge cuts
    last = np.floor((np.asarray(sample_times) - t0) / d).astype(np.int64)
    edges = (np.asarray(window_edges) - t0) / d
    x_at = np.zeros(len(last))
    y_at = np.zeros(len(last))
    cos_cum = np.zeros(len(edges))
    sin_cum = np.zeros(len(edges))
    run_c = run_s = 0.0
    buf = np.empty(CHUNK)
    for start in range(0, n_total, CHUNK):
        n = min(CHUNK, n_total - start)
        noise = buf[:n]
        noise_fill(noise, seed, start, half_width, distribution)
        k = np.arange(start, start + n)
        phase = t0 + (k + 0.5) * d
        c, s = noise * np.cos(phase), noise * np.sin(phase)
        xf, zx = signal.lfilter(bd, ad, 2.0 * c, zi=zx)
        yf, zy = signal.lfilter(bd, ad, 2.0 * s, zi=zy)
        sel = (last >= start) & (last < start + n)
        x_at[sel] = xf[last[sel] - start]
        y_at[sel] = yf[last[sel] - start]
        # cumulative integrals at the window edges (the interval an edge cuts: pro rata)
        cc = run_c + np.cumsum(c) * d
        ss = run_s + np.cumsum(s) * d
        sel = (edges >= start) & (edges < start + n)
        j = np.floor(edges[sel]).astype(np.int64) - start
        frac = edges[sel] - np.floor(edges[sel])
        before_c = np.where(j > 0, cc[np.maximum(j - 1, 0)], run_c)
        before_s = np.where(j > 0, ss[np.maximum(j - 1, 0)], run_s)
        cos_cum[sel] = before_c + frac * c[j] * d
        sin_cum[sel] = before_s + frac * s[j] * d
        run_c, run_s = cc[-1], ss[-1]
    return NoiseResponse(x_at, y_at, np.diff(cos_cum), np.diff(sin_cum))
