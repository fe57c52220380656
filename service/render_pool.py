"""Renders off the event loop, in worker processes, with a time limit.

:class:`RenderPool` runs each render in a :class:`~concurrent.futures.ProcessPoolExecutor`
(``spawn`` context by default) and awaits it with asyncio, so the event loop never
blocks and a CPU-bound render never holds the GIL of the server process. Only plain
strings and ints cross the process boundary: the worker parses and validates the
genotype JSON itself, and answers bytes (SVG as UTF-8, or PNG).

Time limit
    At most ``workers`` renders are submitted at once (the others wait in the pool's
    own asyncio queue), so every submitted render starts at once on an idle worker
    and ``timeout_s`` measures its running time, not its time in the queue. A render
    that exceeds it raises :class:`RenderTimeout`; since a running task cannot be
    cancelled, the pool's processes are killed and a fresh pool replaces them.

Renders caught in a replacement
    Other renders that were running on the killed pool (or on a pool whose worker
    died, e.g. killed by the OOM killer) are **retried once** on the fresh pool with a
    fresh ``timeout_s``; a render that loses its pool a second time raises
    :class:`RenderWorkerError`. So an innocent render takes at most about twice
    ``timeout_s`` (plus a worker start-up) and a guilty one exactly ``timeout_s``.

Abandoned renders
    If the awaiting task is cancelled (a client that disconnects), a render that has
    not started is cancelled; one that is running keeps its worker slot, and its time
    limit, until it ends, so abandoned renders can neither overbook the workers nor
    pin one forever.

Bad input
    Engine errors (:class:`engine.errors.CelticError`) and validation errors
    (:class:`pydantic.ValidationError`) are converted in the worker into
    :class:`RenderInputError`, a plain picklable exception with the message and
    pydantic's JSON error list, for the service to map to 422.

Kinds
    ``_kinds()`` maps every kind of ``service.kinds.KINDS`` (the URL collection
    name, ``"designs"``) to the worker-side function that validates and renders it
    with that kind's schema and engine calls.
    With ``CELTIC_TEST_KINDS=1`` in the workers' environment a test-only kind
    ``"sleep"`` (genotype ``{"seconds": s}``) is registered too.

Usage from a FastAPI lifespan::

    @asynccontextmanager
    async def lifespan(app):
        app.state.renders = RenderPool(workers=2, timeout_s=10)
        await app.state.renders.start()
        yield
        await app.state.renders.close()
"""

from __future__ import annotations

import asyncio
import json
import multiprocessing
import os
import threading
import time
from collections.abc import Callable
from concurrent.futures import BrokenExecutor, Future, ProcessPoolExecutor
from typing import Any

from engine.errors import CelticError

__all__ = [
    "MAX_PNG_SIZE",
    "RenderBusy",
    "RenderError",
    "RenderInputError",
    "RenderPool",
    "RenderTimeout",
    "RenderWorkerError",
]

#: Largest PNG width a worker renders.
MAX_PNG_SIZE = 4096

FORMATS = ("svg", "png")


class RenderError(Exception):
    """Base class of the pool's errors."""


class RenderTimeout(RenderError, TimeoutError):
    """The render took longer than the pool's time limit (map to 503 or 504)."""


class RenderWorkerError(RenderError):
    """The render's worker process died twice, or the pool is closed (map to 503)."""


class RenderBusy(RenderError):
    """Every worker is busy and the waiting line is full (map to 503 with Retry-After)."""


class RenderInputError(RenderError, CelticError):
    """The genotype or the render parameters are invalid (map to 422).

    It is a :class:`~engine.errors.CelticError` (so a ``ValueError``) too, so a handler
    for the engine's errors handles it.

    Attributes:
        message: one human-readable line (or pydantic's multi-line summary).
        errors: pydantic's error list as plain JSON (``loc``, ``msg``, ``type``,
            ``input``...), empty for engine errors.
    """

    def __init__(
        self, message: str, errors: list[dict[str, Any]] | None = None, cause: str = ""
    ) -> None:
        super().__init__(message, list(errors or []), cause)
        self.message = message
        self.errors = list(errors or [])
        #: the class name of the engine error it stands for (e.g. ``CrossingConflict``)
        self.cause = cause

    def __str__(self) -> str:
        return self.message


# --------------------------------------------------------------------------------
# Worker side: everything below runs in the worker processes.


def _render_kind(kind: str) -> Callable[[str, str, int | None], bytes]:
    """The worker-side render of a stored kind, from the service's kind registry."""

    def render(genotype_json: str, fmt: str, size: int | None) -> bytes:
        from service.kinds import get_kind

        k = get_kind(kind)
        genotype = k.schema.model_validate_json(genotype_json)
        if fmt == "svg":
            return k.render_svg(genotype).encode("utf-8")
        assert size is not None
        return k.render_png(genotype, size)

    return render


def _render_sleep(genotype_json: str, fmt: str, size: int | None) -> bytes:
    """Test-only kind: sleeps ``seconds`` and answers ``b"slept"``."""
    seconds = float(json.loads(genotype_json)["seconds"])
    time.sleep(seconds)
    return b"slept"


