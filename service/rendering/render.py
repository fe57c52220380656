"""Rendering for the API: the one call site, :func:`render_bytes`, and the worker pool's settings.

A render is addressed by a content hash of (engine version, kind, canonical
genotype JSON, format, size): the same genotype always gives the same bytes,
so the hash is both the cache key and the ETag.

Renders, like every other computation done for a client (``/info``, the check
before a document is stored, SVG import, a job's layout), run on the app's
:class:`service.rendering.pool.WorkerPool` (``app.state.workers``, built by
:func:`make_pool`), where each can be killed at its time limit; the cache is a
bounded :class:`service.rendering.cache.RenderCache` (``app.state.render_cache``,
:func:`make_cache`).
"""

from __future__ import annotations

import os
from typing import Any, Literal

import anyio.to_thread
from pydantic import BaseModel

from schemas.canonical import canonical_document
from service.grid_limit import ENV as GRID_LIMIT_ENV
from service.rendering.cache import RenderCache
from service.rendering.pool import WorkerPool
from service.settings import Settings

__all__ = ["Format", "make_cache", "make_pool", "render_bytes"]

Format = Literal["svg", "png"]


def make_pool(settings: Settings) -> WorkerPool:
    """The worker pool: one worker per core unless the settings say otherwise."""
    return WorkerPool(
        workers=settings.render_workers or os.cpu_count() or 1,
        timeout_s=settings.render_timeout_s,
        spares=settings.worker_spares,
        max_waiting=settings.render_queue,
        queue_wait_s=settings.render_queue_wait_s,
        memory_mb=settings.worker_memory_mb or None,
        env={GRID_LIMIT_ENV: str(settings.max_grid_size)},
    )


def make_cache(settings: Settings) -> RenderCache:
    """The bounded render cache, with its disk tier."""
    return RenderCache(settings.render_cache_bytes, settings.render_cache_dir)


async def render_bytes(
    app_state: Any, kind: str, genotype: BaseModel, fmt: Format, size: int | None
) -> tuple[bytes, str]:
    """The phenotype of a validated genotype and its strong ETag (the content hash).

    Served from ``app_state.render_cache`` when there, else rendered on a worker
    and cached. Raises the worker pool's errors.
    """
    size = size if fmt == "png" else None
    genotype_json = canonical_document(genotype)
    cache: RenderCache = app_state.render_cache
    key = cache.key_for(kind, genotype_json, fmt, size)
    data = await anyio.to_thread.run_sync(cache.get, key)
    if data is None:
        pool: WorkerPool = app_state.workers
        _, data = await pool.run("render", {
            "kind": kind, "genotype": genotype_json, "format": fmt, "size": size})
        await anyio.to_thread.run_sync(cache.put, key, data)
    return data, f'"{key}"'
