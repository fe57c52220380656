"""Evolution jobs over real HTTP: the issue's spec, progress, events, cancel,
idempotency, limits, browsing the individuals, branching from one."""

from __future__ import annotations

import json
import uuid
from collections.abc import Iterator
from typing import Any

import httpx
import pytest

from schemas.evolution import MAX_WORK
from schemas.jobs import JobEvent
from tests.service.conftest import Server, problem
from tests.service.jobs_support import (
    ISSUE_SPEC,
    assert_same_result,
    client_of,
    engine_result,
    finished,
    post_job,
    serving,
    wait_for,
)


@pytest.fixture(scope="module")
def jobs_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    with serving(tmp_path_factory.mktemp("jobs")) as srv:
        yield srv


@pytest.fixture
def c(jobs_server: Server) -> Iterator[httpx.Client]:
    with client_of(jobs_server) as client:
        yield client


@pytest.fixture(scope="module")
def issue_job(jobs_server: Server) -> dict[str, Any]:
    """The issue's spec, run to the end by the server."""
    with client_of(jobs_server) as c:
        job = post_job(c, ISSUE_SPEC)
        assert job["status"] == "queued" and job["progress"]["generation"] is None
        return wait_for(c, job["id"], finished)


@pytest.mark.slow
def test_the_issue_spec_works_as_written_and_equals_the_engine_run(
        c: httpx.Client, issue_job: dict[str, Any]) -> None:
    assert issue_job["status"] == "succeeded", issue_job["error"]
    assert_same_result(c, issue_job, engine_result(ISSUE_SPEC))
    assert issue_job["result"]["pareto_front"] is None
    assert issue_job["population"] == issue_job["result"]["population"]


def test_progress_reports_every_generation(c: httpx.Client, issue_job: dict[str, Any]) -> None:
    p = issue_job["progress"]
    assert p["generation"] == p["generations"] == 5
    assert [e["generation"] for e in p["logbook"]] == [0, 1, 2, 3, 4, 5]
    assert p["evaluations"] == sum(e["evaluations"] for e in p["logbook"])
    assert p["best"] == p["logbook"][-1]["best"] and set(p["terms"]) == set(ISSUE_SPEC["fitness"])
    assert issue_job["timings"]["evaluation"] > 0
    assert issue_job["finished_at"] >= issue_job["started_at"] >= issue_job["created_at"]
    listed = c.get("/v1/jobs", params={"limit": 100}).json()
    assert issue_job["id"] in [j["id"] for j in listed["data"]]
    assert set(listed) == {"data", "count", "next"}  # the shape of every page
    assert listed["count"] == len(listed["data"]) >= 1
    one = c.get("/v1/jobs", params={"limit": 1}).json()
    assert len(one["data"]) == 1 and one["count"] == listed["count"]


def _events(c: httpx.Client, job_id: str, **headers: str) -> list[tuple[str | None, str, Any]]:
    out: list[tuple[str | None, str, Any]] = []
    with c.stream("GET", f"/v1/jobs/{job_id}/events", headers=headers) as r:
        assert r.status_code == 200
        assert r.headers["content-type"].startswith("text/event-stream")
        event: dict[str, str] = {}
        for line in r.iter_lines():
            if not line:
                if "data" in event:
                    out.append((event.get("id"), event.get("event", "message"),
                                json.loads(event["data"])))
                event = {}
            elif not line.startswith(":"):
                key, _, value = line.partition(":")
                event[key] = value.strip()
    return out


def test_events_one_per_generation_resumable_with_last_event_id(
        c: httpx.Client, issue_job: dict[str, Any]) -> None:
    events = _events(c, issue_job["id"])
    gens = [e for e in events if e[1] == "generation"]
    assert [e[0] for e in gens] == ["0", "1", "2", "3", "4", "5"]
    assert gens[3][2]["best"] == issue_job["progress"]["logbook"][3]["best"]
    assert events[-1][1] == "end" and events[-1][2]["status"] == "succeeded"
    for _, _, data in events:  # what the OpenAPI document says each event's data is
        JobEvent.model_validate(data)
    later = _events(c, issue_job["id"], **{"Last-Event-ID": "3"})
    assert [e[0] for e in later if e[1] == "generation"] == ["4", "5"]
    assert c.get(f"/v1/jobs/{uuid.uuid4()}/events").status_code == 404


