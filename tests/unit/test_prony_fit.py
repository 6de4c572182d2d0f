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
from vedapy.units import to_si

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
    table = tomllib.loads(out.read_text())["viscoelastic"]
    assert table["model"] == "prony"
    veda = np.array([1.49e-01, 1.05e-01, 4.17e-01, 2.55e-01, 5.37e-01, 3.44e-01, 5.77e-01]) * 1e9
    got = np.array([to_si(v, "GPa") for v in table["moduli"]])
    np.testing.assert_allclose(got, veda, rtol=0.1)
    assert to_si(table["modulus_relaxed"], "GPa") == pytest.approx(1.8585e9, rel=0.02)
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
    (51, 1e-7, 1e-3, "--terms = 51; allowed 1 to 50"),
    (3, -1e-7, 1e-3, "must be > 0 s"),
    (3, 1e-3, 1e-7, "must be below"),
])
def test_bad_fit_settings(terms, lo, hi, message):
    with pytest.raises(ConfigError) as exc:
        fit_prony(_data(), terms, lo, hi)
    assert message in str(exc.value)


# --- what fit-prony writes: positive moduli only, a config that runs ----------------------

PP = resources.files("vedapy.examples") / "data" / "polypropylene-dma.csv"


def _fit_cli(tmp_path, capsys, data, *options):
    out, png = tmp_path / "fit.toml", tmp_path / "fit.png"
    assert main(["fit-prony", str(data), "-o", str(out), "--plot", str(png), *options]) == 0
    printed = capsys.readouterr().out
    return tomllib.loads(out.read_text())["viscoelastic"], out.read_text(), printed


def _pasted_into_example_3(fragment: str) -> dict:
    """am-approach-basic/3 with the fragment in place of its viscoelastic line and without
    its youngs_modulus, as the fragment's comment says."""
    import vedapy
    lines = []
    for line in vedapy.examples.text("am-approach-basic/3").splitlines():
        if line.startswith("viscoelastic ="):
            lines.append(fragment)
        elif not line.startswith("youngs_modulus ="):
            lines.append(line)
    return tomllib.loads("\n".join(lines))


def test_arms_that_fit_to_zero_are_dropped():
    """Exact data of a 2-arm series fitted with 30 log-spaced times that miss both: the
    least squares holds all but the neighbours of the two times at zero; those are
    dropped, the rest are positive and the kept arms alone still match the data (the
    relative deviations of a 30-term grid, 0.6 % and 2.5 %)."""
    true = PronySeries(1e9, np.array([0.8e9, 0.5e9]), np.array([3.3e-4, 2.2e-6]))
    data = _data(true)
    fit = fit_prony(data, 30, 1e-7, 1e-2)
    assert 2 <= fit.moduli.size <= 6
    assert np.all(fit.moduli > 0) and fit.modulus_relaxed > 0
    assert fit.relaxation_times.size == fit.moduli.size
    q = fit_quality(data, fit)
    assert q["storage_max"] < 0.01 and q["loss_max"] < 0.03


@pytest.mark.parametrize("options", [["--terms", "50"], ["--terms", "50", "--nonlinear"],
                                     ["--terms", "7", "--tau-min", "0.1 us", "--tau-max", "2 ms"]])
def test_output_has_positive_moduli_reports_the_count_and_pastes_into_a_config(tmp_path, capsys, options):
    """50 arms on the polypropylene data: most fit to zero (the linear solver left them a
    rounding error below zero before). What is written has only positive moduli, as many
    as reported, and pasted into am-approach-basic/3 the config parses and runs."""
    import vedapy
    table, text, printed = _fit_cli(tmp_path, capsys, PP, *options)
    moduli = [to_si(v, "GPa") for v in table["moduli"]]
    assert all(m > 0 for m in moduli) and to_si(table["modulus_relaxed"], "GPa") > 0
    assert len(table["relaxation_times"]) == len(moduli)
    terms = int(options[1])
    assert f"kept {len(moduli)} of {terms} Maxwell arms" in printed
    assert f"{len(moduli)} Maxwell arms kept of {terms} fitted" in text
    if terms == 50:
        assert len(moduli) < 50 and f"({50 - len(moduli)} fitted to zero and dropped)" in printed
    cfg = _pasted_into_example_3(text)
    parsed = vedapy.parse(cfg)
    ve = parsed.sample.params.viscoelastic
    assert ve.model == "prony" and len(ve.moduli) == len(moduli)
    np.testing.assert_allclose(ve.moduli, moduli, rtol=1e-12)
    if options[-1] == "2 ms":      # and runs: a short approach that taps the sample
        cfg["approach"] = {"z_start": "58 nm", "z_end": "57.5 nm", "velocity": "1e5 nm/s"}
        cfg["simulation"].update(points=3, transient_cycles=20)
        cfg["output"] = {"x_axis": "z"}
        ds = vedapy.run(cfg)
        assert ds.attrs["status"] == "complete"
        assert float(ds.amplitude.max()) < 59e-9                          # in contact
        assert float(ds.dissipated_energy.max()) > 0                     # a relaxing sample


