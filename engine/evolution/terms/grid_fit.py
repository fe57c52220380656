"""Grid-fit terms (seed §2 and §5: curves fitted "in the grid" by their
proportions; docs/DESIGN.md §5).

* ``site_errors`` / ``endpoint_cost`` — a grid cord passes through the sites it
  visits at crossings, along the diagonal of its step: the position error (cells)
  and the heading error (radians) there. Cost: mean position error in cord widths
  plus mean heading error in units of 45°.
* ``clearance_cost`` — the centre line keeps ``reach`` = (w + outline + gap) / 2
  from every mirror line (breaks and the border), so the outlined band keeps half
  the gap on each side: max(0, 1 − d_min / reach).
* ``fill_cost`` — the share of the frame covered by the bands against a target
  share: |fill − target| / target.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import shapely
from shapely.geometry import LineString, MultiLineString, Polygon, box
from shapely.geometry.base import BaseGeometry

from engine.chain import CHAIN_VECTORS
from engine.curves.sampled import SampledCurve

__all__ = ["band_union", "clearance_cost", "endpoint_cost", "fill_cost", "mirror_segments",
           "site_errors"]


def site_errors(curves: Sequence, cords: Sequence) -> tuple[np.ndarray, np.ndarray]:
    """Position (cells) and heading (radians) errors of grid cords at their crossing sites.

    Args:
        curves: :class:`~engine.curves.assemble.CordCurve` per cord (``curve``, ``site_s``).
        cords: the traced :class:`~engine.tracer.Cord` s, same order.
    """
    pos, ang = [], []
    for cc, cord in zip(curves, cords, strict=True):
        at = np.flatnonzero(cord.crossing)
        if at.size == 0:
            continue
        s = cc.site_s[at]
        xy = cc.curve.point_at(s)
        pos.append(np.hypot(*(xy - cord.sites[at] / 2.0).T))
        c = cc.curve
        grid = np.append(c.s, c.length) if c.closed else c.s
        tx = np.append(c.tangent[:, 0], c.tangent[0, 0]) if c.closed else c.tangent[:, 0]
        ty = np.append(c.tangent[:, 1], c.tangent[0, 1]) if c.closed else c.tangent[:, 1]
        t = np.stack([np.interp(s, grid, tx), np.interp(s, grid, ty)], axis=-1)
        want = CHAIN_VECTORS[cord.chain[at]].astype(np.float64)
        cross = want[:, 0] * t[:, 1] - want[:, 1] * t[:, 0]
        dot = (want * t).sum(axis=1)
        ang.append(np.abs(np.arctan2(cross, dot)))
    if not pos:
        return np.zeros(0), np.zeros(0)
    return np.concatenate(pos), np.concatenate(ang)


def endpoint_cost(position_errors: np.ndarray, heading_errors: np.ndarray,
                  band_width: float) -> float:
    """Mean position error in band widths plus mean heading error in units of 45°."""
    if position_errors.size == 0:
        return 0.0
    return float(position_errors.mean() / band_width + heading_errors.mean() / (np.pi / 4))


def mirror_segments(width: int, height: int, breaks: Sequence[tuple[int, int, str]]
                    ) -> np.ndarray:
    """(M, 2, 2) mirror line segments (cells): each break's, then the border's four sides.

    A break ``'h'`` at site (X, Y) is the unit horizontal segment centred on (X/2, Y/2);
    ``'v'`` the vertical one.
    """
    segs = []
    for x, y, kind in breaks:
        cx, cy = x / 2.0, y / 2.0
        if kind == "h":
            segs.append(((cx - 0.5, cy), (cx + 0.5, cy)))
        else:
            segs.append(((cx, cy - 0.5), (cx, cy + 0.5)))
    p, q = float(width), float(height)
    segs += [((0, 0), (p, 0)), ((p, 0), (p, q)), ((p, q), (0, q)), ((0, q), (0, 0))]
    return np.asarray(segs, dtype=np.float64)


def clearance_cost(curves: Sequence[SampledCurve], segments: np.ndarray, reach: float) -> float:
    """max(0, 1 − d_min / reach): d_min the centre lines' closest approach to a mirror."""
    lines = [LineString(np.vstack([c.xy, c.xy[:1]]) if c.closed else c.xy)
             for c in curves if len(c) >= 2]
    if not lines or len(segments) == 0:
        return 0.0
    # GEOS finds the closest approach between the two sets of segments exactly.
    d = float(shapely.distance(MultiLineString(lines), MultiLineString(list(segments))))
    return max(0.0, 1.0 - d / reach)


def band_union(curves: Sequence[SampledCurve], band_width: float) -> BaseGeometry:
    """The union of the curves' bands (centre lines buffered by half the width)."""
    lines = []
    for c in curves:
        xy = np.vstack([c.xy, c.xy[:1]]) if c.closed else c.xy
        if len(xy) >= 2:
            lines.append(LineString(xy))
    if not lines:
        return Polygon()
    return shapely.union_all(shapely.buffer(lines, band_width / 2.0, quad_segs=4))


def fill_cost(curves: Sequence[SampledCurve], band_width: float,
              frame: tuple[float, float, float, float], target: float, *,
              bands: BaseGeometry | None = None) -> float:
    """|fill − target| / target: fill the share of the frame (x0, y0, x1, y1) in bands.

    ``bands``: :func:`band_union` of the curves, when the caller has made it already.
    """
    area = (frame[2] - frame[0]) * (frame[3] - frame[1])
    if area <= 0:
        return 0.0
    if bands is None:
        bands = band_union(curves, band_width)
    covered = bands.intersection(box(*frame)).area
    return abs(covered / area - target) / target
