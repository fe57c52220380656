"""PNG of a plain design at a few pixels per cell, stroked from the centre lines.

When a cell is only a few pixels wide — a 200 × 200 design at 1024 px has 5 —
the outline and the gap are fractions of a pixel, and building every visible
run as a polygon (cut ends searched against the over-cord, fills refined inside
their outlines, thinning) costs tens of times what the picture can show: the
scene path takes about 25 s there. This painter draws the same picture from the
centre lines in a handful of cairo strokes, the way knotwork is inked:

1. every cord's centre line stroked in the outline colour at ``w + o`` and then
   in its palette colour at ``w − o`` (round joins);
2. at every crossing, the over-strand's stretch across the under one: first a
   *halo* in the background colour, ``w + o + 2·gap`` wide and just long enough
   to cover the under band, which cuts the under-strand at the gap's distance
   from the over-strand's outline, exactly where the polygon renderer cuts it;
   then the stretch stroked again, outline colour then fill colour, each a
   little longer than the last (so the end of every stroke lands on paint of
   its own colour, leaving no seam), butt-capped; between the two, the rims
   across the under-strand's cut ends, an outline's width inside the gap.

All crossings' halos, outlines and fills are three strokes of one path each
(per colour for the fills): the stretches of different crossings never overlap
at the scales where this painter is used (crossings are √2/2 apart), so the
order within a stroke does not matter.

It applies to plain, rounded styles only (:func:`applies`): hand-drawn widths,
depth cues, sleeves and pointed tips vary the band along the cord and need the
polygons. The centre lines are sampled about a pixel apart
(:func:`sample_spacing`), not at the document's 0.02 cell.
tests/engine/test_coarse.py holds it to the polygon renderer's picture within
antialiasing, at the scales where it is used.
"""

from __future__ import annotations

import io
from collections.abc import Sequence

import numpy as np

from .pieces import CordInput
from .png import MAX_PNG_SIDE, pixel_size
from .raster import _append, _path_data, _path_data_of, _rgb
from .scene import PX_PER_CELL
from .style import RenderStyle

__all__ = ["MAX_PX_PER_CELL", "applies", "coarse_png", "px_per_cell", "sample_spacing"]

#: Largest pixels per cell at which a plain design's PNG is stroked, not built
#: from run polygons: an outline of the default 0.04 cell is half a pixel, and the
#: two pictures differ by antialiasing (tests/engine/test_coarse.py) — a 100 × 100
#: design at 1024 px (10 px per cell) is stroked.
MAX_PX_PER_CELL = 12.0
#: Samples of each crossing's over-stretch (its curve may bend near a mirror).
_STRETCH_SAMPLES = 7


def px_per_cell(bounds: tuple[float, float, float, float], margin: float, size: int) -> float:
    """Pixels per cell of a PNG ``size`` pixels on its longer side."""
    x0, y0, x1, y1 = bounds
    return size / max(x1 - x0 + 2 * margin, y1 - y0 + 2 * margin)


def applies(style: RenderStyle, bounds: tuple[float, float, float, float], size: int) -> bool:
    """Whether :func:`coarse_png` paints this picture: a plain, rounded style at
    most :data:`MAX_PX_PER_CELL` pixels per cell, at a size the PNG allows (others
    go to the scene's painter, which refuses them naming the limit)."""
    if not (isinstance(size, int) and not isinstance(size, bool) and 1 <= size <= MAX_PNG_SIDE):
        return False
    plain = style.artifacts is None and style.depth is None and style.sleeves is None
    return (plain and style.corner == "rounded"
            and px_per_cell(bounds, style.margin, size) <= MAX_PX_PER_CELL)


def sample_spacing(bounds: tuple[float, float, float, float], margin: float, size: int) -> float:
    """The centre lines' sample spacing for a coarse PNG: about a pixel (a chord of
    a pixel on the tightest curve, κ ≤ 2/w, is off by a few hundredths of one)."""
    return min(0.25, 1.0 / px_per_cell(bounds, margin, size))


def coarse_png(cords: Sequence[CordInput], style: RenderStyle,
               bounds: tuple[float, float, float, float], size: int) -> bytes:
    """The picture of ``cords`` (closed or open) in ``bounds`` as PNG bytes, ``size``
    pixels on its longer side, in the document's frame (the scene's view)."""
    import cairocffi as cairo  # here, not at import: commands that draw no PNG never load it

    surface, ctx, scale = _canvas(cairo, style, bounds, size)
    colours = [style.colour_of(i) for i in range(len(cords))]
    _paint_cords(cairo, ctx, cords, style, colours)
    _paint_over_stretches(cairo, ctx, cords, style, colours, scale)
    out = io.BytesIO()
    surface.write_to_png(out)
    surface.finish()
    return out.getvalue()


def _canvas(cairo, style: RenderStyle, bounds: tuple[float, float, float, float], size: int):
    """``(surface, context, scale)``: the picture's surface, its background painted, and
    a context in the document's frame (cairosvg's view transform), ``scale`` pixels per
    cell."""
    x0, y0, x1, y1 = (float(v) for v in bounds)
    m = style.margin
    vx, vy, vw, vh = x0 - m, -(y1 + m), x1 - x0 + 2 * m, y1 - y0 + 2 * m
    width, height = pixel_size(vw * PX_PER_CELL, vh * PX_PER_CELL, size)
    surface = cairo.ImageSurface(cairo.FORMAT_ARGB32, width, height)
    ctx = cairo.Context(surface)
    scale = min(width / vw, height / vh)
    ctx.translate((width - vw * scale) / 2, (height - vh * scale) / 2)
    ctx.scale(scale, scale)
    ctx.translate(-vx, -vy)
    ctx.set_source_rgb(*_rgb(style.background))
    ctx.rectangle(vx, vy, vw, vh)
    ctx.fill()
    ctx.set_line_join(cairo.LINE_JOIN_ROUND)
    return surface, ctx, scale


