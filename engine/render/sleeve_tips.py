"""Sleeve lines at pointed tips: Bain's construction applied to the lines inside.

Near a pointed tip the band is no longer the parallel curve of its (rounded)
centre line: between the arc lengths ``u1 < s_tip < u2`` of the outline's
tangent points, every edge is two straight legs meeting at a point
(:mod:`engine.render.tips`), the edge at signed offset ``e`` from the centre
(positive towards the mirror) along the outline's two tangent lines moved in by
``h − e``, ``h`` the outline's half-width. A sleeve line drawn at offset ``e``
along the round centre line would cross the band's inner edge there (a double
line ran into the inner point's outline). So every sleeve point inside a tip
zone is moved onto the legs of its own offset: a point at ``σ`` between ``u1``
and ``s_tip`` goes the same share of the way from ``c(u1) + e·N(u1)`` to that
offset's apex (likewise on the far leg), and a line crossing the apex gets the
apex as a vertex, so it comes to a point with the band. A mark (a rigid glyph)
keeps its shape: it is set in the frame of the leg its centre lies on, at the
leg's point for its centre. The sleeves' layout keeps every mark on one leg
(:func:`engine.elements.sleeve.sleeve_lines` cuts its portions at the tips).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.curves.sampled import SampledCurve, rotate_left
from engine.curves.tips import Tips
from engine.elements.frame import curve_frame

from .inflate import inflate
from .tips import _inset_point, _nearest, _relative, _tangent_params

__all__ = ["TipZone", "sharpen_lines", "tip_zones"]


@dataclass(frozen=True)
class TipZone:
    """One tip as its band is sharpened: the zone ``(u1, u2)`` around ``s_tip``,
    the outline's point, its apex moved in by one cell (``unit``: the apex for an
    inset i is ``point + i·(unit − point)``), and the side facing the mirror
    (+1: the normal's side)."""

    s_tip: float
    u1: float
    u2: float
    point: np.ndarray
    unit: np.ndarray
    half: float
    side: float


def tip_zones(curve: SampledCurve, tips: Tips, outline: float | np.ndarray) -> list[TipZone]:
    """The tip zones of a cord whose widest band (the outline) is ``outline`` wide
    (a float or one value per sample), found as :func:`engine.render.tips.sharpen_tips`
    finds them."""
    if len(tips) == 0:
        return []
    band = inflate(curve, outline)
    widths = np.broadcast_to(np.asarray(outline, dtype=np.float64), curve.s.shape)
    out = []
    for s_tip, point, normal in zip(tips.s.tolist(), tips.point, tips.normal, strict=True):
        facing = float(curve.normal[_nearest(curve, s_tip)] @ normal) < 0
        edge = band.left if facing else band.right
        found = _tangent_params(edge, s_tip, point, normal, curve.length, curve.closed)
        if found is None:
            continue
        u1, u2 = found
        p1, p2 = (curve_frame(curve, np.array([u]))[0][0] for u in (u1, u2))
        half = float(np.interp(s_tip, curve.s, widths)) / 2
        side = 1.0 if facing else -1.0
        # The tangent points on the outline's edge, where the legs start.
        p1 = p1 + side * half * curve_frame(curve, np.array([u1]))[2][0]
        p2 = p2 + side * half * curve_frame(curve, np.array([u2]))[2][0]
        unit = _inset_point(point, p1, p2, normal, 1.0)
        if unit is None:
            continue
        out.append(TipZone(float(s_tip), float(u1), float(u2), np.asarray(point), unit,
                           half, side))
    return out


def _apex(zone: TipZone, e: np.ndarray) -> np.ndarray:
    """(k, 2) the apex of the legs at offsets ``e`` (k,)."""
    inset = zone.half - e
    return zone.point + inset[:, None] * (zone.unit - zone.point)[None]


def _on_legs(curve: SampledCurve, zone: TipZone, sigma: np.ndarray,
             e: np.ndarray) -> np.ndarray:
    """Where points at centre arc lengths ``sigma`` (relative to the tip, inside the
    zone) and offsets ``e`` lie on the legs."""
    first = sigma <= zone.s_tip
    start = np.where(first, zone.u1, zone.u2)
    p, _, n = curve_frame(curve, start)
    foot = p + (zone.side * e)[:, None] * n
    t = np.abs(sigma - zone.s_tip) / np.where(first, zone.s_tip - zone.u1, zone.u2 - zone.s_tip)
    apex = _apex(zone, e)
    return apex + t[:, None] * (foot - apex)


def sharpen_lines(
    curve: SampledCurve,
    zones: list[TipZone],
    xy: np.ndarray,
    sigma: np.ndarray,
    centre: float | None,
) -> tuple[np.ndarray, np.ndarray]:
    """A placed line's points ``xy`` (σ ``sigma``) moved onto the tips' legs.

    ``centre``: the σ of the line's mark (a rigid glyph, moved whole), or None for
    a line following the cord (moved point by point, each tip's apex inserted).
    Returns the new points and their σ.
    """
    for zone in zones:
        length, closed = float(curve.length), bool(curve.closed)
        if centre is not None:
            rel = _relative(np.array([centre]), zone.s_tip, length, closed)[0]
            if not zone.u1 - zone.s_tip < rel < zone.u2 - zone.s_tip:
                continue
            at = np.array([zone.s_tip + rel])
            p, t, n = (v[0] for v in curve_frame(curve, at))
            a, b = (xy - p) @ t, (xy - p) @ n
            here = _on_legs(curve, zone, at, np.zeros(1))[0]
            first = rel <= 0
            ends = _on_legs(curve, zone, np.array([zone.u1 if first else zone.u2]),
                            np.zeros(1))[0]
            along = (here - ends) if first else (ends - here)
            norm = float(np.linalg.norm(along))
            if norm < 1e-12:
                continue
            t_leg = along / norm
            xy = here + a[:, None] * t_leg + b[:, None] * rotate_left(t_leg)
            continue
        rel = _relative(sigma, zone.s_tip, length, closed)
        inside = (rel > zone.u1 - zone.s_tip) & (rel < zone.u2 - zone.s_tip)
        if not inside.any():
            continue
        s_in = zone.s_tip + rel[inside]
        p, _, n = curve_frame(curve, s_in)
        e = zone.side * np.einsum("ij,ij->i", xy[inside] - p, n)
        moved = xy.copy()
        moved[inside] = _on_legs(curve, zone, s_in, e)
        # The apex as a vertex where the line passes it.
        k = np.flatnonzero(inside[:-1] & inside[1:] & (rel[:-1] < 0) & (rel[1:] > 0))
        if k.size:
            i = int(k[0])
            e_all = np.zeros(len(xy))
            e_all[inside] = e
            e_tip = np.interp(0.0, rel[i:i + 2], e_all[i:i + 2])
            moved = np.insert(moved, i + 1, _apex(zone, np.array([e_tip]))[0], axis=0)
            sigma = np.insert(sigma, i + 1, sigma[i] - rel[i])
        xy = moved
    return xy, sigma

