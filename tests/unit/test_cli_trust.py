"""The command line never loses what a user saved, checks every output before the run,
refuses runs that cannot fit, and answers every failure with one line, never a traceback.

The runs here are a short, nearly free approach (1 nm of Z, about 1,800 drive cycles) so
that the checks cost a second each once the engine is compiled.
"""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import tomli_w

import vedapy
from vedapy.cli import main
from vedapy.results.io import read_result
from vedapy.config.errors import ConfigError
from vedapy.engine.run import Integrator
from vedapy.tools.size import RunSize, check_run_size

SHORT = {"approach": {"z_start": "36 nm", "z_end": "35 nm"},
         "simulation": {"points": 4, "transient_cycles": 20},
         "output": {"time_histories": {"amplitude_ratios": []}}}


def short_config() -> dict:
    cfg = vedapy.examples.load("am-approach-basic/1")
    for section, values in SHORT.items():
        cfg.setdefault(section, {}).update(values)
    cfg["simulation"].pop("points_per_cycle")     # (no histories: it would be warned about)
    return cfg


@pytest.fixture
def short_toml(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "mine.toml"
    path.write_text(tomli_w.dumps(short_config()))
    return path


@pytest.fixture
def no_integration(monkeypatch):
    """Fail the test if anything integrates (a check that must come before the run)."""
    def refuse(*args, **kwargs):
        raise AssertionError("integrated before the check")
    monkeypatch.setattr(Integrator, "advance", refuse)


def run_cli(capsys, *argv):
    status = main(list(map(str, argv)))
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    return status, out, err


# ---- data loss ---------------------------------------------------------------------------

def test_rerun_from_a_result_never_overwrites_it(short_toml, capsys):
    assert run_cli(capsys, "run", short_toml, "-q", "-o", "victim.nc")[0] == 0
    before = Path("victim.nc").read_bytes()
    status, out, _ = run_cli(capsys, "run", "victim.nc", "-q", "--set", "approach.velocity=400")
    assert status == 0
    assert Path("victim.nc").read_bytes() == before
    assert "wrote victim-rerun.nc" in out
    rerun = read_result("victim-rerun.nc")
    assert "velocity = 400" in rerun.attrs["config"]


def test_output_naming_the_input_is_refused(short_toml, capsys, no_integration):
    text = short_toml.read_text()
    status, _, err = run_cli(capsys, "run", "mine.toml", "-o", "mine.toml")
    assert status == 2 and "-o mine.toml" in err and ".nc" in err
    assert short_toml.read_text() == text
    # the same file through another spelling of its path
    status, _, err = run_cli(capsys, "run", short_toml, "--plot", f"./{short_toml.name}")
    assert status == 2 and short_toml.read_text() == text


def test_result_input_is_never_its_own_output(short_toml, capsys):
    assert run_cli(capsys, "run", short_toml, "-q", "-o", "a.nc")[0] == 0
    before = Path("a.nc").read_bytes()
    status, _, err = run_cli(capsys, "run", "a.nc", "-o", "./a.nc")
    assert status == 2 and "never overwrites its own input" in err
    assert Path("a.nc").read_bytes() == before


def test_default_name_never_replaces_an_existing_file(short_toml, capsys):
    Path("mine.nc").write_bytes(b"precious")
    status, out, _ = run_cli(capsys, "run", short_toml, "-q")
    assert status == 0 and "wrote mine-2.nc" in out and "mine.nc exists and is kept" in out
    assert Path("mine.nc").read_bytes() == b"precious"
    status, out, _ = run_cli(capsys, "run", short_toml, "-q", "--overwrite")
    assert status == 0 and "wrote mine.nc" in out
    assert Path("mine.nc").read_bytes()[:4] == b"\x89HDF"


def test_explicit_output_replaces_an_existing_file(short_toml, capsys):
    Path("out.nc").write_bytes(b"old")
    assert run_cli(capsys, "run", short_toml, "-q", "-o", "out.nc")[0] == 0
    assert Path("out.nc").read_bytes()[:4] == b"\x89HDF"


# ---- pre-flight: every output checked before the run --------------------------------------

@pytest.mark.parametrize("option,path,needle", [
    ("-o", "missing/r.nc", "the folder 'missing' does not exist"),
    ("-o", "r.toml", "needs the extension .nc"),
    ("-o", ".", "is a folder"),
    ("--plot", "r.nc", "a figure needs the extension .png"),
    ("--plot", "missing/f.png", "the folder 'missing' does not exist"),
    ("--csv", "r.txt", "needs the extension .csv"),
    ("--movie", "m.avi", "needs the extension .gif or .mp4"),
    ("--movie", "m.gif", "no sample surface to animate"),
])
def test_bad_output_fails_before_the_run(short_toml, capsys, no_integration, option, path, needle):
    status, _, err = run_cli(capsys, "run", short_toml, option, path)
    assert status == 2
    assert err.startswith("vedapy: error: ") and err.count("\n") == 1
    assert needle in err and f"{option} {path}" in err
    assert ".part" not in err and not any(Path().glob(".*part"))


def test_two_options_naming_one_file_are_refused(short_toml, capsys, no_integration):
    status, _, err = run_cli(capsys, "run", short_toml, "--plot", "f.png", "--movie", "f.png")
    assert status == 2


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write in any folder")
def test_unwritable_folder_fails_before_the_run(short_toml, capsys, no_integration, tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    status, _, err = run_cli(capsys, "run", short_toml, "-o", locked / "r.nc")
    assert status == 2 and "permission denied" in err


# ---- runs too large for the machine ---------------------------------------------------------

def test_a_61_million_cycle_approach_asks_for_confirmation(short_toml, capsys, no_integration):
    status, _, err = run_cli(capsys, "run", short_toml, "--set", 'approach.z_start="35 um"',
                             "--set", 'approach.z_end="0 nm"')
    assert status == 2
    # 35 um at 200 nm/s and 350 kHz: 61.25 million cycles, and the estimate says so
    assert "61,25" in err and "drive cycles" in err and "--yes" in err and "minutes" in err


def test_confirmation_lets_a_long_run_through_the_guard():
    size = RunSize(cycles=6.1e7, modes=1, output_points=500, history_samples=0, bytes=1e8)
    with pytest.raises(ConfigError, match="allow_long_run"):
        check_run_size(size, confirmed=False)
    check_run_size(size, confirmed=True)


def test_memory_beyond_the_machine_is_refused_even_when_confirmed(capsys, no_integration):
    # points_per_cycle = 100000 on 10,000 recorded cycles is 1e9 samples (used 24 GB, killed)
    cfg = short_config()
    cfg["tool"] = "single-point"
    for section in ("approach",):
        cfg.pop(section)
    cfg["output"] = {}
    cfg["point"] = {"z": "20 nm", "cycles": 10000, "history_cycles": 10000}
    cfg["simulation"] = {"points_per_cycle": 100000, "allow_long_run": True}
    with pytest.raises(ConfigError, match="more than this machine can give") as err:
        vedapy.run(cfg)
    assert "1,000,000,000 time-history samples" in str(err.value)


def test_huge_free_amplitude_is_refused_with_the_estimate(no_integration):
    # free_amplitude = "1 m" with the automatic Z range: 1.75e12 drive cycles
    cfg = short_config()
    cfg["approach"] = {}
    cfg["excitation"]["free_amplitude"] = "1 m"
    with pytest.raises(ConfigError, match="1,750,000,00"):
        vedapy.run(cfg, allow_long_run=True)


# ---- no tracebacks ----------------------------------------------------------------------------

@pytest.mark.parametrize("make,needle", [
    (lambda d: d / "missing.nc", "does not exist"),
    (lambda d: (d / "corrupt.nc").write_bytes(b"\x89HDF\r\n\x1a\n garbage") and d / "corrupt.nc",
     "corrupt.nc"),
    (lambda d: (d / "text.nc").write_text("tool = 'x'") and d / "text.nc", "not a NetCDF4 result"),
    (lambda d: d, "is a folder"),
    (lambda d: (d / "binary.toml").write_bytes(bytes(range(256))) and d / "binary.toml",
     "not a text file"),
    (lambda d: (d / "bad.toml").write_text("tool = [") and d / "bad.toml", "not valid TOML"),
])
def test_bad_config_files_give_one_line(tmp_path, capsys, make, needle):
    path = make(tmp_path)
    status, _, err = run_cli(capsys, "run", path)
    assert status == 2 and err.startswith("vedapy: error: ") and needle in err
    assert str(Path(path).name) in err


def test_unexpected_errors_are_one_line_too(capsys, monkeypatch):
    import vedapy.cli as cli

    def broken(args):
        raise KeyError("boom")
    monkeypatch.setattr(cli, "_cmd_run", broken)
    status, _, err = run_cli(capsys, "run")
    assert status == 2 and "internal error, KeyError" in err and "report" in err


ENTRY = "import sys; from vedapy.cli import main; sys.exit(main())"   # the console script


def _interrupt_after(seconds, *argv, cwd):
    proc = subprocess.Popen([sys.executable, "-c", ENTRY, *argv], cwd=cwd, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    time.sleep(seconds)
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    try:
        out, err = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:    # pragma: no cover - the defect this test is for
        proc.kill()
        raise AssertionError("Ctrl-C did not stop vedapy within 30 s")
    return proc.returncode, out, err, time.monotonic() - sent


@pytest.fixture(scope="module")
def entry_ready_s():
    """How long this machine takes, now, to start Python and import the console script's
    module: before that no program can catch Ctrl-C (on a loaded machine it took longer
    than the 0.15 s this test once waited, and the interpreter printed its traceback)."""
    start = time.monotonic()
    subprocess.run([sys.executable, "-c", "from vedapy.cli import main"], check=True)
    return time.monotonic() - start


@pytest.mark.parametrize("delay", [0.05, 0.5])
def test_ctrl_c_at_start_up_is_one_line(tmp_path, delay, entry_ready_s):
    # (during the imports of the run command and the engine's compile or cache load)
    status, out, err, _ = _interrupt_after(1.5 * entry_ready_s + delay, "run", "--example",
                                           "am-approach-basic/1", "-q", "-o", "x.nc", cwd=tmp_path)
    assert "Traceback" not in err
    assert status in (130, 0) and (status == 0 or "interrupted" in err)
    assert not (tmp_path / "x.nc").exists()


def test_ctrl_c_stops_a_pathological_run_at_once(tmp_path):
    """k = 1e-6 N/m (a cantilever that sticks to the sample) used to ignore Ctrl-C for
    16-22 s: the compiled loop now returns to Python every ~0.1 s whatever one cycle costs."""
    status, _, err, waited = _interrupt_after(
        8.0, "run", "--example", "am-approach-basic/1", "-q", "--set", "cantilever.k=1e-6",
        "-o", "k.nc", cwd=tmp_path)
    assert status == 130 and "interrupted" in err and "Traceback" not in err
    assert waited < 5.0      # (measured 0.5 s; generous for a loaded machine)
    assert not (tmp_path / "k.nc").exists()


# ---- the Python API ---------------------------------------------------------------------------

def test_api_progress_true_shows_a_bar_and_overrides_may_be_one_string(capsys):
    ds = vedapy.run(short_config(), overrides="approach.velocity=400", progress=True)
    err = capsys.readouterr().err
    assert "cycles" in err and "100%" in err
    assert 'velocity = 400' in ds.attrs["config"]


def test_api_progress_of_the_wrong_type_is_a_clear_error():
    with pytest.raises(TypeError, match="progress: expected True, False or an object"):
        vedapy.run(short_config(), progress="yes")
    with pytest.raises(ConfigError, match="overrides"):
        vedapy.run(short_config(), overrides=[1, 2])


@pytest.mark.parametrize("argv,needle", [
    (["models", "dmtt"], "did you mean 'dmt'"),
    (["examples", "show"], "give an example NAME"),
    (["examples", "show", "nope"], "unknown example 'nope'"),
    (["run", "--example", "am-approach-basic/1", "--set", "bad"], "expected key=value"),
    (["run"], "give a CONFIG file"),
])
def test_misused_commands_give_one_line(capsys, argv, needle):
    status, _, err = run_cli(capsys, *argv)
    assert status == 2 and err.startswith("vedapy: error: ") and needle in err


def test_models_with_a_name_shows_that_model_only(capsys):
    status, out, _ = run_cli(capsys, "models", "hertz")
    assert status == 0 and "youngs_modulus" in out
    assert "  dmt " not in out and "capillary" not in out


def test_default_names_of_plot_and_fit_prony_never_replace_a_file(short_toml, capsys):
    assert run_cli(capsys, "run", short_toml, "-q", "-o", "r.nc")[0] == 0
    Path("r-overlay.png").write_bytes(b"kept")
    status, out, _ = run_cli(capsys, "plot", "r.nc")
    assert status == 0 and "wrote r-overlay-2.png" in out and "r-overlay.png exists and is kept" in out
    assert Path("r-overlay.png").read_bytes() == b"kept"
    status, _, err = run_cli(capsys, "plot", "r.nc", "-o", "r.nc")     # the input: refused
    assert status == 2 and "figure needs the extension" in err


def test_a_failing_contact_scan_counts_output_windows_not_drive_periods():
    """Contact mode has no drive: a run that cannot proceed says where in its own terms."""
    import vedapy
    from vedapy.numerics.status import SimulationError
    cfg = vedapy.examples.load("contact-scan/1")
    with pytest.raises(SimulationError) as err:
        vedapy.run(cfg, overrides="simulation.max_steps=2000")
    assert "output windows" in str(err.value) and "drive periods" not in str(err.value)


def test_several_overrides_in_one_string_are_an_error_that_shows_the_list():
    import vedapy
    from vedapy.config.errors import ConfigError
    cfg = vedapy.examples.load("am-approach-basic/1")
    with pytest.raises(ConfigError, match=r"more than one override.*\['approach.z_start=\"31 nm\"', "
                                          r"'simulation.points=5'\]"):
        vedapy.parse(cfg, overrides='approach.z_start="31 nm" simulation.points=5')
    # one override whose value holds spaces and "=" is still one
    one = vedapy.parse(cfg, overrides="output.time_histories={ amplitude_ratios = [0.5], cycles = 3 }")
    assert one.raw["output"]["time_histories"]["cycles"] == 3
