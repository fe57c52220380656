"""Issue 9 over real HTTP: what a client sends cannot exhaust, stall or outlive the server.

Each test reproduces one report: the 200-byte lattice walk that grew the server to
20 GB, renders that failed others' after a timeout, and worker processes left
running by a SIGKILLed server.
"""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

import httpx
import pytest

from engine.intersect import MAX_CROSSINGS
from service.rendering.pool import WorkerPool
from tests.service.conftest import Server, problem

#: The issue's request, byte for byte: 4,095 steps of a walk on 2 × 2 cells.
LATTICE = {"name": "lat", "genotype": {
    "type": "lattice", "width": 2, "height": 2, "steps": 4095, "start": [0, 0], "seed": 0,
    "random_moves": 0.2, "closed": False, "cord_width": 0.3}}
SMALL = {"kind": "designs", "genotype": {"grid": {"width": 3, "height": 3}}}
#: Far past a one-second limit on any machine (a 200 × 200 panel at 4096 px).
SLOW = {"kind": "designs", "genotype": {"grid": {"width": 200, "height": 200}}}


def test_a_lattice_walk_too_long_for_its_cells_is_refused_before_it_starts(client):
    t0 = time.perf_counter()
    body = problem(client.post("/v1/guide-curves", json=LATTICE), 422)
    assert time.perf_counter() - t0 < 10  # refused by the schema, not by a time limit
    (error,) = body["errors"]
    assert "steps" in error["field"] and error["limit"] == 64
    # Within the bound the same walk is stored, and its summary answers.
    ok = {**LATTICE, "genotype": {**LATTICE["genotype"], "steps": 64}}
    r = client.post("/v1/guide-curves", json=ok)
    assert r.status_code == 201, r.text
    info = client.get(f"/v1/guide-curves/{r.json()['id']}/info")
    assert info.status_code == 200 and info.json()["crossings"] > 0


def test_curves_that_cross_too_often_are_refused_with_the_limit(client):
    # A star polygon {1001/500}: nearly every chord crosses nearly every other, about
    # half a million crossings in 2 000 cells of curve.
    n, m = 1001, 500
    points = [[round(math.cos(2 * math.pi * k * m / n), 6),
               round(math.sin(2 * math.pi * k * m / n), 6)] for k in range(n)]
    star = {"type": "polyline", "points": points, "smoothing": 0.0}
    body = problem(client.post("/v1/render", json={"kind": "guide-curves", "genotype": star}),
                   422)
    assert f"at most {MAX_CROSSINGS} crossings" in body["detail"]
    assert body["errors"][0]["limit"] == MAX_CROSSINGS


@pytest.fixture
def slow_server(tmp_path: Path):
    srv = Server(tmp_path, tmp_path / "celtic.db",
                 env={"CELTIC_RENDER_TIMEOUT_S": "1", "CELTIC_RENDER_WORKERS": "1",
                      "CELTIC_WORKER_SPARES": "1"}).start()
    try:
        yield srv
    finally:
        srv.stop()


@pytest.mark.slow
def test_after_a_timeout_the_next_ten_small_renders_are_quick(slow_server):
    with httpx.Client(base_url=slow_server.url, timeout=60) as c:
        body = problem(c.post("/v1/render?format=png&size=4096", json=SLOW), 504)
        assert body["errors"][0]["limit"] == 1
        times = []
        for n in range(10):
            small = {"kind": "designs", "genotype": {"grid": {"width": 3, "height": 2 + n}}}
            t0 = time.perf_counter()
            r = c.post("/v1/render?format=png&size=64", json=small)
            times.append(time.perf_counter() - t0)
            assert r.status_code == 200, r.text
        # They take ~0.05 s; a worker's start-up takes seconds, and none waited for one.
        assert max(times) < 1.0, times


def test_the_pool_binds_its_workers_to_the_thread_that_started_them():
    # The server starts its pool from the event loop's thread; this asserts the pool
    # (not the caller) puts the parent's pid where each worker reads it.
    pool = WorkerPool(workers=1, spares=0)
    assert pool._env["CELTIC_WORKER_PARENT"] == str(os.getpid())


@pytest.mark.slow
def test_a_crowd_of_slow_renders_is_answered_within_the_bounds(tmp_path: Path):
    """24 concurrent renders that each overrun the limit: every one is answered — 504
    once a worker had it, 503 with Retry-After when none was free in time — within
    the waiting bound plus the time limit, never left hanging."""
    import concurrent.futures

    srv = Server(tmp_path, tmp_path / "celtic.db", env={
        "CELTIC_RENDER_TIMEOUT_S": "1", "CELTIC_RENDER_WORKERS": "2",
        "CELTIC_RENDER_QUEUE": "8", "CELTIC_RENDER_QUEUE_WAIT_S": "2"}).start()
    try:
        def one(n: int) -> tuple[int, str | None, float]:
            genotype = {"grid": {"width": 200, "height": 199 - n}}
            t0 = time.perf_counter()
            with httpx.Client(base_url=srv.url, timeout=120) as c:
                r = c.post("/v1/render?format=png&size=4096",
                           json={"kind": "designs", "genotype": genotype})
            return r.status_code, r.headers.get("retry-after"), time.perf_counter() - t0

        with concurrent.futures.ThreadPoolExecutor(24) as ex:
            answers = list(ex.map(one, range(24)))
    finally:
        srv.stop()
    statuses = sorted(a[0] for a in answers)
    assert set(statuses) <= {503, 504}, statuses
    assert all(a[1] for a in answers if a[0] == 503)  # Retry-After on every 503
    # Waiting ≤ 2 s, running ≤ 1 s (+ the kill): nothing near the old 80 s.
    assert max(a[2] for a in answers) < 30, answers
    assert statuses.count(504) >= 2  # the workers did take work


@pytest.mark.parametrize(("path", "body", "pointer"), [
    ("/v1/render", {"kind": "designs", "genotype": {"grid": {"width": 3, "height": 201}}},
     "/genotype/grid/height"),
    # a grid inside another document: a mirror guide's inline design
    ("/v1/guide-curves", {"name": "m", "genotype": {
        "type": "mirror", "design": {"grid": {"width": 250, "height": 2}}}},
     "/genotype/design/grid/width"),
    ("/v1/jobs", {"kind": "designs", "population": 4, "generations": 1, "seed": 1,
                  "init": {"grid": {"width": 300, "height": 3}}, "fitness": {"curvature": 1.0}},
     "/init/grid/width"),
])
def test_grids_past_the_services_limit_are_refused_wherever_they_sit(client, path, body,
                                                                     pointer):
    # The engine's own limit is 2000 (the command line accepts such grids); the
    # service's, CELTIC_MAX_GRID_SIZE, is 200 by default.
    (error,) = problem(client.post(path, json=body), 422)["errors"]
    assert error["field"] == pointer and error["limit"] == 200
    assert "CELTIC_MAX_GRID_SIZE" in error["message"]
