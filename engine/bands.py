"""Curves drawn as interlacing bands: intersections found, crossings solved, SVG written.

The general form of what :mod:`engine.knotwork` does for a grid: any set of
guide curves, open or closed (a guide curve alone, or the cords and guides of
a composition), is searched for its crossings (:mod:`engine.intersect`), the
crossings are solved to alternate along every curve — open curves included —
(:func:`engine.crossings.solve_crossings`, raising
:class:`engine.errors.CrossingConflict` for an impossible tangle), and the
curves are inflated and drawn with real gaps (:mod:`engine.render`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from engine.crossings import CrossingSolution, solve_crossings
from engine.curves.sampled import SampledCurve
from engine.intersect import Intersections, find_intersections, solver_input
from engine.render import CordInput, RenderStyle, render_svg

__all__ = ["Interlace", "interlace", "interlace_svg"]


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


def interlace(curves: Sequence[SampledCurve], *, flip: bool = False) -> Interlace:
    """Find and solve the crossings of ``curves``.

    Each curve's first pass is above unless ``flip``; the rest follows.

    Raises:
        CrossingConflict: when no alternating assignment exists (names the
            intersections and curves of an odd cycle).
    """
    curves = tuple(curves)
    found = find_intersections(curves)
    inputs = solver_input(found, curves)
    first = [not flip] * len(curves)
    solution = solve_crossings(inputs.sequences, inputs.closed, first_above=first)
    return Interlace(curves, found, solution, tuple(inputs.crossing_s))


def interlace_svg(knot: Interlace, style: RenderStyle) -> str:
    """The curves as bands, in an SVG framed on their bounding box."""
    return render_svg(knot.cord_inputs(), style, knot.bounds(style.cord_width))
