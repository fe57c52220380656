"""Rendering for the API: the one call site, :func:`render_bytes`, and its parts.

A render is addressed by a content hash of (engine version, kind, canonical
genotype JSON, format, size): the same genotype always gives the same bytes,
so the hash is both the cache key and the ETag.

The renderer is a :class:`service.render_pool.RenderPool` — worker processes,
so a render never blocks the event loop and one that overruns its time limit
is killed — and the cache a bounded :class:`service.render_cache.RenderCache`
(memory, with a disk tier under the data directory). Both live on
``app.state`` (``renderer``, ``render_cache``), built by :func:`make_renderer`
and :func:`make_cache`.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from typing import Any, Literal, TypeVar

import anyio
import anyio.to_thread
from pydantic import BaseModel

from service.render_cache import RenderCache
from service.render_pool import RenderBusy, RenderPool, RenderTimeout, RenderWorkerError
from service.settings import Settings

__all__ = [
    "Format",
    "RenderBusy",
    "RenderTimeout",
    "RenderWorkerError",
    "canonical_json",
    "make_cache",
    "make_renderer",
    "render_bytes",
    "run_engine",
]

Format = Literal["svg", "png"]
T = TypeVar("T")


def canonical_json(genotype: BaseModel) -> str:
    """The genotype as canonical JSON: defaults filled in, keys sorted, no spaces."""
    return json.dumps(genotype.model_dump(mode="json"), sort_keys=True, separators=(",", ":"))


def make_renderer(settings: Settings) -> RenderPool:
    """The render pool: one worker per core unless the settings say otherwise."""
    return RenderPool(
        workers=settings.render_workers or os.cpu_count() or 1,
        timeout_s=settings.render_timeout_s,
        max_waiting=settings.render_queue,
    )


def make_cache(settings: Settings) -> RenderCache:
    """The bounded render cache, with its disk tier."""
    return RenderCache(settings.render_cache_bytes, settings.render_cache_dir)


async def render_bytes(
    app_state: Any, kind: str, genotype: BaseModel, fmt: Format, size: int | None
) -> tuple[bytes, str]:
    """The phenotype of a validated genotype and its strong ETag (the content hash).

    Served from ``app_state.render_cache`` when there, else rendered by
    ``app_state.renderer`` and cached. Raises :class:`RenderTimeout`,
    :class:`RenderBusy`, or the engine's ``CelticError``.
    """
    size = size if fmt == "png" else None
    genotype_json = canonical_json(genotype)
    cache = app_state.render_cache
    key = cache.key_for(kind, genotype_json, fmt, size)
    data = cache.get(key)
    if data is None:
        data = await app_state.renderer.render(kind, genotype_json, fmt, size)
        cache.put(key, data)
    return data, f'"{key}"'


async def run_engine(timeout_s: float, fn: Callable[..., T], *args: Any) -> T:
    """Run a (quick) engine call in a thread under the render time limit."""
    try:
        with anyio.fail_after(timeout_s):
            return await anyio.to_thread.run_sync(lambda: fn(*args), abandon_on_cancel=True)
    except TimeoutError:
        raise RenderTimeout(f"the computation took longer than {timeout_s:g} s") from None
