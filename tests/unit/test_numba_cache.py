"""The numba cache key: each compiled function is keyed by its module's dependency
closure (vedapy._numba_cache), so a model's edit does not recompile the engine and an
edit to anything a kernel can inline does."""
import os

import numba

from vedapy import _numba_cache as nc
from vedapy._numba_locator import ClosureCacheLocator
from vedapy.engine import loop, system
from vedapy.interactions import dmt, hertz

PKG = nc.PACKAGE


def _rel(files):
    return {f.relative_to(PKG).as_posix() for f in files}


def test_the_engine_does_not_depend_on_any_model():
    engine = _rel(nc.dependency_closure(PKG / "engine/loop.py"))
    # what the loop inlines is in its closure ...
    for f in ("engine/system.py", "engine/clock.py", "engine/zstage.py", "numerics/integrate.py",
              "instruments/pi.py", "interactions/calls.py"):
        assert f in engine
    # ... and no model: the engine reaches them through their addresses only
    models = {f for f in engine if f.startswith("interactions/")}
    assert models <= {"interactions/base.py", "interactions/calls.py"}, models


def test_a_model_depends_on_the_helpers_it_inlines_and_not_on_other_models():
    closure = _rel(nc.dependency_closure(PKG / "interactions/dmt.py"))
    assert {"interactions/dmt.py", "interactions/base.py", "interactions/laws.py"} <= closure
    assert "interactions/hertz.py" not in closure
    assert not any(f.startswith("engine/") for f in closure)


def test_imports_inside_functions_are_not_dependencies(tmp_path):
    # engine/path.py imports interactions.kernels (every model) inside a Python function only
    assert "interactions/kernels.py" not in _rel(nc.direct_imports(PKG / "engine/path.py"))
    assert "interactions/calls.py" in _rel(nc.direct_imports(PKG / "engine/path.py"))


def test_the_locator_keys_vedapy_functions_by_closure_and_declines_others(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    py = system.afm_rhs.py_func
    loc = ClosureCacheLocator.from_function(py, py.__code__.co_filename)
    assert loc.get_source_stamp() == nc.closure_hash(PKG / "engine/system.py")
    assert loc.get_cache_path() == str(tmp_path / "vedapy" / "engine" / loc.get_source_stamp())
    assert os.path.isdir(loc.get_cache_path())
    # two files of one closure differ in stamp only through their own sources
    other = ClosureCacheLocator.from_function(dmt.dmt_entry, dmt.__file__)
    assert other.get_source_stamp() != loc.get_source_stamp()
    assert ClosureCacheLocator.from_function(hertz.hertz_entry, hertz.__file__).get_source_stamp() \
        != other.get_source_stamp()


def _function_in(path, text):
    path.write_text(text)
    namespace = {}
    exec(compile(text, str(path), "exec"), namespace)
    return namespace["f"]


def test_code_elsewhere_is_keyed_by_the_vedapy_code_it_imports(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "cache"))
    plain = tmp_path / "plain.py"
    f = _function_in(plain, "import math\ndef f(x):\n    return math.sin(x)\n")
    assert ClosureCacheLocator.from_function(f, str(plain)) is None    # numba's own locators
    user = tmp_path / "my_force.py"
    f = _function_in(user, "from vedapy.interactions.calls import model_force\ndef f(x):\n    return x\n")
    loc = ClosureCacheLocator.from_function(f, str(user))
    closure = nc.dependency_closure(user.resolve())
    assert PKG / "interactions/calls.py" in closure and PKG / "numerics/fnptr.py" in closure
    assert "/external/" in loc.get_cache_path()
    stamp = loc.get_source_stamp()
    # an edit of the user's file (a long-lived process, a notebook) gives a new stamp
    f = _function_in(user, "from vedapy.interactions.calls import model_force\ndef f(x):\n    return 2 * x\n")
    assert ClosureCacheLocator.from_function(f, str(user)).get_source_stamp() != stamp


def test_code_elsewhere_is_keyed_by_the_modules_of_its_own_package_too(tmp_path, monkeypatch):
    """A compiled loop outside vedapy that inlines functions of a sibling module (the
    integrator tests' loop and systems): editing the sibling gives a new stamp."""
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.syspath_prepend(str(tmp_path))
    pkg = tmp_path / "mypkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    systems = pkg / "systems.py"
    systems.write_text("from vedapy.numerics.jit import kernel\n\n@kernel\ndef rhs(x):\n    return x\n")
    loop = pkg / "loop.py"
    text = "from mypkg import systems as S\ndef f(x):\n    return S.rhs(x)\n"
    f = _function_in(loop, text)
    assert systems.resolve() in nc.dependency_closure(loop.resolve())
    stamp = ClosureCacheLocator.from_function(f, str(loop)).get_source_stamp()
    systems.write_text("from vedapy.numerics.jit import kernel\n\n@kernel\ndef rhs(x):\n    return 2 * x\n")
    assert ClosureCacheLocator.from_function(f, str(loop)).get_source_stamp() != stamp


def test_numba_uses_the_locator_for_vedapy_and_keeps_a_users_list(monkeypatch):
    assert numba.config.CACHE_LOCATOR_CLASSES.split(",")[0] == nc.LOCATOR
    assert loop.afm_integrate_explicit._cache._impl.locator.__class__ is ClosureCacheLocator
    monkeypatch.setenv("NUMBA_CACHE_LOCATOR_CLASSES", "UserWideCacheLocator")
    monkeypatch.setattr(numba.config, "CACHE_LOCATOR_CLASSES", "UserWideCacheLocator")
    nc.configure()
    assert os.environ["NUMBA_CACHE_LOCATOR_CLASSES"] == f"{nc.LOCATOR},UserWideCacheLocator"
    assert numba.config.CACHE_LOCATOR_CLASSES == f"{nc.LOCATOR},UserWideCacheLocator"