def _kinds() -> dict[str, Callable[[str, str, int | None], bytes]]:
    from service.kinds import KINDS

    kinds = {name: _render_kind(name) for name in KINDS}
    if os.environ.get("CELTIC_TEST_KINDS") == "1":
        kinds["sleep"] = _render_sleep
    return kinds


def _warm_up() -> None:
    """Worker initializer: import the engine and render once so caches are hot."""
    from engine.knotwork import render_design_png
    from schemas.design import DesignGenotype

    render_design_png(DesignGenotype.model_validate({"grid": {"width": 2, "height": 2}}), 16)


def _ping() -> int:
    return os.getpid()


def _render_job(kind: str, genotype_json: str, fmt: str, size: int | None) -> bytes:
    """Validate and render one genotype; bad input becomes :class:`RenderInputError`."""
    from pydantic import ValidationError

    kinds = _kinds()
    render = kinds.get(kind)
    if render is None:
        raise RenderInputError(f"unknown kind {kind!r}: one of {sorted(kinds)}")
    if fmt not in FORMATS:
        raise RenderInputError(f"unknown format {fmt!r}: one of {list(FORMATS)}")
    if fmt == "png":
        if not isinstance(size, int) or isinstance(size, bool) or not 1 <= size <= MAX_PNG_SIZE:
            raise RenderInputError(f"size must be an integer from 1 to {MAX_PNG_SIZE}, "
                                   f"got {size!r}")
    try:
        return render(genotype_json, fmt, size)
    except ValidationError as e:
        raise RenderInputError(str(e), json.loads(e.json(include_url=False))) from None
    except CelticError as e:
        raise RenderInputError(str(e), cause=type(e).__name__) from None


# --------------------------------------------------------------------------------
# Server side.


