"""What every child process of the service does first: die with its parent, fit its memory.

A process the server starts (render worker, job worker, a job's evaluation
process) must never outlive it — not even when the server is SIGKILLed, when no
shutdown code runs. :func:`confine` arranges that with Linux's
``PR_SET_PDEATHSIG``: the kernel sends the child SIGKILL when the thread that
started it ends. (So children are started from long-lived threads only: the
event loop's, or the job supervisor's.) Where ``prctl`` is missing a daemon
thread polls the parent pid instead.

It also caps the process's address space (``RLIMIT_AS``), so a request that
needs more memory than the limit fails inside its own worker with a
:class:`MemoryError` — which the worker reports — instead of growing until the
kernel kills something. And it keeps numerical libraries to one thread: the
pool already runs one process per core.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import resource
import signal
import threading
import time

__all__ = ["SINGLE_THREADED", "confine", "limit_memory"]

_PR_SET_PDEATHSIG = 1

#: Environment that keeps BLAS and OpenMP pools to one thread in a worker.
SINGLE_THREADED = {
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "NUMEXPR_NUM_THREADS": "1",
    # Each thread's malloc arena reserves 64 MiB of address space; two are plenty.
    "MALLOC_ARENA_MAX": "2",
}


def _watch_parent(parent_pid: int) -> None:
    while True:
        if os.getppid() != parent_pid:
            os._exit(70)
        time.sleep(0.25)


def die_with_parent(parent_pid: int) -> None:
    """Be killed when ``parent_pid`` (our parent) dies; exit now if it already has."""
    libc_name = ctypes.util.find_library("c")
    armed = False
    if libc_name:
        try:
            libc = ctypes.CDLL(libc_name, use_errno=True)
            armed = libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
        except (OSError, AttributeError):
            armed = False
    # The parent may have died before prctl took effect: then we were re-parented.
    if os.getppid() != parent_pid:
        os._exit(70)
    if not armed:
        threading.Thread(target=_watch_parent, args=(parent_pid,), daemon=True,
                         name="lifeline").start()


def limit_memory(megabytes: int | None) -> None:
    """Cap this process's address space at ``megabytes`` (None or 0: no cap)."""
    if not megabytes:
        return
    limit = int(megabytes) * 2**20
    _soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    if hard != resource.RLIM_INFINITY:
        limit = min(limit, hard)
    resource.setrlimit(resource.RLIMIT_AS, (limit, hard))


def confine(parent_pid: int, memory_mb: int | None = None) -> None:
    """Both: die with ``parent_pid``, and cap memory at ``memory_mb``."""
    die_with_parent(parent_pid)
    limit_memory(memory_mb)
