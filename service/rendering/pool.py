"""Worker processes that do the server's heavy work, each killable, awaited from asyncio.

:class:`WorkerPool` keeps ``workers + spares`` processes of
:mod:`service.rendering.worker_main` running, warmed up and waiting, and runs at most
``workers`` tasks at once. Only framed JSON and bytes cross the pipes
(:mod:`service.rendering.protocol`), never pickle. Why not a library pool
(``concurrent.futures``, pebble): both pickle tasks and results, neither
keeps warm spares ready before a replacement is needed, and neither awaits
from asyncio without a helper thread per task.

Bounds, each enforced where the work runs:

Time
    A task's ``timeout_s`` counts from the moment its worker receives it — a
    worker is idle and warm when it does — not from when the request arrived. A
    task past it is answered :class:`WorkTimeout`, and its process is killed
    (SIGKILL) and replaced.
Memory
    Each worker caps its own address space (``memory_mb``); a task that needs
    more fails inside the worker with ``MemoryError``, is answered
    :class:`WorkMemoryExceeded`, and the worker is replaced.
Waiting
    At most ``max_waiting`` tasks wait for a free worker, each for at most
    ``queue_wait_s``; beyond either, :class:`WorkersBusy` (503 with Retry-After).
Isolation
    Replacements start the moment a worker is lost, and ``spares`` warm workers
    beyond ``workers`` stand ready meanwhile, so a killed worker costs the
    next task nothing.
Lifetime
    Workers die with the server (:mod:`service.lifeline`), even on SIGKILL.
    They are started from the event loop's thread, which lives as long as the pool.

A task whose caller goes away (a client disconnects) keeps running to its end
or its time limit on its worker, which then serves the next task: its slot is
never overbooked and never pinned.

Bad input comes back from the worker as the problem document it stands for,
raised here as :class:`WorkRefused`.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import math
import os
import sys
import time
from dataclasses import dataclass, field
from typing import Any

from service.lifeline import SINGLE_THREADED
from service.rendering.protocol import ProtocolError, encode, read_message_async

__all__ = [
    "WorkError",
    "WorkMemoryExceeded",
    "WorkRefused",
    "WorkTimeout",
    "WorkerBug",
    "WorkerLost",
    "WorkerPool",
    "WorkersBusy",
]

log = logging.getLogger("service.workers")


class WorkError(Exception):
    """Base class of the pool's errors."""


class WorkTimeout(WorkError, TimeoutError):
    """The task ran past its time limit; its worker was killed (504)."""

    def __init__(self, message: str, limit_s: float) -> None:
        super().__init__(message)
        self.limit_s = limit_s


class WorkersBusy(WorkError):
    """No worker could take the task within the waiting bound (503 with Retry-After)."""

    def __init__(self, message: str, retry_after_s: int) -> None:
        super().__init__(message)
        self.retry_after_s = retry_after_s


class WorkerLost(WorkError):
    """The worker died while it held the task, or the pool is closed (503)."""

    def __init__(self, message: str, retry_after_s: int = 1) -> None:
        super().__init__(message)
        self.retry_after_s = retry_after_s


class WorkMemoryExceeded(WorkError):
    """The task needed more memory than a worker may have (422 naming the limit)."""

    def __init__(self, message: str, limit_mb: int | None) -> None:
        super().__init__(message)
        self.limit_mb = limit_mb


class WorkRefused(WorkError):
    """The input is bad: the worker's problem document (``status``, ``detail``, ``slug``,
    ``errors``), answered as it is."""

    def __init__(self, problem: dict[str, Any]) -> None:
        super().__init__(problem.get("detail", ""))
        self.problem = problem


class WorkerBug(WorkError):
    """The task failed in a way that is our fault, not the input's (500; logged)."""


@dataclass(eq=False)
class _Worker:
    process: asyncio.subprocess.Process
    started: float = field(default_factory=time.monotonic)
    tasks: int = 0
    doomed: bool = False  # killed, not yet reaped

    @property
    def alive(self) -> bool:
        return self.process.returncode is None and not self.doomed

    def kill(self) -> None:
        self.doomed = True
        with contextlib.suppress(ProcessLookupError):
            self.process.kill()


