"""A design's drawing as data: what the SVG writer writes and the rasteriser paints.

:func:`design_scene` turns cords into the filled polygons and stroked lines of
the picture, thinned (:mod:`engine.render.thin`), in document coordinates (cell
units, y down) and rounded to :data:`DECIMALS` — exactly the numbers the SVG
document carries. :mod:`engine.render.svg` writes a scene as text (the canonical
phenotype) and :mod:`engine.render.raster` paints the same scene straight onto a
cairo surface, so a PNG never pays for writing SVG text and parsing it again,
and shows the polygons the SVG describes.

The structure is the document's (see :mod:`engine.render.svg`): one group per
cord; inside it, each visible run as its outline polygon then its fill polygon,
the runs below before the runs above, and after a run's polygons the stroke of
its interior sleeve lines, if any.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from engine.errors import CelticError
from engine.svg_writer import DECIMALS, document_polyline, document_polylines

from .lookup import ranges
from .pieces import CordInput
from .runs import RunPolygon, run_polygons
from .sleeves import sleeve_strokes
from .style import RenderStyle
from .thin import simplify, simplify_many

__all__ = ["DECIMALS", "PX_PER_CELL", "Fill", "Group", "Scene", "Stroke", "design_scene"]

#: Default pixel size of one cell (the document's ``width``/``height``).
PX_PER_CELL = 48


@dataclass(frozen=True)
class Fill:
    """A filled path: rings ``first_ring … first_ring + ring_count - 1`` of the scene.

    Attributes:
        css_class: the SVG ``class`` (``"outline below"``, ``"band loop"``, …).
        colour: ``#rrggbb``, or None for the group's colour.
        evenodd: the even-odd fill rule (an annulus); else non-zero.
    """

    css_class: str
    colour: str | None
    evenodd: bool
    first_ring: int
    ring_count: int


@dataclass(frozen=True)
class Stroke:
    """Open polylines stroked with round caps and joins (a run's sleeve lines).

    Attributes:
        lines: each (m ≥ 2, 2), document coordinates, rounded like the rings.
    """

    css_class: str
    colour: str
    width: float
    lines: tuple[np.ndarray, ...]


@dataclass(frozen=True)
class Group:
    """One cord: its items in painting order, filled with ``colour`` unless they say."""

    id: str
    colour: str
    items: tuple[Fill | Stroke, ...]


@dataclass(frozen=True)
class Scene:
    """A whole picture.

    Attributes:
        view: ``(x, y, width, height)`` of the picture in cell units, y down (the
            SVG ``viewBox``).
        background: ``#rrggbb`` painted under everything.
        groups: the cords, in painting order.
        points: (n, 2) the vertices of every ring, rounded to :data:`DECIMALS`,
            y down, consecutive repeats dropped.
        ring_offsets: (r + 1,) ring k is ``points[ring_offsets[k]:ring_offsets[k + 1]]``.
    """

    view: tuple[float, float, float, float]
    background: str
    groups: tuple[Group, ...]
    points: np.ndarray
    ring_offsets: np.ndarray

    def ring(self, k: int) -> np.ndarray:
        """Ring ``k``'s vertices (closed implicitly: the last joins the first)."""
        return self.points[self.ring_offsets[k]:self.ring_offsets[k + 1]]


def design_scene(
    cords: Sequence[CordInput],
    style: RenderStyle,
    bounds: tuple[float, float, float, float],
) -> Scene:
    """The picture of the cords in ``bounds`` (``(x0, y0, x1, y1)``, cell units, y up).

    Raises:
        CelticError: if the bounds are empty.
        GeometryError: if a cord cannot be inflated (see :func:`engine.render.inflate`).
    """
    x0, y0, x1, y1 = (float(v) for v in bounds)
    if not (x1 > x0 and y1 > y0):
        raise CelticError(f"bounds must have x1 > x0 and y1 > y0, got {bounds}")
    m = style.margin
    view = (x0 - m, -(y1 + m), x1 - x0 + 2 * m, y1 - y0 + 2 * m)
    per_cord = run_polygons(cords, style)
    points, ring_offsets, ring_ranges = _rings([p for polys in per_cord for p in polys])
    strokes = _sleeve_strokes(cords, style, per_cord)
    next_range = iter(ring_ranges)
    groups = []
    for i, polygons in enumerate(per_cord):
        items: list[Fill | Stroke] = []
        for n, poly in enumerate(polygons):
            first, count = next(next_range)
            items.append(Fill(
                css_class=f"{poly.layer} {poly.state}",
                colour=style.outline if poly.layer == "outline" else None,
                evenodd=poly.state == "loop", first_ring=first, ring_count=count))
            last_of_run = n + 1 == len(polygons) or polygons[n + 1].run is not poly.run
            if strokes is not None and last_of_run:
                lines = tuple(pts for pts in (document_polyline(simplify(ln))
                                              for ln in strokes[i].get(id(poly.run), []))
                              if len(pts) > 1)
                if lines:
                    assert style.sleeves is not None
                    items.append(Stroke("sleeve", style.outline,
                                        style.sleeves.interior_width, lines))
        groups.append(Group(f"cord-{i}", style.colour_of(i), tuple(items)))
    return Scene(view, style.background, tuple(groups), points, ring_offsets)


def _sleeve_strokes(
    cords: Sequence[CordInput], style: RenderStyle, per_cord: list[list[RunPolygon]]
) -> list[dict[int, list[np.ndarray]]] | None:
    """Per cord, run (by ``id``) → its interior sleeve polylines; None without sleeves."""
    if style.sleeves is None:
        return None
    runs = [list({id(p.run): p.run for p in polygons if p.run is not None}.values())
            for polygons in per_cord]
    # Each run's fill: its last polygon (the band on its outline, or the one layer).
    last = [{id(p.run): p for p in polygons} for polygons in per_cord]
    fills = [[last_of[id(run)] for run in rs] for rs, last_of in zip(runs, last, strict=True)]
    lines = sleeve_strokes(cords, style, runs, fills)
    return [{id(r): ln for r, ln in zip(rs, ls, strict=True)}
            for rs, ls in zip(runs, lines, strict=True)]


def _rings(polys: Sequence[RunPolygon]) -> tuple[np.ndarray, np.ndarray, list[tuple[int, int]]]:
    """Every polygon's rings, all parts thinned and rounded at once.

    A polygon is one closed ring, or two for an annulus. Each part is thinned on
    its own, so the corners where a cut end meets an edge are kept exactly: the
    same arithmetic as thinning each part with :func:`simplify` and rounding each
    ring with :func:`~engine.svg_writer.document_polyline`, on all of them together.

    Returns:
        ``(points, ring_offsets, ranges)``: the scene's ring arrays and, per polygon,
        ``(first ring, ring count)``.
    """
    parts = [part for poly in polys for part in poly.parts]
    if not parts:
        return np.zeros((0, 2)), np.zeros(1, dtype=np.int64), []
    xy, offsets = simplify_many(parts)
    # Rings: a loop's parts each; else left, stop[1:-1], right, start[1:-1].
    starts: list[list[int]] = []
    counts: list[list[int]] = []
    ring_ranges: list[tuple[int, int]] = []
    lo, hi = offsets[:-1].tolist(), offsets[1:].tolist()
    n = 0
    for poly in polys:
        k = len(poly.parts)
        if poly.state == "loop":
            ring_ranges.append((len(starts), k))
            for m in range(n, n + k):
                starts.append([lo[m]])
                counts.append([hi[m] - lo[m]])
        else:
            ring_ranges.append((len(starts), 1))
            starts.append([lo[n], lo[n + 1] + 1, lo[n + 2], lo[n + 3] + 1])
            counts.append([
                hi[n] - lo[n],
                max(hi[n + 1] - lo[n + 1] - 2, 0),
                hi[n + 2] - lo[n + 2],
                max(hi[n + 3] - lo[n + 3] - 2, 0),
            ])
        n += k
    ring_len = np.array([sum(c) for c in counts])
    flat_start = np.array([s for row in starts for s in row], dtype=np.int64)
    flat_count = np.array([c for row in counts for c in row], dtype=np.int64)
    points, ring_offsets = document_polylines(xy[ranges(flat_start, flat_count)], ring_len)
    return points, ring_offsets, ring_ranges
