"""Time histories of the approach tools are labelled with the A/A0 their data satisfy, are
recorded at the first crossing in the direction of travel, and a ratio that is never
crossed is reported (result attributes, a ResultWarning, the CLI's warning line)."""
import math
import re

import numpy as np
import pytest

import vedapy
from vedapy.cli import main
from vedapy.config.load import dumps_toml
from vedapy.notices import ResultWarning
from vedapy.results.io import read_result

A0 = 30e-9
F1 = 350e3
SPP = 400


def config(z_start, z_end, ratios, cycles, velocity="20000 nm/s"):
    """am-approach-basic/1 over a few nanometres in 20 windows: at 20000 nm/s 9 cycles per
    window, A/A0 changes by up to 0.04 from one window to the next."""
    cfg = vedapy.examples.load("am-approach-basic/1")
    cfg["approach"].update(z_start=z_start, z_end=z_end, velocity=velocity)
    cfg["simulation"].update(points=20, transient_cycles=100, points_per_cycle=SPP)
    cfg["output"]["time_histories"] = {"amplitude_ratios": ratios, "cycles": cycles}
    return cfg


SAMPLED = 5e-5    # the sum over samples is a rectangle rule: on a curve A/A0 drifts within
                  # the history, which leaves an end error of about dA / (2 SPP A) (measured
                  # 1e-5 here; at fixed Z the two agree to 4e-9)


def sampled_ratio(deflection):
    """A/A0 of a sampled history: the first-harmonic Fourier sum of its samples (whole
    cycles, SPP per cycle), independent of the engine's integrals."""
    u = deflection[np.isfinite(deflection)]
    theta = 2 * math.pi * np.arange(u.size) / SPP
    return 2 * abs(np.sum(u * np.exp(-1j * theta))) / u.size / A0


def test_approach_history_is_labelled_with_its_own_ratio():
    ds = vedapy.run(config("30 nm", "20 nm", [0.9], 9))
    per = ds.attrs["cycles_per_point"]
    assert per == 9 and ds.sizes["history"] == 1
    actual = float(ds.history_amplitude_ratio[0])
    assert float(ds.history_requested_ratio[0]) == 0.9
    assert int(ds.history_cycles[0]) == 9
    # the label is what the sampled data give ...
    assert sampled_ratio(ds.deflection.values[0]) == pytest.approx(actual, abs=SAMPLED)
    # ... and, a history of one whole window, exactly that window's point of the curve
    z_start = float(ds.history_z[0])
    half = 0.5 * per * 20e-6 / F1                     # half a window of Z [m]
    k = int(np.argmin(np.abs(ds.z.values - (z_start - half))))
    assert float(ds.amplitude_ratio[k]) == pytest.approx(actual, rel=1e-12)
    # recorded at the first crossing: the window before it crossed 0.9 downwards
    ratio = ds.amplitude_ratio.values
    assert ratio[k - 2] >= 0.9 > ratio[k - 1]
    assert np.all(ratio[:k - 1] >= 0.9)
    assert actual < 0.9 and 0.9 - actual <= ratio[k - 2] - ratio[k]   # within the windows' step
    assert "histories_not_recorded" not in ds.attrs


def test_a_ratio_never_reached_is_reported_not_faked():
    with pytest.warns(ResultWarning, match=r"A/A0 = 0.01 not recorded: A/A0 never fell below it"):
        ds = vedapy.run(config("30 nm", "20 nm", [0.9, 0.01], 3))
    assert list(ds.history_requested_ratio.values) == [0.9]
    assert int(ds.history_cycles[0]) == 3
    assert sampled_ratio(ds.deflection.values[0]) == pytest.approx(float(ds.history_amplitude_ratio[0]),
                                                                   abs=SAMPLED)
    assert list(ds.attrs["histories_not_recorded"]) == [0.01]
    smallest = ds.amplitude_ratio.values.min()
    assert f"smallest A/A0 {smallest:.4g}" in ds.attrs["histories_not_recorded_reasons"]


def test_a_start_beyond_the_ratio_records_nothing():
    """Starting at 22 nm the first window is already below 0.9 (about 0.78): no crossing."""
    with pytest.warns(ResultWarning, match="already below it at the first output point"):
        ds = vedapy.run(config("22 nm", "20 nm", [0.9], 3))
    assert "history" not in ds.dims
    assert float(ds.amplitude_ratio[0]) < 0.9
    assert list(ds.attrs["histories_not_recorded"]) == [0.9]


def test_retract_records_where_the_amplitude_rises_through_the_ratio():
    """(slower, 105 cycles a window: at 20000 nm/s the amplitude lags far behind Z)"""
    ds = vedapy.run(config("20 nm", "32 nm", [0.9, 0.8], 105, velocity="2000 nm/s"))
    ratio = ds.amplitude_ratio.values
    assert ratio[-1] > 0.99 and ratio[0] < 0.8           # A/A0 rises on the retract
    assert list(ds.history_requested_ratio.values) == [0.8, 0.9]    # in the order they were met
    for j, r in enumerate((0.8, 0.9)):
        actual = float(ds.history_amplitude_ratio[j])
        assert actual > r
        assert sampled_ratio(ds.deflection.values[j]) == pytest.approx(actual, abs=SAMPLED)
        k = int(np.argmin(np.abs(ratio - actual)))
        assert ratio[k] == pytest.approx(actual, rel=1e-12)           # one whole window
        assert ratio[k - 2] <= r < ratio[k - 1]                         # first upward crossing
    assert np.all(np.diff(ds.history_z.values) > 0)


def test_the_cli_prints_the_warning_as_one_line(tmp_path, capsys):
    path = tmp_path / "short.toml"
    path.write_text(dumps_toml(config("30 nm", "20 nm", [0.01], 3)))
    assert main(["run", str(path), "-q", "-o", str(tmp_path / "short.nc")]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert re.fullmatch(r"vedapy: warning: time history at A/A0 = 0\.01 not recorded: A/A0 never "
                        r"fell below it \(smallest A/A0 0\.\d+\)", err[0])
    # (netCDF gives a one-element list back as a scalar)
    assert np.atleast_1d(read_result(tmp_path / "short.nc").attrs["histories_not_recorded"]).tolist() == [0.01]
