"""Writing a file atomically: into a temporary file beside it, then a rename.

An interrupted write (Ctrl-C, a full disk, an exception in the writer) never leaves a
half file under the final name, and an existing file of that name is kept until the new
one is complete. The finished file gets the permissions a plainly created file would
(0666 less the umask), not the owner-only 0600 of the temporary file.
"""
from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path
from typing import Iterator

__all__ = ["atomic_path"]


def _default_mode() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


@contextlib.contextmanager
def atomic_path(path, suffix: str = ".part") -> Iterator[Path]:
    """Yield a temporary path in the folder of `path` (created if missing); when the
    block completes, the file written there replaces `path`; on an exception it is
    removed and `path` is untouched. `suffix` is the temporary file's suffix (writers
    such as matplotlib choose the format by it)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=path.parent)
    os.close(fd)
    tmp = Path(tmp)
    try:
        yield tmp
        os.chmod(tmp, _default_mode())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