def test_events_follow_a_running_job(c: httpx.Client) -> None:
    spec = {**ISSUE_SPEC, "population": 6, "generations": 3, "seed": 5,
            "init": {"grid": {"width": 3, "height": 3}}}
    job = post_job(c, spec)
    events = _events(c, job["id"])
    assert [e[0] for e in events if e[1] == "generation"] == ["0", "1", "2", "3"]
    assert events[-1][2]["status"] == "succeeded"


def test_stored_individuals_are_browsable_with_lineage(
        c: httpx.Client, issue_job: dict[str, Any]) -> None:
    best = c.get(f"/v1/designs/{issue_job['result']['hall_of_fame'][0]}").json()
    assert best["job_id"] == issue_job["id"]
    assert best["tags"] == ["evolved", f"job:{issue_job['id']}"]
    assert best["fitness"] == issue_job["progress"]["best"]
    lin = best["lineage"]
    number = lin["key"].split("-")[1]
    assert best["name"] == f"{issue_job['id'][:8]} g{best['generation']} #{number}"
    assert set(lin["scores"]) == set(ISSUE_SPEC["fitness"])
    # Follow the lineage of an offspring back to generation 0: every parent is stored
    # too. (The best may be of generation 0; an offspring is in the hall of fame or
    # the final population.)
    ids = issue_job["result"]["hall_of_fame"] + issue_job["result"]["population"]
    child = next((d for d in (c.get(f"/v1/designs/{i}").json() for i in ids)
                  if d["generation"] > 0), None)
    assert child is not None
    seen, todo = 0, [child]
    while todo:
        doc = todo.pop()
        seen += 1
        if doc["generation"] == 0:
            assert doc["lineage"]["operator"] in ("random", "initial")
            assert doc["lineage"]["parents"] == []
        for p in doc["lineage"]["parents"]:
            parent = c.get(f"/v1/designs/{p}").json()
            assert parent["generation"] < doc["generation"] or (
                doc["lineage"]["operator"] == "reproduction")
            todo.append(parent)
    assert seen > 1
    thumb = c.get(f"/v1/designs/{best['id']}/thumbnail.png")
    assert thumb.status_code == 200 and thumb.headers["content-type"] == "image/png"
    assert "max-age" in thumb.headers["cache-control"]
    again = c.get(f"/v1/designs/{best['id']}/thumbnail.png",
                  headers={"If-None-Match": thumb.headers["etag"]})
    assert again.status_code == 304
    listed = c.get("/v1/designs", params={"tag": f"job:{issue_job['id']}", "limit": 100}).json()
    assert listed["count"] == len(c.get(
        "/v1/gallery", params={"job": issue_job["id"], "limit": 100}).json()["data"])


def test_idempotency_key_replays_the_same_job(c: httpx.Client) -> None:
    spec = {**ISSUE_SPEC, "generations": 0, "population": 4, "seed": 9}
    key = f"retry-{uuid.uuid4()}"
    first = post_job(c, spec, **{"Idempotency-Key": key})
    again = post_job(c, spec, **{"Idempotency-Key": key})
    assert again["id"] == first["id"]
    other = c.post("/v1/jobs", json={**spec, "seed": 10}, headers={"Idempotency-Key": key})
    assert other.status_code == 422
    assert other.headers["content-type"] == "application/problem+json"
    assert other.json()["errors"][0]["field"] == "Idempotency-Key"
    assert other.json()["errors"][0]["in"] == "header"
    assert post_job(c, spec)["id"] != first["id"]  # no key: a new job
    wait_for(c, first["id"], finished)


