"""SVG, the canonical phenotype (DESIGN.md §3 step 5).

The document is plain SVG 1.1: a background ``rect`` and one
``<g class="cord" id="cord-{i}">`` per cord. Each band is a fill polygon (left
edge forward, right edge backward) without stroke, followed by its two edges
as separate open stroked paths, so the cut ends of an under-cord stay open as
in traditional drawings. Inside a group the fills come first, the below pieces
before the above pieces (the seed's two passes), then the edges, each one
stroke from cut to cut. The gaps are real cuts, so the order of the groups
does not change the picture.

Coordinates are cell units. Engine y points up; the writer negates y, and the
``viewBox`` is ``x0 - margin, -(y1 + margin), width, height`` in cell units.
Polylines are thinned to within :data:`SIMPLIFY_TOLERANCE` of the samples and
numbers written with :data:`DECIMALS` fixed decimals: the same input gives the
same bytes.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from engine.errors import CelticError

from .inflate import Band, inflate
from .pieces import CordInput, Span, occlusion_cuts, split_pieces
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
    bands = [inflate(cord.curve, style.cord_width) for cord in cords]
    cuts = occlusion_cuts(cords, bands, style.cut_half_length, style.cord_width)
    for i, cord in enumerate(cords):
        out.append(
            f'<g class="cord" id="cord-{i}" fill="{style.colour_of(i)}" stroke="{style.outline}"'
            f' stroke-width="{_fixed(style.outline_width)}"'
            ' stroke-linejoin="round" stroke-linecap="butt">'
        )
        out.extend(_cord_paths(cord, bands[i], cuts[i], style))
        out.append("</g>")
    out.append("</svg>")
    return "\n".join(out) + "\n"


def _cord_paths(cord: CordInput, band: Band, cuts: np.ndarray, style: RenderStyle) -> list[str]:
    """The fills of all pieces (below pieces first, then above), then the edges.

    Fills of adjacent pieces overlap by ``PIECE_OVERLAP`` so their antialiased
    ends leave no seam. Edges are not split at piece boundaries: each edge is
    one open stroke from cut to cut (a closed one when the cord is never
    below), so no stroke ends, overlaps or is painted over where pieces meet.
    All edges come after all fills, so no fill covers an edge.
    """
    pieces = split_pieces(cord, style.cut_half_length, cuts=cuts)
    if pieces[0].loop:
        lpath = _polyline(_points(band.left.xy)) + " Z"
        rpath = _polyline(_points(band.right.xy)) + " Z"
        return [
            f'<path class="band loop" stroke="none" fill-rule="evenodd" d="{lpath} {rpath}"/>',
            _edge_path(lpath),
            _edge_path(rpath),
        ]
    paths: list[str] = []
    # Two passes: below pieces first, then above (stable: arc-length order within).
    for piece in sorted(pieces, key=lambda p: p.above):
        state = "above" if piece.above else "below"
        for span in piece.spans:
            left, right = band.slice(*span.left, right=span.right)
            lpts, rpts = _points(left), _points(right)
            fill = "M " + lpts[0] + " L " + " ".join(lpts[1:] + rpts[::-1]) + " Z"
            paths.append(f'<path class="band {state}" stroke="none" d="{fill}"/>')
    runs = _edge_runs([span for piece in pieces for span in piece.spans], band)
    if runs is None:  # closed and never cut: the edges are closed curves
        paths += [_edge_path(_polyline(_points(e.xy)) + " Z") for e in (band.left, band.right)]
        return paths
    for run in runs:
        left, right = band.slice(*run.left, right=run.right)
        paths += [_edge_path(_polyline(_points(left))), _edge_path(_polyline(_points(right)))]
    return paths


def _edge_runs(spans: list[Span], band: Band) -> list[Span] | None:
    """Chain spans that overlap (meet at a piece boundary) into runs from cut to cut.

    ``spans`` are in arc-length order. Returns None when a closed band has no
    cut at all.
    """
    runs: list[Span] = []
    for sp in spans:
        if runs and sp.left[0] < runs[-1].left[1] and sp.right[0] < runs[-1].right[1]:
            last = runs[-1]
            runs[-1] = Span((last.left[0], sp.left[1]), (last.right[0], sp.right[1]))
        else:
            runs.append(sp)
    if band.closed and runs:
        first, last, turn = runs[0], runs[-1], band.length
        if first.left[0] + turn < last.left[1] and first.right[0] + turn < last.right[1]:
            if len(runs) == 1:
                return None
            runs[-1] = Span(
                (last.left[0], first.left[1] + turn), (last.right[0], first.right[1] + turn)
            )
            runs.pop(0)
    return runs


def _edge_path(d: str) -> str:
    return f'<path class="edge" fill="none" d="{d}"/>'


def _polyline(pts: list[str]) -> str:
    return "M " + pts[0] + " L " + " ".join(pts[1:]) if len(pts) > 1 else "M " + pts[0]


def _points(xy: np.ndarray) -> list[str]:
    """Formatted ``"x y"`` pairs of the simplified polyline, y negated, repeats dropped."""
    flipped = np.round(_simplify(xy) * np.array([1.0, -1.0]), DECIMALS) + 0.0  # + 0.0: no -0
    if len(flipped) > 1:
        moved = np.any(flipped[1:] != flipped[:-1], axis=1)
        flipped = flipped[np.concatenate([[True], moved])]
    fmt = f"%.{DECIMALS}f %.{DECIMALS}f"
    return [fmt % (x, y) for x, y in flipped.tolist()]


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


def _fixed(v: float) -> str:
    return f"{round(float(v), DECIMALS) + 0.0:.{DECIMALS}f}"


def _num(v: float) -> str:
    """A pixel size without trailing zeros (``480``, ``312.5``)."""
    return _fixed(v).rstrip("0").rstrip(".")
