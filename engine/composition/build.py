"""A composition built: its strands gathered and all their crossings solved together.

The crossings of every strand — design cords, guide curves, the symmetry of
every posed form, open curves included — are found and solved to alternate
along every strand (:mod:`engine.intersect`, :func:`engine.bands.solve_with_depth`,
as :func:`engine.bands.interlace` does, less the touching of an open strand's
ends). Where two space curves (guides with depth z, forms posed on them)
cross at depths more than a tolerance apart the nearer goes over and
alternation decides the rest. A posed form's end that stops inside another form is no
crossing (:func:`.ends.without_tips`); overlaps no order can draw are refused
(:mod:`.clashes`). Where no alternating solution exists (the seed's tangle case)
:class:`engine.errors.CompositionConflict`
names the elements and intersections in conflict — unless the genotype's
``alternation`` is ``"fewest-non-alternating"``: then the tangle is drawn with
the fewest crossings where alternation breaks (:mod:`engine.relaxed_crossings`), and
:meth:`Composition.info` says how many, where, and whether that is proven minimal.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from engine.adapters.from_schemas import composition_from_dict
from engine.bands import Interlace, solve_with_depth
from engine.curves.sampled import SampledCurve
from engine.errors import CompositionConflict, CrossingConflict
from engine.intersect import Intersections, SolverInput, find_intersections, solver_input
from schemas.composition import CompositionGenotype

from .clashes import check_overlaps
from .ends import without_tips
from .strands import Strand, gather_strands

__all__ = ["Composition", "build_composition", "composition_info"]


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
        """A summary: elements, strands, crossings, strands per element, and where the
        drawn states fail to alternate (``non_alternating``: how many passes have the
        state of the pass before them on their strand; their crossings in canvas
        coordinates, sorted; whether no states have fewer)."""
        points = self.knot.non_alternating_points()
        sites = sorted((round(float(x), 6), round(float(y), 6)) for x, y in points)
        return {
            "elements": len(self.genotype.elements),
            "strands": len(self.strands),
            "crossings": len(self.knot.intersections),
            "open": sum(1 for s in self.strands if not s.curve.closed),
            "flip": self.genotype.flip,
            "strands_per_element": [sum(1 for s in self.strands if s.element == i)
                                    for i in range(len(self.genotype.elements))],
            "alternation": self.genotype.alternation,
            "non_alternating": len(sites),
            "non_alternating_sites": [list(p) for p in sites],
            "non_alternating_minimal": self.knot.minimal,
        }


def build_composition(genotype: Mapping[str, Any] | CompositionGenotype) -> Composition:
    """Gather the strands of every element and solve their crossings together.

    ``genotype``: the validated document, or its JSON (validated here, through
    :func:`engine.adapters.from_schemas.composition_from_dict`).

    Raises:
        CompositionConflict: when no alternating solution exists and the genotype's
            ``alternation`` is ``"strict"``.
        OverlapConflict: when outlines overlap where nothing can order them (a head on
            a head, a form on itself within one piece: :mod:`.clashes`).
        CelticError: when an element cannot be built (named) or a reference is unresolved.
    """
    if not isinstance(genotype, CompositionGenotype):
        genotype = composition_from_dict(genotype)
    strands = tuple(gather_strands(genotype))
    curves = [s.curve for s in strands]
    found = without_tips(_crossings(curves), strands,
                         lambda fewer: _solvable(curves, fewer, genotype.flip))
    inputs = solver_input(found, curves)
    relaxed = genotype.alternation == "fewest-non-alternating"
    # Of equally few breaks, those beside a crossing of two elements: each element's own
    # weave (a plait under a serpent laid over it) then alternates where it can.
    element_of = np.array([s.element for s in strands], dtype=np.int64)
    between = element_of[found.curve[:, 0]] != element_of[found.curve[:, 1]]
    try:
        solved = solve_with_depth(curves, found, inputs, flip=genotype.flip, relaxed=relaxed,
                                  break_near=between if relaxed else None)
    except CrossingConflict as exc:
        raise _conflict(exc, strands, curves, found, inputs, genotype.flip) from None
    knot = Interlace(tuple(curves), found, solved.solution, tuple(inputs.crossing_s),
                     solved.depth_overrides, solved.minimal)
    check_overlaps(strands, knot.crossing_s, genotype.style.gap)
    return Composition(genotype, strands, knot)


def composition_info(genotype: CompositionGenotype) -> dict[str, Any]:
    """The ``/info`` summary of a validated composition (:meth:`Composition.info`)."""
    return build_composition(genotype).info()


def _solvable(curves: Sequence[SampledCurve], found: Intersections, flip: bool) -> bool:
    """Whether ``found`` has an alternating solution (depth deciding where it does)."""
    try:
        solve_with_depth(curves, found, solver_input(found, curves), flip=flip)
    except CrossingConflict:
        return False
    return True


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


@dataclass(frozen=True)
class _Conflict:
    """A contradiction found among some of the strands, in the whole's ids."""

    cycle: frozenset[int]  # intersections on the contradictory cycle
    between: frozenset[int]  # intersections between them along the cycle's curves
    curves: frozenset[int]  # the curves on the cycle
    closed_odd: bool  # a closed curve meets an odd number of passes


def _restated(exc: CrossingConflict, inputs: SolverInput, ids: np.ndarray,
              curves: np.ndarray) -> _Conflict:
    """A sub-problem's conflict with its intersection and curve ids mapped to the whole's.

    Along each curve of the contradictory cycle, the passes met between the cycle's
    intersections fix the cycle's parity: their intersections are part of it too.
    """
    cycle = set(exc.intersections)
    between: set[int] = set()
    for c in exc.curves:
        seq = inputs.sequences[c]
        at = [k for k, x in enumerate(seq) if x in cycle]
        if len(at) >= 2:
            between.update(x for x in seq[min(at) + 1: max(at)] if x not in cycle)
    return _Conflict(frozenset(int(ids[i]) for i in cycle),
                     frozenset(int(ids[i]) for i in between),
                     frozenset(int(curves[c]) for c in exc.curves),
                     str(exc).startswith("closed curve"))


