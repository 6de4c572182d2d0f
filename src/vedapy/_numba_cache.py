"""Where numba keeps vedapy's compiled kernels, and when a cached kernel is stale.

numba invalidates a cached function only when its own source file changes, not when a
function it inlines from another module does, and vedapy's kernels inline across
modules (the engine inlines the system, the clock, the Z stage, the integrator...). So
vedapy keys each compiled function's cache by its **dependency closure**: the source of
its module and of every vedapy module that module imports at module level, transitively
(a compiled function can only reach other code through its module's globals, which
module-level imports bind; imports inside functions are Python-side and left out).
Editing a file recompiles exactly the kernels whose closure contains it: a model edit
recompiles that model's entry, not the engine (which reaches the models only through
their addresses, interactions.calls). Compiled code elsewhere that imports vedapy (a
user's force law, a test's system) is keyed the same way, by its file and the closures
of the vedapy modules it imports, so it never runs against stale vedapy code; modules
of its own package that it imports (a test's loop and the test's systems) count too.

The cache lives in ``~/.cache/vedapy/numba`` (``$XDG_CACHE_HOME`` respected;
``NUMBA_CACHE_DIR`` set by the user overrides the folder), one subfolder per source folder
and closure hash, so checkouts with the same sources share their compiled code and no
version overwrites another. numba reaches the locator through its documented
``NUMBA_CACHE_LOCATOR_CLASSES`` (vedapy._numba_locator); functions of other packages
keep numba's own locators. Everything here runs before numba is imported, so
``import vedapy`` stays light.
"""
from __future__ import annotations

import ast
import atexit
import hashlib
import json
import os
import sys
from functools import lru_cache
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
LOCATOR = "vedapy._numba_locator.ClosureCacheLocator"
NUMBA_LOCATORS = ("UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator",
                  "IPythonCacheLocator", "ZipCacheLocator")


def cache_root() -> Path:
    """The folder vedapy's compiled kernels are cached in."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return Path(os.environ["NUMBA_CACHE_DIR"]) / "vedapy"
    return Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "vedapy" / "numba"


def configure() -> None:
    """Put vedapy's locator first in numba's list (keeping any list the user set)."""
    current = os.environ.get("NUMBA_CACHE_LOCATOR_CLASSES", "")
    names = [n.strip() for n in current.split(",") if n.strip()] or list(NUMBA_LOCATORS)
    if LOCATOR not in names:
        names.insert(0, LOCATOR)
    value = ",".join(names)
    os.environ["NUMBA_CACHE_LOCATOR_CLASSES"] = value
    numba = sys.modules.get("numba")
    if numba is not None:       # (its config read the environment when it was imported)
        numba.config.CACHE_LOCATOR_CLASSES = value


def module_file(name: str) -> Path | None:
    """The source file of vedapy module ``name`` (dotted, 'vedapy.engine.clock'), or None."""
    parts = name.split(".")
    if parts[0] != "vedapy":
        return None
    base = PACKAGE.joinpath(*parts[1:])
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE).with_suffix("")
    parts = ["vedapy", *rel.parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _module_level_nodes(tree: ast.AST):
    """The statements a module runs at import: everything but function bodies."""
    todo = list(ast.iter_child_nodes(tree))
    while todo:
        node = todo.pop()
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            continue
        yield node
        todo.extend(ast.iter_child_nodes(node))


def _stat_key(path: Path) -> tuple:
    st = path.stat()
    return path, st.st_mtime_ns, st.st_size


def direct_imports(path: Path) -> frozenset:
    """The vedapy source files that module ``path`` imports at module level.

    Parsing every module costs a few tenths of a second at each start, so the answers
    are kept on disk (``imports.json`` in the cache root), each with its file's stamp
    (mtime, size): a stale or missing entry is parsed anew."""
    key = _stat_key(path)
    index = _import_index()
    entry = index.get(str(path))
    if entry is not None and entry[0] == key[1] and entry[1] == key[2]:
        return frozenset(Path(p) for p in entry[2])
    found = _direct_imports(*key)
    index[str(path)] = [key[1], key[2], sorted(str(f) for f in found)]
    _INDEX_CHANGED.append(True)
    return found


_INDEX: dict = {}
_INDEX_CHANGED: list = []


def _import_index() -> dict:
    if not _INDEX:
        _INDEX["loaded"] = True
        try:
            _INDEX.update(json.loads((cache_root() / "imports.json").read_text()))
        except (OSError, ValueError):
            pass
        atexit.register(_save_import_index)
    return _INDEX


def _save_import_index() -> None:
    if not _INDEX_CHANGED:
        return
    target = cache_root() / "imports.json"
    data = {k: v for k, v in _INDEX.items() if k != "loaded"}
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = target.with_name(f"imports.{os.getpid()}.tmp")
        tmp.write_text(json.dumps(data))
        os.replace(tmp, target)          # (atomic: concurrent processes never read half a file)
    except OSError:
        pass


@lru_cache(maxsize=None)
def _direct_imports(path: Path, mtime_ns: int, size: int) -> frozenset:
    # (keyed by the file's stamp too, so a file edited in a long-lived process is re-read)
    tree = ast.parse(path.read_bytes(), filename=str(path))
    inside = _inside(path)
    here = _module_name(path) if inside else ""
    package = here if path.name == "__init__.py" else here.rpartition(".")[0]
    found = set()
    for node in _module_level_nodes(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level and not inside:
                continue          # (another package's relative import)
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                origin = ".".join(base + ([node.module] if node.module else []))
            else:
                origin = node.module or ""
            # `from pkg import name`: name may be a submodule
            names = [origin] + [f"{origin}.{a.name}" for a in node.names]
        else:
            continue
        for name in names:
            f = module_file(name)
            if f is None and not inside:
                f = _package_file(name, path)
            if f is not None and f != path:
                found.add(f)
    return frozenset(found)


def _package_file(name: str, path: Path) -> Path | None:
    """For code outside vedapy: the source file of module ``name`` in a package beside or
    above ``path`` (a test's loop importing the test's systems), or None. Its edits must
    recompile the compiled code that inlines it, as vedapy's own do."""
    parts = name.split(".")
    for root in path.parents:
        if (root / parts[0] / "__init__.py").is_file():
            base = root.joinpath(*parts)
            for candidate in (base.with_suffix(".py"), base / "__init__.py"):
                if candidate.is_file():
                    return candidate
            return None
    return None


