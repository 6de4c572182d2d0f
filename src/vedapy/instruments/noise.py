"""Measurement noise on the deflection signal (manual IV D; section VIII "Signal/Noise ratio").

What VEDA does (its Fortran source, read for the facts): one noise value per output
step (the "deflection points per cycle" of the drive period), drawn only after the
transient is over, uniform on [-a, a] with a = A0 10^(-SNR/20) (A0 the unconstrained
amplitude; the manual: S/N (dB) = 20 log10(S/N), "the ratio of the initial cantilever
amplitude to noise amplitude"), added to the observed signal before the lock-in and the
Fourier integrals; the tip-sample observables use the clean signal. Its generator is the
compiler's ``rand()``, unseeded: every run draws the same numbers, on that compiler only.

vedapy keeps the distribution and the amplitude convention and replaces the generator by
one with a documented algorithm, chosen by a seed ("same seed, same image"): integer
arithmetic, so the uniform values are identical on every platform (the Gaussian ones to
the last bit of the platform's log and cos):

Generator: SplitMix64 (Steele, Lea & Flood, "Fast splittable pseudorandom number
generators", OOPSLA 2014; the seeding generator of xoshiro256**). Its state after k
steps is ``seed + k * 0x9E3779B97F4A7C15 (mod 2^64)``, so the k-th output (k = 0, 1, ...)
is a pure function of (seed, k)::

    z = seed + (k + 1) * 0x9E3779B97F4A7C15        (mod 2^64)
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9        (mod 2^64)
    z = (z ^ (z >> 27)) * 0x94D049BB133111EB        (mod 2^64)
    x_k = z ^ (z >> 31)

A counter-based generator needs no state but the index: a sample is the same whatever
the integrator's steps, restarts or chunking were, and a chunked run reproduces a
one-piece run exactly. Sample k of a stream is ``noise_value(seed, k, ...)``;
``noise_fill`` writes samples start, start + 1, ... into an array; the stateful form
``noise_next(state, ...)`` keeps ``[seed, next index]`` in a 2-element int64 array for a
compiled loop that draws in order.

From 64 bits to a number: u_k = (x_k >> 11) 2^-53, uniform on [0, 1) with 53 random bits.
Uniform noise (VEDA's): a (2 u_k - 1), on [-a, a), RMS a / sqrt(3). Gaussian noise
(an option VEDA lacks): Box-Muller on the pair (u_2k, u_2k+1) of the same stream,
sqrt(-2 ln(1 - u_2k)) cos(2 pi u_2k+1), scaled to the same RMS a / sqrt(3), so a given
S/N in dB means the same noise power for both distributions.

References
----------
Manual IV D (lock-in amplifiers and noise), section VIII (Signal/Noise ratio (dB)).
Reference outputs of SplitMix64 for seed 1234567: 6457827717110365317,
3203168211198807973, 9817491932198370423, ... (tested in tests/unit/test_noise.py).
"""
from __future__ import annotations

import math

import numpy as np

from ..numerics.jit import kernel

__all__ = ["NOISE_UNIFORM", "NOISE_GAUSSIAN", "DISTRIBUTIONS", "NS_SEED", "NS_INDEX",
           "NOISE_STATE_SIZE", "splitmix64", "uniform01", "noise_unit", "noise_value",
           "noise_fill", "noise_next", "noise_state", "noise_half_width", "noise_rms", "MAX_SEED"]

NOISE_UNIFORM = 0      # VEDA's: uniform on [-a, a)
NOISE_GAUSSIAN = 1     # normal, same RMS a/sqrt(3)
DISTRIBUTIONS = {"uniform": NOISE_UNIFORM, "gaussian": NOISE_GAUSSIAN}

# state of a stream drawn in order (int64 array)
NS_SEED = 0            # the seed, 0 <= seed < 2^63
NS_INDEX = 1           # index of the next sample
NOISE_STATE_SIZE = 2
MAX_SEED = 2**63 - 1   # the seed travels in int64 arrays