def test_fit_and_config_take_the_same_number_of_arms():
    from pydantic import ValidationError

    from vedapy.interactions.viscoelastic import options
    from vedapy import prony
    n = options.MAX_PRONY_TERMS
    assert prony.MAX_PRONY_TERMS is n
    options.Prony(moduli=["1 GPa"] * n, relaxation_times=["1 us"] * n)
    with pytest.raises(ValidationError, match=f"1 to {n} values"):
        options.Prony(moduli=["1 GPa"] * (n + 1), relaxation_times=["1 us"] * (n + 1))
    assert fit_prony(_data(), n, 1e-8, 1e-1).moduli.size <= n
    with pytest.raises(ConfigError, match=f"allowed 1 to {n}"):
        fit_prony(_data(), n + 1, 1e-8, 1e-1)


@pytest.mark.parametrize("setup, args, message", [
    (None, ["missing.csv"], "cannot read"),
    ("frequency [Hz],storage [Pa]\n1,2\n", ["d.csv"], "lacks the column(s) loss"),
    ("frequency [Hz],storage [Hz],loss [Pa]\n1,2,3\n2,3,4\n", ["d.csv"], "is a frequency"),
    ("frequency [Hz],storage [Pa],loss [Pa]\n1,2,3\n2,nan,4\n", ["d.csv"], "must be > 0"),
    (b"\x89PNG\r\n\x1a\n\x00\x00", ["d.csv"], "not a CSV text file"),
    ("pp", ["d.csv", "--terms", "0"], "--terms = 0; allowed 1 to 50"),
    ("pp", ["d.csv", "--terms", "1000"], "--terms = 1000; allowed 1 to 50"),
    ("pp", ["d.csv", "--tau-min", "1 ms", "--tau-max", "1 us"], "must be below --tau-max"),
    ("pp", ["d.csv", "--tau-min", "abc"], "--tau-min = 'abc' is not a quantity"),
    ("pp", ["d.csv", "-o", "d.csv"], "-o d.csv: a TOML config needs the extension .toml"),
    ("pp", ["d.csv", "--plot", "d.csv"], "--plot d.csv: a figure needs the extension .png"),
    ("pp", ["d.csv", "--plot", "fit.xyz"], "--plot fit.xyz: a figure needs the extension .png"),
    ("pp", ["d.csv", "-o", "f.toml", "--plot", "missing/f.png"], "the folder 'missing' does not exist"),
])
def test_cli_errors_are_one_line_and_write_nothing(tmp_path, monkeypatch, capsys, setup, args, message):
    monkeypatch.chdir(tmp_path)
    data = tmp_path / "d.csv"
    if setup == "pp":
        data.write_bytes(PP.read_bytes())
    elif isinstance(setup, bytes):
        data.write_bytes(setup)
    elif setup is not None:
        data.write_text(setup)
    before = data.read_bytes() if data.exists() else None
    assert main(["fit-prony", *args]) != 0
    err = capsys.readouterr().err
    assert err.startswith(("vedapy: error: fit-prony: ", "vedapy: error: --tau", "vedapy: error: -o ",
                           "vedapy: error: --plot "))
    assert err.count("\n") == 1 and "Traceback" not in err and message in err
    assert sorted(p.name for p in tmp_path.iterdir()) == (["d.csv"] if setup else [])
    assert (data.read_bytes() if data.exists() else None) == before


def test_writes_no_temporary_file_beside_the_outputs(tmp_path, capsys):
    data = tmp_path / "pp.csv"
    data.write_bytes(PP.read_bytes())
    assert main(["fit-prony", str(data)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pp-prony.png", "pp-prony.toml", "pp.csv"]
    assert data.read_bytes() == PP.read_bytes()
