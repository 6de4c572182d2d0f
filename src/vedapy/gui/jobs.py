"""The GUI's job runner: simulations in worker processes, a bounded queue, a time limit.

The server's own process only serves pages: each run goes to a worker process
(worker.py), so the page stays responsive and a run can be stopped at any moment by
ending its worker (Cancel, the per-job time limit); a fresh worker takes its place. Jobs
belong to a session (a browser tab): a session sees only its own jobs. The queue is
bounded, in all and per session, so that no user can fill the server.
"""
from __future__ import annotations

import itertools
import multiprocessing as mp
import threading
import time
from dataclasses import dataclass, field
from multiprocessing.connection import wait

from .worker import worker_main

__all__ = ["Job", "JobRunner", "QueueFull", "shared_runner"]

QUEUED, RUNNING, DONE, FAILED, CANCELLED = "queued", "running", "done", "failed", "cancelled"
FINISHED = (DONE, FAILED, CANCELLED)


class QueueFull(RuntimeError):
    """The runner takes no more jobs now (the message says why)."""


@dataclass
class Job:
    """One simulation of one session, as the page sees it."""

    id: str
    session: str
    raw: dict
    label: str
    state: str = QUEUED
    total: float = 0.0          # drive cycles of the run (progress)
    done: float = 0.0
    description: str = ""
    notes: list = field(default_factory=list)    # compiling the engine, warnings
    result: object = None       # the xarray.Dataset of a finished run
    error: str = ""
    submitted: float = field(default_factory=time.monotonic)
    started: float | None = None
    progress_started: float | None = None
    finished: float | None = None

    @property
    def finished_state(self) -> bool:
        return self.state in FINISHED

    def fraction(self) -> float:
        return min(1.0, self.done / self.total) if self.total > 0 else 0.0

    def eta(self) -> float | None:
        """Seconds left, from the rate so far (None before the first cycles)."""
        if self.state != RUNNING or self.progress_started is None or self.done <= 0 or self.total <= 0:
            return None
        rate = self.done / max(time.monotonic() - self.progress_started, 1e-9)
        return max(self.total - self.done, 0.0) / rate

    def compiling(self) -> bool:
        """Whether the run is compiling the engine (its first run in a worker)."""
        return (self.state == RUNNING and any("compiling" in n for n in self.notes)
                and not any("compiled in" in n for n in self.notes))


class _Worker:
    def __init__(self, ctx):
        self.conn, child = ctx.Pipe()
        self.process = ctx.Process(target=worker_main, args=(child,), daemon=True,
                                   name="vedapy-gui-worker")
        self.process.start()
        child.close()
        self.job: Job | None = None

    def stop(self) -> None:
        if self.process.is_alive():
            self.process.kill()
        self.process.join(5)
        self.conn.close()


