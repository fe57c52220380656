"""A composition built: its strands gathered and all their crossings solved together.

The crossings of every strand — design cords, guide curves, the symmetry of
every posed form, open curves included — are found and solved to alternate
along every strand (:mod:`engine.intersect`, :func:`engine.bands.solve_with_depth`,
as :func:`engine.bands.interlace` does, less the touching of an open strand's
ends). Where two space curves (guides with depth z, forms posed on them)
cross at depths more than a tolerance apart the nearer goes over and
alternation decides the rest. Where no alternating solution exists (the seed's tangle case)
:class:`engine.errors.CompositionConflict`
names the elements and intersections in conflict.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from pydantic import ValidationError

from engine.bands import Interlace, solve_with_depth
from engine.curves.sampled import SampledCurve
from engine.elements.lines import validation_message
from engine.errors import CelticError, CompositionConflict, CrossingConflict
from engine.intersect import Intersections, SolverInput, find_intersections, solver_input
from schemas.composition import CompositionGenotype

from .strands import Strand, gather_strands

__all__ = ["Composition", "build_composition", "composition_from_dict"]


@dataclass(frozen=True, eq=False)
class Composition:
    """A composition with its crossings solved.

    Attributes:
        genotype: the validated document.
        strands: every curve, with the element it comes from (strand i is curve i
            of ``knot``).
        knot: the curves' intersections and alternating states.
    """

    genotype: CompositionGenotype
    strands: tuple[Strand, ...]
    knot: Interlace

    def states(self, strand: int) -> np.ndarray:
        """(k,) bool: above at each crossing of ``strand``, in arc-length order."""
        return self.knot.solution.curve_states(strand)

    def crossing_s(self, strand: int) -> np.ndarray:
        """(k,) arc lengths of the crossings of ``strand``."""
        return self.knot.crossing_s[strand]

    def info(self) -> dict[str, Any]:
        """A summary: elements, strands, crossings, strands per element."""
        return {
            "elements": len(self.genotype.elements),
            "strands": len(self.strands),
            "crossings": len(self.knot.intersections),
            "open": sum(1 for s in self.strands if not s.curve.closed),
            "flip": self.genotype.flip,
            "strands_per_element": [sum(1 for s in self.strands if s.element == i)
                                    for i in range(len(self.genotype.elements))],
        }


def composition_from_dict(doc: Mapping[str, Any] | CompositionGenotype) -> CompositionGenotype:
    """Validate a composition document.

    Raises:
        CelticError: naming the field and the rule broken.
    """
    if isinstance(doc, CompositionGenotype):
        return doc
    try:
        return CompositionGenotype.model_validate(doc)
    except ValidationError as exc:
        raise CelticError(validation_message(exc, "composition", doc)) from None


def build_composition(genotype: Mapping[str, Any] | CompositionGenotype) -> Composition:
    """Gather the strands of every element and solve their crossings together.

    Raises:
        CompositionConflict: when no alternating solution exists.
        CelticError: when an element cannot be built (named) or a reference is unresolved.
    """
    genotype = composition_from_dict(genotype)
    strands = tuple(gather_strands(genotype))
    curves = [s.curve for s in strands]
    found = _crossings(curves)
    inputs = solver_input(found, curves)
    try:
        solution, overrides = solve_with_depth(curves, found, inputs, flip=genotype.flip)
    except CrossingConflict as exc:
        raise _conflict(exc, strands, found, inputs) from None
    knot = Interlace(tuple(curves), found, solution, tuple(inputs.crossing_s), overrides)
    return Composition(genotype, strands, knot)


def _crossings(curves: Sequence[SampledCurve], tol: float = 1e-6) -> Intersections:
    """Every crossing of the curves, less the touchings at an open curve's very ends.

    A form posed round a whole closed guide has its head touch its tail: that is
    not a crossing.
    """
    found = find_intersections(curves)
    if not len(found):
        return found
    lengths = np.array([c.length for c in curves])
    open_ = ~np.array([c.closed for c in curves], dtype=bool)
    s, cc = found.s, found.curve
    at_end = open_[cc] & ((s <= tol) | (s >= lengths[cc] - tol))
    keep = ~np.any(at_end, axis=1)
    if keep.all():
        return found
    return Intersections(found.curve[keep], found.s[keep], found.point[keep],
                         found.angle[keep], found.sign[keep])


def _conflict(exc: CrossingConflict, strands: Sequence[Strand], found: Intersections,
              inputs: SolverInput) -> CompositionConflict:
    """The solver's conflict restated in terms of the composition's elements.

    Along each curve of the contradictory cycle, the passes met between the
    cycle's intersections fix the cycle's parity: their intersections (and the
    elements they belong to) are part of the conflict too.
    """
    cycle = set(exc.intersections)
    between: set[int] = set()
    for c in exc.curves:
        seq = inputs.sequences[c]
        at = [k for k, x in enumerate(seq) if x in cycle]
        if len(at) >= 2:
            between.update(x for x in seq[min(at) + 1: max(at)] if x not in cycle)
    between_l = sorted(between)
    elem = sorted({strands[c].element for c in exc.curves}
                  | {strands[int(c)].element for i in between_l for c in found.curve[i]})
    points = [tuple(float(v) for v in found.point[i]) for i in sorted(cycle)] \
        if len(found) else []

    def describe(ids: Sequence[int]) -> str:
        parts = []
        for i in ids:
            a, b = (strands[int(c)].element for c in found.curve[i])
            x, y = found.point[i]
            parts.append(f"{i} (elements {a} and {b} at ({x:.3g}, {y:.3g}))")
        return ", ".join(parts)

    if str(exc).startswith("closed curve"):
        why = "a closed strand meets an odd number of crossings, so its states cannot alternate,"
    else:
        why = "a needed reservation is already taken (an odd cycle of constraints)"
    msg = (f"no alternating solution for the crossings of elements {elem}: {why} around "
           f"intersections {describe(sorted(cycle))}")
    if between_l:
        msg += f", with intersections {describe(between_l)} between them"
    return CompositionConflict(msg, sorted(cycle), exc.curves, elem, between_l, points)
