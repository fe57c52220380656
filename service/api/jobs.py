"""The evolution job endpoints and the gallery (issue 5).

``POST /v1/jobs`` accepts a spec (202, ``Location``; ``Idempotency-Key``
replays), ``GET /v1/jobs[/{id}]`` reports status, progress and result,
``GET /v1/jobs/{id}/events`` streams one server-sent event per generation
(resumable with ``Last-Event-ID``), ``POST …/cancel`` stops a job within a
generation and ``POST …/choice`` steers an interactive one. ``GET /v1/gallery``
lists the individuals jobs kept. The jobs themselves run in worker processes
(:mod:`service.jobs.runner`); nothing here computes more than a layout.
"""

from collections.abc import AsyncIterator
from typing import Annotated, Any
from uuid import UUID

import anyio
from fastapi import APIRouter, Depends, Header, Query, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import JSONResponse
from fastapi.sse import EventSourceResponse, ServerSentEvent

from schemas.errors import json_pointer
from schemas.evolution import JobSpec
from schemas.jobs import Choice, GalleryPage, JobEvent, JobPublic, JobsPublic
from service.api.dependencies import StoreDep, WorkersDep, problems, require_json
from service.api.problems import ProblemException, field_problem, invalid
from service.jobs.admission import resolve_initial
from service.jobs.gallery import MAX_GALLERY_PAGE, gallery_query
from service.jobs.store import (
    FINISHED,
    IdempotencyConflict,
    JobStore,
    NotAwaiting,
    TooManyJobs,
    population_ids,
)
from service.settings import Settings
from service.storage.store import aware

__all__ = ["job_public", "jobs_router"]

#: How often the event stream looks at the job.
POLL_S = 0.2
#: ``Retry-After`` when the queue is full: a job runs for seconds to minutes, so a
#: client asking again every half minute finds room soon without hammering the queue.
QUEUE_FULL_RETRY_S = 30


def _time(t: Any) -> str | None:
    return None if t is None else aware(t).isoformat()


def job_public(job: dict[str, Any]) -> dict[str, Any]:
    """The job resource (JSON) of a job row."""
    return {
        "id": job["id"], "kind": job["kind"], "name": job["name"], "status": job["status"],
        "spec": job["spec"], "progress": job["progress"], "result": job["result"],
        "awaiting_choice": job["awaiting_choice"],
        "population": population_ids(job["checkpoint"], job["key_ids"]),
        "cancel_requested": job["cancel_requested"], "error": job["error"],
        "timings": job["timings"], "created_at": _time(job["created_at"]),
        "updated_at": _time(job["updated_at"]), "started_at": _time(job["started_at"]),
        "finished_at": _time(job["finished_at"]),
    }


def _event(job: dict[str, Any], entry: dict[str, Any] | None) -> dict[str, Any]:
    return {**(entry or {}), "status": job["status"], "awaiting_choice": job["awaiting_choice"],
            "error": job["error"]}


