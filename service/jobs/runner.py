"""The job supervisor: a thread in the app's lifespan that runs queued jobs.

It claims queued jobs (oldest first) up to ``CELTIC_MAX_JOBS`` at a time and
runs each in its own spawned worker process (:mod:`service.jobs.worker`), never
on the event loop. At start-up, and then every few seconds, it queues again the
jobs that were running under a server that is gone (this host, dead pid) or
whose lease lapsed, so they resume from their last checkpoint. A worker that
dies without ending its job (killed, out of memory) fails the job. On shut-down
the workers are stopped and their jobs queued again for the next start.
"""

from __future__ import annotations

import json
import logging
import multiprocessing
import os
import socket
import threading
import time
import uuid
from dataclasses import dataclass
from typing import Any

from service.jobs.store import JobStore
from service.settings import Settings
from service.storage.db import Database

__all__ = ["JobRunner", "pid_alive"]

log = logging.getLogger("service.jobs")

#: How long a worker's claim lasts without renewal, and how often it is renewed.
LEASE_S = 15.0
HEARTBEAT_S = 2.0
#: How often the supervisor looks for lapsed leases.
SWEEP_S = 5.0


def pid_alive(pid: int) -> bool:
    """Whether a process with this pid exists (on this host)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


@dataclass
class _Worker:
    process: Any
    owner: str


class JobRunner:
    """Claims and runs jobs of one database in worker processes."""

    def __init__(self, settings: Settings, database: Database) -> None:
        self.settings = settings
        self.database = database
        self.jobs = JobStore(database)
        self.host = socket.gethostname()
        self.pid = os.getpid()
        self._workers: dict[str, _Worker] = {}
        self._stop = threading.Event()
        self._wake = threading.Event()
        self._thread: threading.Thread | None = None
        self._ctx = multiprocessing.get_context("spawn")
        self._swept = 0.0

    # -- lifecycle -----------------------------------------------------------------------

    def start(self) -> None:
        """Re-queue the jobs of a server that died, then start supervising."""
        resumed = self.jobs.requeue_orphans(self.host, pid_alive)
        if resumed:
            log.info("resuming %d job(s) from their checkpoints: %s", len(resumed), resumed)
        self._swept = time.monotonic()
        self._thread = threading.Thread(target=self._loop, name="job-supervisor", daemon=True)
        self._thread.start()

    def wake(self) -> None:
        """Look for queued jobs now (a job was posted or a choice made)."""
        self._wake.set()

    def close(self) -> None:
        """Stop supervising; stop the workers and queue their jobs again."""
        self._stop.set()
        self._wake.set()
        if self._thread is not None:
            self._thread.join(timeout=10)
        held = []
        for job_id, w in list(self._workers.items()):
            if w.process.is_alive():
                w.process.terminate()
            held.append((job_id, w.owner))
        for w in self._workers.values():
            w.process.join(timeout=5)
            if w.process.is_alive():
                w.process.kill()
                w.process.join(timeout=5)
        if held:
            try:
                self.jobs.release(held)
            except Exception:
                log.exception("could not release the running jobs; they resume when "
                              "their lease lapses")
        self._workers.clear()

    @property
    def running(self) -> int:
        return len(self._workers)

    # -- the loop ------------------------------------------------------------------------

    def _loop(self) -> None:
        while not self._stop.is_set():
            try:
                self._tick()
            except Exception:  # a busy or unreachable database: try again shortly
                log.exception("job supervisor")
            self._wake.wait(0.25)
            self._wake.clear()

    def _tick(self) -> None:
        self._reap()
        if time.monotonic() - self._swept > SWEEP_S:
            self._swept = time.monotonic()
            self.jobs.requeue_orphans(self.host, pid_alive)
        while len(self._workers) < self.settings.max_jobs and not self._stop.is_set():
            owner = uuid.uuid4().hex
            job = self.jobs.claim(owner, self.pid, self.host, LEASE_S)
            if job is None:
                return
            self._spawn(job["id"], owner)

    def _spawn(self, job_id: str, owner: str) -> None:
        s = self.settings
        config = {"database_url": self.database.url, "job_id": job_id, "owner": owner,
                  "parent_pid": self.pid, "map": s.job_map, "processes": s.job_processes or None,
                  "dask_scheduler": s.dask_scheduler, "lease_s": LEASE_S,
                  "heartbeat_s": HEARTBEAT_S, "watch_s": 0.1,
                  "memory_mb": s.worker_memory_mb or None}
        from service.jobs.worker import main

        process = self._ctx.Process(target=main, args=(json.dumps(config),),
                                    name=f"celtic-job-{job_id[:8]}")
        try:
            process.start()
        except Exception:
            log.exception("could not start a worker for job %s", job_id)
            self.jobs.release([(job_id, owner)])
            return
        self._workers[job_id] = _Worker(process, owner)
        assert process.pid is not None  # a started process has one
        self.jobs.started(job_id, owner, process.pid)
        log.info("job %s started in worker pid %s", job_id, process.pid)

    def _reap(self) -> None:
        for job_id, w in list(self._workers.items()):
            if w.process.is_alive():
                continue
            w.process.join()
            del self._workers[job_id]
            code = w.process.exitcode
            # A worker that ended its job (or handed it back) wrote so itself; one
            # that died holding it fails it.
            if self.jobs.end(job_id, w.owner, "failed", f"the worker died (exit code {code})"):
                log.error("job %s: worker pid %s died with exit code %s", job_id,
                          w.process.pid, code)
