"""Start-up and first run: the lazy registries (a run imports the models and tools it
uses, `vedapy models` still lists every one), `vedapy warmup`, the compile note, and a
cache key that does not depend on where vedapy is installed. No timings: what is
imported, what numba compiles or loads."""
import io
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import vedapy
from vedapy import _numba_cache as nc
from vedapy.api import ProgressBar
from vedapy.interactions import MODELS
from vedapy.interactions.kernel_table import KERNEL_IDS
from vedapy.interactions.kernels import AUX_ENTRIES, ENTRIES
from vedapy.tools import TOOLS
from vedapy.warmup import jobs

SRC = Path(vedapy.__file__).resolve().parent.parent


def _python(code: str, env=None, path=SRC) -> str:
    """stdout of ``python -c code`` with vedapy imported from ``path``."""
    env = dict(os.environ if env is None else env, PYTHONPATH=str(path))
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_a_run_imports_only_its_tool_and_model_and_the_registries_list_every_one():
    """In a fresh process: the names are known before any model or tool is imported; a
    force-viewer config imports the force viewer and DMT only; then, every module of
    vedapy.interactions and vedapy.tools imported (as `import vedapy.interactions` did
    before the registries were lazy), the registries hold exactly the declared names, with
    the same parameters as reached lazily."""
    out = _python(
        "import importlib, json, pkgutil, sys, vedapy\n"
        "from vedapy.interactions import ADDITIVE_FORCES as A, MODELS as M\n"
        "from vedapy.tools import TOOLS as T\n"
        "names = M.names(), T.names()\n"
        "vedapy.parse(vedapy.examples.load('force-viewer/1'))\n"
        "loaded = sorted(m for m in sys.modules if m.startswith('vedapy.'))\n"
        "lazy = {r.kind: {n: [repr(p) for p in r.get(n).parameters()] if r is not T else r.get(n).name\n"
        "                 for n in r.names()} for r in (M, A, T)}\n"
        "import vedapy.interactions as i, vedapy.tools as t\n"
        "for pkg in (i, t):\n"
        "    for m in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + '.'):\n"
        "        importlib.import_module(m.name)\n"
        "eager = {r.kind: {n: [repr(p) for p in o.parameters()] if r is not T else o.name\n"
        "                  for n, o in r._items.items()} for r in (M, A, T)}\n"
        "print(json.dumps([names, loaded, lazy, eager]))")
    (models, tools), loaded, lazy, eager = json.loads(out)
    assert models == MODELS.names() and tools == TOOLS.names()
    assert "vedapy.interactions.dmt" in loaded and "vedapy.tools.force_viewer" in loaded
    others = [m for m in loaded if m.startswith(("vedapy.interactions.hertz", "vedapy.interactions.jkr",
                                                 "vedapy.interactions.attard", "vedapy.tools.approach",
                                                 "vedapy.tools.scan", "vedapy.results.figures"))]
    assert others == []
    for kind in lazy:
        assert lazy[kind] == eager[kind], kind


def test_an_undeclared_or_misdeclared_name_is_a_clear_error():
    with pytest.raises(ValueError, match=r"unknown tip-sample model 'dmx' \(did you mean 'dmt'\?\)"):
        MODELS.get("dmx")
    from vedapy.registry import Registry
    reg = Registry("thing")
    reg.declare("json", "a")
    with pytest.raises(RuntimeError, match="module json was declared to register thing 'a'"):
        reg.get("a")
    with pytest.raises(ValueError, match="declared twice"):
        reg.declare("json", "a")


def test_warmup_has_a_job_for_the_engine_and_every_kernel_entry():
    kinds = jobs()
    assert "engine" in kinds
    ids = {arg for fn, arg in kinds.values() if arg is not None}
    assert ids == set(ENTRIES) == set(KERNEL_IDS.values()) and set(AUX_ENTRIES) <= ids


