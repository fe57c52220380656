"""SVG, the canonical phenotype (docs/DESIGN.md §3 step 5).

The document is plain SVG 1.1: a background ``rect`` and one
``<g class="cord" id="cord-{i}">`` per cord. Nothing is stroked: every visible
run of a cord (see :mod:`engine.render.runs`) is two nested filled polygons,
first the outline band of half-width (w + outline)/2 in the outline colour
(``class="outline …"``), then the fill band of half-width (w − outline)/2 in
the cord's colour on top of it (``class="band …"``). The dark rim left at each
side is the outline; at a cut both polygons end on the gap boundary, so the
cut end stays open as in traditional drawings and nothing pokes into the gap.
Inside a group the runs below at their middle come before the runs above (the
seed's two passes), each as its outline then its fill. A closed cord that is
never below is one run drawn as two annuli (``fill-rule="evenodd"``). The
gaps are real cuts, so the order of the groups does not change the picture.

Coordinates are cell units. Engine y points up; the document's y points down,
and the ``viewBox`` is ``x0 - margin, -(y1 + margin), width, height`` in cell
units. The drawing itself is a :class:`~engine.render.scene.Scene` (polylines
thinned to within :data:`~engine.render.thin.SIMPLIFY_TOLERANCE` of the samples
and rounded to :data:`~engine.svg_writer.DECIMALS`): this module only writes
it, in :data:`engine.svg_writer.KNOTWORK` (that many fixed decimals), so the same
input gives the same bytes and the PNG painted from the same scene
(:mod:`engine.render.raster`) shows the same polygons.

With ``RenderStyle.sleeves`` each run is followed, inside its cord's group, by
one ``<path class="sleeve">`` stroking the interior lines of the sleeves along
that run in the outline colour (:mod:`engine.render.sleeves`); without it the
document is exactly as above.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import numpy as np

from engine.svg_writer import KNOTWORK, document, empty_tag, end_tag, start_tag

from .pieces import CordInput
from .scene import DECIMALS, PX_PER_CELL, Fill, Scene, Stroke, design_scene
from .style import RenderStyle
from .thin import SIMPLIFY_TOLERANCE

__all__ = ["DECIMALS", "PX_PER_CELL", "SIMPLIFY_TOLERANCE", "render_svg", "scene_svg"]


def render_svg(
    cords: Sequence[CordInput],
    style: RenderStyle,
    bounds: tuple[float, float, float, float],
) -> str:
    """Render cords as an SVG document.

    Args:
        cords: the cords; cord i is filled with ``style.colour_of(i)``.
        style: widths, gap and colours.
        bounds: ``(x0, y0, x1, y1)`` of the design in cell units, y up (e.g. the
            grid ``(0, 0, p, q)``); ``style.margin`` is added around it.

    Returns:
        The SVG document as a string (UTF-8, newline-terminated).

    Raises:
        CelticError: if the bounds are empty.
        GeometryError: if a cord cannot be inflated (see :func:`inflate`).
    """
    return scene_svg(design_scene(cords, style, bounds))


def scene_svg(scene: Scene) -> str:
    """The scene as an SVG document (UTF-8 text, newline-terminated)."""
    out = KNOTWORK.root(scene.view, PX_PER_CELL)
    out.append(KNOTWORK.background(scene.view, scene.background))
    # The scene's points are rounded already: every ring spelt at once.
    rings = KNOTWORK.paths(scene.points, scene.ring_offsets, closed=True)
    strokes = _stroke_paths(scene)
    for group in scene.groups:
        out.append(start_tag("g", {"class": "cord", "id": group.id, "fill": group.colour}))
        for item in group.items:
            if isinstance(item, Fill):
                d = " ".join(rings[item.first_ring:item.first_ring + item.ring_count])
                out.append(empty_tag("path", {
                    "class": item.css_class, "fill": item.colour,
                    "fill-rule": "evenodd" if item.evenodd else None, "d": d}))
            else:
                d = next(strokes)
                out.append(empty_tag("path", {
                    "class": item.css_class, "fill": "none", "stroke": item.colour,
                    "stroke-width": KNOTWORK.number(item.width), "stroke-linecap": "round",
                    "stroke-linejoin": "round", "d": d}))
        out.append(end_tag("g"))
    out.append(end_tag("svg"))
    return document(out)


def _stroke_paths(scene: Scene) -> Iterator[str]:
    """The path data of every stroke of the scene, in order: all their lines spelt at once."""
    items = [item for group in scene.groups for item in group.items if isinstance(item, Stroke)]
    lines = [line for item in items for line in item.lines]
    if not lines:
        return
    texts = KNOTWORK.paths(np.concatenate(lines), np.cumsum([0, *map(len, lines)]))
    at = 0
    for item in items:
        yield " ".join(texts[at:at + len(item.lines)])
        at += len(item.lines)