def _paint_cords(cairo, ctx, cords: Sequence[CordInput], style: RenderStyle,
                 colours: list[str]) -> None:
    """Every cord whole, closed ones first: its outline, then its fill on top."""
    w, ow = style.cord_width, style.outline_width
    ctx.set_line_cap(cairo.LINE_CAP_ROUND)  # the ends of open cords
    for closed in (True, False):
        mine = [i for i, c in enumerate(cords) if c.curve.closed == closed]
        lines = [_document(cords[i].curve.xy) for i in mine]
        if ow > 0:  # an outline of no width would still darken the fill's fringe
            _stroke(cairo, ctx, lines, style.outline, w + ow, closed)
        _stroke_by_colour(cairo, ctx, lines, [colours[i] for i in mine], w - ow, closed)


def _paint_over_stretches(cairo, ctx, cords: Sequence[CordInput], style: RenderStyle,
                          colours: list[str], scale: float) -> None:
    """The over-stretches: a halo covering the under band, then outline and fill,
    each longer by ``step`` at both ends (about a pixel, within the room before
    the cord's next crossing, √2/2 on)."""
    w, ow, gap = style.cord_width, style.outline_width, style.gap
    halo = w + ow + gap
    room = np.sqrt(0.5) - (w + ow) / 2 - gap - halo / 2
    step = max(0.0, min(1.0 / scale, room / 2))
    ctx.set_line_cap(cairo.LINE_CAP_BUTT)
    over = [(i, s) for i, c in enumerate(cords) for s in c.crossing_s[c.above].tolist()]
    if not over:
        return
    owner = np.array([i for i, _ in over])
    at = np.array([s for _, s in over])
    _stroke(cairo, ctx, _stretches(cords, owner, at, halo), style.background,
            w + ow + 2 * gap)
    if ow > 0 and gap > 0:  # the rims across the under-strand's two cut ends
        rim = (w + ow) / 2 + gap + ow / 2
        across = _stretches(cords, owner, at, w + ow)
        _stroke(cairo, ctx, np.concatenate([_offset(across, rim), _offset(across, -rim)]),
                style.outline, ow)
    for length, colour, line_width in ((halo + 2 * step, style.outline, w + ow),
                                       (halo + 4 * step, None, w - ow)):
        stretches = _stretches(cords, owner, at, length)
        if colour is None:
            _stroke_by_colour(cairo, ctx, stretches, [colours[i] for i in owner.tolist()],
                              line_width)
        elif ow > 0:
            _stroke(cairo, ctx, stretches, colour, line_width)


def _document(xy: np.ndarray) -> np.ndarray:
    """Cell coordinates (y up) in the document's frame (y down)."""
    return xy * np.array([1.0, -1.0])


def _stretches(cords: Sequence[CordInput], owner: np.ndarray, at: np.ndarray,
               length: float) -> np.ndarray:
    """(n, S, 2): the centre line over ``at ± length/2`` on each crossing's over cord."""
    t = np.linspace(-length / 2, length / 2, _STRETCH_SAMPLES)
    out = np.empty((owner.size, t.size, 2))
    for i in np.unique(owner).tolist():
        rows = np.flatnonzero(owner == i)
        curve = cords[i].curve
        s = at[rows][:, None] + t[None, :]
        if curve.closed:
            grid = np.append(curve.s, curve.length)
            xs = np.append(curve.xy[:, 0], curve.xy[0, 0])
            ys = np.append(curve.xy[:, 1], curve.xy[0, 1])
            s = np.mod(s, curve.length)
        else:
            grid, xs, ys = curve.s, curve.xy[:, 0], curve.xy[:, 1]
            s = np.clip(s, 0.0, curve.length)
        out[rows] = _document(np.stack([np.interp(s, grid, xs), np.interp(s, grid, ys)], axis=-1))
    return out


def _offset(lines: np.ndarray, d: float) -> np.ndarray:
    """(n, S, 2) polylines moved ``d`` along their left normals (per vertex)."""
    tangent = np.gradient(lines, axis=1)
    tangent /= np.maximum(np.linalg.norm(tangent, axis=2, keepdims=True), 1e-12)
    return lines + d * np.stack([-tangent[..., 1], tangent[..., 0]], axis=-1)


def _stroke(cairo, ctx, lines: list[np.ndarray] | np.ndarray, colour: str, line_width: float,
            closed: bool = False) -> None:
    """Stroke polylines: a list of (k, 2) arrays, or an (n, S, 2) array of them."""
    if line_width <= 0 or len(lines) == 0:
        return
    ctx.set_source_rgb(*_rgb(colour))
    ctx.set_line_width(line_width)
    if isinstance(lines, np.ndarray):
        n, k = lines.shape[:2]
        data = _path_data_of(lines.reshape(-1, 2), np.full(n, k), closed=closed)
    else:
        data = _path_data(lines, closed=closed)
    _append(cairo, ctx, *data)
    ctx.stroke()


def _stroke_by_colour(cairo, ctx, lines: list[np.ndarray] | np.ndarray, colours: list[str],
                      line_width: float, closed: bool = False) -> None:
    names = np.array(colours, dtype=object)
    for colour in dict.fromkeys(colours):
        mine = np.flatnonzero(names == colour)
        part = lines[mine] if isinstance(lines, np.ndarray) else [lines[i] for i in mine]
        _stroke(cairo, ctx, part, colour, line_width, closed)
