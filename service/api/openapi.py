"""The OpenAPI document as clients' generators read it: OpenAPI 3.1, problems as problems.

:func:`problem_openapi` builds FastAPI's document once and corrects what FastAPI
writes otherwise:

* every error answer is ``application/problem+json`` with the ``Problem``
  schema (FastAPI's own ``HTTPValidationError`` is dropped: our 422 is a
  problem), and a ``304`` has no content;
* a streamed answer (server-sent events) has a ``schema`` — a string, its
  events' data named in the description and kept under ``components`` —
  instead of ``itemSchema``, an OpenAPI 3.2 keyword a 3.1 document may not use;
* an operation that reads its body raw (``POST /v1/forms/import-svg``) declares
  it: FastAPI sees no body parameter there.
"""

from __future__ import annotations

from typing import Any

from fastapi import FastAPI
from fastapi.openapi.utils import get_openapi

from service.api.problems import PROBLEM_JSON

__all__ = ["problem_openapi"]

_PROBLEM = {"$ref": "#/components/schemas/Problem"}


def problem_openapi(app: FastAPI) -> dict[str, Any]:
    """The app's OpenAPI document (built once, then cached on the app)."""
    if app.openapi_schema:
        return app.openapi_schema
    schema = get_openapi(title=app.title, version=app.version, description=app.description,
                         routes=app.routes)
    for operations in schema.get("paths", {}).values():
        for op in operations.values():
            _problems_as_problems(op.get("responses", {}))
            for response in op.get("responses", {}).values():
                for media in response.get("content", {}).values():
                    _without_item_schema(media)
    components = schema.get("components", {}).get("schemas", {})
    for unused in ("HTTPValidationError", "ValidationError"):
        components.pop(unused, None)
    settings = getattr(app.state, "settings", None)
    _service_grid_limit(components, None if settings is None else settings.max_grid_size)
    app.openapi_schema = schema
    return schema


def _service_grid_limit(components: dict[str, Any], limit: int | None) -> None:
    """Publish the service's own grid limit (``CELTIC_MAX_GRID_SIZE``), not the schemas'
    engine limit, as the grid's maximum width and height: what a client may send."""
    grid = components.get("GridGenotype", {}).get("properties", {})
    if limit is None:
        return
    for name in ("width", "height"):
        if name in grid:
            grid[name]["maximum"] = limit
            grid[name]["description"] = (f"{grid[name].get('description', '')}; at most "
                                         f"{limit} here (CELTIC_MAX_GRID_SIZE)").lstrip("; ")


def _problems_as_problems(responses: dict[str, Any]) -> None:
    for code, response in responses.items():
        if code.isdigit() and int(code) >= 400:
            response["content"] = {PROBLEM_JSON: {"schema": _PROBLEM}}
        elif code == "304":
            response.pop("content", None)


def _without_item_schema(media: dict[str, Any]) -> None:
    """A 3.1 ``schema`` for a stream FastAPI described with 3.2's ``itemSchema``."""
    item = media.pop("itemSchema", None)
    if item is None:
        return
    described = "A stream of server-sent events (lines `id:`, `event:`, `data:`)."
    data = item.get("properties", {}).get("data", {})
    ref = data.get("contentSchema", {}).get("$ref")
    if ref:
        described += f" Each event's `data` is one JSON document, a {ref.rsplit('/', 1)[-1]} " \
                     f"(`{ref}`)."
    media.setdefault("schema", {"type": "string", "description": described})
