"""Refusals without a web framework: the domain's one error for bad input, and its entries.

:class:`Refused` is what every room below the API raises when input is refused
before any work (a job spec, a render task, a stored reference): it carries the
``errors`` entries of RFC 9457 problem documents (:func:`field_problem`,
:func:`validation_problems`), each naming a field and the limit it broke.
:mod:`service.api.problems` turns it into the HTTP answer (a 422) and the command
line into one line on standard error. Kept apart so that worker processes
(:mod:`service.rendering.worker_main`) start without importing FastAPI, Starlette
or SQLAlchemy: each worker start is that much cheaper.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from schemas.errors import document_path, error_message, json_pointer

__all__ = ["Refused", "field_problem", "problem_detail", "refused", "validation_problems"]

_LIMIT_KEYS = ("le", "ge", "lt", "gt", "max_length", "min_length", "pattern", "expected")


class Refused(Exception):
    """Input refused before any work: one or more ``errors`` entries (at least one).

    ``detail`` is the first entry as ``"<field>: <message>"`` and how many more.
    """

    def __init__(self, errors: Sequence[dict[str, Any]]) -> None:
        self.errors = list(errors)
        self.detail = problem_detail(self.errors)
        super().__init__(self.detail)


def refused(field: str, message: str, *, limit: Any = None,
            where: str | None = None) -> Refused:
    """The refusal of one field (raise it)."""
    return Refused([field_problem(field, message, limit=limit, where=where)])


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
