"""Interactive jobs (the designer's choice), the gallery's paging and filters,
and the limit on queued jobs — over real HTTP, on a server that runs one job at
a time and queues one more."""

from __future__ import annotations

import uuid
from collections.abc import Iterator
from typing import Any

import httpx
import pytest

from tests.service.conftest import Server, problem
from tests.service.jobs_support import client_of, finished, post_job, serving, wait_for

SMALL = {"kind": "designs", "population": 6, "generations": 2, "seed": 11,
         "init": {"grid": {"width": 3, "height": 3}}, "fitness": {"grid_fit": 1.0,
                                                                  "single_cord": 1.0}}


@pytest.fixture(scope="module")
def srv(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    with serving(tmp_path_factory.mktemp("steer"), CELTIC_MAX_JOBS="1",
                 CELTIC_MAX_QUEUED_JOBS="1") as s:
        yield s


@pytest.fixture
def c(srv: Server) -> Iterator[httpx.Client]:
    with client_of(srv) as client:
        yield client


@pytest.mark.slow
def test_an_interactive_job_waits_for_the_designers_choice(c: httpx.Client) -> None:
    job = post_job(c, {**SMALL, "interactive": True, "fitness": {"grid_fit": 1.0,
                                                                "designer": 1.0}})
    waiting = wait_for(c, job["id"], lambda j: j["awaiting_choice"])
    assert waiting["status"] == "running" and waiting["progress"]["generation"] == 0
    population = waiting["population"]
    assert len(population) == 6
    stranger = str(uuid.uuid4())
    p = problem(c.post(f"/v1/jobs/{job['id']}/choice",
                        json={"parents": [population[0], stranger]}), 422)
    assert p["errors"][0]["field"] == "/parents/1" and stranger in p["errors"][0]["message"]
    p = problem(c.post(f"/v1/jobs/{job['id']}/choice",
                        json={"ratings": {stranger: 0.5}}), 422)
    assert p["errors"][0]["field"] == f"/ratings/{stranger}"
    problem(c.post(f"/v1/jobs/{job['id']}/choice", json={"ratings": {population[0]: 2}}), 422)
    picked = population[:2]
    r = c.post(f"/v1/jobs/{job['id']}/choice",
               json={"parents": picked, "ratings": {population[0]: 1.0, population[5]: 0.0}})
    assert r.status_code == 202, r.text
    assert r.json()["status"] == "queued" and not r.json()["awaiting_choice"]
    problem(c.post(f"/v1/jobs/{job['id']}/choice", json={"parents": picked}), 409)
    second = wait_for(c, job["id"], lambda j: j["awaiting_choice"] or finished(j))
    assert second["progress"]["generation"] == 1
    # The new generation was bred from the designer's pick only.
    gen1 = c.get("/v1/gallery", params={"job": job["id"], "generation": 1}).json()["data"]
    assert gen1 and all(set(g["parents"]) <= set(picked) for g in gen1)
    r = c.post(f"/v1/jobs/{job['id']}/choice", json={})  # no guidance: tournament
    assert r.status_code == 202
    done = wait_for(c, job["id"], finished)
    assert done["status"] == "succeeded" and done["progress"]["generation"] == 2
    problem(c.post(f"/v1/jobs/{job['id']}/choice", json={}), 409)


def test_cancel_a_job_waiting_for_a_choice(c: httpx.Client) -> None:
    job = post_job(c, {**SMALL, "interactive": True, "seed": 12})
    wait_for(c, job["id"], lambda j: j["awaiting_choice"])
    r = c.post(f"/v1/jobs/{job['id']}/cancel")
    assert r.status_code == 202 and r.json()["status"] == "cancelled"
    assert r.json()["result"]["population"]


def test_too_many_queued_jobs_is_a_429_naming_the_limit(c: httpx.Client) -> None:
    long = {**SMALL, "generations": 400, "population": 20, "seed": 13}
    first = post_job(c, long)
    second = post_job(c, {**long, "seed": 14})  # queued behind the first
    refused = c.post("/v1/jobs", json={**long, "seed": 15})
    p = problem(refused, 429)
    assert p["type"] == "/problems/too-many-jobs"
    assert int(refused.headers["retry-after"]) > 0
    assert p["errors"][0]["field"] == "CELTIC_MAX_JOBS" and p["errors"][0]["limit"] == 2
    assert p["errors"][0]["in"] == "settings"
    assert c.get(f"/v1/jobs/{second['id']}").json()["status"] == "queued"
    assert c.post(f"/v1/jobs/{second['id']}/cancel").json()["status"] == "cancelled"
    c.post(f"/v1/jobs/{first['id']}/cancel")
    assert wait_for(c, first["id"], finished)["status"] == "cancelled"


def test_gallery_pages_by_fitness_and_time_with_filters(c: httpx.Client) -> None:
    job = wait_for(c, post_job(c, {**SMALL, "seed": 21})["id"], finished)
    everyone: list[dict[str, Any]] = []
    counts = []
    cursor = None
    while True:
        params: dict[str, Any] = {"job": job["id"], "limit": 4}
        if cursor:
            params["cursor"] = cursor
        page = c.get("/v1/gallery", params=params).json()
        assert set(page) == {"data", "count", "next"}  # the shape of every page
        assert len(page["data"]) <= 4
        everyone += page["data"]
        counts.append(page["count"])
        cursor = page["next"]
        if cursor is None:
            break
    ids = [g["id"] for g in everyone]
    assert counts == [len(ids)] * len(counts)  # all that match, on every page
    assert len(ids) == len(set(ids)) > 6
    fits = [(g["fitness"], g["id"]) for g in everyone]
    assert fits == sorted(fits, reverse=True)
    assert {g["job_id"] for g in everyone} == {job["id"]}
    # The gallery names the job as the genotype's own document does.
    assert c.get(f"/v1/designs/{everyone[0]['id']}").json()["job_id"] == job["id"]
    assert set(job["result"]["population"]) <= set(ids)
    first = everyone[0]
    assert first["thumbnail_url"] == f"/v1/designs/{first['id']}/thumbnail.png"
    assert first["render_url"] == f"/v1/designs/{first['id']}/render.svg"
    assert c.get(first["thumbnail_url"]).headers["content-type"] == "image/png"
    assert set(first) == {"id", "kind", "name", "fitness", "scores", "generation", "job_id",
                          "parents", "operator", "thumbnail_url", "thumbnail_2x_url",
                          "render_url", "created_at"}
    gen0_page = c.get("/v1/gallery", params={"job": job["id"], "generation": 0, "limit": 2}
                      ).json()
    assert gen0_page["count"] == 6 and len(gen0_page["data"]) == 2
    gen0 = c.get("/v1/gallery", params={"job": job["id"], "generation": 0, "limit": 100}
                 ).json()["data"]
    assert len(gen0) == 6 and {g["generation"] for g in gen0} == {0}
    by_time = c.get("/v1/gallery", params={"job": job["id"], "sort": "created",
                                           "limit": 100}).json()["data"]
    assert sorted(g["id"] for g in by_time) == sorted(ids)
    stamps = [(g["created_at"], g["id"]) for g in by_time]
    assert stamps == sorted(stamps, reverse=True)
    assert c.get("/v1/gallery", params={"kind": "forms", "job": job["id"]}).json() == {
        "data": [], "count": 0, "next": None}
    # A cursor of one sort is refused by the other; nonsense and bad sorts are 422s.
    fit_cursor = c.get("/v1/gallery", params={"job": job["id"], "limit": 1}).json()["next"]
    p = problem(c.get("/v1/gallery", params={"sort": "created", "cursor": fit_cursor}), 422)
    assert p["errors"][0]["field"] == "cursor" and p["errors"][0]["in"] == "query"
    problem(c.get("/v1/gallery", params={"cursor": "x"}), 422)
    problem(c.get("/v1/gallery", params={"sort": "beauty"}), 422)
    problem(c.get("/v1/gallery", params={"limit": 1000}), 422)


@pytest.mark.slow
def test_the_gallery_shows_a_jobs_current_population(c: httpx.Client) -> None:
    job = post_job(c, {**SMALL, "interactive": True, "seed": 12})
    waiting = wait_for(c, job["id"], lambda j: j["awaiting_choice"])
    population = waiting["population"]
    r = c.post(f"/v1/jobs/{job['id']}/choice", json={"parents": population[:2]})
    assert r.status_code == 202, r.text
    after = wait_for(c, job["id"], lambda j: j["awaiting_choice"] or finished(j))
    page = c.get("/v1/gallery", params={"job": job["id"], "current": "true", "limit": 100}
                 ).json()
    current = page["data"]
    assert sorted(i["id"] for i in current) == sorted(after["population"])
    assert page["count"] == len(current)
    everyone = c.get("/v1/gallery", params={"job": job["id"], "limit": 100}).json()["data"]
    assert len(everyone) > len(current)
    c.post(f"/v1/jobs/{job['id']}/cancel")


def test_hand_made_genotypes_are_in_the_gallery_after_evolved_ones(c: httpx.Client) -> None:
    made = c.post("/v1/designs", json={"name": "by hand", "genotype": {
        "grid": {"width": 2, "height": 3}}})
    assert made.status_code == 201, made.text
    hand = made.json()["id"]
    newest = c.get("/v1/gallery", params={"sort": "created", "kind": "designs",
                                          "limit": 1}).json()["data"][0]
    assert newest["id"] == hand and newest["fitness"] is None and newest["job_id"] is None
    seen, cursor = [], None
    while True:
        page = c.get("/v1/gallery", params={"kind": "designs", "limit": 7,
                                            **({"cursor": cursor} if cursor else {})}).json()
        seen += page["data"]
        cursor = page["next"]
        if cursor is None:
            break
    assert len({i["id"] for i in seen}) == len(seen)
    fitness = [i["fitness"] for i in seen]
    rated = [f for f in fitness if f is not None]
    assert rated == sorted(rated, reverse=True)
    assert fitness.index(None) == len(rated)  # every unrated one after every rated one
    assert hand in {i["id"] for i in seen}
    big = c.get(newest["thumbnail_2x_url"])
    assert big.status_code == 200 and big.headers["content-type"] == "image/png"
    ihdr = big.content[16:24]  # the PNG's IHDR: width, height
    assert max(int.from_bytes(ihdr[:4], "big"), int.from_bytes(ihdr[4:], "big")) == 512
