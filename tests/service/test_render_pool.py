"""The render pool: worker processes, determinism, bad input, the time limit."""

from __future__ import annotations

import asyncio
import json
import pickle
import time
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager

import pytest

from engine.errors import CelticError, GeometryError
from engine.knotwork import render_design_png, render_design_svg
from schemas.design import DesignGenotype
from service import render_pool
from service.render_pool import (
    RenderBusy,
    RenderInputError,
    RenderPool,
    RenderTimeout,
    RenderWorkerError,
)

DESIGN = {"grid": {"width": 5, "height": 4, "breaks": [{"at": [2, 3]}, {"at": [5, 4]}]}}


@pytest.fixture(scope="module")
def loop():
    loop = asyncio.new_event_loop()
    yield loop
    loop.close()


@asynccontextmanager
async def own_pool(**options) -> AsyncIterator[RenderPool]:
    """A pool of its own for one test, closed (its workers gone) however the test ends."""
    pool = RenderPool(**options)
    await pool.start()
    try:
        yield pool
    finally:
        await pool.close()


@pytest.fixture(scope="module")
def pool(loop):
    pool = RenderPool(workers=2, timeout_s=60)
    loop.run_until_complete(pool.start())
    yield pool
    loop.run_until_complete(pool.close())


def test_svg_and_png_match_the_in_process_engine(loop, pool):
    text = json.dumps(DESIGN)
    design = DesignGenotype.model_validate_json(text)
    svg = loop.run_until_complete(pool.render("designs", text, "svg", None))
    png = loop.run_until_complete(pool.render("designs", text, "png", 200))
    assert svg == render_design_svg(design).encode("utf-8")
    assert png == render_design_png(design, 200)
    assert png.startswith(b"\x89PNG\r\n\x1a\n")


def test_concurrent_renders_do_not_block_the_loop(loop, pool):
    designs = [
        {"grid": {"width": 6 + n, "height": 5}, "style": {"palette": [f"#0000{n:02x}"]}}
        for n in range(6)
    ]
    gaps: list[float] = []

    async def ticker(stop: asyncio.Event) -> None:
        last = time.perf_counter()
        while not stop.is_set():
            await asyncio.sleep(0.01)
            now = time.perf_counter()
            gaps.append(now - last)
            last = now

    async def run() -> list[bytes]:
        stop = asyncio.Event()
        tick = asyncio.create_task(ticker(stop))
        out = await asyncio.gather(
            *(pool.render("designs", json.dumps(d), "png", 128) for d in designs)
        )
        stop.set()
        await tick
        return out

    results = loop.run_until_complete(run())
    for d, png in zip(designs, results, strict=True):
        assert png == render_design_png(DesignGenotype.model_validate(d), 128)
    assert len(set(results)) == len(designs)
    assert max(gaps) < 0.5  # the loop kept ticking while the workers rendered


@pytest.mark.parametrize(
    ("kind", "genotype", "fmt", "size", "needle"),
    [
        ("designs", '{"grid": {"width": 0, "height": 2}}', "svg", None, "width"),
        ("designs", '{"grid": {"width": 2, "height": 2}, "colour": 1}', "svg", None, "colour"),
        ("designs", '{"grid": ', "svg", None, "JSON"),
        ("designs", '{"grid": {"width": 2, "height": 2, "breaks": [{"at": [1, 1]}]}}', "svg",
         None, "not a site"),
        ("designs", '{"grid": {"width": 2, "height": 2}}', "png", 0, "size"),
        ("designs", '{"grid": {"width": 2, "height": 2}}', "png", None, "size"),
        ("designs", '{"grid": {"width": 2, "height": 2}}', "gif", None, "format"),
        ("nonsense", '{"grid": {"width": 2, "height": 2}}', "svg", None, "kind"),
    ],
)
def test_bad_input_comes_back_as_render_input_error(loop, pool, kind, genotype, fmt, size,
                                                   needle):
    with pytest.raises(RenderInputError) as info:
        loop.run_until_complete(pool.render(kind, genotype, fmt, size))
    assert needle in str(info.value)


def test_validation_errors_carry_the_field(loop, pool):
    with pytest.raises(RenderInputError) as info:
        loop.run_until_complete(
            pool.render("designs", '{"grid": {"width": 2, "height": 999}}', "svg", None)
        )
    (error,) = info.value.errors
    assert error["loc"] == ["grid", "height"]
    assert error["type"] == "less_than_equal"
    json.dumps(info.value.errors)  # plain JSON, ready for a problem-details body


def test_engine_errors_are_converted_in_the_worker(monkeypatch):
    # The worker-side dispatch, run in this process with a kind whose engine call fails.
    def boom(genotype_json: str, fmt: str, size: int | None) -> bytes:
        raise GeometryError("cord too wide for the corner")

    monkeypatch.setattr(render_pool, "_kinds", lambda: {"boom": boom})
    with pytest.raises(RenderInputError) as info:
        render_pool._render_job("boom", "{}", "svg", None)
    assert not isinstance(info.value, GeometryError)
    again = pickle.loads(pickle.dumps(info.value))  # crosses the process boundary intact
    assert type(again) is RenderInputError
    assert str(again) == "cord too wide for the corner" and again.errors == []


