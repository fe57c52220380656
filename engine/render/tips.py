"""Pointed tips: the outer edge of a band sharpened to a point (Bain's pointed style).

The centre line of a pointed-style cord stays G2 (its tip apexes are rounded,
only further from the mirror); the point is a property of the band's outline.
Near each tip the outer edge of the outline band is replaced by the two lines
from the tip point tangent to that edge — the edge's convex hull with the
point — so the outer line comes to a point. Every other edge is sharpened
between the *same* arc lengths, along the same two lines moved inwards (Bain's
construction): the fill's outer edge by the difference of the half-widths, so
the outline rim keeps its width along both sides of the point; each band's
inner edge by that plus the band's own width, so the band keeps its width into
the point and its inner line comes to a point as well.
"""

from __future__ import annotations

import numpy as np

from engine.curves.sampled import SampledCurve
from engine.curves.tips import Tips

from .inflate import Band, Edge

__all__ = ["TIP_REACH", "sharpen_tips"]

#: Arc length on either side of a tip searched for the tangent points (cells);
#: less than the distance from a tip's apex to its neighbouring crossings.
TIP_REACH = 0.45


def sharpen_tips(
    curve: SampledCurve, tips: Tips, bands: list[Band], widths: list[float]
) -> list[Band]:
    """Sharpen the outer edges of nested bands of one cord at its tips.

    Args:
        curve: the cord's centre line.
        tips: its tips.
        bands: bands of the same curve from the widest (the outline, whose edge
            reaches ``tips.point``) to the narrowest.
        widths: the bands' widths, in the same order.

    Returns:
        The bands with the outer edge of each replaced near every tip.
    """
    if len(tips) == 0 or not bands:
        return bands
    out = [dict(left=b.left, right=b.right) for b in bands]
    for s_tip, point, normal in zip(tips.s, tips.point, tips.normal, strict=True):
        n_curve = curve.normal[_nearest(curve, s_tip)]
        side = "left" if float(n_curve @ normal) < 0 else "right"  # the edge facing the mirror
        widest = out[0][side]
        found = _tangent_params(widest, s_tip, point, normal, curve.length, curve.closed)
        if found is None:
            continue
        u1, u2 = found
        p1 = _point_at(widest, u1, curve.length, curve.closed)
        p2 = _point_at(widest, u2, curve.length, curve.closed)
        other = "right" if side == "left" else "left"
        out[0][side] = _replace(widest, s_tip, u1, u2, point, curve.length, curve.closed)
        for n, (layer, width) in enumerate(zip(out, widths, strict=True)):
            # Bain's construction: both sides of every band follow the outline's two
            # tangent lines, the side facing the mirror moved in by the difference of
            # the half-widths, the other side by that plus the band's own width — so
            # each band keeps its width into the point and its inner line comes to a
            # point too (the inner line used to stay round: flat, and the band ~30 %
            # wider there).
            for edge_side, inset in ((side, (widths[0] - width) / 2),
                                     (other, (widths[0] + width) / 2)):
                if n == 0 and edge_side == side:
                    continue  # the outline's own tangents, replaced above
                apex = _inset_point(point, p1, p2, normal, inset)
                if apex is not None:
                    layer[edge_side] = _replace(layer[edge_side], s_tip, u1, u2, apex,
                                                curve.length, curve.closed)
    return [
        Band(o["left"], o["right"], b.closed, b.length) for o, b in zip(out, bands, strict=True)
    ]


def _nearest(curve: SampledCurve, s: float) -> int:
    return int(np.argmin(np.abs(curve.s - s)))


def _relative(u: np.ndarray, s0: float, length: float, closed: bool) -> np.ndarray:
    """Arc lengths relative to ``s0``, wrapped into [−length/2, length/2) when closed."""
    rel = u - s0
    return (rel + length / 2) % length - length / 2 if closed else rel


def _tangent_params(
    edge: Edge, s_tip: float, point: np.ndarray, normal: np.ndarray, length: float, closed: bool
) -> tuple[float, float] | None:
    """Centre-line arc lengths of the two tangent points from ``point`` to ``edge``
    (None where the edge near the tip does not reach both sides of it)."""
    rel = _relative(edge.u, s_tip, length, closed)
    near = np.abs(rel) <= TIP_REACH
    if not near.any():
        return None
    v = edge.xy[near] - point
    along = v @ normal
    across = v[:, 0] * normal[1] - v[:, 1] * normal[0]
    angle = np.arctan2(across, along)  # signed angle of each edge point seen from the tip
    r = rel[near]
    before, after = r < 0, r > 0
    if not before.any() or not after.any():
        return None
    # The tangent points subtend the widest angle on each side of the apex.
    side_sign = np.sign(np.median(angle[before]))
    i1 = np.argmax(side_sign * np.where(before, angle, -np.inf * side_sign))
    i2 = np.argmax(-side_sign * np.where(after, angle, np.inf * side_sign))
    return float(s_tip + r[i1]), float(s_tip + r[i2])


def _point_at(edge: Edge, u: float, length: float, closed: bool) -> np.ndarray:
    uu, xy = edge.u, edge.xy
    if closed:
        uu = np.concatenate([uu - length, uu, uu + length])
        xy = np.vstack([xy, xy, xy])
    return np.array([np.interp(u, uu, xy[:, 0]), np.interp(u, uu, xy[:, 1])])


def _inset_point(
    point: np.ndarray, p1: np.ndarray, p2: np.ndarray, normal: np.ndarray, inset: float
) -> np.ndarray | None:
    """Where the sides ``point``→``p1`` and ``point``→``p2`` meet once both are moved
    ``inset`` inwards (towards the cord, the side ``normal`` points to)."""
    lines = []
    for p in (p1, p2):
        e = p - point
        e = e / np.linalg.norm(e)
        m = np.array([-e[1], e[0]])
        if m @ normal < 0:
            m = -m
        lines.append((point + inset * m, e))
    (a, e1), (b, e2) = lines
    det = e1[0] * (-e2[1]) - e1[1] * (-e2[0])
    if abs(det) < 1e-12:
        return None
    t = ((b - a)[0] * (-e2[1]) - (b - a)[1] * (-e2[0])) / det
    return a + t * e1


def _replace(
    edge: Edge, s_tip: float, u1: float, u2: float, apex: np.ndarray, length: float, closed: bool
) -> Edge:
    """The edge with its points strictly between ``u1`` and ``u2`` replaced by ``apex``."""
    rel = _relative(edge.u, s_tip, length, closed)
    inside = (rel > u1 - s_tip) & (rel < u2 - s_tip)
    keep_u, keep_xy = edge.u[~inside], edge.xy[~inside]
    tip_u = s_tip % length if closed else s_tip
    at = int(np.searchsorted(keep_u, tip_u))
    return Edge(np.insert(keep_u, at, tip_u), np.insert(keep_xy, at, apex, axis=0))
