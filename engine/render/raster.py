"""PNG straight from a scene: its polygons painted onto a cairo image surface.

The SVG document is the canonical phenotype, but rasterising it means writing
every coordinate as text and parsing it again in Python (cairosvg), which costs
more than the geometry. Here the scene's rings go to cairo as one
``cairo_path_data_t`` array built with numpy (cairocffi's documented cffi
interface: ``cairocffi.ffi``, ``cairocffi.cairo``, ``Context._pointer``), one
``cairo_append_path`` per polygon, so no Python loop runs over vertices.

The painting is cairosvg's: the same viewBox transform (``xMidYMid meet``), the
same fill rules, caps and joins, cairo's default antialiasing; the two PNGs
agree pixel for pixel within antialiasing noise (tests/engine/test_raster.py).
"""

from __future__ import annotations

import io

import numpy as np

from engine.errors import CelticError

from .png import pixel_size
from .scene import PX_PER_CELL, Fill, Scene

__all__ = ["scene_png"]

# cairo_path_data_type_t
_MOVE_TO, _LINE_TO, _CLOSE_PATH = 0, 1, 3


def scene_png(scene: Scene, size: int) -> bytes:
    """The scene as PNG bytes, ``size`` pixels on its longer side.

    Raises:
        CelticError: if ``size`` is not an int in ``1..MAX_PNG_SIDE``, or a colour
            is not ``#rrggbb``.
    """
    import cairocffi as cairo  # here, not at import: commands that draw no PNG never load it

    vx, vy, vw, vh = scene.view
    width, height = pixel_size(vw * PX_PER_CELL, vh * PX_PER_CELL, size)
    surface = cairo.ImageSurface(cairo.FORMAT_ARGB32, width, height)
    ctx = cairo.Context(surface)
    scale = min(width / vw, height / vh)
    ctx.translate((width - vw * scale) / 2, (height - vh * scale) / 2)
    ctx.scale(scale, scale)
    ctx.translate(-vx, -vy)

    ctx.set_source_rgb(*_rgb(scene.background))
    ctx.rectangle(vx, vy, vw, vh)
    ctx.fill()

    rings = _ClosedRings(cairo, scene)
    for group in scene.groups:
        colour = _rgb(group.colour)
        for item in group.items:
            if isinstance(item, Fill):
                ctx.set_source_rgb(*(colour if item.colour is None else _rgb(item.colour)))
                ctx.set_fill_rule(cairo.FILL_RULE_EVEN_ODD if item.evenodd
                                  else cairo.FILL_RULE_WINDING)
                rings.append(ctx, item.first_ring, item.ring_count)
                ctx.fill()
            else:
                ctx.set_source_rgb(*_rgb(item.colour))
                ctx.set_line_width(item.width)
                ctx.set_line_cap(cairo.LINE_CAP_ROUND)
                ctx.set_line_join(cairo.LINE_JOIN_ROUND)
                _append(cairo, ctx, *_path_data(list(item.lines), closed=False))
                ctx.stroke()
    out = io.BytesIO()
    surface.write_to_png(out)
    surface.finish()
    return out.getvalue()


class _ClosedRings:
    """Every ring of the scene as one cairo path array; a polygon is a slice of it."""

    def __init__(self, cairo, scene: Scene) -> None:
        lengths = np.diff(scene.ring_offsets)
        self.data, self.entry_offsets = _path_data_of(scene.points, lengths, closed=True)
        self.cairo = cairo
        self.base = cairo.ffi.cast("cairo_path_data_t *", cairo.ffi.from_buffer(self.data))

    def append(self, ctx, first: int, count: int) -> None:
        start, stop = self.entry_offsets[first], self.entry_offsets[first + count]
        _append_pointer(self.cairo, ctx, self.base + start, stop - start)


def _path_data(lines: list[np.ndarray], *, closed: bool) -> tuple[np.ndarray, np.ndarray]:
    lengths = np.array([len(ln) for ln in lines], dtype=np.int64)
    points = np.concatenate(lines) if lines else np.zeros((0, 2))
    return _path_data_of(points, lengths, closed=closed)


def _path_data_of(points: np.ndarray, lengths: np.ndarray, *, closed: bool
                  ) -> tuple[np.ndarray, np.ndarray]:
    """``cairo_path_data_t`` entries (16 bytes each) for polylines concatenated in
    ``points`` with ``lengths``: per polyline a move-to, line-tos, and a close-path
    if ``closed``; each command is a header entry ``(type, length)`` followed by its
    point. Returns the (E, 2) float64 array and the (n + 1,) entry offsets."""
    entries = 2 * lengths + (1 if closed else 0)
    offsets = np.concatenate([[0], np.cumsum(entries)]).astype(np.int64)
    data = np.zeros((int(offsets[-1]), 2), dtype=np.float64)
    header = data.view(np.int32).reshape(-1, 4)  # (type, length, padding) per entry
    owner = np.repeat(np.arange(lengths.size), lengths)
    first_point = np.concatenate([[0], np.cumsum(lengths)])[:-1]
    j = np.arange(len(points)) - first_point[owner]  # index of a point in its polyline
    at = offsets[:-1][owner] + 2 * j
    header[at, 0] = np.where(j == 0, _MOVE_TO, _LINE_TO)
    header[at, 1] = 2
    data[at + 1] = points
    if closed:
        ends = offsets[1:] - 1
        header[ends, 0] = _CLOSE_PATH
        header[ends, 1] = 1
    return data, offsets


def _append(cairo, ctx, data: np.ndarray, offsets: np.ndarray) -> None:
    if len(data):
        pointer = cairo.ffi.cast("cairo_path_data_t *", cairo.ffi.from_buffer(data))
        _append_pointer(cairo, ctx, pointer, len(data))


def _append_pointer(cairo, ctx, pointer, num_data: int) -> None:
    path = cairo.ffi.new("cairo_path_t *")
    path.status = cairo.cairo.CAIRO_STATUS_SUCCESS
    path.data = pointer
    path.num_data = int(num_data)
    cairo.cairo.cairo_append_path(ctx._pointer, path)


def _rgb(colour: str) -> tuple[float, float, float]:
    if len(colour) != 7 or colour[0] != "#":
        raise CelticError(f"colours are #rrggbb, got {colour!r}")
    try:
        value = int(colour[1:], 16)
    except ValueError:
        raise CelticError(f"colours are #rrggbb, got {colour!r}") from None
    return ((value >> 16) / 255, ((value >> 8) & 0xFF) / 255, (value & 0xFF) / 255)
