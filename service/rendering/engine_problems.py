"""Refusals of the engine and of validation as problem documents: one mapping, used twice.

Engine work runs in worker processes (:mod:`service.rendering.worker_main`); an error
there cannot travel back as a Python object (nothing is pickled), so the
worker turns it into the problem it stands for with :func:`problem_for` and
sends that as JSON. The server's exception handlers use the same function for
an engine error raised in the server process itself, so both answer alike.
"""

from __future__ import annotations

from typing import Any

from pydantic import ValidationError

from engine.errors import (
    CelticError,
    CompositionConflict,
    CrossingConflict,
    FormFoldError,
    OverlapConflict,
)
from schemas.errors import json_pointer
from service.problem_documents import field_problem, problem_detail, validation_problems

__all__ = ["Problem", "problem_for"]

#: ``{status, detail, slug, errors}``: the keyword arguments of :func:`problem_response`.
Problem = dict[str, Any]


def _conflict_problems(exc: CompositionConflict) -> list[dict[str, Any]]:
    """One entry per element that causes a composition's conflict: where it is, and the
    crossings (``sites``, canvas coordinates) that cannot alternate."""
    out = []
    for e in exc.elements:
        if e in exc.alone:
            message = "no alternating solution on its own: its strands cross each other"
        else:
            others = [o for o in exc.elements if o != e and o not in exc.alone]
            message = (f"no alternating solution together with elements {others}" if others
                       else "no alternating solution")
        entry = field_problem(json_pointer(["genotype", "elements", e]), message)
        entry["element"] = e
        entry["sites"] = [[round(x, 6), round(y, 6)] for x, y in exc.sites.get(e, ())]
        out.append(entry)
    return out


def _fold_problems(exc: FormFoldError, field: str) -> list[dict[str, Any]]:
    """The form too wide for its guide: the element, the guide's arc lengths where it is,
    the radius of curvature there (the limit) against the form's half-width."""
    if exc.element is not None:
        field = json_pointer(["genotype", "elements", exc.element])
    entry = field_problem(field, str(exc).removeprefix(f"elements[{exc.element}]: "),
                          limit=exc.limit)
    if exc.element is not None:
        entry["element"] = exc.element
    entry["arc_length"] = [[round(a, 6), round(b, 6)] for a, b in exc.spans]
    entry["radius"] = round(exc.radius, 6)
    entry["half_width"] = round(exc.half_width, 6)
    return [entry]


def _overlap_problems(exc: OverlapConflict) -> list[dict[str, Any]]:
    """One entry per element of an overlap nothing can draw, with where it overlaps."""
    out = []
    for e in exc.elements:
        others = [o for o in exc.elements if o != e]
        message = (f"its head overlaps the head of element {others[0]}" if others
                   else "the form lies on itself within one piece")
        entry = field_problem(json_pointer(["genotype", "elements", e]), message)
        entry["element"] = e
        entry["sites"] = [[round(x, 6), round(y, 6)] for x, y in exc.sites.get(e, ())]
        out.append(entry)
    return out


def _engine_errors(exc: CelticError, field: str) -> list[dict[str, Any]] | None:
    if isinstance(exc, CompositionConflict):
        return _conflict_problems(exc)
    if isinstance(exc, FormFoldError):
        return _fold_problems(exc, field)
    if isinstance(exc, OverlapConflict):
        return _overlap_problems(exc)
    if isinstance(exc, CrossingConflict):
        return [field_problem(field, f"intersections {list(exc.intersections)} "
                              f"on curves {list(exc.curves)}")]
    if exc.limit is not None:
        return [field_problem(field, str(exc), limit=exc.limit)]
    return None


def problem_for(exc: Exception, prefix: tuple[Any, ...] = (), document: Any = None,
                field: str = "/genotype") -> Problem | None:
    """The problem a validation or engine error stands for; None for any other error.

    ``prefix`` is where the validated document sat in the request (a worker
    validates the bare genotype, which the request carried under ``genotype``),
    and ``document`` that request document, so the pointers leave out the tags
    of tagged unions (:func:`service.api.problems.validation_problems`). An engine
    error is located at ``field``: the genotype, or ``""`` (the whole body) for
    an SVG import.
    """
    if isinstance(exc, ValidationError):
        errors = validation_problems(exc.errors(include_input=False), prefix, document)
        return {"status": 422, "detail": problem_detail(errors), "slug": "validation",
                "errors": errors}
    if isinstance(exc, CelticError):
        return {"status": 422, "detail": str(exc), "slug": type(exc).__name__.lower(),
                "errors": _engine_errors(exc, field)}
    return None