def test_render_input_error_is_an_engine_error():
    # So a service handler for CelticError (→ 422) covers it too.
    assert issubclass(RenderInputError, CelticError)
    assert issubclass(RenderTimeout, TimeoutError)


def test_a_full_waiting_line_is_refused_at_once(loop, monkeypatch):
    monkeypatch.setenv("CELTIC_TEST_KINDS", "1")

    async def run() -> None:
        async with own_pool(workers=1, timeout_s=30, max_waiting=1) as pool:
            running = asyncio.create_task(pool.render("sleep", '{"seconds": 1.5}', "svg", None))
            await asyncio.sleep(0.2)
            waiting = asyncio.create_task(pool.render("sleep", '{"seconds": 0}', "svg", None))
            await asyncio.sleep(0.2)
            t0 = time.perf_counter()
            with pytest.raises(RenderBusy):
                await pool.render("designs", json.dumps(DESIGN), "svg", None)
            assert time.perf_counter() - t0 < 0.5
            assert await running == b"slept" and await waiting == b"slept"
            assert pool.stats()["busy"] == 1

    loop.run_until_complete(run())


def test_the_pool_refuses_work_before_start_and_after_close(loop):
    pool = RenderPool(workers=1)
    with pytest.raises(RenderWorkerError):
        loop.run_until_complete(pool.render("designs", json.dumps(DESIGN), "svg", None))
    loop.run_until_complete(pool.start())
    loop.run_until_complete(pool.close())
    with pytest.raises(RenderWorkerError):
        loop.run_until_complete(pool.render("designs", json.dumps(DESIGN), "svg", None))


@pytest.mark.slow
def test_timeout_kills_replaces_and_retries(loop, monkeypatch):
    """A stuck render raises RenderTimeout after ``timeout_s``; the pool is replaced;
    a render caught running on the killed pool is retried once on the fresh one."""
    monkeypatch.setenv("CELTIC_TEST_KINDS", "1")  # workers register the "sleep" kind
    timeout = 6.0

    async def run() -> None:
        async with own_pool(workers=2, timeout_s=timeout) as pool:
            t0 = time.perf_counter()
            stuck = asyncio.create_task(pool.render("sleep", '{"seconds": 120}', "svg", None))
            await asyncio.sleep(timeout - 1.0)
            # Still running when the stuck one times out (at `timeout`), so it loses its pool.
            caught = asyncio.create_task(pool.render("sleep", '{"seconds": 1.5}', "svg", None))
            with pytest.raises(RenderTimeout):
                await stuck
            elapsed = time.perf_counter() - t0
            assert timeout - 0.1 < elapsed < timeout + 2.0
            assert await caught == b"slept"
            stats = pool.stats()
            assert stats["timeouts"] == 1 and stats["restarts"] == 1 and stats["retries"] == 1
            # The fresh pool renders as before.
            svg = await pool.render("designs", json.dumps(DESIGN), "svg", None)
            assert svg == render_design_svg(DesignGenotype.model_validate(DESIGN)).encode()

    loop.run_until_complete(run())


def test_an_abandoned_render_keeps_its_slot_and_its_time_limit(loop, monkeypatch):
    monkeypatch.setenv("CELTIC_TEST_KINDS", "1")
    timeout = 3.0

    async def run() -> None:
        async with own_pool(workers=1, timeout_s=timeout) as pool:
            t0 = time.perf_counter()
            abandoned = asyncio.create_task(pool.render("sleep", '{"seconds": 120}', "svg", None))
            await asyncio.sleep(0.5)
            abandoned.cancel()
            with pytest.raises(asyncio.CancelledError):
                await abandoned
            # The only worker is still busy: this waits for the slot, which comes back
            # when the abandoned render hits its limit and the pool is replaced.
            svg = await pool.render("designs", json.dumps(DESIGN), "svg", None)
            assert time.perf_counter() - t0 > timeout - 0.1
            assert svg.startswith(b"<?xml")
            stats = pool.stats()
            assert stats["timeouts"] == 1 and stats["restarts"] == 1

    loop.run_until_complete(run())


def test_a_tiny_timeout_on_a_big_design(loop):
    big = json.dumps({"grid": {"width": 60, "height": 60}})

    async def run() -> None:
        async with own_pool(workers=1, timeout_s=0.001) as pool:
            with pytest.raises(RenderTimeout):
                await pool.render("designs", big, "png", 256)
            pool.timeout_s = 60.0
            small = await pool.render("designs", json.dumps(DESIGN), "png", 64)
            assert small == render_design_png(DesignGenotype.model_validate(DESIGN), 64)

    loop.run_until_complete(run())
