"""Output files checked before a run: nothing a user saved is lost, no run is wasted.

A run writes its result, figure, CSV and movie only after it has integrated, which can
take minutes. Each target is checked first (:func:`check_target`): a known extension for
what it is, not a folder, its folder exists and is writable, and it is not one of the
run's inputs (a run never overwrites its own input). A name the user gave replaces an
existing file of that name (they asked for it); a default name never does unless asked
(:func:`free_name` finds the next free one).
"""
from __future__ import annotations

import os
from pathlib import Path

__all__ = ["FORMATS", "OutputPathError", "check_target", "check_distinct", "free_name", "same_file"]

FORMATS = {
    "result": (".nc",),
    "figure": (".png", ".pdf", ".svg", ".jpg", ".jpeg", ".eps", ".ps", ".tif", ".tiff", ".webp"),
    "csv": (".csv",),
    "movie": (".gif", ".mp4"),
    "toml": (".toml",),
    "gsf": (".gsf",),
    "gwy": (".gwy",),
}
_WHAT = {"result": "a result file", "figure": "a figure", "csv": "a CSV export", "movie": "a movie",
         "toml": "a TOML config", "gsf": "a Gwyddion Simple Field image", "gwy": "a Gwyddion file"}


class OutputPathError(ValueError):
    """An output path that cannot be written as asked; the message names the option and
    the path the user gave."""


def same_file(a, b) -> bool:
    """Whether two paths name the same file (through links and relative paths)."""
    a, b = Path(a), Path(b)
    try:
        if a.exists() and b.exists():
            return os.path.samefile(a, b)
    except OSError:
        pass
    return a.resolve() == b.resolve()


def check_target(option: str, path, kind: str, inputs=()) -> Path:
    """Check an output path before the run; returns it as a Path.

    Parameters
    ----------
    option : str
        How the user named it (``"-o"``, ``"--plot"`` ...), for the messages.
    path : str | Path
        The path as given.
    kind : str
        A key of FORMATS: which extensions it may have.
    inputs : iterable of paths
        The run's input files, which it must not be.

    Raises
    ------
    OutputPathError
        Unknown extension, a folder, a missing or unwritable folder, a read-only file, or
        one of the inputs.
    """
    p = Path(path)
    shown = f"{option} {str(path)}"
    allowed = FORMATS[kind]
    if p.is_dir():
        raise OutputPathError(f"{shown}: is a folder; give a file name in it, e.g. "
                              f"{p / ('result' + allowed[0])}")
    if p.suffix.lower() not in allowed:
        raise OutputPathError(f"{shown}: {_WHAT[kind]} needs the extension "
                              f"{' or '.join(allowed)} (got {p.suffix or 'none'!r})")
    folder = p.parent
    if not folder.is_dir():
        raise OutputPathError(f"{shown}: the folder {str(folder)!r} does not exist; create it first")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputPathError(f"{shown}: cannot write in the folder {str(folder)!r} (permission denied)")
    if p.exists() and not os.access(p, os.W_OK):
        raise OutputPathError(f"{shown}: the file exists and is read-only; it is kept")
    for source in inputs:
        if source is not None and same_file(p, source):
            raise OutputPathError(f"{shown}: is the run's input {str(source)!r}; a run never "
                                  "overwrites its own input: choose another name")
    return p


def check_distinct(targets: dict) -> None:
    """Two options must not name the same file (``{option: path}``, None skipped)."""
    given = [(opt, p) for opt, p in targets.items() if p is not None]
    for i, (oa, pa) in enumerate(given):
        for ob, pb in given[i + 1:]:
            if same_file(pa, pb):
                raise OutputPathError(f"{oa} and {ob} both name {str(pa)!r}: give each output its own file")


def free_name(path, inputs=(), overwrite: bool = False) -> Path:
    """`path`, or the first of path-2, path-3 ... that is free: not an existing file
    (unless `overwrite`) and not one of `inputs`."""
    p = Path(path)
    for n in range(1, 10000):
        candidate = p if n == 1 else p.with_name(f"{p.stem}-{n}{p.suffix}")
        if any(s is not None and same_file(candidate, s) for s in inputs):
            continue
        if overwrite or not candidate.exists():
            return candidate
    raise OutputPathError(f"no free file name like {str(p)!r} in its folder; give one with -o")
