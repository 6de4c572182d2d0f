"""The deflection-noise generator (vedapy.instruments.noise): SplitMix64, VEDA's uniform
noise of half width A0 10^(-SNR/20), and a Gaussian of the same RMS.

Statistical tolerances are 5 standard errors of the estimate for N samples (the streams
are deterministic, so each test gives the same verdict on every run and platform).
"""
import math

import numpy as np
import pytest
from scipy import stats

from vedapy.config.errors import ConfigError, from_validation_error
from vedapy.config.instruments import NoiseConfig
from vedapy.instruments.noise import (
    MAX_SEED, NOISE_GAUSSIAN, NOISE_UNIFORM, NS_INDEX, noise_fill, noise_half_width, noise_next,
    noise_rms, noise_state, noise_value, splitmix64, uniform01)
from pydantic import ValidationError

N = 200_000
SE5 = 5.0 / math.sqrt(N)          # 5 standard errors of a correlation coefficient


def _mask(x):
    return x & (2**64 - 1)


def reference_splitmix64(seed, k):
    """SplitMix64 as published (Steele, Lea & Flood 2014), in Python integers."""
    z = _mask(seed + (k + 1) * 0x9E3779B97F4A7C15)
    z = _mask((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9)
    z = _mask((z ^ (z >> 27)) * 0x94D049BB133111EB)
    return z ^ (z >> 31)


def draw(seed, n=N, distribution=NOISE_UNIFORM, half_width=1.0, start=0):
    out = np.empty(n)
    noise_fill(out, seed, start, half_width, distribution)
    return out


def test_published_reference_values():
    # the SplitMix64 test vector for seed 1234567 (the one quoted with its reference code)
    assert [int(splitmix64(1234567, k)) for k in range(5)] == [
        6457827717110365317, 3203168211198807973, 9817491932198370423,
        4593380528125082431, 16408922859458223821]
    # seed 0: 0xE220A8397B1DCDAF, ... ; the first uniform numbers [0, 1) and noise values
    # [-1, 1) that follow from them, so that any change of the generator is caught
    assert [int(splitmix64(0, k)) for k in range(3)] == [
        16294208416658607535, 7960286522194355700, 487617019471545679]
    assert [uniform01(0, k) for k in range(3)] == [
        (16294208416658607535 >> 11) * 2.0**-53, (7960286522194355700 >> 11) * 2.0**-53,
        (487617019471545679 >> 11) * 2.0**-53]
    np.testing.assert_allclose(draw(0, 4), [0.7666216164272852, -0.13694400590298006,
                                            -0.9471324568148045, 0.941763956307657], rtol=0, atol=0)


@pytest.mark.parametrize("seed", [0, 1, 42, 2**32 + 7, MAX_SEED])
def test_kernel_matches_reference_implementation(seed):
    for k in (0, 1, 2, 1000, 2**40 + 3):
        assert int(splitmix64(seed, k)) == reference_splitmix64(seed, k)


def test_same_seed_same_sequence_in_any_order_or_chunking():
    whole = draw(7, 1000)
    # in chunks, from a state drawn in order, and one index at a time in reverse
    chunks = np.concatenate([draw(7, 300, start=0), draw(7, 700, start=300)])
    state = noise_state(7)
    in_order = np.array([noise_next(state, 1.0, NOISE_UNIFORM) for _ in range(1000)])
    reverse = np.array([noise_value(7, k, 1.0, NOISE_UNIFORM) for k in range(999, -1, -1)])[::-1]
    assert np.array_equal(whole, chunks) and np.array_equal(whole, in_order)
    assert np.array_equal(whole, reverse)
    assert state[NS_INDEX] == 1000
    assert np.array_equal(draw(7, 1000, NOISE_GAUSSIAN), draw(7, 1000, NOISE_GAUSSIAN))


def test_different_seeds_give_uncorrelated_sequences():
    a, b, c = draw(0), draw(1), draw(2**62)
    assert not np.any(a[:100] == b[:100])
    for x, y in ((a, b), (a, c), (b, c)):
        assert abs(np.corrcoef(x, y)[0, 1]) < SE5


@pytest.mark.parametrize("seed", [0, 12345])
def test_uniform_moments_and_distribution(seed):
    x = draw(seed)
    assert x.min() >= -1.0 and x.max() < 1.0
    # mean 0 (sd 1/sqrt(3N)), variance 1/3 (sd sqrt(4/45 / N)), kurtosis 9/5
    assert abs(x.mean()) < 5 / math.sqrt(3 * N)
    assert abs(x.var() - 1 / 3) < 5 * math.sqrt(4 / 45 / N)
    assert abs(stats.kurtosis(x, fisher=False) - 1.8) < 0.01
    assert stats.kstest(x, stats.uniform(loc=-1, scale=2).cdf).pvalue > 1e-3


@pytest.mark.parametrize("seed", [0, 12345])
def test_gaussian_moments_and_distribution(seed):
    x = draw(seed, distribution=NOISE_GAUSSIAN)
    sigma = 1 / math.sqrt(3)          # the RMS of the uniform noise of the same half width
    assert abs(x.mean()) < 5 * sigma / math.sqrt(N)
    assert abs(x.var() / sigma**2 - 1) < 5 * math.sqrt(2 / N)
    assert abs(stats.kurtosis(x, fisher=False) - 3.0) < 5 * math.sqrt(24 / N)
    assert stats.kstest(x, stats.norm(scale=sigma).cdf).pvalue > 1e-3


@pytest.mark.parametrize("distribution", [NOISE_UNIFORM, NOISE_GAUSSIAN])
def test_successive_samples_are_uncorrelated(distribution):
    x = draw(3, distribution=distribution)
    for lag in (1, 2, 3, 10):
        rho = np.corrcoef(x[:-lag], x[lag:])[0, 1]
        assert abs(rho) < SE5, (lag, rho)
    # white: the periodogram is flat (no band holds much more than its share of power)
    power = np.abs(np.fft.rfft(x))**2
    bands = np.array([b.mean() for b in np.array_split(power[1:], 20)])
    assert np.all(np.abs(bands / bands.mean() - 1) < 0.1)


@pytest.mark.parametrize("distribution", [NOISE_UNIFORM, NOISE_GAUSSIAN])
@pytest.mark.parametrize("snr_db", [20.0, 30.0, 80.0])
def test_signal_to_noise_in_db(snr_db, distribution):
    a0 = 10e-9
    a = noise_half_width(snr_db, a0)
    assert 20 * math.log10(a0 / a) == pytest.approx(snr_db, rel=1e-12)   # manual VIII
    x = draw(5, distribution=distribution, half_width=a)
    rms = math.sqrt(np.mean(x**2))
    # RMS a/sqrt(3) for both: A0 / RMS = sqrt(3) 10^(SNR/20)
    assert rms == pytest.approx(noise_rms(snr_db, a0), rel=5 * math.sqrt(2 / N))
    assert a0 / rms == pytest.approx(math.sqrt(3) * 10 ** (snr_db / 20), rel=5 * math.sqrt(2 / N))
    if distribution == NOISE_UNIFORM:
        assert np.max(np.abs(x)) <= a


@pytest.mark.parametrize("seed", [-1, MAX_SEED + 1, 1.5, True, "0"])
def test_bad_seed_is_refused(seed):
    with pytest.raises(ValueError, match=r"noise.seed = .* allowed an integer 0 <= seed <= "):
        noise_state(seed)


def test_noise_config():
    assert NoiseConfig().signal_to_noise is None          # no noise by default
    cfg = NoiseConfig(signal_to_noise=30, seed=4, distribution="gaussian")
    assert (cfg.signal_to_noise, cfg.seed) == (30.0, 4)
    for bad, message in (({"signal_to_noise": -3}, r"noise.signal_to_noise = -3 .* allowed >= 0"),
                         ({"seed": -1}, r"noise.seed"),
                         ({"distribution": "pink"}, r"noise.distribution")):
        with pytest.raises(ValidationError) as err:
            NoiseConfig(**bad)
        with pytest.raises(ConfigError, match=message):
            raise from_validation_error(err.value, "noise", NoiseConfig)
