"""Problem documents without a web framework: what a worker process needs to refuse.

:class:`ProblemException` and the ``errors`` entries of RFC 9457 problem documents
(:func:`field_problem`, :func:`validation_problems`, :func:`problem_detail`), as
described in :mod:`service.api.problems`, which turns them into HTTP answers. Kept apart
so that worker processes (:mod:`service.rendering.worker_main`) start without importing
FastAPI, Starlette or SQLAlchemy: each worker start is that much cheaper.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from schemas.errors import document_path, error_message, json_pointer

__all__ = ["ProblemException", "field_problem", "invalid", "problem_detail",
           "validation_problems"]

_LIMIT_KEYS = ("le", "ge", "lt", "gt", "max_length", "min_length", "pattern", "expected")


class ProblemException(Exception):
    """Raise anywhere in a request to answer with a problem document."""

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


#: Where FastAPI says a request error is, as OpenAPI names the parameter locations.
_PARAMETER_LOCATIONS = ("query", "header", "path")


def field_problem(field: str, message: str, *, limit: Any = None,
                  where: str | None = None) -> dict[str, Any]:
    """One ``errors`` entry: ``field`` a JSON pointer into the body, or with ``where``
    (``"query"``, ``"header"``, ``"path"``, ``"settings"``) the name of what is wrong."""
    entry: dict[str, Any] = {"field": field}
    if where is not None:
        entry["in"] = where
    entry["message"] = message
    if limit is not None:
        entry["limit"] = limit
    return entry


def _header_name(name: Any) -> str:
    return "-".join(p.capitalize() for p in str(name).split("-"))


def _located(loc: Sequence[Any], document: Any) -> tuple[str, str | None]:
    """``(field, in)`` of a pydantic location, FastAPI's ``body``/``query``/… first."""
    parts = list(loc)
    if parts and parts[0] in _PARAMETER_LOCATIONS:
        where, name = parts[0], parts[1] if len(parts) > 1 else ""
        return (_header_name(name) if where == "header" else str(name)), where
    if parts and parts[0] == "body":
        parts = parts[1:]
    return json_pointer(document_path(parts, document)), None


def validation_problems(
    errors: Sequence[Any], prefix: Sequence[Any] = (), document: Any = None
) -> list[dict[str, Any]]:
    """Pydantic errors as ``errors`` entries.

    ``prefix`` is where the validated document sits (``("genotype",)``, or
    ``("query",)`` for query parameters); ``document`` is what was validated,
    prefix included, so that the pointers can leave out the tags of tagged unions
    (:func:`schemas.errors.document_path`). Without it they are pydantic's
    locations as they are.
    """
    out = []
    for e in errors:
        field, where = _located([*prefix, *e.get("loc", ())], document)
        ctx = e.get("ctx") or {}
        limit = next((ctx[k] for k in _LIMIT_KEYS
                      if k in ctx and isinstance(ctx[k], int | float | str)), None)
        out.append(field_problem(field, error_message(e), limit=limit, where=where))
    return out


def problem_detail(errors: Sequence[dict[str, Any]]) -> str:
    """The ``detail`` line of a problem with these entries: the first, and how many more."""
    first = errors[0]
    more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
    return f"{first['field'] or 'the body'}: {first['message']}{more}"


def invalid(errors: list[dict[str, Any]]) -> ProblemException:
    """The 422 for these entries (raise it)."""
    return ProblemException(422, problem_detail(errors), slug="validation", errors=errors)
