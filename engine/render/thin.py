"""Thinning polylines for output: drop vertices while staying within a tolerance.

The one tolerance, :data:`SIMPLIFY_TOLERANCE`, and the two ways of meeting it:

* :func:`simplify` / :func:`simplify_many` — sampled curves (dense, smooth but for
  their kinks): vertices kept by the arc's own measure of bending, every corner
  kept, numpy only. The knotwork scene (:mod:`engine.render.scene`) draws with it,
  and both of its writers (:mod:`engine.render.svg` and :mod:`engine.render.raster`)
  draw the thinned polylines, so the SVG and the PNG show the same polygons.
* :func:`simplify_line` / :func:`simplify_region` — Douglas–Peucker (shapely), for
  what compositions draw: lines and the (multi)polygons shapely's own operations
  (halos, cut lines, differences) leave.

They are two because each family's documents are written with its own (byte for
byte: goldens, content hashes); drawing compositions with the arc measure would
change every composition document.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from .lookup import ranges

if TYPE_CHECKING:
    from shapely.geometry.base import BaseGeometry

__all__ = ["SIMPLIFY_TOLERANCE", "simplify", "simplify_line", "simplify_many",
           "simplify_region"]

#: Largest departure (cell units) of a written polyline from the sampled one:
#: 0.05 px at 200 px per cell.
SIMPLIFY_TOLERANCE = 2.5e-4
_SHARP = 0.3  # radians: a vertex turning more than this is a corner, always kept


def _turns(seg: np.ndarray) -> np.ndarray:
    """The unsigned turn (radians, 0..π) between consecutive segments: one arctan2 of
    the cross and dot products, a third of the cost of differencing headings."""
    a, b = seg[:-1], seg[1:]
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    dot = a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1]
    return np.arctan2(np.abs(cross), dot)


def simplify(xy: np.ndarray, tol: float = SIMPLIFY_TOLERANCE) -> np.ndarray:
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
    length = np.hypot(seg[:, 0], seg[:, 1])
    if len(xy) <= 2:
        return xy
    turn = _turns(seg)  # at vertices 1..n-2
    measure = np.cumsum(np.sqrt(turn * (length[:-1] + length[1:]) / 2))
    bucket = np.floor(measure / np.sqrt(8 * tol))
    keep = np.ones(len(xy), dtype=bool)
    keep[1:-1] = (np.diff(np.concatenate([[0.0], bucket])) > 0) | (turn > _SHARP)
    return xy[keep]


def simplify_many(
    parts: Sequence[np.ndarray], tol: float = SIMPLIFY_TOLERANCE
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`simplify` of every polyline in ``parts``, computed on all at once.

    Elementwise the same arithmetic; each polyline's running measure is summed
    on its own, in order (rows of equal length accumulated together), so the
    kept vertices are those :func:`simplify` keeps.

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
    same[1:] = (xy[1:, 0] == xy[:-1, 0]) & (xy[1:, 1] == xy[:-1, 1])
    dropped = same & ~first & (lengths > 2)[owner]
    if dropped.any():  # rare: copy only then
        xy, owner = xy[~dropped], owner[~dropped]
        lengths = np.bincount(owner, minlength=lengths.size)
        starts = np.cumsum(lengths) - lengths
    keep = np.ones(len(xy), dtype=bool)
    thin = np.flatnonzero(lengths > 2)
    if thin.size:
        every = thin.size == lengths.size
        sel = slice(None) if every else ranges(starts[thin], lengths[thin])
        sub = xy[sel]
        seg = np.diff(sub, axis=0)  # segments across polylines are never used
        length = np.hypot(seg[:, 0], seg[:, 1])
        turn = _turns(seg)  # turn[g - 1]: at vertex g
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
    kept_before = np.concatenate([[0], np.cumsum(keep)])  # vertices kept before each index
    offsets = kept_before[np.append(starts, len(xy))]
    return xy[keep], offsets


def simplify_line(xy: np.ndarray, closed: bool,
                  tol: float = SIMPLIFY_TOLERANCE) -> np.ndarray:
    """``xy`` (a closed line's last point joining its first) thinned by Douglas–Peucker
    to within ``tol``, self-intersections allowed (the line is stroked, not filled)."""
    if len(xy) < 3:
        return np.asarray(xy)
    import shapely  # here, not at import: the knotwork renderer never needs it

    line = shapely.LineString(np.vstack([xy, xy[:1]]) if closed else xy)
    out = np.asarray(shapely.simplify(line, tol, preserve_topology=False).coords)
    return out[:-1] if closed and len(out) > 3 else out


def simplify_region(geom: BaseGeometry, tol: float = SIMPLIFY_TOLERANCE) -> BaseGeometry:
    """A (multi)polygon thinned by Douglas–Peucker to within ``tol``, its topology kept
    (rings neither cross nor vanish, so the even-odd fill stays the region)."""
    import shapely

    return shapely.simplify(geom, tol)