def test_limits_are_422_problems_naming_the_field_and_limit(c: httpx.Client) -> None:
    big = {**ISSUE_SPEC, "population": 500, "generations": 1000}
    p = problem(c.post("/v1/jobs", json=big), 422)
    assert p["errors"][0]["field"] == "/population" and p["errors"][0]["limit"] == MAX_WORK
    unknown = str(uuid.uuid4())
    p = problem(c.post("/v1/jobs", json={**ISSUE_SPEC, "initial": [unknown]}), 422)
    assert p["errors"][0]["field"] == "/initial/0" and unknown in p["detail"]
    small = c.post("/v1/designs", json={"name": "3x2", "genotype": {"grid": {
        "width": 3, "height": 2}}}).json()["id"]
    other = c.post("/v1/designs", json={"name": "4x4", "genotype": {"grid": {
        "width": 4, "height": 4}}}).json()["id"]
    p = problem(c.post("/v1/jobs", json={**ISSUE_SPEC, "initial": [small, other]}), 422)
    assert p["errors"][0]["field"] == "/initial/1"
    p = problem(c.post("/v1/jobs", json={**ISSUE_SPEC, "init": {"grid": {
        "width": 500, "height": 2}}, "generations": 1, "population": 2}), 422)
    assert p["errors"][0]["field"] == "/init/grid/width" and p["errors"][0]["limit"] == 200
    assert p["detail"].startswith("/init/grid/width: ")
    p = problem(c.post("/v1/jobs", json={**ISSUE_SPEC, "fitness": {"beauty": 1.0}}), 422)
    assert p["errors"][0]["field"] == "/fitness"
    p = problem(c.post("/v1/jobs", json={**ISSUE_SPEC, "population": 100_000}), 422)
    assert p["errors"][0]["field"] == "/population"
    problem(c.get("/v1/jobs", params={"cursor": "nonsense"}), 422)
    problem(c.get(f"/v1/jobs/{uuid.uuid4()}"), 404)


@pytest.mark.slow
def test_cancel_stops_a_running_job_within_a_generation(c: httpx.Client) -> None:
    spec = {**ISSUE_SPEC, "generations": 500, "seed": 3}
    job = post_job(c, spec)
    wait_for(c, job["id"], lambda j: (j["progress"]["generation"] or 0) >= 1)
    r = c.post(f"/v1/jobs/{job['id']}/cancel")
    assert r.status_code == 202 and r.json()["cancel_requested"]
    # "Within a generation" is what the generation count below shows; how long that
    # takes is the machine's business, so the wait is the helper's generous default.
    done = wait_for(c, job["id"], finished)
    assert done["status"] == "cancelled"
    assert done["progress"]["generation"] < 500
    assert len(done["result"]["hall_of_fame"]) == 10
    assert c.post(f"/v1/jobs/{job['id']}/cancel").status_code == 202  # idempotent
    # A finished job cannot be cancelled.
    quick = post_job(c, {**ISSUE_SPEC, "generations": 0, "population": 3, "seed": 4})
    wait_for(c, quick["id"], finished)
    assert problem(c.post(f"/v1/jobs/{quick['id']}/cancel"), 409)


def test_a_gallery_item_seeds_a_new_job(c: httpx.Client, issue_job: dict[str, Any]) -> None:
    item = c.get("/v1/gallery", params={"job": issue_job["id"], "limit": 1}).json()["data"][0]
    spec = {"kind": "designs", "population": 4, "generations": 1, "seed": 2,
            "initial": [item["id"]], "fitness": {"grid_fit": 1.0}, "name": "branch"}
    job = wait_for(c, post_job(c, spec)["id"], finished)
    assert job["status"] == "succeeded"
    gen0 = c.get("/v1/gallery", params={"job": job["id"], "generation": 0}).json()["data"]
    seeded = [g for g in gen0 if g["operator"] == "initial"]
    assert len(seeded) == 1 and seeded[0]["name"] == "branch g0 #0"
    mine = c.get(f"/v1/designs/{seeded[0]['id']}").json()["genotype"]
    assert mine == c.get(f"/v1/designs/{item['id']}").json()["genotype"]
