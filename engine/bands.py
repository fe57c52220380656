"""Curves drawn as interlacing bands: intersections found, crossings solved, SVG written.

The general form of what :mod:`engine.knotwork` does for a grid: any set of
guide curves, open or closed (a guide curve alone, or the cords and guides of
a composition), is searched for its crossings (:mod:`engine.intersect`), the
crossings are solved to alternate along every curve — open curves included —
(:func:`engine.crossings.solve_crossings`, raising
:class:`engine.errors.CrossingConflict` for an impossible tangle), and the
curves are inflated and drawn with real gaps (:mod:`engine.render`).

**Depth.** Space curves (a curvature guide with torsion, a spline with z)
carry a depth z per sample, +z towards the viewer (docs/DESIGN.md §2,
``SampledCurve.depth``). Where both strands of a crossing have a depth and
they differ by more than ``depth_tol``, the nearer strand goes over
(:func:`solve_with_depth`): depth wins there, alternation decides the rest.
The alternating solution is solved first as usual; each connected group of
curves (whose states can only flip together) is then flipped if that makes
more of its depth-decided crossings agree with the depth; the crossings that
still disagree are set by depth, so alternation breaks only there. When the
crossings have no alternating solution at all, the depth-decided crossings
are taken out of the alternation and the rest solved alone. ``flip`` inverts
the depth-decided states too (the knot seen from behind).

**Relaxed.** With ``relaxed`` a tangle that has no alternating solution is not
refused: its states break alternation at the fewest crossings
(:mod:`engine.relaxed_crossings`), and everything that does alternate is solved
exactly as without it. :meth:`Interlace.non_alternating` lists where the drawn
states fail to alternate, whatever caused it (the tangle, or depth).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from engine.crossings import CrossingSolution, solve_crossings
from engine.curves.sampled import SampledCurve
from engine.errors import CrossingConflict
from engine.intersect import Intersections, SolverInput, find_intersections, solver_input
from engine.relaxed_crossings import non_alternating_passes, solve_crossings_relaxed
from engine.render import CordInput, RenderStyle, render_svg

__all__ = ["DEPTH_TOL", "Interlace", "Solved", "crossing_depths", "interlace", "interlace_svg",
           "solve_with_depth"]

#: Depth difference (cells) above which depth, not alternation, decides a crossing.
DEPTH_TOL = 0.05


@dataclass(frozen=True, eq=False)
class Interlace:
    """Curves with their crossings solved.

    Attributes:
        curves: the centre lines.
        intersections: every crossing between and within them.
        solution: the alternating states (passes grouped by curve, in arc-length order).
        crossing_s: per curve, the arc lengths of its passes, in the same order.
    """

    curves: tuple[SampledCurve, ...]
    intersections: Intersections
    solution: CrossingSolution
    crossing_s: tuple[np.ndarray, ...]
    #: how many crossings depth set against the alternating solution
    depth_overrides: int = 0
    #: whether no states break alternation at fewer crossings (proven by the solver; False
    #: when depth set crossings against it or a relaxed search stopped at its limit)
    minimal: bool = True

    def non_alternating(self) -> np.ndarray:
        """Sorted pass indices whose state equals the previous pass's on their curve
        (the first pass of a closed curve follows its last); empty when every curve
        alternates."""
        closed = np.array([c.closed for c in self.curves], dtype=bool)
        return non_alternating_passes(self.solution, closed)

    def non_alternating_points(self) -> np.ndarray:
        """(k, 2) where the drawn states fail to alternate: the intersection of each
        non-alternating pass (a crossing twice when both of its passes are)."""
        ids = self.solution.pass_intersection[self.non_alternating()]
        return self.intersections.point[ids].reshape(-1, 2)

    def cord_inputs(self) -> list[CordInput]:
        """The renderer's input: each curve with its crossings and states."""
        return [
            CordInput(curve=c, crossing_s=s, above=self.solution.curve_states(i).copy())
            for i, (c, s) in enumerate(zip(self.curves, self.crossing_s, strict=True))
        ]

    def bounds(self, pad: float = 0.0) -> tuple[float, float, float, float]:
        """The bounding box of the curves, ``pad`` added on every side."""
        xy = np.vstack([c.xy for c in self.curves])
        lo, hi = xy.min(axis=0) - pad, xy.max(axis=0) + pad
        return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])


def interlace(curves: Sequence[SampledCurve], *, flip: bool = False,
              depth_tol: float = DEPTH_TOL, relaxed: bool = False) -> Interlace:
    """Find and solve the crossings of ``curves``.

    Each curve's first pass is above unless ``flip``; the rest follows. Where
    two space curves cross at depths more than ``depth_tol`` apart, the nearer
    is over (see the module docstring).

    Raises:
        CrossingConflict: when no alternating assignment exists (names the
            intersections and curves of an odd cycle); never when ``relaxed``.
    """
    curves = tuple(curves)
    found = find_intersections(curves)
    inputs = solver_input(found, curves)
    solved = solve_with_depth(curves, found, inputs, flip=flip, tol=depth_tol, relaxed=relaxed)
    return Interlace(curves, found, solved.solution, tuple(inputs.crossing_s),
                     solved.depth_overrides, solved.minimal)


def crossing_depths(curves: Sequence[SampledCurve], found: Intersections) -> np.ndarray:
    """(m, 2) depth z of both passes of every intersection (NaN on a plane curve)."""
    z = np.full((len(found), 2), np.nan)
    for c, curve in enumerate(curves):
        if curve.depth is None:
            continue
        grid, depth = curve.s, curve.depth
        if curve.closed:
            grid, depth = np.append(grid, curve.length), np.append(depth, depth[0])
        for k in (0, 1):
            at = found.curve[:, k] == c
            z[at, k] = np.interp(found.s[at, k], grid, depth)
    return z


