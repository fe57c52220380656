"""SVG, the canonical phenotype (DESIGN.md §3 step 5).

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

Coordinates are cell units. Engine y points up; the writer negates y, and the
``viewBox`` is ``x0 - margin, -(y1 + margin), width, height`` in cell units.
Polylines are thinned to within :data:`SIMPLIFY_TOLERANCE` of the samples and
numbers written with :data:`DECIMALS` fixed decimals: the same input gives the
same bytes.

With ``RenderStyle.sleeves`` each run is followed, inside its cord's group, by
one ``<path class="sleeve">`` stroking the interior lines of the sleeves along
that run in the outline colour (:mod:`engine.render.sleeves`); without it the
document is exactly as above.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from engine.errors import CelticError

from .lookup import ranges
from .pieces import CordInput
from .runs import RunPolygon, run_polygons
from .sleeves import sleeve_strokes
from .style import RenderStyle

__all__ = ["DECIMALS", "PX_PER_CELL", "SIMPLIFY_TOLERANCE", "render_svg"]

#: Decimals of every coordinate written.
DECIMALS = 4
#: Default pixel size of one cell (the ``width``/``height`` attributes).
PX_PER_CELL = 48
#: Largest departure (cell units) of a written polyline from the sampled one:
#: 0.05 px at 200 px per cell.
SIMPLIFY_TOLERANCE = 2.5e-4
_SHARP = 0.3  # radians: a vertex turning more than this is a corner, always kept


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
    x0, y0, x1, y1 = (float(v) for v in bounds)
    if not (x1 > x0 and y1 > y0):
        raise CelticError(f"bounds must have x1 > x0 and y1 > y0, got {bounds}")
    m = style.margin
    view = (x0 - m, -(y1 + m), x1 - x0 + 2 * m, y1 - y0 + 2 * m)
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<svg xmlns="http://www.w3.org/2000/svg" version="1.1"'
        f' width="{_num(view[2] * PX_PER_CELL)}" height="{_num(view[3] * PX_PER_CELL)}"'
        f' viewBox="{" ".join(_fixed(v) for v in view)}">',
        f'<rect class="background" x="{_fixed(view[0])}" y="{_fixed(view[1])}"'
        f' width="{_fixed(view[2])}" height="{_fixed(view[3])}" fill="{style.background}"/>',
    ]
    per_cord = run_polygons(cords, style)
    paths = iter(_paths([poly for polygons in per_cord for poly in polygons]))
    strokes = _sleeve_strokes(cords, style, per_cord)
    for i, polygons in enumerate(per_cord):
        out.append(f'<g class="cord" id="cord-{i}" fill="{style.colour_of(i)}">')
        for n, poly in enumerate(polygons):
            attrs = f' fill="{style.outline}"' if poly.layer == "outline" else ""
            if poly.state == "loop":
                attrs += ' fill-rule="evenodd"'
            out.append(f'<path class="{poly.layer} {poly.state}"{attrs} d="{next(paths)}"/>')
            last = n + 1 == len(polygons) or polygons[n + 1].run is not poly.run
            if strokes is not None and last:
                out.extend(_sleeve_path(strokes[i].get(id(poly.run), []), style))
        out.append("</g>")
    out.append("</svg>")
    return "\n".join(out) + "\n"


def _sleeve_strokes(
    cords: Sequence[CordInput], style: RenderStyle, per_cord: list[list[RunPolygon]]
) -> list[dict[int, list[np.ndarray]]] | None:
    """Per cord, run (by ``id``) → its interior sleeve polylines; None without sleeves."""
    if style.sleeves is None:
        return None
    runs = [list({id(p.run): p.run for p in polygons if p.run is not None}.values())
            for polygons in per_cord]
    lines = sleeve_strokes(cords, style, runs)
    return [{id(r): ln for r, ln in zip(rs, ls, strict=True)} for rs, ls in zip(runs, lines,
                                                                                strict=True)]


def _sleeve_path(lines: list[np.ndarray], style: RenderStyle) -> list[str]:
    """The ``<path>`` stroking a run's interior sleeve lines, or nothing."""
    assert style.sleeves is not None
    subpaths = []
    for line in lines:
        pts = _points(line)
        if len(pts) > 1:
            subpaths.append(_polyline(pts))
    if not subpaths:
        return []
    return [
        f'<path class="sleeve" fill="none" stroke="{style.outline}"'
        f' stroke-width="{_fixed(style.sleeves.interior_width)}" stroke-linecap="round"'
        f' stroke-linejoin="round" d="{" ".join(subpaths)}"/>'
    ]