def jobs_router(settings: Settings) -> APIRouter:
    """``/v1/jobs`` and ``/v1/gallery``."""
    router = APIRouter(prefix="/v1", tags=["jobs"])
    json_only = [Depends(require_json)]
    max_active = settings.max_jobs + settings.max_queued_jobs

    def job_store(request: Request) -> JobStore:
        jobs: JobStore = request.app.state.job_store
        return jobs

    Jobs = Annotated[JobStore, Depends(job_store)]

    def wake(request: Request) -> None:
        runner = getattr(request.app.state, "job_runner", None)
        if runner is not None:
            runner.wake()

    async def load(jobs: JobStore, id_: UUID) -> dict[str, Any]:
        return await run_in_threadpool(jobs.get, str(id_))

    @router.post(
        "/jobs", status_code=202, response_model=JobPublic, dependencies=json_only,
        summary="Start an evolution job",
        description="Answers 202 Accepted with `Location`; the job runs in a worker process. "
        "A retried POST with the same `Idempotency-Key` and spec answers the same job; the "
        "same key with another spec is a 422. Refused (422, naming the limit) when "
        "population × generations × genes is over the work limit, or an `initial` id is "
        "unknown or does not fit the layout; 429 with `Retry-After` while "
        f"{max_active} jobs (CELTIC_MAX_JOBS + CELTIC_MAX_QUEUED_JOBS) are queued or running.",
        responses=problems(400, 413, 415, 422, 429, 503, 504),
    )
    async def create(
        request: Request, spec: JobSpec, store: StoreDep, jobs: Jobs, workers: WorkersDep,
        idempotency_key: Annotated[str | None, Header(
            max_length=255, description="a retry with the same key returns the same job")] = None,
    ) -> JSONResponse:
        # The stored documents are read here; the layout, which walks them, is built in a
        # worker process (service.rendering.tasks.job_layout), bounded like any computation.
        docs = await run_in_threadpool(resolve_initial, spec, store)
        await workers.run("job_layout", {"spec": spec.model_dump(mode="json"), "docs": docs})
        try:
            job, _created = await run_in_threadpool(
                jobs.create, kind=spec.kind, name=spec.name,
                spec=spec.model_dump(mode="json"), initial_docs=docs,
                idempotency_key=idempotency_key, max_active=max_active)
        except IdempotencyConflict:
            raise ProblemException(
                422, "Idempotency-Key: this key was used with another spec",
                slug="idempotency-key-reused",
                errors=[field_problem("Idempotency-Key", "used before with another spec",
                                      where="header")],
            ) from None
        except TooManyJobs as exc:
            # Nothing is wrong with the spec: the server is full for now (429, not 422).
            raise ProblemException(
                429, f"too many jobs: {exc.limit} are already queued or running",
                slug="too-many-jobs",
                errors=[field_problem(
                    "CELTIC_MAX_JOBS", "queued and running jobs (+ CELTIC_MAX_QUEUED_JOBS)",
                    limit=exc.limit, where="settings")],
                headers={"Retry-After": str(QUEUE_FULL_RETRY_S)},
            ) from None
        wake(request)
        return JSONResponse(job_public(job), status_code=202,
                            headers={"Location": f"/v1/jobs/{job['id']}"})

    @router.get("/jobs", response_model=JobsPublic, summary="List jobs",
                description=f"Newest first; `limit` 1–{MAX_GALLERY_PAGE}, `cursor` from `next`.",
                responses=problems(422))
    async def list_(
        jobs: Jobs,
        limit: Annotated[int, Query(ge=1, le=MAX_GALLERY_PAGE)] = 20,
        cursor: Annotated[str | None, Query(max_length=512)] = None,
    ) -> JSONResponse:
        page, count, nxt = await run_in_threadpool(jobs.list, limit=limit, cursor=cursor)
        return JSONResponse({"data": [job_public(j) for j in page], "count": count,
                             "next": nxt})

    @router.get("/jobs/{id}", response_model=JobPublic, summary="A job: status, progress, result",
                responses=problems(404, 422))
    async def get(id: UUID, jobs: Jobs) -> JSONResponse:
        return JSONResponse(job_public(await load(jobs, id)))

    async def existing(id: UUID, request: Request) -> dict[str, Any]:
        return await run_in_threadpool(job_store(request).status, str(id))

    @router.get(
        "/jobs/{id}/events", response_class=EventSourceResponse,
        summary="Server-sent events: one per generation",
        description="Each event's `id` is the generation and its data that generation's "
        "logbook entry with the job's status. With `Last-Event-ID` only later generations "
        "are sent. A last event `end` carries the final status; then the stream closes.",
        responses=problems(404, 422),
    )
    async def events(
        request: Request, id: UUID, job: Annotated[dict[str, Any], Depends(existing)],
        last_event_id: Annotated[str | None, Header(alias="Last-Event-ID")] = None,
    ) -> AsyncIterator[JobEvent]:
        # The annotation is what FastAPI documents as each event's data. The events are
        # yielded as ServerSentEvents (to set their id and type), whose data FastAPI
        # sends as it is: JobEvent's fields.
        jobs = job_store(request)
        try:
            sent = int(last_event_id) if last_event_id is not None else -1
        except ValueError:
            sent = -1
        waiting = False
        while True:
            for entry in job["progress"]["logbook"]:
                if entry["generation"] > sent:
                    sent = entry["generation"]
                    yield ServerSentEvent(  # type: ignore[misc]  # see the annotation
                        id=str(sent), event="generation", data=_event(job, entry))
            if job["status"] in FINISHED:
                yield ServerSentEvent(  # type: ignore[misc]  # see the annotation
                    event="end", data=_event(job, None))
                return
            if job["awaiting_choice"] and not waiting:
                yield ServerSentEvent(  # type: ignore[misc]  # see the annotation
                    event="awaiting_choice", data=_event(job, None))
            waiting = job["awaiting_choice"]
            if await request.is_disconnected():
                return
            await anyio.sleep(POLL_S)
            job = await run_in_threadpool(jobs.status, str(id))

    @router.post("/jobs/{id}/cancel", status_code=202, response_model=JobPublic,
                 summary="Cancel a job",
                 description="A queued or waiting job ends at once; a running one within a "
                 "generation. 409 when it has already succeeded or failed.",
                 responses=problems(404, 409, 422))
    async def cancel(id: UUID, jobs: Jobs) -> JSONResponse:
        try:
            job = await run_in_threadpool(jobs.cancel, str(id))
        except NotAwaiting as exc:
            raise ProblemException(409, str(exc), slug="job-ended") from None
        return JSONResponse(job_public(job), status_code=202)

    @router.post(
        "/jobs/{id}/choice", status_code=202, response_model=JobPublic, dependencies=json_only,
        summary="Steer an interactive job",
        description="`parents`: genotype ids of the current population to breed from; "
        "`ratings`: id → 0..1 (the `designer` fitness term). Ids outside the current "
        "population are a 422 naming them; 409 unless the job is awaiting a choice.",
        responses=problems(400, 404, 409, 413, 415, 422),
    )
    async def choose(request: Request, id: UUID, body: Choice, jobs: Jobs) -> JSONResponse:
        job = await load(jobs, id)
        if not job["awaiting_choice"] or job["checkpoint"] is None:
            raise ProblemException(409, "the job is not waiting for a choice",
                                   slug="not-awaiting-choice")
        keys = {job["key_ids"][r["key"]]: r["key"] for r in job["checkpoint"]["population"]
                if r["key"] in job["key_ids"]}
        errors = [field_problem(json_pointer(["parents", i]),
                                f"{p} is not in the current population")
                  for i, p in enumerate(body.parents) if str(p) not in keys]
        errors += [field_problem(json_pointer(["ratings", r]),
                                 f"{r} is not in the current population")
                   for r in body.ratings if str(r) not in keys]
        if errors:
            raise invalid(errors)
        choice = {"parents": [keys[str(p)] for p in body.parents],
                  "ratings": {keys[str(r)]: v for r, v in body.ratings.items()}}
        try:
            job = await run_in_threadpool(jobs.choose, str(id), choice)
        except NotAwaiting as exc:
            raise ProblemException(409, str(exc), slug="not-awaiting-choice") from None
        wake(request)
        return JSONResponse(job_public(job), status_code=202)

    @router.get(
        "/gallery", response_model=GalleryPage, tags=["gallery"],
        summary="Stored genotypes with their thumbnails, best or newest first",
        description="Filter by `kind`, `job`, `generation`, and `current=true` (with `job`) "
        "for the job's current population; `sort` fitness (best first; genotypes without a "
        "fitness last) or "
        f"created (newest first); `limit` 1–{MAX_GALLERY_PAGE}; `cursor` from `next`. "
        "`thumbnail_url` renders on demand and is cached by content hash (ETag).",
        responses=problems(422),
    )
    async def gallery(
        store: StoreDep,
        kind: Annotated[str | None, Query(max_length=32)] = None,
        job: UUID | None = None,
        generation: Annotated[int | None, Query(ge=0)] = None,
        current: bool = False,
        sort: Annotated[str, Query(pattern="^(fitness|created)$")] = "fitness",
        limit: Annotated[int, Query(ge=1, le=MAX_GALLERY_PAGE)] = 24,
        cursor: Annotated[str | None, Query(max_length=512)] = None,
    ) -> JSONResponse:
        page = await run_in_threadpool(
            gallery_query, store, kind=kind, job=None if job is None else str(job),
            generation=generation, current=current,
            sort="fitness" if sort == "fitness" else "created", limit=limit, cursor=cursor)
        return JSONResponse(page)

    return router