_GAMMA = np.uint64(0x9E3779B97F4A7C15)   # 2^64 / golden ratio, odd
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)
_S30, _S27, _S31, _S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)
_ONE = np.uint64(1)
_TWO_M53 = 2.0 ** -53
_SQRT3 = math.sqrt(3.0)
_TWO_PI = 2.0 * math.pi


@kernel(inline=True)
def splitmix64(seed, k):
    """The k-th output (k = 0, 1, ...) of SplitMix64 seeded with `seed` (a uint64)."""
    z = np.uint64(seed) + (np.uint64(k) + _ONE) * _GAMMA
    z = (z ^ (z >> _S30)) * _MIX1
    z = (z ^ (z >> _S27)) * _MIX2
    return z ^ (z >> _S31)


@kernel(inline=True)
def uniform01(seed, k):
    """Sample k of the stream `seed`, uniform on [0, 1): the top 53 bits of splitmix64."""
    return np.float64(splitmix64(seed, k) >> _S11) * _TWO_M53


@kernel(inline=True)
def noise_unit(seed, k, distribution):
    """Sample k of the stream `seed` with RMS 1/sqrt(3) ('unit' half-width a = 1).

    distribution: NOISE_UNIFORM -> 2u - 1 on [-1, 1); NOISE_GAUSSIAN -> Box-Muller on
    the uniforms 2k and 2k + 1, scaled to the uniform's RMS 1/sqrt(3).
    """
    if distribution == NOISE_GAUSSIAN:
        u1 = uniform01(seed, 2 * k)
        u2 = uniform01(seed, 2 * k + 1)
        # 1 - u1 is in (0, 1]: the logarithm is finite
        return math.sqrt(-2.0 * math.log(1.0 - u1)) * math.cos(_TWO_PI * u2) / _SQRT3
    return 2.0 * uniform01(seed, k) - 1.0


@kernel
def noise_value(seed, k, half_width, distribution):
    """Noise sample k of the stream `seed` [unit of `half_width`]: uniform on
    [-half_width, half_width), or Gaussian of the same RMS half_width/sqrt(3)."""
    return half_width * noise_unit(seed, k, distribution)


@kernel
def noise_fill(out, seed, start, half_width, distribution):
    """out[i] = noise_value(seed, start + i, half_width, distribution) (no allocation)."""
    for i in range(out.shape[0]):
        out[i] = half_width * noise_unit(seed, start + i, distribution)


@kernel
def noise_next(state, half_width, distribution):
    """The next sample of the stream in `state` ([seed, next index], int64), advancing it."""
    k = state[NS_INDEX]
    state[NS_INDEX] = k + 1
    return half_width * noise_unit(state[NS_SEED], k, distribution)


def noise_state(seed: int, start: int = 0) -> np.ndarray:
    """A stream's state array: [seed, index of the next sample]."""
    seed = _check_seed(seed)
    if isinstance(start, bool) or not isinstance(start, (int, np.integer)) or start < 0:
        raise ValueError(f"noise start index = {start!r}: expected an integer >= 0")
    return np.array([seed, start], dtype=np.int64)


def _check_seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed <= MAX_SEED:
        raise ValueError(f"noise.seed = {seed!r} is out of range: allowed an integer "
                         f"0 <= seed <= {MAX_SEED} (2^63 - 1)")
    return int(seed)


def noise_half_width(signal_to_noise_db: float, free_amplitude: float) -> float:
    """VEDA's noise amplitude a = A0 10^(-SNR/20) [unit of `free_amplitude`]: the half
    width of the uniform noise (manual section VIII: S/N (dB) = 20 log10(S/N), S the
    unconstrained amplitude A0, N the noise amplitude)."""
    if not math.isfinite(signal_to_noise_db):
        raise ValueError(f"noise.signal_to_noise = {signal_to_noise_db!r} is not a finite number")
    if not free_amplitude > 0:
        raise ValueError(f"free amplitude = {free_amplitude!r} must be > 0")
    return free_amplitude * 10.0 ** (-signal_to_noise_db / 20.0)


def noise_rms(signal_to_noise_db: float, free_amplitude: float) -> float:
    """RMS of the noise, both distributions: a / sqrt(3) [unit of `free_amplitude`]."""
    return noise_half_width(signal_to_noise_db, free_amplitude) / _SQRT3

