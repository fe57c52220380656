"""The FastAPI application: :func:`create_app` wires settings, store, worker pool and routes.

On start-up the data directory is created, the database migrated to the
latest revision (Alembic), the worker pool and render cache built and the job
supervisor started (it resumes jobs a dead server left running); on
shut-down they are released.
"""

from __future__ import annotations

import logging
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager

import anyio.to_thread
from fastapi import FastAPI

from schemas.api import MAX_NAME_LENGTH, MAX_TAG_LENGTH, MAX_TAGS, Health
from service.api.dependencies import problems
from service.api.docs_pages import serve_docs_offline
from service.api.gallery_page import gallery_page_router
from service.api.imports import import_router
from service.api.jobs import jobs_router
from service.api.methods import AllowedMethods
from service.api.openapi import problem_openapi
from service.api.problems import BodyLimit, install_handlers
from service.api.resources import render_router, resource_router
from service.jobs.runner import JobRunner
from service.jobs.store import JobStore
from service.kinds import KINDS
from service.rendering.render import make_cache, make_pool
from service.settings import MIN_RENDER_PX, Settings, get_settings
from service.storage import migrations
from service.storage.db import Database
from service.storage.store import Store

__all__ = ["create_app"]

log = logging.getLogger("service")

DESCRIPTION = """\
A store of genotypes (knotwork designs today) that renders their phenotypes.

**Limits.** Request bodies at most {body} bytes (413). Names 1–{name} characters,
at most {tags} tags of 1–{tag} characters, grids at most {grid} × {grid}, unknown fields
refused (422). PNG sizes {min_px}–{max_px} pixels. Every computation (render, info,
the check before a store, SVG import) runs in a worker process: it has {timeout:g} s once
a worker starts it (504 past it) and {memory} MiB of memory (422 past it), and may wait
{wait:g} s for a worker (503 with Retry-After past it, or at once when {queue} are waiting).

**Errors** are RFC 9457 problem details (`application/problem+json`) naming
the field and the limit. **Concurrency:** documents carry an ETag; `PUT` and
`PATCH` need `If-Match` (428 without it, 412 when it is stale).
"""




def create_app(settings: Settings | None = None) -> FastAPI:
    """The application for ``settings`` (default: the environment's)."""
    settings = settings or get_settings()

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        settings.data_dir.mkdir(parents=True, exist_ok=True)
        database = Database(settings.database_url)
        await anyio.to_thread.run_sync(migrations.upgrade, database)
        app.state.database = database
        app.state.store = Store(database)
        for kind in KINDS.values():
            if kind.builtins is not None:
                await anyio.to_thread.run_sync(
                    app.state.store.ensure_builtins, kind.name, kind.builtins()
                )
        # Started here, on the event loop's thread, which lives as long as the app: the
        # workers are bound to the thread that started them (service.lifeline).
        app.state.workers = make_pool(settings)
        app.state.render_cache = make_cache(settings)
        await app.state.workers.start()
        app.state.job_store = JobStore(database)
        app.state.job_runner = JobRunner(settings, database)
        await anyio.to_thread.run_sync(app.state.job_runner.start)
        try:
            yield
        finally:
            await anyio.to_thread.run_sync(app.state.job_runner.close)
            await app.state.workers.close()
            database.dispose()

    app = FastAPI(
        title="Celtic Canvas",
        version="0.1.0",
        description=DESCRIPTION.format(
            body=settings.max_body_bytes, name=MAX_NAME_LENGTH, tags=MAX_TAGS,
            tag=MAX_TAG_LENGTH, grid=settings.max_grid_size, min_px=MIN_RENDER_PX,
            max_px=settings.max_render_px,
            timeout=settings.render_timeout_s, memory=settings.worker_memory_mb or "unbounded",
            wait=settings.render_queue_wait_s, queue=settings.render_queue,
        ),
        lifespan=lifespan,
    )
    app.state.settings = settings
    install_handlers(app)
    app.add_middleware(BodyLimit, max_bytes=settings.max_body_bytes)
    app.add_middleware(AllowedMethods)

    @app.get("/healthz", response_model=Health, tags=["health"],
             summary="Liveness and database reachability", responses=problems(503))
    async def healthz() -> dict[str, str]:
        await anyio.to_thread.run_sync(app.state.database.ping)
        return {"status": "ok", "database": "ok"}

    app.include_router(import_router(settings))  # before /v1/forms/{id}
    for kind in KINDS.values():
        app.include_router(resource_router(kind, settings))
    app.include_router(render_router(list(KINDS.values()), settings))
    app.include_router(jobs_router(settings))
    app.include_router(gallery_page_router())
    serve_docs_offline(app)
    app.openapi = lambda: problem_openapi(app)  # type: ignore[method-assign]
    return app
