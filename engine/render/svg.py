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
and rounded to :data:`~engine.render.scene.DECIMALS`): this module only writes
it, with that many fixed decimals, so the same input gives the same bytes and
the PNG painted from the same scene (:mod:`engine.render.raster`) shows the same
polygons.

With ``RenderStyle.sleeves`` each run is followed, inside its cord's group, by
one ``<path class="sleeve">`` stroking the interior lines of the sleeves along
that run in the outline colour (:mod:`engine.render.sleeves`); without it the
document is exactly as above.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .pieces import CordInput
from .scene import DECIMALS, PX_PER_CELL, Fill, Scene, design_scene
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
    view = scene.view
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<svg xmlns="http://www.w3.org/2000/svg" version="1.1"'
        f' width="{_num(view[2] * PX_PER_CELL)}" height="{_num(view[3] * PX_PER_CELL)}"'
        f' viewBox="{" ".join(_fixed(v) for v in view)}">',
        f'<rect class="background" x="{_fixed(view[0])}" y="{_fixed(view[1])}"'
        f' width="{_fixed(view[2])}" height="{_fixed(view[3])}" fill="{scene.background}"/>',
    ]
    pts = _format(scene.points)
    offsets = scene.ring_offsets.tolist()
    for group in scene.groups:
        out.append(f'<g class="cord" id="{group.id}" fill="{group.colour}">')
        for item in group.items:
            if isinstance(item, Fill):
                attrs = f' fill="{item.colour}"' if item.colour is not None else ""
                if item.evenodd:
                    attrs += ' fill-rule="evenodd"'
                d = " ".join(_polyline(pts[offsets[k]:offsets[k + 1]]) + " Z"
                             for k in range(item.first_ring, item.first_ring + item.ring_count))
                out.append(f'<path class="{item.css_class}"{attrs} d="{d}"/>')
            else:
                d = " ".join(_polyline(_format(line)) for line in item.lines)
                out.append(
                    f'<path class="{item.css_class}" fill="none" stroke="{item.colour}"'
                    f' stroke-width="{_fixed(item.width)}" stroke-linecap="round"'
                    f' stroke-linejoin="round" d="{d}"/>')
        out.append("</g>")
    out.append("</svg>")
    return "\n".join(out) + "\n"


def _polyline(pts: list[str]) -> str:
    return "M " + pts[0] + " L " + " ".join(pts[1:]) if len(pts) > 1 else "M " + pts[0]


def _format(xy: np.ndarray) -> list[str]:
    """``"x y"`` of every (already rounded) point, with :data:`DECIMALS` decimals."""
    if not len(xy):
        return []
    fmt = f"%.{DECIMALS}f %.{DECIMALS}f\x00"
    return ((fmt * len(xy)) % tuple(xy.ravel().tolist())).split("\x00")[:-1]


def _fixed(v: float) -> str:
    return f"{round(float(v), DECIMALS) + 0.0:.{DECIMALS}f}"


def _num(v: float) -> str:
    """A pixel size without trailing zeros (``480``, ``312.5``)."""
    return _fixed(v).rstrip("0").rstrip(".")
