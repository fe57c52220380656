"""Every error as an RFC 9457 problem-details response, mapped in one place.

``{type, title, status, detail, instance, errors: [{field, in?, message, limit?}]}``
with ``Content-Type: application/problem+json``.

Where an error is (``field``):

* in the JSON body: an RFC 6901 JSON pointer into it — ``/genotype/grid/width``,
  ``/genotype/grid/breaks/3/at``, ``""`` for the whole body; ``~`` and ``/`` in
  a key are written ``~0`` and ``~1``. A render of a stored document points into
  that document the same way (``/genotype/...``).
* in a query parameter, a header or a path parameter: its name as sent
  (``size``, ``If-Match``, ``id``) with ``in`` saying which — ``"query"``,
  ``"header"`` or ``"path"`` (OpenAPI's names for them);
* a limit of the server, not of the request (``CELTIC_MAX_JOBS``): ``in`` is
  ``"settings"``.

An entry carries the ``limit`` it broke (``200``) when there is one. Messages
are the validators' own (pydantic's ``"Value error, "`` left off, see
:mod:`schemas.errors`); ``detail`` is the first entry as ``"<field>: <message>"``.

The ``errors`` entries are built in :mod:`service.problem_documents`, which workers
import without FastAPI; the rooms below the API raise its :class:`Refused` (a 422
here) and their own domain errors, each mapped once in :func:`install_handlers`.
:class:`ProblemException` is for the routes themselves.

Also here: :class:`BodyLimit`, the middleware that refuses bodies over the limit
(413) from ``Content-Length`` before reading, and while reading for chunked
bodies or lying headers.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Sequence
from http import HTTPStatus
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from pydantic import ValidationError
from sqlalchemy.exc import OperationalError
from starlette.exceptions import HTTPException
from starlette.responses import Response
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from engine.errors import CelticError
from service.problem_documents import (
    Refused,
    field_problem,
    problem_detail,
    validation_problems,
)
from service.rendering.pool import (
    WorkerBug,
    WorkerLost,
    WorkersBusy,
    WorkMemoryExceeded,
    WorkRefused,
    WorkTimeout,
)
from service.storage.store import InvalidCursor, NotFound, ReadOnly, VersionMismatch

__all__ = [
    "PROBLEM_JSON",
    "BodyLimit",
    "BodyTooLarge",
    "ProblemException",
    "field_problem",
    "install_handlers",
    "invalid",
    "problem_detail",
    "problem_response",
    "validation_problems",
]

PROBLEM_JSON = "application/problem+json"
log = logging.getLogger("service")


class ProblemException(Exception):
    """Raise in a route to answer with a problem document (the rooms below raise
    :class:`~service.problem_documents.Refused` or their own errors instead)."""

    def __init__(
        self,
        status: int,
        detail: str,
        *,
        slug: str | None = None,
        errors: Sequence[dict[str, Any]] | None = None,
        headers: dict[str, str] | None = None,
    ) -> None:
        super().__init__(detail)
        self.status, self.detail, self.slug = status, detail, slug
        self.errors, self.headers = errors, headers


def invalid(errors: list[dict[str, Any]]) -> ProblemException:
    """The 422 for these entries (raise it)."""
    return ProblemException(422, problem_detail(errors), slug="validation", errors=errors)

def _clean(text: str) -> str:
    # A lone surrogate in a client's JSON would make the response unencodable.
    return text.encode("utf-8", "replace").decode("utf-8")


def problem_response(
    status: int,
    detail: str,
    *,
    slug: str | None = None,
    title: str | None = None,
    errors: Sequence[dict[str, Any]] | None = None,
    instance: str | None = None,
    headers: dict[str, str] | None = None,
) -> Response:
    """A problem-details response; ``slug`` names the type ``/problems/<slug>``."""
    phrase = HTTPStatus(status).phrase
    body: dict[str, Any] = {
        "type": f"/problems/{slug}" if slug else "about:blank",
        "title": title or phrase,
        "status": status,
        "detail": _clean(detail),
    }
    if instance is not None:
        body["instance"] = _clean(instance)
    if errors:
        body["errors"] = [
            {k: _clean(v) if isinstance(v, str) else v for k, v in e.items()} for e in errors
        ]
    content = json.dumps(body, ensure_ascii=False).encode()
    return Response(content, status_code=status, media_type=PROBLEM_JSON, headers=headers)


class BodyTooLarge(HTTPException):
    """The request body is over the limit (raised while it is read)."""

    def __init__(self, limit: int) -> None:
        super().__init__(413, f"the request body is larger than {limit} bytes")
        self.limit = limit


def _invalid(errors: list[dict[str, Any]]) -> Response:
    return problem_response(422, problem_detail(errors), slug="validation", errors=errors)


def install_handlers(app: FastAPI) -> None:
    """Register the one mapping of exceptions to problem responses."""

    @app.exception_handler(RequestValidationError)
    async def _request_invalid(request: Request, exc: RequestValidationError) -> Response:
        errs = list(exc.errors())
        bad_json = [e for e in errs if e.get("type") == "json_invalid"]
        if bad_json:
            e = bad_json[0]
            pos = e["loc"][-1] if e.get("loc") else "?"
            reason = (e.get("ctx") or {}).get("error", "invalid")
            return problem_response(
                400, f"the body is not valid JSON: {reason} at character {pos}",
                slug="malformed-json",
            )
        return _invalid(validation_problems(errs, document=exc.body))

    @app.exception_handler(ValidationError)
    async def _model_invalid(request: Request, exc: ValidationError) -> Response:
        # Raised when the service validates a document itself, e.g. after a merge patch.
        return _invalid(validation_problems(exc.errors(include_input=False)))

    @app.exception_handler(ProblemException)
    async def _problem(request: Request, exc: ProblemException) -> Response:
        return problem_response(exc.status, exc.detail, slug=exc.slug, errors=exc.errors,
                                headers=exc.headers)

    @app.exception_handler(Refused)
    async def _refused_input(request: Request, exc: Refused) -> Response:
        return problem_response(422, exc.detail, slug="validation", errors=exc.errors)

    @app.exception_handler(HTTPException)
    async def _http(request: Request, exc: HTTPException) -> Response:
        errors = None
        if isinstance(exc, BodyTooLarge):
            errors = [field_problem("", "too large", limit=exc.limit)]
        slug = {404: "not-found", 405: "method-not-allowed", 413: "body-too-large"}.get(
            exc.status_code
        )
        return problem_response(exc.status_code, str(exc.detail), slug=slug, errors=errors,
                                headers=dict(exc.headers) if exc.headers else None)

    @app.exception_handler(NotFound)
    async def _not_found(request: Request, exc: NotFound) -> Response:
        return problem_response(404, f"no document with id {exc}", slug="not-found",
                                instance=request.url.path)

    @app.exception_handler(ReadOnly)
    async def _read_only(request: Request, exc: ReadOnly) -> Response:
        return problem_response(409, f"{exc}; built-in documents cannot be modified or deleted",
                                slug="read-only", instance=request.url.path)

    @app.exception_handler(VersionMismatch)
    async def _stale(request: Request, exc: VersionMismatch) -> Response:
        return problem_response(
            412, f"If-Match names another version: the document is at \"{exc.current}\"",
            slug="precondition-failed",
            errors=[field_problem("If-Match", "stale entity tag", limit=f'"{exc.current}"',
                                  where="header")],
            headers={"ETag": f'"{exc.current}"'},
        )

    @app.exception_handler(InvalidCursor)
    async def _cursor(request: Request, exc: InvalidCursor) -> Response:
        return _invalid([field_problem("cursor", str(exc), where="query")])

    @app.exception_handler(CelticError)
    async def _engine(request: Request, exc: CelticError) -> Response:
        from service.rendering.engine_problems import problem_for

        problem = problem_for(exc)
        assert problem is not None
        return problem_response(**problem)

    @app.exception_handler(WorkRefused)
    async def _refused(request: Request, exc: WorkRefused) -> Response:
        p = exc.problem
        return problem_response(p["status"], p["detail"], slug=p.get("slug"),
                                errors=p.get("errors"))

    @app.exception_handler(WorkTimeout)
    async def _timeout(request: Request, exc: WorkTimeout) -> Response:
        return problem_response(
            504, str(exc), slug="render-timeout",
            errors=[field_problem("CELTIC_RENDER_TIMEOUT_S", "time limit of one computation, "
                                  "seconds", limit=exc.limit_s, where="settings")])

    @app.exception_handler(WorkMemoryExceeded)
    async def _memory(request: Request, exc: WorkMemoryExceeded) -> Response:
        return problem_response(
            422, str(exc), slug="memory-limit",
            errors=[field_problem("CELTIC_WORKER_MEMORY_MB", "memory of one computation, MiB",
                                  limit=exc.limit_mb, where="settings")])

    @app.exception_handler(WorkersBusy)
    async def _busy(request: Request, exc: WorkersBusy) -> Response:
        return problem_response(503, str(exc), slug="render-busy",
                                headers={"Retry-After": str(exc.retry_after_s)})

    @app.exception_handler(WorkerLost)
    async def _lost(request: Request, exc: WorkerLost) -> Response:
        return problem_response(503, str(exc), slug="render-worker",
                                headers={"Retry-After": str(exc.retry_after_s)})

    @app.exception_handler(WorkerBug)
    async def _worker_bug(request: Request, exc: WorkerBug) -> Response:
        log.error("a worker failed on %s %s: %s", request.method, request.url.path, exc)
        return problem_response(500, "an internal error in a worker; it has been logged",
                                slug="internal")

    @app.exception_handler(OperationalError)
    async def _db_down(request: Request, exc: OperationalError) -> Response:
        log.error("database error on %s %s: %s", request.method, request.url.path, exc.orig)
        return problem_response(503, "the database is unavailable", slug="database",
                                headers={"Retry-After": "5"})

    @app.exception_handler(Exception)
    async def _bug(request: Request, exc: Exception) -> Response:
        log.exception("unhandled error on %s %s", request.method, request.url.path)
        return problem_response(500, "an internal error; it has been logged", slug="internal")


class BodyLimit:
    """ASGI middleware: refuse request bodies over ``max_bytes`` with a 413 problem."""

    def __init__(self, app: ASGIApp, max_bytes: int) -> None:
        self.app = app
        self.max_bytes = max_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        length = dict(scope["headers"]).get(b"content-length")
        if length is not None and length.isdigit() and int(length) > self.max_bytes:
            response = problem_response(
                413, f"the request body is larger than {self.max_bytes} bytes",
                slug="body-too-large",
                errors=[field_problem("", "too large", limit=self.max_bytes)],
                headers={"Connection": "close"},
            )
            await response(scope, receive, send)
            return
        received = 0

        async def limited() -> Message:
            nonlocal received
            message = await receive()
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > self.max_bytes:
                    raise BodyTooLarge(self.max_bytes)
            return message

        await self.app(scope, limited, send)
