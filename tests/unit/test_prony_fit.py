"""vedapy fit-prony: recovery of known series, the manual's polypropylene case, bad input."""
from __future__ import annotations

import math
import tomllib
from importlib import resources

import numpy as np
import pytest

from vedapy.cli import main
from vedapy.config.errors import ConfigError
from vedapy.prony import DMAData, PronySeries, fit_prony, fit_quality, read_dma_csv

TAUS = np.geomspace(2e-3, 1e-7, 7)
TRUE = PronySeries(1.5e9, np.array([0.1, 0.3, 0.2, 0.5, 0.4, 0.25, 0.6]) * 1e9, TAUS)
F = np.geomspace(1.0, 1e8, 40)


def _data(series=TRUE, noise=0.0, seed=1):
    rng = np.random.default_rng(seed)
    return DMAData(F, series.storage(F) * (1 + noise * rng.standard_normal(F.size)),
                   series.loss(F) * (1 + noise * rng.standard_normal(F.size)))


def test_moduli_formulas_are_eq_54_55_and_the_relaxation_modulus_eq_52():
    """One element: G' = Ginf + G w^2 t^2/(1 + w^2 t^2), G'' = G w t/(1 + w^2 t^2);
    psi(0) = Ginf + G, psi(inf) = Ginf; G' -> psi(0) at high frequency."""
    s = PronySeries(2.0, np.array([3.0]), np.array([0.5]))
    w = 2 * math.pi * 0.7
    assert s.storage([0.7])[0] == pytest.approx(2.0 + 3.0 * (w * 0.5) ** 2 / (1 + (w * 0.5) ** 2))
    assert s.loss([0.7])[0] == pytest.approx(3.0 * w * 0.5 / (1 + (w * 0.5) ** 2))
    assert s.relaxation(0.0) == pytest.approx(5.0) and s.relaxation(1e3) == pytest.approx(2.0)
    assert s.storage([1e9])[0] == pytest.approx(5.0, rel=1e-9)


def test_exact_data_recovers_the_series():
    """Noise-free data on the fit's own relaxation times: every modulus to 1e-6."""
    fit = fit_prony(_data(), 7, 1e-7, 2e-3)
    np.testing.assert_allclose(fit.relaxation_times, TAUS, rtol=1e-12)
    np.testing.assert_allclose(fit.moduli, TRUE.moduli, rtol=1e-6)
    assert fit.modulus_relaxed == pytest.approx(TRUE.modulus_relaxed, rel=1e-6)


def test_noisy_data_fits_to_the_noise_and_nonlinear_refinement_never_worsens():
    data = _data(noise=0.02)
    lin = fit_prony(data, 7, 1e-7, 2e-3)
    q = fit_quality(data, lin)
    assert q["storage_rms"] < 0.03 and q["loss_rms"] < 0.03      # 2% scatter
    non = fit_prony(data, 7, 1e-7, 2e-3, nonlinear=True)
    qn = fit_quality(data, non)
    assert qn["storage_rms"] ** 2 + qn["loss_rms"] ** 2 <= q["storage_rms"] ** 2 + q["loss_rms"] ** 2 + 1e-12
    assert np.all(non.moduli >= 0) and np.all((non.relaxation_times >= 1e-7 * (1 - 1e-9))
                                              & (non.relaxation_times <= 2e-3 * (1 + 1e-9)))


def test_polypropylene_example_recovers_vedas_series(tmp_path):
    """The packaged polypropylene data (VEDA's 7-term series + 2% scatter): the CLI
    writes a TOML fragment whose moduli are within 10% of VEDA's, and a figure."""
    src = resources.files("vedapy.examples") / "data" / "polypropylene-dma.csv"
    out, png = tmp_path / "fit.toml", tmp_path / "fit.png"
    assert main(["fit-prony", str(src), "--terms", "7", "--tau-min", "0.1 us",
                 "--tau-max", "2 ms", "-o", str(out), "--plot", str(png)]) == 0
    table = tomllib.loads(out.read_text())["sample"]["viscoelastic"]
    assert table["model"] == "prony"
    veda = np.array([1.49e-01, 1.05e-01, 4.17e-01, 2.55e-01, 5.37e-01, 3.44e-01, 5.77e-01]) * 1e9
    got = np.array([float(v.split()[0]) for v in table["moduli"]])
    np.testing.assert_allclose(got, veda, rtol=0.1)
    assert float(table["modulus_relaxed"].split()[0]) == pytest.approx(1.8585e9, rel=0.02)
    assert png.stat().st_size > 10_000


@pytest.mark.parametrize("text, message", [
    ("", "is empty"),
    ("frequency [Hz],storage [Pa]\n1,2\n", "lacks the column(s) loss"),
    ("frequency [Hz],storage [Pa],loss [Pa]\n1,2,x\n", "row 2: loss = 'x' is not a number"),
    ("frequency [Hz],storage [Pa],loss [Pa]\n1,2,3\n2,-1,3\n", "row 3: storage = -1 Pa; must be > 0"),
    ("frequency [Hz],storage [Pa],loss [Pa]\n1,2,3\n", "1 distinct frequencies"),
])
def test_bad_data_gives_a_clear_error(tmp_path, text, message):
    p = tmp_path / "d.csv"
    p.write_text(text)
    with pytest.raises(ConfigError, match=None) as exc:
        read_dma_csv(p)
    assert message in str(exc.value)


def test_unsorted_data_is_sorted_and_units_are_read(tmp_path):
    p = tmp_path / "d.csv"
    p.write_text("frequency [kHz], storage [GPa], loss [MPa]\n2,1.5,30\n1,1.4,20\n")
    d = read_dma_csv(p)
    np.testing.assert_allclose(d.frequency, [1e3, 2e3])
    np.testing.assert_allclose(d.storage, [1.4e9, 1.5e9])
    np.testing.assert_allclose(d.loss, [2e7, 3e7])


@pytest.mark.parametrize("terms, lo, hi, message", [
    (0, 1e-7, 1e-3, "--terms = 0"),
    (3, -1e-7, 1e-3, "must be > 0 s"),
    (3, 1e-3, 1e-7, "must be below"),
])
def test_bad_fit_settings(terms, lo, hi, message):
    with pytest.raises(ConfigError) as exc:
        fit_prony(_data(), terms, lo, hi)
    assert message in str(exc.value)
