"""The worker pool: real worker processes, their bounds (time, memory, waiting), isolation.

Every test runs real ``service.rendering.worker_main`` processes; none depends on how fast the
machine is: limits are generous where work must finish, and where a limit must trip
the work is a sleep far past it.
"""

from __future__ import annotations

import asyncio
import json
import os
import time
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager

import pytest

from engine.knotwork import render_design_png, render_design_svg
from schemas.design import DesignGenotype
from service.rendering.pool import (
    WorkerLost,
    WorkerPool,
    WorkersBusy,
    WorkMemoryExceeded,
    WorkRefused,
    WorkTimeout,
)

DESIGN = {"grid": {"width": 5, "height": 4, "breaks": [{"at": [2, 3]}, {"at": [5, 4]}]}}
TEST_OPS = {"CELTIC_TEST_KINDS": "1"}


def render_args(design: dict, fmt: str = "svg", size: int | None = None) -> dict:
    return {"kind": "designs", "genotype": json.dumps(design), "format": fmt, "size": size}


@asynccontextmanager
async def own_pool(**options) -> AsyncIterator[WorkerPool]:
    """A pool for one test, closed (its workers gone) however the test ends.

    Tasks may wait a minute for a worker (the default is 5 s): on a busy machine a
    replacement worker can take longer than that to start.
    """
    options.setdefault("env", TEST_OPS)
    options.setdefault("queue_wait_s", 60.0)
    pool = WorkerPool(**options)
    await pool.start()
    try:
        yield pool
    finally:
        await pool.close()


async def until(predicate, timeout_s: float = 60.0) -> None:
    """Wait for ``predicate()`` (polling), failing after a generous ``timeout_s``."""
    deadline = time.monotonic() + timeout_s
    while not predicate():
        assert time.monotonic() < deadline, "condition not reached"
        await asyncio.sleep(0.05)


def run(coro) -> None:
    asyncio.run(coro)


def test_renders_match_the_in_process_engine():
    async def main() -> None:
        async with own_pool(workers=1, spares=0, timeout_s=60) as pool:
            _, svg = await pool.run("render", render_args(DESIGN))
            _, png = await pool.run("render", render_args(DESIGN, "png", 200))
            design = DesignGenotype.model_validate(DESIGN)
            assert svg == render_design_svg(design).encode("utf-8")
            assert png == render_design_png(design, 200)
            info, _ = await pool.run("info", {"kind": "designs",
                                              "genotype": json.dumps(DESIGN)})
            assert info["cords"] >= 1 and info["width"] == 5

    run(main())


def test_bad_input_comes_back_as_the_problem_it_is():
    async def main() -> None:
        async with own_pool(workers=1, spares=0, timeout_s=60) as pool:
            bad = {"grid": {"width": 2, "height": 999}}
            with pytest.raises(WorkRefused) as info:
                await pool.run("render", render_args(bad))
            problem = info.value.problem
            assert problem["status"] == 422
            (error,) = problem["errors"]
            assert "height" in error["field"] and error["limit"] == 200
            with pytest.raises(WorkRefused) as info:
                await pool.run("render", render_args(DESIGN, "png", 0))
            assert info.value.problem["errors"][0]["field"] == "size"
            with pytest.raises(WorkRefused) as info:
                await pool.run("check", {"kind": "nonsense", "genotype": "{}"})
            assert "kind" in info.value.problem["detail"]
            # The worker that refused is still the pool's, and still works.
            pids = pool.pids()
            _, svg = await pool.run("render", render_args(DESIGN))
            assert svg.startswith(b"<?xml") and pool.pids() == pids

    run(main())


@pytest.mark.slow
def test_a_timed_out_task_is_killed_and_the_next_ten_are_quick():
    """The issue's isolation test: after a timeout, 10 small renders each answer fast.

    Their time limit counts from when a worker starts them, and a warm spare stood
    ready, so none pays for the killed worker's replacement."""

    async def main() -> None:
        async with own_pool(workers=1, spares=1, timeout_s=2.0) as pool:
            victim = pool.pids()
            with pytest.raises(WorkTimeout) as info:
                await pool.run("sleep", {"seconds": 600})
            assert info.value.limit_s == 2.0
            times = []
            for _ in range(10):
                t0 = time.perf_counter()
                await pool.run("render", render_args(DESIGN))
                times.append(time.perf_counter() - t0)
            # "Well under a second" each, and far under a worker's start-up (~2 s).
            assert max(times) < 1.0, times
            await until(lambda: len(pool.pids()) == 2)
            assert len(set(victim) - set(pool.pids())) == 1  # exactly one was killed
            assert pool.stats()["timeouts"] == 1

    run(main())