class RenderPool:
    """Worker processes that render genotypes, awaited without blocking the loop.

    Args:
        workers: number of worker processes (default: the CPU count).
        timeout_s: time limit of one render, in seconds.
        max_waiting: how many renders may wait for a busy worker before
            :class:`RenderBusy` is raised (``None``: no bound; ``0``: fail at once).
        context: multiprocessing start method, ``"spawn"`` or ``"forkserver"``
            (never ``"fork"``: the server process has threads).
    """

    def __init__(
        self,
        workers: int | None = None,
        timeout_s: float = 10.0,
        *,
        max_waiting: int | None = None,
        context: str = "spawn",
    ) -> None:
        if context not in ("spawn", "forkserver"):
            raise ValueError(f"context must be 'spawn' or 'forkserver', got {context!r}")
        self.workers = max(1, workers or os.cpu_count() or 1)
        self.timeout_s = float(timeout_s)
        self.max_waiting = max_waiting
        self._waiting = 0
        self._context = multiprocessing.get_context(context)
        self._executor: ProcessPoolExecutor | None = None
        self._generation = 0
        self._lock = threading.Lock()  # guards the executor swap
        self._slots: asyncio.Semaphore | None = None
        self._watchers: set[asyncio.Task[None]] = set()
        self._closed = False
        self._counts = {"renders": 0, "timeouts": 0, "retries": 0, "restarts": 0,
                        "input_errors": 0, "busy": 0}

    # -- life cycle -------------------------------------------------------------

    async def start(self) -> None:
        """Start every worker and wait until each has imported and warmed the engine."""
        self._closed = False
        self._slots = asyncio.Semaphore(self.workers)
        with self._lock:
            if self._executor is None:
                self._executor = self._new_executor()
            executor = self._executor
        await self._spawn_all(executor)

    async def close(self) -> None:
        """Stop the workers; renders still running after a short grace are killed."""
        self._closed = True
        with self._lock:
            executor, self._executor = self._executor, None
        if executor is not None:
            await asyncio.to_thread(_shutdown, executor)
        for task in list(self._watchers):
            task.cancel()

    async def __aenter__(self) -> RenderPool:
        await self.start()
        return self

    async def __aexit__(self, *exc: object) -> None:
        await self.close()

    def stats(self) -> dict[str, int]:
        """Counters: ``renders`` (successful), ``timeouts``, ``retries``, ``restarts``
        (pool replacements), ``input_errors`` and ``busy`` (refused)."""
        return dict(self._counts)

    # -- rendering --------------------------------------------------------------

    async def render(self, kind: str, genotype_json: str, fmt: str, size: int | None) -> bytes:
        """Render ``genotype_json`` of resource ``kind`` as ``fmt`` (``svg``, or ``png``
        ``size`` pixels wide).

        Raises:
            RenderInputError: invalid genotype, kind, format or size.
            RenderTimeout: the render ran longer than ``timeout_s``.
            RenderBusy: all workers busy and ``max_waiting`` renders already waiting.
            RenderWorkerError: the worker died twice, or the pool is closed.
        """
        if self._slots is None or self._closed:
            raise RenderWorkerError("the render pool is not started")
        slots = self._slots
        if slots.locked():
            if self.max_waiting is not None and self._waiting >= self.max_waiting:
                self._counts["busy"] += 1
                raise RenderBusy(f"all {self.workers} render workers are busy")
            self._waiting += 1
            try:
                await slots.acquire()
            finally:
                self._waiting -= 1
        else:
            await slots.acquire()
        handed_over = False  # the slot now belongs to a watcher of an abandoned render
        try:
            for attempt in (1, 2):
                executor, generation = self._current()
                try:
                    future = executor.submit(_render_job, kind, genotype_json, fmt, size)
                except (BrokenExecutor, RuntimeError):  # broken or shut down meanwhile
                    if self._closed:
                        raise RenderWorkerError("the render pool is closed") from None
                    self._replace(generation)
                    continue
                deadline = time.monotonic() + self.timeout_s
                try:
                    # Cancelling the wrapper cancels the job only if it has not started.
                    data = await asyncio.wait_for(asyncio.wrap_future(future), self.timeout_s)
                except TimeoutError:
                    self._counts["timeouts"] += 1
                    self._replace(generation)
                    raise RenderTimeout(
                        f"render took longer than the limit of {self.timeout_s:g} s"
                    ) from None
                except asyncio.CancelledError:
                    # The caller went away (e.g. the client disconnected) but the worker
                    # is still busy: keep its slot, and its time limit, until it is done.
                    if not future.done():
                        task = asyncio.create_task(
                            self._watch(future, generation, deadline, slots)
                        )
                        self._watchers.add(task)
                        task.add_done_callback(self._watchers.discard)
                        handed_over = True
                    raise
                except BrokenExecutor:
                    # Our pool was killed (another render's timeout) or a worker died.
                    if self._closed:
                        raise RenderWorkerError("the render pool is closed") from None
                    self._replace(generation)
                    if attempt == 2:
                        break
                    self._counts["retries"] += 1
                    continue
                except RenderInputError:
                    self._counts["input_errors"] += 1
                    raise
                self._counts["renders"] += 1
                return data
        finally:
            if not handed_over:
                slots.release()
        raise RenderWorkerError("the render worker died twice")

    async def _watch(self, future: Future[bytes], generation: int, deadline: float,
                     slots: asyncio.Semaphore) -> None:
        """Hold an abandoned render's slot until it ends; enforce its time limit."""
        try:
            await asyncio.wait_for(
                asyncio.wrap_future(future), max(0.0, deadline - time.monotonic())
            )
        except TimeoutError:
            self._counts["timeouts"] += 1
            self._replace(generation)
        except Exception:  # its result or error has no one to go to
            pass
        finally:
            slots.release()

    # -- internals --------------------------------------------------------------

    def _new_executor(self) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(
            max_workers=self.workers, mp_context=self._context, initializer=_warm_up
        )

    def _current(self) -> tuple[ProcessPoolExecutor, int]:
        with self._lock:
            if self._executor is None:
                if self._closed:
                    raise RenderWorkerError("the render pool is closed")
                self._executor = self._new_executor()
            return self._executor, self._generation

    def _replace(self, generation: int) -> None:
        """Kill the pool of ``generation`` and put a fresh one in its place (once)."""
        with self._lock:
            if generation != self._generation or self._closed:
                return  # somebody else replaced it already
            old = self._executor
            self._executor = self._new_executor()
            self._generation += 1
            self._counts["restarts"] += 1
            fresh = self._executor
        if old is not None:
            _kill(old)
        # Start the fresh workers now rather than on the next request.
        for _ in range(self.workers):
            fresh.submit(_ping)

    async def _spawn_all(self, executor: ProcessPoolExecutor) -> None:
        # One ping per worker: each submit spawns a process while none is idle, and the
        # ping completes only after that worker's initializer has warmed it up.
        pings = [asyncio.wrap_future(executor.submit(_ping)) for _ in range(self.workers)]
        await asyncio.gather(*pings)


def _kill(executor: ProcessPoolExecutor, processes: dict[int, Any] | None = None) -> None:
    """Kill an executor's processes (Python < 3.14 has no public API for it)."""
    kill_workers = getattr(executor, "kill_workers", None)
    if kill_workers is not None and processes is None:  # Python ≥ 3.14
        kill_workers()
        return
    if processes is None:
        processes = dict(getattr(executor, "_processes", None) or {})
    for process in processes.values():
        try:
            process.kill()
        except (OSError, AttributeError):
            pass
    executor.shutdown(wait=False, cancel_futures=True)


def _shutdown(executor: ProcessPoolExecutor, grace_s: float = 2.0) -> None:
    """Stop an executor: idle workers exit, busy ones are killed after ``grace_s``."""
    processes = dict(getattr(executor, "_processes", None) or {})
    executor.shutdown(wait=False, cancel_futures=True)
    deadline = time.monotonic() + grace_s
    for process in processes.values():
        process.join(timeout=max(0.0, deadline - time.monotonic()))
    if any(p.is_alive() for p in processes.values()):
        _kill(executor, processes)
    executor.shutdown(wait=True)