def _copy_of_vedapy(where: Path) -> Path:
    shutil.copytree(SRC / "vedapy", where / "vedapy",
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    return where


def test_the_cache_key_does_not_depend_on_the_install_path(tmp_path):
    """Two installs of the same files (another site-packages): the same cache folder and
    closure hash for every kernel module, so the second finds the first's compiled code."""
    code = ("import json\nfrom vedapy import _numba_cache as nc\n"
            "files = ['engine/loop.py', 'engine/system.py', 'interactions/dmt.py', 'tools/force_viewer.py']\n"
            "print(json.dumps([[nc.cache_folder(str(nc.PACKAGE / f)), nc.closure_hash(nc.PACKAGE / f)]\n"
            "                  for f in files]))")
    here = json.loads(_python(code))
    env = dict(os.environ, XDG_CACHE_HOME=str(tmp_path / "xdg"))
    for name in ("site-a", "site-b"):
        copy = _copy_of_vedapy(tmp_path / name)
        assert json.loads(_python(code, env, copy)) == here
    assert here[0][0] == "engine" and here[2][0] == "interactions"


def test_warmup_fills_the_cache_that_another_install_then_loads(tmp_path):
    """`vedapy warmup --only "model linear"` from one install into an empty cache compiles
    the entry; from a second install of the same files the same job only loads it."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), XDG_CACHE_HOME=str(tmp_path / "xdg"),
               NUMBA_DEBUG_CACHE="1")
    logs = []
    for name in ("site-a", "site-b"):
        copy = _copy_of_vedapy(tmp_path / name)
        done = subprocess.run([sys.executable, "-m", "vedapy.cli", "warmup", "--only", "model linear"],
                              env=dict(env, PYTHONPATH=str(copy)), capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        assert "vedapy: warmup 1/1: model linear" in done.stdout
        logs.append(done.stdout)
    entry = "linear.linear_entry"
    saved = [[ln for ln in log.splitlines() if ln.startswith("[cache] data saved") and entry in ln]
             for log in logs]
    loaded = [ln for ln in logs[1].splitlines() if ln.startswith("[cache] data loaded") and entry in ln]
    assert len(saved[0]) == 1 and saved[1] == [] and len(loaded) == 1


def test_warmup_refuses_an_unknown_job(capsys):
    from vedapy.cli import main
    assert main(["warmup", "--only", "model nosuch"]) == 2
    assert "warmup --only model nosuch: no such job; jobs: engine, model dmt" in capsys.readouterr().err


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_the_compile_note_is_one_terminal_line_with_its_seconds():
    out = _Terminal()
    bar = ProgressBar(auto=False, file=out)
    bar.note("vedapy: compiling the engine ...")
    bar.note("vedapy: engine compiled in 40 s")
    bar.close()
    text = out.getvalue()
    assert text.startswith("\rvedapy: compiling the engine ... 0 s")
    assert text.endswith("\r\x1b[Kvedapy: engine compiled in 40 s\n") and text.count("\n") == 1
    log = io.StringIO()          # not a terminal: plain lines
    bar = ProgressBar(auto=False, file=log)
    bar.note("vedapy: compiling the engine ...")
    bar.note("vedapy: engine compiled in 40 s")
    assert log.getvalue() == "vedapy: compiling the engine ...\nvedapy: engine compiled in 40 s\n"


def test_units_parse_the_same_from_pints_disk_cache(tmp_path):
    """pint's parsed registry is kept in <cache>/vedapy/pint: a process that parses the
    definitions and one that loads them from there read every unit alike."""
    code = ("import json\nfrom vedapy.units import si_unit_of, to_si\n"
            "vals = [('30 nm', 'nm'), ('0.001 um', 'nm'), ('2 µm', 'nm'), ('350 kHz', 'kHz'), (1.2, 'GPa'),\n"
            "        ('3.4e-20 J', 'J'), ('500 Pa s', 'Pa*s'), ('200 nm/s', 'nm/s')]\n"
            "print(json.dumps([[to_si(v, u) for v, u in vals], [si_unit_of(u) for u in ('nm/s', 'GPa', 'um')]]))")
    env = dict(os.environ, XDG_CACHE_HOME=str(tmp_path))
    first = json.loads(_python(code, env))
    assert list((tmp_path / "vedapy" / "pint").glob("*.pickle"))
    assert json.loads(_python(code, env)) == first
    assert first[0] == pytest.approx([30e-9, 1e-9, 2e-6, 350e3, 1.2e9, 3.4e-20, 500.0, 200e-9], rel=1e-12)
    assert first[1] == ["m / s", "kg / m / s ** 2", "m"]