class WorkerPool:
    """``workers`` tasks at once on warm, killable worker processes.

    Args:
        workers: tasks that run at once (default: one per core).
        timeout_s: a task's time limit once its worker has it.
        spares: warm workers kept beyond ``workers``, ready to take a lost one's place.
        max_waiting: tasks that may wait for a worker (beyond: WorkersBusy at once).
        queue_wait_s: how long a task may wait for a worker.
        memory_mb: each worker's address-space cap (None: none).
        env: extra environment for the workers (tests: ``CELTIC_TEST_KINDS``).
        startup_timeout_s: how long a new worker may take to warm up.
    """

    def __init__(
        self,
        workers: int | None = None,
        timeout_s: float = 10.0,
        *,
        spares: int = 1,
        max_waiting: int = 16,
        queue_wait_s: float = 5.0,
        memory_mb: int | None = None,
        env: dict[str, str] | None = None,
        startup_timeout_s: float = 120.0,
    ) -> None:
        self.workers = max(1, workers or os.cpu_count() or 1)
        self.timeout_s = float(timeout_s)
        self.spares = max(0, spares)
        self.max_waiting = max(0, max_waiting)
        self.queue_wait_s = float(queue_wait_s)
        self.memory_mb = memory_mb
        self.startup_timeout_s = startup_timeout_s
        self._env = {**os.environ, **SINGLE_THREADED, **(env or {}),
                     "CELTIC_WORKER_PARENT": str(os.getpid()),
                     "CELTIC_WORKER_MEMORY_MB": str(memory_mb or 0)}
        self._idle: asyncio.Queue[_Worker] | None = None
        self._slots: asyncio.Semaphore | None = None
        self._all: set[_Worker] = set()
        self._starting = 0
        self._waiting = 0
        self._tasks: set[asyncio.Task[Any]] = set()
        self._closed = True
        self._failed_starts = 0
        self._counts = {"tasks": 0, "timeouts": 0, "lost": 0, "memory": 0, "problems": 0,
                        "busy": 0, "started": 0}

    # -- life cycle -----------------------------------------------------------------

    async def start(self) -> None:
        """Start every worker and return once each is warm."""
        self._closed = False
        self._idle = asyncio.Queue()
        self._slots = asyncio.Semaphore(self.workers)
        count = self.workers + self.spares
        self._starting += count
        await asyncio.gather(*(self._spawn() for _ in range(count)))

    async def close(self) -> None:
        """Stop every worker (running tasks end with WorkerLost)."""
        self._closed = True
        for worker in list(self._all):
            if worker.process.stdin is not None:
                worker.process.stdin.close()
            worker.kill()
        for worker in list(self._all):
            with contextlib.suppress(Exception):
                await asyncio.wait_for(worker.process.wait(), 5)
        for task in list(self._tasks):
            task.cancel()
        self._all.clear()

    async def __aenter__(self) -> WorkerPool:
        await self.start()
        return self

    async def __aexit__(self, *exc: object) -> None:
        await self.close()

    def stats(self) -> dict[str, int]:
        """Counters: ``tasks`` done, ``timeouts``, ``lost`` workers, ``memory`` refusals,
        ``problems`` (bad input), ``busy`` refusals, workers ``started``; and the
        processes ``alive``, ``idle`` and ``starting`` now."""
        idle = self._idle.qsize() if self._idle is not None else 0
        return {**self._counts, "alive": sum(w.alive for w in self._all), "idle": idle,
                "starting": self._starting}

    def pids(self) -> list[int]:
        """The pids of the live workers."""
        return sorted(w.process.pid for w in self._all if w.alive)

    # -- running a task ---------------------------------------------------------------

    async def run(self, op: str, args: dict[str, Any], payload: bytes = b"",
                  *, timeout_s: float | None = None) -> tuple[Any, bytes]:
        """Run ``op`` on a worker: its JSON result and payload bytes.

        Raises:
            WorkRefused: the input is bad (the worker's problem document).
            WorkTimeout, WorkMemoryExceeded, WorkersBusy, WorkerLost, WorkerBug.
        """
        if self._closed or self._slots is None or self._idle is None:
            raise WorkerLost("the worker pool is not running")
        worker = await self._acquire()
        task = asyncio.create_task(
            self._execute(worker, op, args, payload, timeout_s or self.timeout_s))
        self._tasks.add(task)
        task.add_done_callback(self._tasks.discard)
        # The caller may be cancelled (its client left); the task still ends on its own.
        return await asyncio.shield(task)

    def _retry_after(self) -> int:
        return max(1, math.ceil(min(self.timeout_s, 30.0)))

    async def _acquire(self) -> _Worker:
        assert self._slots is not None and self._idle is not None
        if self._slots.locked() and self._waiting >= self.max_waiting:
            self._counts["busy"] += 1
            raise WorkersBusy(f"all {self.workers} workers are busy and {self._waiting} "
                              f"tasks are waiting (the limit)", self._retry_after())
        self._waiting += 1
        slot = False
        try:
            async with asyncio.timeout(self.queue_wait_s):
                await self._slots.acquire()
                slot = True
                while True:
                    worker = await self._idle.get()
                    if worker.alive:
                        return worker
        except TimeoutError:
            if slot:
                self._slots.release()
            self._counts["busy"] += 1
            raise WorkersBusy(f"no worker was free within {self.queue_wait_s:g} s",
                              self._retry_after()) from None
        except BaseException:
            if slot:
                self._slots.release()
            raise
        finally:
            self._waiting -= 1

    async def _execute(self, worker: _Worker, op: str, args: dict[str, Any], payload: bytes,
                       timeout_s: float) -> tuple[Any, bytes]:
        assert self._slots is not None and self._idle is not None
        keep = False
        try:
            try:
                async with asyncio.timeout(timeout_s):
                    reply, out = await self._exchange(worker, op, args, payload)
            except TimeoutError:
                self._counts["timeouts"] += 1
                raise WorkTimeout(f"the computation took longer than the limit of "
                                  f"{timeout_s:g} s", timeout_s) from None
            except (ProtocolError, ConnectionError, BrokenPipeError):
                self._counts["lost"] += 1
                raise WorkerLost("the worker stopped while it held the task",
                                 self._retry_after()) from None
            worker.tasks += 1
            if reply.get("ok"):
                keep = True
                self._counts["tasks"] += 1
                return reply.get("result"), out
            error = reply.get("error") or {}
            if error.get("kind") == "problem":
                keep = True
                self._counts["problems"] += 1
                raise WorkRefused(error["problem"])
            if error.get("kind") == "memory":
                self._counts["memory"] += 1
                limit = error.get("limit_mb")
                raise WorkMemoryExceeded(
                    f"the computation needs more memory than a worker may use "
                    f"({limit} MB)", limit)
            keep = True
            raise WorkerBug(str(error.get("message", "the worker failed")))
        finally:
            if keep and worker.alive and not self._closed:
                self._idle.put_nowait(worker)
            else:
                worker.kill()
                self._replenish()
            self._slots.release()

    async def _exchange(self, worker: _Worker, op: str, args: dict[str, Any],
                        payload: bytes) -> tuple[dict[str, Any], bytes]:
        stdin, stdout = worker.process.stdin, worker.process.stdout
        if stdin is None or stdout is None:
            raise ProtocolError("the worker has no pipes")
        stdin.write(encode({"op": op, "args": args}, payload))
        await stdin.drain()
        return await read_message_async(stdout)

    # -- keeping workers ----------------------------------------------------------------

    def _replenish(self) -> None:
        """Start workers until ``workers + spares`` are alive or starting."""
        if self._closed:
            return
        alive = sum(w.alive for w in self._all)
        for _ in range(self.workers + self.spares - alive - self._starting):
            # Counted now, not when the task first runs: a second call before then (the
            # watcher and the task's end both replace a lost worker) must not double it.
            self._starting += 1
            task = asyncio.create_task(self._spawn())
            self._tasks.add(task)
            task.add_done_callback(self._tasks.discard)

    async def _spawn(self) -> None:
        """Start one worker (already counted in ``_starting``) and make it idle once warm."""
        try:
            if self._failed_starts:  # a worker that cannot start: do not spin on it
                await asyncio.sleep(min(30.0, 0.5 * 2 ** min(self._failed_starts, 6)))
            try:
                process = await asyncio.create_subprocess_exec(
                    sys.executable, "-m", "service.rendering.worker_main",
                    stdin=asyncio.subprocess.PIPE, stdout=asyncio.subprocess.PIPE,
                    env=self._env, limit=2**16,
                )
            except OSError as exc:  # out of processes or descriptors: try again later
                self._start_failed(exc)
                return
            worker = _Worker(process)
            self._all.add(worker)
            try:
                assert process.stdout is not None
                ready, _ = await asyncio.wait_for(read_message_async(process.stdout),
                                                  self.startup_timeout_s)
                if not ready.get("ready"):
                    raise ProtocolError(f"unexpected first message {ready!r}")
            except (TimeoutError, ProtocolError, OSError) as exc:
                worker.kill()
                self._all.discard(worker)
                self._start_failed(exc)
                return
            self._failed_starts = 0
            self._counts["started"] += 1
            watcher = asyncio.create_task(self._watch(worker))
            self._tasks.add(watcher)
            watcher.add_done_callback(self._tasks.discard)
            if self._closed:
                worker.kill()
            elif self._idle is not None:
                self._idle.put_nowait(worker)
        finally:
            self._starting -= 1

    def _start_failed(self, exc: BaseException) -> None:
        if self._closed:  # closing kills starting workers: no news
            return
        self._failed_starts += 1
        log.error("a worker did not start (%s); trying again", exc)
        # Called from inside _spawn, whose own count must drop first.
        asyncio.get_running_loop().call_soon(self._replenish)

    async def _watch(self, worker: _Worker) -> None:
        """Forget a worker once its process ends (killed, or died idle), and replace it."""
        await worker.process.wait()
        self._all.discard(worker)
        if not self._closed:
            if worker.process.returncode not in (0, -9):
                log.warning("worker pid %s ended with %s", worker.process.pid,
                            worker.process.returncode)
            self._replenish()