def _conflict_among(keep: np.ndarray, curves: Sequence[SampledCurve], found: Intersections,
                    flip: bool) -> _Conflict | None:
    """The conflict of the strands ``keep`` (sorted ids) with the crossings among them
    only, solved as the whole is; None when they solve."""
    rows = np.flatnonzero(np.isin(found.curve, keep).all(axis=1)) if len(found) else keep[:0]
    if not rows.size:
        return None
    # Curve ids renumbered 0.. in order, so each intersection keeps curve[0] ≤ curve[1].
    sub = Intersections(np.searchsorted(keep, found.curve[rows]), found.s[rows],
                        found.point[rows], found.angle[rows], found.sign[rows])
    sub_curves = [curves[int(c)] for c in keep]
    inputs = solver_input(sub, sub_curves)
    try:
        solve_with_depth(sub_curves, sub, inputs, flip=flip)
    except CrossingConflict as exc:
        return _restated(exc, inputs, rows, keep)
    return None


def _conflict(exc: CrossingConflict, strands: Sequence[Strand], curves: Sequence[SampledCurve],
              found: Intersections, inputs: SolverInput, flip: bool) -> CompositionConflict:
    """The solver's conflict restated in terms of the composition's elements, its causes.

    The cause is looked for first in each element alone: an element whose own
    strands have no alternating solution (an open guide tangled on itself) causes
    the conflict wherever the solver met the contradiction — the odd cycle it
    finds may run through an innocent design the tangle crosses — and the
    elements beside it are innocent, unless the others still conflict without it:
    then the elements of that conflict are named too. When every element solves
    on its own, the conflict is the combination's: every element on the solver's
    cycle, and those whose crossings between the cycle's intersections make its
    parity odd.
    """
    alone, rest = _causes(exc, strands, curves, found, inputs, flip)
    parts = [*alone.values(), *([rest] if rest is not None else [])]
    cycle = set().union(*(p.cycle for p in parts))
    between = set().union(*(p.between for p in parts)) - cycle
    on_cycle = set().union(*(p.curves for p in parts))
    together = sorted({strands[c].element for c in rest.curves}.union(
        *(_elements_at(strands, found, i) for i in rest.cycle | rest.between))
    ) if rest is not None else []
    elements = sorted(set(alone) | set(together))
    sites = {e: [_point(found, i) for i in sorted(cycle | between)
                 if e in _elements_at(strands, found, i)]
             for e in elements}
    cycle_l, between_l = sorted(cycle), sorted(between)
    msg = (f"{'; '.join(_heads(alone, together))}: {_why(parts)} around intersections "
           f"{_describe(strands, found, cycle_l)}")
    if between_l:
        msg += f", with intersections {_describe(strands, found, between_l)} between them"
    return CompositionConflict(msg, cycle_l, sorted(on_cycle), elements, between_l,
                               [_point(found, i) for i in cycle_l], alone=sorted(alone),
                               sites=sites)


def _causes(exc: CrossingConflict, strands: Sequence[Strand], curves: Sequence[SampledCurve],
            found: Intersections, inputs: SolverInput, flip: bool
            ) -> tuple[dict[int, _Conflict], _Conflict | None]:
    """The conflict of every element that has no solution alone, and the conflict of the
    rest without them (None if they solve); with none alone, the solver's own."""
    element_of = np.array([s.element for s in strands], dtype=np.int64)
    alone: dict[int, _Conflict] = {}
    for element in np.unique(element_of).tolist():
        found_alone = _conflict_among(np.flatnonzero(element_of == element), curves, found,
                                      flip)
        if found_alone is not None:
            alone[element] = found_alone
    if not alone:
        return alone, _restated(exc, inputs, found.ids, np.arange(len(curves)))
    return alone, _conflict_among(np.flatnonzero(~np.isin(element_of, list(alone))), curves,
                                  found, flip)


def _elements_at(strands: Sequence[Strand], found: Intersections, i: int) -> set[int]:
    """The elements whose strands meet at intersection ``i``."""
    return {strands[int(c)].element for c in found.curve[i]}


def _heads(alone: dict[int, _Conflict], together: list[int]) -> list[str]:
    """The message's first part: which elements have no alternating solution."""
    heads = []
    if alone:
        heads.append(f"element {min(alone)} has no alternating solution on its own"
                     if len(alone) == 1 else
                     f"elements {sorted(alone)} have no alternating solution, each on its own")
    if together:
        heads.append(f"no alternating solution for the crossings of elements {together}"
                     + (" together" if alone else ""))
    return heads


def _why(parts: Sequence[_Conflict]) -> str:
    """Why the states cannot alternate."""
    if any(p.closed_odd for p in parts):
        return ("a closed strand meets an odd number of crossings (another strand crosses it "
                "an odd number of times), so its states cannot alternate,")
    return "a needed reservation is already taken (an odd cycle of constraints)"


def _describe(strands: Sequence[Strand], found: Intersections, ids: Sequence[int]) -> str:
    """The intersections ``ids``, each with the elements meeting there and its point."""
    parts = []
    for i in ids:
        a, b = (strands[int(c)].element for c in found.curve[i])
        x, y = found.point[i]
        parts.append(f"{i} (elements {a} and {b} at ({x:.3g}, {y:.3g}))")
    return ", ".join(parts)


def _point(found: Intersections, i: int) -> tuple[float, float]:
    x, y = found.point[i]
    return float(x), float(y)
