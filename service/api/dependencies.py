"""What every route depends on: the app's store and workers, JSON bodies, and how
routes declare their problem answers in the OpenAPI document.
"""

from typing import Annotated, Any

from fastapi import Depends, Request

from schemas.api import Problem
from service.api.problems import ProblemException, field_problem
from service.rendering.pool import WorkerPool
from service.storage.store import Store

__all__ = ["StoreDep", "WorkersDep", "get_store", "get_workers", "problems", "require_json"]

_DESCRIPTIONS = {
    304: "Not Modified: the If-None-Match tag is current",
    400: "Bad Request: the body is not valid JSON",
    404: "Not Found",
    409: "Conflict: the document is built in (read-only); copy it to change it",
    412: "Precondition Failed: If-Match names a version that is no longer current",
    413: "Content Too Large: the body is over the limit",
    415: "Unsupported Media Type: the body must be application/json",
    422: "Unprocessable Content: a field is invalid; the problem names it and its limit",
    428: "Precondition Required: send If-Match with the ETag you last read",
    429: "Too Many Requests: the server is full for now; ask again after Retry-After seconds",
    503: "Service Unavailable: every render slot is busy",
    504: "Gateway Timeout: the render ran past its time limit",
}


#: Answers that tell the client when to ask again.
_RETRY_AFTER = {429, 503}


def problems(*codes: int) -> dict[int | str, dict[str, Any]]:
    """OpenAPI ``responses`` for problem-details answers (moved to problem+json later)."""
    out: dict[int | str, dict[str, Any]] = {}
    for code in codes:
        entry: dict[str, Any] = {"description": _DESCRIPTIONS[code]}
        if code != 304:
            entry["model"] = Problem
        if code in _RETRY_AFTER:
            entry["headers"] = {"Retry-After": {
                "description": "seconds to wait before asking again",
                "schema": {"type": "integer", "minimum": 0}}}
        out[code] = entry
    return out


def get_store(request: Request) -> Store:
    """The app's store."""
    store: Store = request.app.state.store
    return store


StoreDep = Annotated[Store, Depends(get_store)]


def get_workers(request: Request) -> WorkerPool:
    """The app's worker pool: where every computation for a client runs."""
    workers: WorkerPool = request.app.state.workers
    return workers


WorkersDep = Annotated[WorkerPool, Depends(get_workers)]


def require_json(request: Request) -> None:
    """415 unless a request that carries a body says it is JSON."""
    has_body = request.headers.get("content-length", "0") != "0" or (
        "transfer-encoding" in request.headers
    )
    media = request.headers.get("content-type", "").split(";")[0].strip().lower()
    if not has_body and not media:
        return
    maintype, _, subtype = media.partition("/")
    if maintype != "application" or not (subtype == "json" or subtype.endswith("+json")):
        raise ProblemException(
            415, f"the body must be application/json, not {media or 'untyped'}",
            slug="unsupported-media-type",
            errors=[field_problem("Content-Type", "not JSON", limit="application/json",
                                  where="header")],
        )
