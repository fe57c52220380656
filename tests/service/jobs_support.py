"""Helpers of the job tests: a server with a serial job map, polling, the engine's own run."""

from __future__ import annotations

import json
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import httpx

from tests.service.conftest import CLIENT_TIMEOUT_S, Server

#: The spec of the issue, exactly as written there.
ISSUE_SPEC: dict[str, Any] = {
    "kind": "designs", "population": 20, "generations": 5, "seed": 1,
    "init": {"grid": {"width": 6, "height": 6}},
    "fitness": {"single_cord": 1.0, "curvature": 1.0, "grid_fit": 1.0},
}

#: Jobs evaluate serially in the tests (CI has two cores).
SERIAL = {"CELTIC_JOB_MAP": "serial", "CELTIC_RENDER_WORKERS": "1"}


def job_server(workdir: Path, db: Path | None = None, **env: str) -> Server:
    return Server(workdir, db or workdir / "celtic.db", env={**SERIAL, **env}).start()


@contextmanager
def serving(workdir: Path, **env: str) -> Iterator[Server]:
    """A job server for a module's tests; its log must end without a traceback."""
    srv = job_server(workdir, **env)
    try:
        yield srv
    finally:
        srv.stop()
    assert "Traceback" not in srv.output(), srv.output()


@contextmanager
def client_of(srv: Server) -> Iterator[httpx.Client]:
    with httpx.Client(base_url=srv.url, timeout=CLIENT_TIMEOUT_S) as client:
        yield client


def post_job(c: httpx.Client, spec: dict[str, Any], **headers: str) -> dict[str, Any]:
    r = c.post("/v1/jobs", json=spec, headers=headers)
    assert r.status_code == 202, r.text
    assert r.headers["location"] == f"/v1/jobs/{r.json()['id']}"
    return r.json()


def wait_for(c: httpx.Client, job_id: str, until: Any, timeout: float = 300.0
             ) -> dict[str, Any]:
    """Poll the job until ``until(job)`` holds; fail on a failed job.

    The deadline only bounds a hang: it is far beyond a job's time on a quiet machine
    (seconds) because the suite runs in parallel beside other work, and the poll
    returns as soon as the job gets there."""
    deadline = time.monotonic() + timeout
    while True:
        job = c.get(f"/v1/jobs/{job_id}").json()
        if until(job):
            return job
        assert job["status"] != "failed", job["error"]
        assert not finished(job), f"job {job['status']} without getting there: {job}"
        assert time.monotonic() < deadline, f"job still {job['status']}: {job['progress']}"
        time.sleep(0.1)


def finished(job: dict[str, Any]) -> bool:
    return job["status"] in ("succeeded", "failed", "cancelled")


def engine_result(spec_doc: dict[str, Any]) -> dict[str, Any]:
    """The engine's serial run of a spec, as the service would run it."""
    from engine.evolution import loop
    from engine.evolution.layouts import layout_for
    from engine.evolution.maps import SerialMap
    from schemas.evolution import JobSpec
    from service.jobs.execution import run_context
    from service.kinds import KINDS

    spec = JobSpec.model_validate(spec_doc)
    layout = layout_for(KINDS[spec.kind].engine.name, spec.init, None)
    states = list(loop.run(spec, layout, [], SerialMap(), context=run_context(spec)))
    return loop.result(states[-1])


def canonical(kind: str, doc: dict[str, Any]) -> str:
    from service.kinds import KINDS

    model = KINDS[kind].schema.model_validate(doc)
    return json.dumps(model.model_dump(mode="json"), sort_keys=True)


def stored(c: httpx.Client, kind: str, ids: list[str]) -> list[tuple[str, float]]:
    out = []
    for id_ in ids:
        d = c.get(f"/v1/{kind}/{id_}").json()
        out.append((json.dumps(d["genotype"], sort_keys=True), d["fitness"]))
    return out


def assert_same_result(c: httpx.Client, job: dict[str, Any], expected: dict[str, Any]) -> None:
    """The job's hall of fame and population are the engine's: docs and fitness, in order."""
    kind = job["kind"]
    for part in ("hall_of_fame", "population"):
        want = [(canonical(kind, r["doc"]), r["fitness"]) for r in expected[part]]
        assert stored(c, kind, job["result"][part]) == want, part
    assert job["progress"]["logbook"] == expected["logbook"]
