"""Refusals of the engine and of validation as problem documents: one mapping, used twice.

Engine work runs in worker processes (:mod:`service.worker_main`); an error
there cannot travel back as a Python object (nothing is pickled), so the
worker turns it into the problem it stands for with :func:`problem_for` and
sends that as JSON. The server's exception handlers use the same function for
the rare engine error raised in the server process itself, so both answer alike.
"""

from __future__ import annotations

from typing import Any

from pydantic import ValidationError

from engine.errors import CelticError, CompositionConflict, CrossingConflict
from service.problems import validation_problems

__all__ = ["Problem", "problem_for"]

#: ``{status, detail, slug, errors}``: the keyword arguments of a ProblemException.
Problem = dict[str, Any]


def _invalid(errors: list[dict[str, Any]]) -> Problem:
    first = errors[0]
    more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
    return {"status": 422, "detail": f"{first['field']}: {first['message']}{more}",
            "slug": "validation", "errors": errors}


def _engine_errors(exc: CelticError) -> list[dict[str, Any]] | None:
    if isinstance(exc, CompositionConflict):
        return [{"field": f"genotype.elements.{e}",
                 "message": f"in conflict at intersections {list(exc.intersections)}"}
                for e in exc.elements]
    if isinstance(exc, CrossingConflict):
        return [{"field": "genotype", "message":
                 f"intersections {list(exc.intersections)} on curves {list(exc.curves)}"}]
    limit = getattr(exc, "limit", None)
    if limit is not None:
        return [{"field": "genotype", "message": str(exc), "limit": limit}]
    return None


def problem_for(exc: Exception, prefix: tuple[Any, ...] = ()) -> Problem | None:
    """The problem a validation or engine error stands for; None for any other error.

    ``prefix`` is prepended to a validation error's location: a worker validates
    the bare genotype, which the request carried under ``genotype``.
    """
    if isinstance(exc, ValidationError):
        return _invalid(validation_problems(exc.errors(include_input=False), prefix))
    if isinstance(exc, CelticError):
        return {"status": 422, "detail": str(exc), "slug": type(exc).__name__.lower(),
                "errors": _engine_errors(exc)}
    return None
