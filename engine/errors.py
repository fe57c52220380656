"""The engine's one error family.

Every error the engine raises on bad input or an impossible request derives from
:class:`CelticError` (itself a ``ValueError``), so the service can map the whole
family to problem-details responses in one place and the CLI to one-line messages.
An error that refuses input for breaking a limit carries that limit as ``limit``
(``None`` otherwise), so a problem document can name it in ``errors[].limit``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

__all__ = [
    "CelticError",
    "CompositionConflict",
    "CrossingConflict",
    "FormFoldError",
    "GeometryError",
    "GridError",
    "OverlapConflict",
]


class CelticError(ValueError):
    """Base class of every error the engine raises on bad input.

    Attributes:
        limit: the limit the input broke (a number, or a short text such as a
            media type), or ``None`` when the error is not about a limit. The
            message names it too; this is the machine-readable copy.
    """

    limit: int | float | str | None = None

    def __init__(self, *args: object, limit: int | float | str | None = None) -> None:
        super().__init__(*args)
        # Kept in the instance __dict__, so it survives pickling (BaseException.__reduce__
        # carries __dict__) when a worker process raises it.
        if limit is not None:
            self.limit = limit


class GridError(CelticError):
    """A grid or break pattern that is not well formed (size, site, mirror kind)."""


class GeometryError(CelticError):
    """A curve that cannot be built within its constraints (e.g. cord too wide)."""


class FormFoldError(GeometryError):
    """A form posed on a guide that turns tighter than the form is wide, past what
    narrowing it can take (:mod:`engine.elements.narrowing`): drawn, it would fold.

    Attributes:
        spans: ``(a, b)`` arc lengths of the guide where the form is too wide, each run.
        radius: the guide's radius of curvature at the worst place (the ``limit``).
        half_width: the form's half-width on the inside of the turn there.
        fraction: the share of its width the form would keep, narrowed to fit.
        element: the composition element it belongs to, once known.
    """

    def __init__(self, message: str, *, spans: Sequence[tuple[float, float]], radius: float,
                 half_width: float, fraction: float, element: int | None = None,
                 limit: int | float | str | None = None):
        super().__init__(message, limit=limit)
        self.spans = tuple((float(a), float(b)) for a, b in spans)
        self.radius = float(radius)
        self.half_width = float(half_width)
        self.fraction = float(fraction)
        self.element = element


class CrossingConflict(CelticError):
    """No alternating above/below assignment exists: a needed reservation is taken.

    Attributes:
        intersections: ids of the intersections whose constraints contradict
            each other (at least one).
        curves: ids of the curves that pass through those intersections.
    """

    def __init__(self, message: str, intersections: Sequence[int], curves: Sequence[int]):
        super().__init__(message)
        self.intersections = tuple(int(i) for i in intersections)
        self.curves = tuple(int(c) for c in curves)


class CompositionConflict(CrossingConflict):
    """A :class:`CrossingConflict` among the elements of a composition (the tangle case).

    Attributes:
        elements: indices (into the composition's ``elements``) of the elements that
            cause the conflict: those that have no alternating solution on their
            own (``alone``) — the elements beside them are innocent — and those of a
            conflict the others still have together: every element of the
            contradictory cycle, and those whose crossings between the cycle's
            intersections make its parity odd.
        alone: the elements of ``elements`` that conflict on their own, with their own
            strands only.
        intersections: ids of the intersections on the cycle.
        between: ids of the intersections met between them along the cycle's curves.
        points: (x, y) of each intersection in ``intersections``.
        sites: per element of ``elements``, the (x, y) of the intersections of
            ``intersections`` and ``between`` on its strands.
        curves: ids of the curves on the cycle (the composition's strands).
    """

    def __init__(self, message: str, intersections: Sequence[int], curves: Sequence[int],
                 elements: Sequence[int], between: Sequence[int] = (),
                 points: Sequence[tuple[float, float]] = (), *, alone: Sequence[int] = (),
                 sites: Mapping[int, Sequence[tuple[float, float]]] | None = None):
        super().__init__(message, intersections, curves)
        self.elements = tuple(int(e) for e in elements)
        self.alone = tuple(int(e) for e in alone)
        self.between = tuple(int(i) for i in between)
        self.points = tuple((float(x), float(y)) for x, y in points)
        self.sites = {int(e): tuple((float(x), float(y)) for x, y in at)
                      for e, at in (sites or {}).items()}


class OverlapConflict(CelticError):
    """Outlines of a composition that overlap where no rule can draw them: a head on
    another head, or a form lying on itself within one piece (no crossing to order it).

    Attributes:
        elements: indices of the elements involved (one for a form on itself).
        sites: per element, the (x, y) of the overlaps.
    """

    def __init__(self, message: str, elements: Sequence[int],
                 sites: Mapping[int, Sequence[tuple[float, float]]]):
        super().__init__(message)
        self.elements = tuple(int(e) for e in elements)
        self.sites = {int(e): tuple((float(x), float(y)) for x, y in at)
                      for e, at in sites.items()}
