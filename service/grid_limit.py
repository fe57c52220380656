"""The service's own grid limit: smaller than the engine's, and a setting.

The schemas admit grids up to the engine's limit (``schemas.grid.MAX_GRID_SIZE``,
2000), which the command line uses. A shared server renders for many clients
inside a time limit, so it refuses bigger grids than ``CELTIC_MAX_GRID_SIZE``
(default :data:`DEFAULT_MAX_GRID_SIZE`) wherever a grid sits in a document — a
design, a mirror guide's inline design, a composition's element, a job's initial
grid — before any work starts, with a 422 naming the field and the limit.

Workers enforce it (every computation and every check before a document is stored
runs in one), reading the limit from their environment, where the pool puts it.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from typing import Any

from pydantic import BaseModel, RootModel

from schemas.grid import MAX_GRID_SIZE, GridGenotype

__all__ = ["DEFAULT_MAX_GRID_SIZE", "ENV", "max_grid_size", "oversized_grids"]

#: The service's grid limit unless configured: a 200 × 200 design renders to PNG
#: in a few seconds.
DEFAULT_MAX_GRID_SIZE = 200
#: The environment variable a worker reads it from (the setting's own name).
ENV = "CELTIC_MAX_GRID_SIZE"


def max_grid_size() -> int:
    """This process's limit: ``CELTIC_MAX_GRID_SIZE``, at most the engine's."""
    value = int(os.environ.get(ENV, DEFAULT_MAX_GRID_SIZE))
    return max(1, min(value, MAX_GRID_SIZE))


def oversized_grids(document: BaseModel, limit: int, at: str = ""
                    ) -> Iterator[tuple[str, int]]:
    """``(JSON pointer, value)`` of every grid width or height above ``limit``.

    A grid is a :class:`GridGenotype`, or a JSON object under a ``grid`` key with
    integer ``width`` and ``height`` (a job's initial grid, validated later).
    """
    if isinstance(document, GridGenotype):
        yield from _sides(document.width, document.height, limit, at)
        return
    for name in type(document).model_fields:
        # A root model (a union on "type") is its value: no "/root" in the pointer.
        step = "" if isinstance(document, RootModel) else f"/{name}"
        yield from _walk(getattr(document, name), limit, f"{at}{step}", name)


def _sides(width: Any, height: Any, limit: int, at: str) -> Iterator[tuple[str, int]]:
    for name, value in (("width", width), ("height", height)):
        if isinstance(value, int) and value > limit:
            yield f"{at}/{name}", value


def _walk(value: Any, limit: int, at: str, key: str) -> Iterator[tuple[str, int]]:
    if isinstance(value, BaseModel):
        yield from oversized_grids(value, limit, at)
    elif isinstance(value, list | tuple):
        for i, item in enumerate(value):
            yield from _walk(item, limit, f"{at}/{i}", str(i))
    elif isinstance(value, dict):
        if key == "grid":
            yield from _sides(value.get("width"), value.get("height"), limit, at)
        for name, item in value.items():
            yield from _walk(item, limit, f"{at}/{name}", str(name))