class Solved(NamedTuple):
    """What :func:`solve_with_depth` found."""

    solution: CrossingSolution
    #: how many crossings depth set against the alternating solution
    depth_overrides: int
    #: no states break alternation at fewer crossings (see :attr:`Interlace.minimal`)
    minimal: bool


def solve_with_depth(curves: Sequence[SampledCurve], found: Intersections,
                     inputs: SolverInput, *, flip: bool = False,
                     tol: float = DEPTH_TOL, relaxed: bool = False,
                     break_near: np.ndarray | None = None) -> Solved:
    """Alternating states, with depth deciding where two depths differ by more than ``tol``.

    With ``relaxed``, where no alternating solution exists (even without the
    depth-decided crossings) the states break alternation at the fewest
    crossings instead (:func:`engine.relaxed_crossings.solve_fewest_non_alternating`),
    beside the crossings ``break_near`` names where that costs no more.

    Returns:
        The solution, how many crossings depth set against alternation, and whether
        no states break alternation at fewer crossings.

    Raises:
        CrossingConflict: when even without the depth-decided crossings the
            rest has no alternating solution, unless ``relaxed``.
    """
    first = [not flip] * len(curves)
    z = crossing_depths(curves, found)
    dz = z[:, 0] - z[:, 1]
    decisive = np.isfinite(dz) & (np.abs(dz) > tol)
    want = (dz > 0) != flip  # pass 0 above
    if not decisive.any():
        if relaxed:
            got = solve_crossings_relaxed(inputs.sequences, inputs.closed, first_above=first,
                                          sign=found.sign, break_near=break_near)
            return Solved(got.solution, 0, got.minimal)
        return Solved(solve_crossings(inputs.sequences, inputs.closed, first_above=first), 0,
                      True)
    minimal = True
    try:
        sol = solve_crossings(inputs.sequences, inputs.closed, first_above=first)
    except CrossingConflict:
        without = _solve_without(inputs, decisive, first)
        if without is not None:
            sol = without
        elif not relaxed:
            raise
        else:
            # Fewest on the crossings depth leaves; with depth's states put back
            # among them, the whole is not proven minimal.
            sol, minimal = _solve_without_relaxed(inputs, decisive, first, found.sign), False
    above = sol.above.copy()
    # The first pass of an intersection met in pass order is its pass 0.
    inter = sol.pass_intersection
    order = np.argsort(inter, kind="stable")
    p0, p1 = order[0::2], order[1::2]
    ids = inter[p0]
    dec = decisive[ids]
    # Flip whole groups of curves (their states can only flip together) to agree.
    n = len(curves)
    cc = found.curve
    graph = coo_matrix((np.ones(len(found)), (cc[:, 0], cc[:, 1])), shape=(n, n))
    _, group = connected_components(graph, directed=False)
    agree = above[p0] == want[ids]
    score = np.zeros(group.max() + 1)
    np.add.at(score, group[sol.pass_curve[p0][dec]], np.where(agree[dec], 1.0, -1.0))
    flip_group = score < 0
    above ^= flip_group[group[sol.pass_curve]]
    wrong = dec & (above[p0] != want[ids])
    above[p0[dec]] = want[ids[dec]]
    above[p1[dec]] = ~want[ids[dec]]
    fixed = CrossingSolution(sol.pass_curve, sol.pass_intersection, above, sol.curve_start,
                             sol.curve_count)
    overrides = int(wrong.sum())
    return Solved(fixed, overrides, minimal and overrides == 0)


def _solve_without(inputs: SolverInput, decisive: np.ndarray,
                   first: list[bool]) -> CrossingSolution | None:
    """The alternating solution of the crossings depth does not decide, as a full solution.

    Depth-decided passes get a placeholder state (set by the caller).
    """
    rest = [[x for x in seq if not decisive[x]] for seq in inputs.sequences]
    try:
        part = solve_crossings(rest, inputs.closed, first_above=first)
    except CrossingConflict:
        return None
    return _with_placeholders(inputs, decisive, part)


def _solve_without_relaxed(inputs: SolverInput, decisive: np.ndarray, first: list[bool],
                           sign: np.ndarray) -> CrossingSolution:
    """:func:`_solve_without` with the fewest non-alternating crossings instead."""
    rest = [[x for x in seq if not decisive[x]] for seq in inputs.sequences]
    got = solve_crossings_relaxed(rest, inputs.closed, first_above=first, sign=sign)
    return _with_placeholders(inputs, decisive, got.solution)


def _with_placeholders(inputs: SolverInput, decisive: np.ndarray,
                       part: CrossingSolution) -> CrossingSolution:
    """The states of ``part`` (the crossings depth does not decide) as a full solution;
    depth-decided passes get a placeholder state."""
    pc, pi, above = [], [], []
    for c, seq in enumerate(inputs.sequences):
        states = iter(part.curve_states(c).tolist())
        for x in seq:
            pc.append(c)
            pi.append(x)
            above.append(False if decisive[x] else next(states))
    counts = np.array([len(s) for s in inputs.sequences], dtype=np.int64)
    return CrossingSolution(np.array(pc, dtype=np.int64), np.array(pi, dtype=np.int64),
                            np.array(above, dtype=bool), np.cumsum(counts) - counts, counts)


def interlace_svg(knot: Interlace, style: RenderStyle) -> str:
    """The curves as bands, in an SVG framed on their bounding box."""
    return render_svg(knot.cord_inputs(), style, knot.bounds(style.cord_width))