def dependency_closure(path: Path) -> tuple:
    """``path`` and every vedapy file it imports at module level, transitively (sorted)."""
    seen, todo = {path}, [path]
    while todo:
        for f in direct_imports(todo.pop()):
            if f not in seen:
                seen.add(f)
                todo.append(f)
    return tuple(sorted(seen))


def closure_hash(path: Path) -> str:
    """A hash of the contents (and package paths) of ``dependency_closure(path)``
    (remembered per process while none of its files' stamps change: a few hundred
    kernels of one module share it)."""
    memo = _CLOSURES.get(path)
    if memo is not None and all(_stat_key(f) == k for f, k in memo[0]):
        return memo[1]
    closure = dependency_closure(path)
    stamps = tuple((f, _stat_key(f)) for f in closure)
    digest = _closure_digest(closure)
    _CLOSURES[path] = (stamps, digest)
    return digest


_CLOSURES: dict = {}


def _closure_digest(closure) -> str:
    h = hashlib.sha1()
    for f in closure:
        name = f.relative_to(PACKAGE).as_posix() if _inside(f) else f.name
        h.update(name.encode() + b"\0")
        h.update(_content_hash(*_stat_key(f)))
    return h.hexdigest()[:16]


@lru_cache(maxsize=None)
def _content_hash(path: Path, mtime_ns: int, size: int) -> bytes:
    return hashlib.sha1(path.read_bytes()).digest()


def _inside(path: Path) -> bool:
    try:
        path.relative_to(PACKAGE)
    except ValueError:
        return False
    return True


def cache_folder(py_file: str) -> str | None:
    """The cache subfolder of compiled functions defined in ``py_file``: the package
    folder for vedapy's own files ('engine', 'interactions.viscoelastic'), a folder per
    directory for other files that import vedapy, None for files that do not (numba's
    own locators take those)."""
    try:
        path = Path(py_file).resolve()
        if path.suffix != ".py" or not path.is_file():
            return None
    except OSError:
        return None
    if _inside(path):
        return path.parent.relative_to(PACKAGE).as_posix().replace("/", ".") or "vedapy"
    try:
        if not any(_inside(f) for f in dependency_closure(path)):
            return None
    except (OSError, SyntaxError, ValueError):
        return None
    digest = hashlib.sha1(str(path.parent).encode()).hexdigest()[:12]
    return f"external/{path.parent.name}_{digest}"
