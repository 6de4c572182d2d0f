"""The worker process of the GUI's job runner: runs configs with ``vedapy.run`` and sends
progress and results back through a pipe.

A worker lives for many jobs (its compiled engine stays loaded: only the first run of a
worker loads or compiles it). Messages to the server, each a tuple:
``("start", job, total, description)``, ``("update", job, cycles_done)``,
``("note", job, text)`` (compiling the engine), ``("done", job, dataset)``,
``("error", job, message)``. A failure is its message, never a traceback.
"""
from __future__ import annotations

import time

__all__ = ["worker_main", "PipeProgress", "error_message"]

UPDATE_SECONDS = 0.2       # progress messages at most this often


class PipeProgress:
    """The progress protocol of vedapy.run (start/update/close/note), sent to the server."""

    def __init__(self, conn, job: str):
        self.conn, self.job, self.done, self.sent_at = conn, job, 0.0, 0.0

    def start(self, total, description=""):
        self.done = 0.0
        self.conn.send(("start", self.job, float(total), str(description)))

    def update(self, n=1):
        self.done += float(n)
        now = time.monotonic()
        if now - self.sent_at >= UPDATE_SECONDS:
            self.sent_at = now
            self.conn.send(("update", self.job, self.done))

    def close(self):
        self.conn.send(("update", self.job, self.done))

    def note(self, text):
        self.conn.send(("note", self.job, str(text)))


def error_message(exc: BaseException) -> str:
    """What the user is shown for a run that failed: vedapy's own message for a config or
    simulation that cannot proceed (it says what to change), else the error in one line."""
    from ..numerics.status import SimulationError
    if isinstance(exc, (ValueError, SimulationError)):        # ConfigError is a ValueError
        return str(exc)
    if isinstance(exc, MemoryError):
        return "the run needs more memory than the server has: fewer points or a shorter run"
    return (f"internal error, {type(exc).__name__}: {exc} (a bug in vedapy: please report it "
            "with the config)")


def worker_main(conn) -> None:
    """Serve jobs ``(job_id, raw_config)`` from `conn` until it closes or sends None."""
    import warnings
    import vedapy
    while True:
        try:
            item = conn.recv()
        except (EOFError, OSError):
            return
        if item is None:
            return
        job, raw = item
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                ds = vedapy.run(raw, progress=PipeProgress(conn, job))
            for w in caught:
                if isinstance(w.message, Warning) and "vedapy" in type(w.message).__module__:
                    conn.send(("note", job, f"warning: {w.message}"))
            conn.send(("done", job, ds))
        except Exception as exc:  # noqa: BLE001 - every failure becomes a message for the page
            try:
                conn.send(("error", job, error_message(exc)))
            except (OSError, EOFError):
                return
