"""Schemathesis against the service's own OpenAPI document, over real HTTP, every phase.

``bench/fuzz.py`` runs schemathesis' engine — examples, coverage, fuzzing and
stateful phases — against a live ``celtic serve`` with the checks that fit this
API (response schema, status code, content type and headers conformance,
rejection of invalid data, use after delete, availability after create,
unsupported methods). Every answer must pass them and none may be a server
error, except the limits the API documents: a render or a knot summary may run
out of time (504), and so may the check of a composition or guide curve; a
render may find every worker busy (503 with Retry-After). The fuzz server gets
a one-second render limit, so that the largest valid inputs (grids of
200 × 200, PNGs of 4096 px) end quickly.

Two budgets: the quick run is part of the normal suite (about a minute); the full
one (≥ 2,000 cases, minutes) is marked ``long`` and runs with ``--run-long``, or
as ``python bench/fuzz.py``. Both are derandomized, so CI sends the same requests
on every run; ``CELTIC_FUZZ_RANDOM=1`` explores new ones (the seed is printed).
Findings already reported are listed apart (``bench.fuzz.KNOWN``) and do not fail.
"""

from __future__ import annotations

from collections.abc import Iterator

import httpx
import pytest

from bench.fuzz import FULL, PHASES, QUICK, SERVER_ENV, FuzzRun, explore_seed, fuzz, seed_data
from tests.service.conftest import Server

#: The full run's floor: schemathesis must really have sent this many.
MIN_FULL_CASES = 2000


@pytest.fixture
def fuzz_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    """A server of its own for each run, seeded with a design and a finished job."""
    workdir = tmp_path_factory.mktemp("fuzz")
    srv = Server(workdir, workdir / "fuzz.db", env=SERVER_ENV).start()
    try:
        seed_data(srv.url)
        yield srv
    finally:
        srv.stop()
    out = srv.output()
    assert "Traceback" not in out and "database is locked" not in out, out[-3000:]


def assert_clean(run: FuzzRun) -> None:
    print(run.histogram(), run.report(), sep="\n\n")  # shown with the failure (or -s)
    assert not run.errors, "\n".join(run.errors)  # time-outs (hangs) and engine errors
    assert run.undocumented_5xx == 0, run.summary()
    assert not run.new_failures, "\n\n".join(map(str, run.new_failures))


@pytest.mark.slow(seconds=25)
def test_quick_fuzz_finds_nothing(fuzz_server: Server) -> None:
    run = fuzz(fuzz_server.url, seed=explore_seed(), **QUICK)
    assert run.stop_reason == "completed", run.summary()
    assert set(run.by_phase) == set(PHASES), run.summary()  # every phase sent requests
    assert_clean(run)


@pytest.mark.slow
@pytest.mark.long
def test_full_fuzz_finds_nothing(fuzz_server: Server) -> None:
    run = fuzz(fuzz_server.url, seed=explore_seed(), **FULL)
    assert run.stop_reason == "completed", run.summary()
    assert set(run.by_phase) == set(PHASES), run.summary()
    assert run.cases >= MIN_FULL_CASES, run.summary()
    assert_clean(run)


THIN = {"type": "polyline", "points": [[0, 0], [1000, 0]], "width": 0.01}


@pytest.mark.parametrize(("body", "size"), [
    # A PNG less than a pixel tall at this width: one row of pixels, not cairo's error.
    ({"kind": "designs", "genotype": {"grid": {"width": 200, "height": 1}}}, 16),
    ({"kind": "guide-curves", "genotype": THIN}, 256),
    # Once taller than cairo can make (411,648 px at 4096 px wide): now ``size`` is the
    # longer side, so it is 4096 px tall and a few pixels wide.
    ({"kind": "designs", "genotype": {"grid": {"width": 1, "height": 200}}}, 4096),
])
def test_pictures_fuzzing_found_with_extreme_aspects(
    client: httpx.Client, body: dict, size: int
) -> None:
    """Found by an exploring run (CELTIC_FUZZ_RANDOM=1): each once answered 500."""
    r = client.post("/v1/render", params={"format": "png", "size": size}, json=body)
    assert r.status_code == 200, r.text
    assert r.headers["content-type"] == "image/png" and r.content.startswith(b"\x89PNG")
    width, height = (int.from_bytes(r.content[k:k + 4], "big") for k in (16, 20))
    assert max(width, height) == size and min(width, height) >= 1
