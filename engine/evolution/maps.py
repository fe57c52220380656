"""Evaluation maps: where batches of individuals are evaluated.

Each map takes a list of JSON payloads (one batch of individuals each, see
:func:`~.evaluate.evaluate_batch`) and returns their JSON answers in order.
Only text crosses the boundary, so nothing a user wrote is ever unpickled.

* :class:`SerialMap` — in this process.
* :class:`PoolMap` — a local process pool (spawned workers, all cores by default).
* :class:`DaskMap` — a Dask distributed cluster, by scheduler address (what
  ``CELTIC_DASK_SCHEDULER`` names) or an existing client (tests use a
  ``LocalCluster``). Dask is an optional extra (``pip install
  'celtic-canvas[dask]'``), imported only here, when a Dask map is made; without
  it, asking for one raises :class:`DaskUnavailable`, which says what to install.

``workers`` says how many batches the loop should cut a generation into.
"""

from __future__ import annotations

import importlib.util
import multiprocessing
import os
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from .evaluate import evaluate_batch

__all__ = ["DASK_MISSING", "DaskMap", "DaskUnavailable", "PoolMap", "SerialMap",
           "dask_installed", "make_map"]

#: Why a Dask map cannot be made here, and what to install.
DASK_MISSING = ("the Dask map needs Dask, an optional extra that is not installed: "
                "pip install 'celtic-canvas[dask]'")


class DaskUnavailable(RuntimeError):
    """A Dask map was asked for, but ``distributed`` (the ``[dask]`` extra) is not
    installed; the message says what to install."""


def dask_installed() -> bool:
    """Whether ``distributed`` can be imported: found on the path, not imported (a
    server checks its settings with this at start, without Dask's import time)."""
    try:
        return importlib.util.find_spec("distributed") is not None
    except ValueError:  # already imported, by something that left it no __spec__
        return True


class SerialMap:
    """Evaluate in the calling process."""

    workers = 1

    def __call__(self, payloads: list[str]) -> list[str]:
        return [evaluate_batch(p) for p in payloads]

    def close(self) -> None:
        pass

    def __enter__(self) -> SerialMap:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class PoolMap(SerialMap):
    """Evaluate in a pool of spawned worker processes (``processes`` or all cores).

    ``initializer(*initargs)`` runs first in each process: the service uses it to
    bind the processes' lives and memory to the job that started them.
    """

    def __init__(self, processes: int | None = None, *,
                 initializer: Callable[..., None] | None = None, initargs: tuple[Any, ...] = ()):
        self.workers = processes or os.cpu_count() or 1
        self._pool = ProcessPoolExecutor(self.workers,
                                         mp_context=multiprocessing.get_context("spawn"),
                                         initializer=initializer, initargs=initargs)

    def __call__(self, payloads: list[str]) -> list[str]:
        return list(self._pool.map(evaluate_batch, payloads))

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)


class DaskMap(SerialMap):
    """Evaluate on a Dask distributed cluster.

    Args:
        address: the scheduler's address (``tcp://host:8786``), or None with ``client``.
        client: an existing ``distributed.Client`` (not closed by :meth:`close`).

    Raises:
        DaskUnavailable: Dask (the ``[dask]`` extra) is not installed.
    """

    def __init__(self, address: str | None = None, *, client: Any = None):
        try:
            from distributed import Client
        except ImportError as exc:  # an optional extra: say which, not the module path
            raise DaskUnavailable(DASK_MISSING) from exc

        self._own = client is None
        self._client = client if client is not None else Client(address)
        info = self._client.scheduler_info()
        self.workers = max(1, sum(w.get("nthreads", 1) for w in info["workers"].values()))

    def __call__(self, payloads: list[str]) -> list[str]:
        # pure=False: equal payloads in one generation are still separate tasks.
        futures = self._client.map(evaluate_batch, payloads, pure=False)
        return self._client.gather(futures)

    def close(self) -> None:
        if self._own:
            self._client.close()


def make_map(kind: str = "pool", *, processes: int | None = None,
             dask_scheduler: str | None = None,
             initializer: Callable[..., None] | None = None,
             initargs: tuple[Any, ...] = ()) -> SerialMap:
    """The map a runner asked for: ``serial``, ``pool`` or ``dask`` (a scheduler
    address is needed for ``dask``; when one is given, ``pool`` becomes ``dask``).
    ``initializer(*initargs)`` runs in each process of a ``pool`` map."""
    if dask_scheduler:
        return DaskMap(dask_scheduler)
    if kind == "serial":
        return SerialMap()
    if kind == "dask":
        raise ValueError("a dask map needs a scheduler address (CELTIC_DASK_SCHEDULER)")
    return PoolMap(processes, initializer=initializer, initargs=initargs)