class JobRunner:
    """Runs jobs in `workers` worker processes.

    Parameters
    ----------
    workers : number of simulations that run at once (processes)
    max_jobs : most jobs queued or running, all sessions together
    max_per_session : most jobs queued or running of one session
    time_limit : seconds a run may take before it is stopped
    """

    def __init__(self, workers: int = 1, max_jobs: int = 8, max_per_session: int = 2,
                 time_limit: float = 900.0, start_workers: bool = False):
        self.ctx = mp.get_context("spawn")
        self.max_jobs, self.max_per_session, self.time_limit = max_jobs, max_per_session, time_limit
        self.n_workers = max(1, workers)
        # the worker processes start with the first job (a notebook that never runs starts
        # none), or at once (a server: the first run finds them ready)
        self.workers: list[_Worker] = []
        if start_workers:
            self._start_workers()
        self.jobs: dict[str, Job] = {}
        self.queue: list[Job] = []
        self.lock = threading.Lock()
        self.ids = itertools.count(1)
        self.running = True
        self.thread = threading.Thread(target=self._loop, name="vedapy-gui-jobs", daemon=True)
        self.thread.start()

    def _start_workers(self) -> None:
        while len(self.workers) < self.n_workers:
            self.workers.append(_Worker(self.ctx))

    # -- what sessions call --------------------------------------------------------------
    def submit(self, session: str, raw: dict, label: str) -> Job:
        with self.lock:
            self._start_workers()
            active = [j for j in self.jobs.values() if not j.finished_state]
            if len(active) >= self.max_jobs:
                raise QueueFull(f"the server is busy ({len(active)} runs queued or running, at most "
                                f"{self.max_jobs}); try again when one has finished")
            mine = [j for j in active if j.session == session]
            if len(mine) >= self.max_per_session:
                raise QueueFull(f"{len(mine)} of your runs are queued or running (at most "
                                f"{self.max_per_session}); wait for one or cancel it")
            job = Job(f"job{next(self.ids)}", session, raw, label)
            self.jobs[job.id] = job
            self.queue.append(job)
        return job

    def cancel(self, job: Job) -> None:
        with self.lock:
            if job.state == QUEUED:
                self.queue.remove(job)
                self._finish(job, CANCELLED, "cancelled before it started")
            elif job.state == RUNNING:
                self._replace_worker(job, CANCELLED, "cancelled by the user")

    def jobs_of(self, session: str) -> list[Job]:
        return [j for j in self.jobs.values() if j.session == session]

    def forget(self, session: str) -> None:
        """A closed session: its queued and running jobs are cancelled, its results dropped."""
        for job in self.jobs_of(session):
            self.cancel(job)
        with self.lock:
            for job in self.jobs_of(session):
                self.jobs.pop(job.id, None)

    def shutdown(self) -> None:
        self.running = False
        self.thread.join(2)
        for w in self.workers:
            try:
                w.conn.send(None)
            except (OSError, EOFError):
                pass
            w.stop()

    # -- the runner's thread -------------------------------------------------------------
    def _finish(self, job: Job, state: str, error: str = "") -> None:
        job.state, job.error, job.finished = state, error, time.monotonic()

    def _replace_worker(self, job: Job, state: str, error: str) -> None:
        """Stop the worker running `job` (cancel, time limit, death) and start a fresh one."""
        for i, w in enumerate(self.workers):
            if w.job is job:
                w.stop()
                self.workers[i] = _Worker(self.ctx)
        self._finish(job, state, error)

    def _dispatch(self) -> None:
        for w in self.workers:
            if w.job is None and self.queue:
                job = self.queue.pop(0)
                job.state, job.started = RUNNING, time.monotonic()
                w.job = job
                w.conn.send((job.id, job.raw))

    def _handle(self, w: _Worker, message) -> None:
        kind, job_id = message[0], message[1]
        job = self.jobs.get(job_id)
        if job is None or w.job is not job:
            return
        if kind == "start":
            job.total, job.description, job.done = message[2], message[3], 0.0
            job.progress_started = time.monotonic()
        elif kind == "update":
            job.done = message[2]
        elif kind == "note":
            job.notes.append(message[2])
        elif kind == "done":
            job.result = message[2]
            job.done = job.total
            w.job = None
            self._finish(job, DONE)
        elif kind == "error":
            w.job = None
            self._finish(job, FAILED, message[2])

    def _loop(self) -> None:
        while self.running:
            with self.lock:
                self._dispatch()
                conns = {w.conn: w for w in self.workers}
            ready = wait(list(conns), timeout=0.1) if conns else time.sleep(0.1) or []
            with self.lock:
                for conn in ready:
                    w = conns[conn]
                    if w not in self.workers:
                        continue
                    try:
                        while w.conn.poll():
                            self._handle(w, w.conn.recv())
                    except (EOFError, OSError):       # the worker died (killed, out of memory)
                        if w.job is not None:
                            self._replace_worker(w.job, FAILED, "the simulation's worker process "
                                                 "ended unexpectedly (out of memory?); no result")
                        else:
                            self.workers[self.workers.index(w)] = _Worker(self.ctx)
                            w.stop()
                now = time.monotonic()
                for w in list(self.workers):
                    job = w.job
                    if job is not None and job.started is not None and now - job.started > self.time_limit:
                        self._replace_worker(job, FAILED, f"stopped: the run took longer than the "
                                             f"server's time limit of {self.time_limit:g} s; shorten it "
                                             "(fewer points, a faster approach, a shorter scan)")


_SHARED: JobRunner | None = None
_SHARED_LOCK = threading.Lock()


def shared_runner(**options) -> JobRunner:
    """The process's one runner (created on first use with `options`)."""
    global _SHARED
    with _SHARED_LOCK:
        if _SHARED is None:
            _SHARED = JobRunner(**options)
        return _SHARED
