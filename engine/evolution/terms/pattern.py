"""Design terms: one cord, symmetry, coverage.

* ``single_cord_cost`` — cords beyond one (the seed's "eternity" of one
  unbroken line): n − 1.
* ``break_symmetry`` — the best Jaccard agreement of the break pattern with its
  image under the grid's symmetries (mirror left–right, mirror top–bottom, the
  half turn, and on square grids the quarter turn, which swaps mirror kinds);
  a plain grid is perfectly symmetric. Cost: 1 − best.
* ``shape_symmetry`` — for free curves: the mean distance (in band widths) from the
  curves' samples mirrored or turned about the centre of their bounds to the
  nearest original sample, for the best of the same symmetries.
* ``coverage`` — the share of the frame's unit cells that some band touches.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import shapely
from scipy.spatial import cKDTree
from shapely.geometry.base import BaseGeometry

from engine.curves.sampled import SampledCurve

from .grid_fit import band_union

__all__ = ["break_symmetry", "coverage", "shape_symmetry", "single_cord_cost"]


def single_cord_cost(cords: int) -> float:
    """n − 1 for n ≥ 1 cords (0 for one cord)."""
    return float(max(0, cords - 1))


def break_symmetry(width: int, height: int, breaks: Sequence[tuple[int, int, str]]) -> float:
    """1 − the best symmetry agreement of the breaks (0: perfectly symmetric)."""
    pattern = {(int(x), int(y), k) for x, y, k in breaks}
    if not pattern:
        return 0.0
    p2, q2 = 2 * width, 2 * height
    ops = [
        lambda x, y, k: (p2 - x, y, k),
        lambda x, y, k: (x, q2 - y, k),
        lambda x, y, k: (p2 - x, q2 - y, k),
    ]
    if width == height:
        ops.append(lambda x, y, k: (y, p2 - x, "v" if k == "h" else "h"))
    best = 0.0
    for op in ops:
        image = {op(*b) for b in pattern}
        best = max(best, len(pattern & image) / len(pattern | image))
    return 1.0 - best


def shape_symmetry(curves: Sequence[SampledCurve], band_width: float) -> float:
    """Mean distance, in band widths, of the best mirror or half-turn image from the shape."""
    pts = np.vstack([c.xy for c in curves if len(c)])
    if len(pts) < 2:
        return 0.0
    centre = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    q = pts - centre
    tree = cKDTree(q)
    best = np.inf
    for m in (np.array([-1.0, 1.0]), np.array([1.0, -1.0]), np.array([-1.0, -1.0])):
        d, _ = tree.query(q * m)
        best = min(best, float(d.mean()))
    return best / band_width


def coverage(curves: Sequence[SampledCurve], band_width: float,
             frame: tuple[float, float, float, float], *,
             bands: BaseGeometry | None = None) -> float:
    """Share of the unit cells of the frame (x0, y0, x1, y1) that a band touches.

    ``bands``: :func:`~.grid_fit.band_union` of the curves, when the caller has made it already.
    """
    x0, y0, x1, y1 = frame
    xs = np.arange(np.floor(x0), np.ceil(x1))
    ys = np.arange(np.floor(y0), np.ceil(y1))
    if xs.size == 0 or ys.size == 0:
        return 1.0
    gx, gy = np.meshgrid(xs, ys)
    cells = shapely.box(gx.ravel(), gy.ravel(), gx.ravel() + 1.0, gy.ravel() + 1.0)
    union = band_union(curves, band_width) if bands is None else bands
    shapely.prepare(union)
    return float(np.mean(shapely.intersects(union, cells)))