def _paths(polys: Sequence[RunPolygon]) -> list[str]:
    """The ``d`` of every polygon, all parts thinned and written at once.

    A polygon's ``d`` is one closed ring, or two for an annulus. Each part is
    thinned on its own, so the corners where a cut end meets an edge are kept
    exactly: the same arithmetic as thinning each part with :func:`_simplify`
    and writing each ring with :func:`_format`, on all of them together.
    """
    parts = [part for poly in polys for part in poly.parts]
    if not parts:
        return []
    xy, offsets = _simplify_many(parts)
    # Rings: a loop's parts each; else left, stop[1:-1], right, start[1:-1].
    starts, counts, ring_of_poly = [], [], []
    lo, hi = offsets[:-1].tolist(), offsets[1:].tolist()
    n = 0
    for poly in polys:
        k = len(poly.parts)
        if poly.state == "loop":
            ring_of_poly.append(k)
            for m in range(n, n + k):
                starts.append([lo[m]])
                counts.append([hi[m] - lo[m]])
        else:
            ring_of_poly.append(1)
            starts.append([lo[n], lo[n + 1] + 1, lo[n + 2], lo[n + 3] + 1])
            counts.append(
                [
                    hi[n] - lo[n],
                    max(hi[n + 1] - lo[n + 1] - 2, 0),
                    hi[n + 2] - lo[n + 2],
                    max(hi[n + 3] - lo[n + 3] - 2, 0),
                ]
            )
        n += k
    ring_len = np.array([sum(c) for c in counts])
    flat_start = np.array([s for row in starts for s in row], dtype=np.int64)
    flat_count = np.array([c for row in counts for c in row], dtype=np.int64)
    rings = xy[ranges(flat_start, flat_count)]
    pts, ring_offsets = _format_many(rings, ring_len)
    strings = []
    r = 0
    for k in ring_of_poly:
        subpaths = []
        for m in range(r, r + k):
            subpaths.append(_polyline(pts[ring_offsets[m] : ring_offsets[m + 1]]) + " Z")
        strings.append(" ".join(subpaths))
        r += k
    return strings


def _polyline(pts: list[str]) -> str:
    return "M " + pts[0] + " L " + " ".join(pts[1:]) if len(pts) > 1 else "M " + pts[0]


def _points(xy: np.ndarray) -> list[str]:
    """Formatted ``"x y"`` pairs of the simplified polyline, y negated, repeats dropped."""
    return _format(_simplify(xy))


def _format(xy: np.ndarray) -> list[str]:
    """Formatted ``"x y"`` pairs of the polyline, y negated, repeats dropped."""
    flipped = np.round(xy * np.array([1.0, -1.0]), DECIMALS) + 0.0  # + 0.0: no -0
    if len(flipped) > 1:
        moved = np.any(flipped[1:] != flipped[:-1], axis=1)
        flipped = flipped[np.concatenate([[True], moved])]
    fmt = f"%.{DECIMALS}f %.{DECIMALS}f"
    return [fmt % (x, y) for x, y in flipped.tolist()]


def _format_many(xy: np.ndarray, lengths: np.ndarray) -> tuple[list[str], list[int]]:
    """:func:`_format` of many polylines, concatenated in ``xy`` with ``lengths``.

    Returns:
        All formatted pairs in one list and the (n + 1,) offsets of each polyline's.
    """
    flipped = np.round(xy * np.array([1.0, -1.0]), DECIMALS) + 0.0  # + 0.0: no -0
    first = np.zeros(len(flipped), dtype=bool)
    first[np.cumsum(lengths)[:-1][lengths[1:] > 0]] = True
    first[:1] = True
    moved = np.ones(len(flipped), dtype=bool)
    moved[1:] = np.any(flipped[1:] != flipped[:-1], axis=1)
    keep = moved | first
    flipped = flipped[keep]
    owner = np.repeat(np.arange(len(lengths)), lengths)[keep]
    offsets = np.concatenate([[0], np.cumsum(np.bincount(owner, minlength=len(lengths)))])
    fmt = f"%.{DECIMALS}f %.{DECIMALS}f\x00"
    text = (fmt * len(flipped)) % tuple(flipped.ravel().tolist())
    return text.split("\x00")[:-1], offsets.tolist()