@pytest.mark.slow
def test_a_renders_limit_counts_from_when_its_worker_starts_it():
    async def main() -> None:
        async with own_pool(workers=1, spares=0, timeout_s=3.0, queue_wait_s=60) as pool:
            first = asyncio.create_task(pool.run("sleep", {"seconds": 2.0}))
            await asyncio.sleep(0.1)
            # Waits ~2 s for the worker, then sleeps 2 s: 4 s after it was asked, more than
            # the 3 s limit, but only 2 s on its worker.
            t0 = time.perf_counter()
            result = await pool.run("sleep", {"seconds": 2.0})
            assert result == (None, b"slept")
            assert time.perf_counter() - t0 > 3.0
            assert await first == (None, b"slept")

    run(main())


def test_memory_over_the_limit_is_refused_and_the_worker_replaced():
    async def main() -> None:
        async with own_pool(workers=1, spares=0, timeout_s=60, memory_mb=1024) as pool:
            (victim,) = pool.pids()
            with pytest.raises(WorkMemoryExceeded) as info:
                await pool.run("allocate", {"megabytes": 4096})
            assert info.value.limit_mb == 1024
            await until(lambda: len(pool.pids()) == 1 and pool.pids() != [victim])
            # Within the limit the same operation works on the replacement.
            result, _ = await pool.run("allocate", {"megabytes": 64})
            assert result == 64

    run(main())


def test_a_full_waiting_line_is_refused_at_once():
    async def main() -> None:
        async with own_pool(workers=1, spares=0, timeout_s=60, max_waiting=1,
                            queue_wait_s=60) as pool:
            running = asyncio.create_task(pool.run("sleep", {"seconds": 1.5}))
            await asyncio.sleep(0.2)
            waiting = asyncio.create_task(pool.run("sleep", {"seconds": 0}))
            await asyncio.sleep(0.2)
            with pytest.raises(WorkersBusy) as info:
                await pool.run("render", render_args(DESIGN))
            assert info.value.retry_after_s >= 1
            assert await running == (None, b"slept") and await waiting == (None, b"slept")
            assert pool.stats()["busy"] == 1

    run(main())


@pytest.mark.slow
def test_waiting_is_bounded_in_time():
    async def main() -> None:
        async with own_pool(workers=1, spares=0, timeout_s=60, queue_wait_s=0.5) as pool:
            running = asyncio.create_task(pool.run("sleep", {"seconds": 3}))
            await asyncio.sleep(0.2)
            with pytest.raises(WorkersBusy, match=r"within 0\.5 s"):
                await pool.run("render", render_args(DESIGN))
            assert await running == (None, b"slept")

    run(main())


def test_an_abandoned_task_keeps_its_worker_until_it_ends():
    async def main() -> None:
        async with own_pool(workers=1, spares=0, timeout_s=60, queue_wait_s=60) as pool:
            (pid,) = pool.pids()
            abandoned = asyncio.create_task(pool.run("sleep", {"seconds": 1.5}))
            await asyncio.sleep(0.3)
            abandoned.cancel()
            with pytest.raises(asyncio.CancelledError):
                await abandoned
            # The only worker is still busy with it: this waits, then runs on the same
            # worker (nothing was killed).
            t0 = time.perf_counter()
            _, svg = await pool.run("render", render_args(DESIGN))
            assert svg.startswith(b"<?xml") and time.perf_counter() - t0 > 0.5
            assert pool.pids() == [pid] and pool.stats()["timeouts"] == 0

    run(main())


@pytest.mark.slow
def test_a_worker_killed_from_outside_is_replaced():
    async def main() -> None:
        async with own_pool(workers=1, spares=0, timeout_s=60) as pool:
            running = asyncio.create_task(pool.run("sleep", {"seconds": 30}))
            await asyncio.sleep(0.3)
            (pid,) = pool.pids()
            os.kill(pid, 9)  # as the kernel's OOM killer would
            with pytest.raises(WorkerLost):
                await running
            await until(lambda: pool.stats()["starting"] == 0 and pool.stats()["idle"] == 1)
            # Replaced once: both the process's watcher and the task's end see it go, and
            # (a race once lost under load) must not start two.
            assert len(pool.pids()) == 1 and pool.pids() != [pid]
            assert pool.stats()["started"] == 2
            _, svg = await pool.run("render", render_args(DESIGN))
            assert svg.startswith(b"<?xml")

    run(main())


def test_the_pool_refuses_work_before_start_and_after_close():
    async def main() -> None:
        pool = WorkerPool(workers=1, spares=0)
        with pytest.raises(WorkerLost):
            await pool.run("render", render_args(DESIGN))
        await pool.start()
        pids = pool.pids()
        await pool.close()
        with pytest.raises(WorkerLost):
            await pool.run("render", render_args(DESIGN))
        for pid in pids:
            with pytest.raises(ProcessLookupError):
                os.kill(pid, 0)

    run(main())