def _simplify(xy: np.ndarray, tol: float = SIMPLIFY_TOLERANCE) -> np.ndarray:
    """Drop vertices while keeping the polyline within about ``tol`` of the original.

    An arc of length L and curvature κ departs from its chord by κL²/8, so
    vertices are kept every sqrt(8·tol) of ∫ sqrt(|κ|) ds (exact for circles,
    close for slowly varying curvature), plus every sharp vertex (a kink's
    corner). Straight runs collapse to their end points.
    """
    if len(xy) <= 2:
        return xy
    xy = xy[np.concatenate([[True], np.any(xy[1:] != xy[:-1], axis=1)])]  # no zero-length segments
    seg = np.diff(xy, axis=0)
    length = np.linalg.norm(seg, axis=1)
    if len(xy) <= 2:
        return xy
    heading = np.arctan2(seg[:, 1], seg[:, 0])
    turn = np.abs(np.angle(np.exp(1j * np.diff(heading))))  # at vertices 1..n-2
    measure = np.cumsum(np.sqrt(turn * (length[:-1] + length[1:]) / 2))
    bucket = np.floor(measure / np.sqrt(8 * tol))
    keep = np.ones(len(xy), dtype=bool)
    keep[1:-1] = (np.diff(np.concatenate([[0.0], bucket])) > 0) | (turn > _SHARP)
    return xy[keep]


def _simplify_many(
    parts: Sequence[np.ndarray], tol: float = SIMPLIFY_TOLERANCE
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_simplify` of every polyline in ``parts``, computed on all at once.

    Elementwise the same arithmetic; each polyline's running measure is summed
    on its own, in order (rows of equal length accumulated together), so the
    kept vertices are those :func:`_simplify` keeps.

    Returns:
        ``(xy, offsets)``: the thinned polylines concatenated and their (n + 1,) offsets.
    """
    lengths = np.array([len(p) for p in parts], dtype=np.int64)
    xy = np.concatenate(parts, axis=0) if len(parts) else np.zeros((0, 2))
    owner = np.repeat(np.arange(lengths.size), lengths)
    starts = np.cumsum(lengths) - lengths
    first = np.zeros(len(xy), dtype=bool)
    first[starts[lengths > 0]] = True
    # Zero-length segments dropped (in polylines of more than two points).
    same = np.zeros(len(xy), dtype=bool)
    same[1:] = ~np.any(xy[1:] != xy[:-1], axis=1)
    kept = ~(same & ~first & (lengths > 2)[owner])
    xy, owner = xy[kept], owner[kept]
    lengths = np.bincount(owner, minlength=lengths.size)
    starts = np.cumsum(lengths) - lengths
    keep = np.ones(len(xy), dtype=bool)
    thin = np.flatnonzero(lengths > 2)
    if thin.size:
        sel = ranges(starts[thin], lengths[thin])
        sub = xy[sel]
        seg = np.diff(sub, axis=0)  # segments across polylines are never used
        length = np.linalg.norm(seg, axis=1)
        heading = np.arctan2(seg[:, 1], seg[:, 0])
        turn = np.abs(np.angle(np.exp(1j * np.diff(heading))))  # turn[g - 1]: at vertex g
        inc = np.sqrt(turn * (length[:-1] + length[1:]) / 2)
        step = np.sqrt(8 * tol)
        sub_starts = np.cumsum(lengths[thin]) - lengths[thin]
        interior = lengths[thin] - 2
        vertex_keep = np.ones(len(sub), dtype=bool)
        for m in np.unique(interior).tolist():
            rows = sub_starts[interior == m]
            at = rows[:, None] + np.arange(1, m + 1)[None, :]  # interior vertices g
            measure = np.cumsum(inc[at - 1], axis=1)
            bucket = np.floor(measure / step)
            grows = np.diff(np.concatenate([np.zeros((len(rows), 1)), bucket], axis=1), axis=1) > 0
            vertex_keep[at] = grows | (turn[at - 1] > _SHARP)
        keep[sel] = vertex_keep
    offsets = np.concatenate([[0], np.cumsum(np.bincount(owner[keep], minlength=lengths.size))])
    return xy[keep], offsets


def _fixed(v: float) -> str:
    return f"{round(float(v), DECIMALS) + 0.0:.{DECIMALS}f}"


def _num(v: float) -> str:
    """A pixel size without trailing zeros (``480``, ``312.5``)."""
    return _fixed(v).rstrip("0").rstrip(".")
