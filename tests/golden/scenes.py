"""Synthetic render input built without the tracer or the curve fitter.

Curves are sampled from closed forms; crossings are placed analytically. Used
by the render tests, the golden references and for looking at pictures.
"""

from __future__ import annotations

import numpy as np

from engine.curves.sampled import SampledCurve
from engine.render import CordInput

__all__ = [
    "circle",
    "crossing_lines_scene",
    "figure_eight_scene",
    "lemniscate",
    "polyline_curve",
    "sampled_from_xy",
    "two_circles_scene",
]


def circle(
    centre: tuple[float, float], radius: float, n: int = 400, phase: float = 0.0
) -> SampledCurve:
    """Anticlockwise circle starting at angle ``phase``; s = radius·(angle − phase)."""
    t = phase + np.arange(n) * (2 * np.pi / n)
    xy = np.asarray(centre) + radius * np.stack([np.cos(t), np.sin(t)], axis=-1)
    tangent = np.stack([-np.sin(t), np.cos(t)], axis=-1)
    s = radius * (t - phase)
    return SampledCurve(s, xy, tangent, np.full(n, 1 / radius), True, 2 * np.pi * radius)


def sampled_from_xy(xy: np.ndarray, closed: bool) -> SampledCurve:
    """A smooth curve from dense points: chord-length s, finite-difference T and κ."""
    xy = np.asarray(xy, dtype=np.float64)
    nxt = np.roll(xy, -1, axis=0) if closed else np.vstack([xy[1:], 2 * xy[-1:] - xy[-2:-1]])
    prv = np.roll(xy, 1, axis=0) if closed else np.vstack([2 * xy[:1] - xy[1:2], xy[:-1]])
    seg = np.linalg.norm(np.diff(np.vstack([xy, xy[:1]]) if closed else xy, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)[: len(xy) - 1]])
    length = float(seg.sum())
    d = nxt - prv
    tangent = d / np.linalg.norm(d, axis=1, keepdims=True)
    theta = np.unwrap(np.arctan2(tangent[:, 1], tangent[:, 0]))
    kappa = np.gradient(theta, s) if not closed else _periodic_gradient(theta, s, length)
    return SampledCurve(s, xy, tangent, kappa, closed, length)


def _periodic_gradient(theta: np.ndarray, s: np.ndarray, length: float) -> np.ndarray:
    turn = theta[-1] - theta[0] + (theta[1] - theta[0])  # total turning, approximately
    total = 2 * np.pi * np.round(turn / (2 * np.pi))
    th = np.concatenate([[theta[-1] - total], theta, [theta[0] + total]])
    ss = np.concatenate([[s[-1] - length], s, [s[0] + length]])
    return (th[2:] - th[:-2]) / (ss[2:] - ss[:-2])


def polyline_curve(
    points: list[tuple[float, float]], step: float = 0.02, closed: bool = False
) -> SampledCurve:
    """A polyline sampled every ~``step``, with a kink at every inner vertex.

    Closed: the last point joins the first and every vertex is a kink; the
    curve starts halfway along the first side so no kink straddles the seam.
    """
    pts = np.asarray(points, dtype=np.float64)
    if closed:
        pts = np.vstack([(pts[0] + pts[1]) / 2, pts[1:], pts[:1], (pts[0] + pts[1]) / 2])
    s_all, xy_all, t_all, kinks, s0 = [], [], [], [], 0.0
    for k in range(len(pts) - 1):
        p, q = pts[k], pts[k + 1]
        seg = float(np.linalg.norm(q - p))
        n = max(2, int(np.ceil(seg / step)) + 1)
        f = np.linspace(0.0, 1.0, n)
        if k:
            kinks.append(len(s_all) - 1)  # previous side's last sample; this side's first follows
        s_all.extend(s0 + f * seg)
        xy_all.extend(p + f[:, None] * (q - p))
        t_all.extend([(q - p) / seg] * n)
        s0 += seg
    s, xy, tangent = np.asarray(s_all), np.asarray(xy_all), np.asarray(t_all)
    if closed:  # drop the repeated start
        s, xy, tangent = s[:-1], xy[:-1], tangent[:-1]
    return SampledCurve(s, xy, tangent, np.zeros(len(s)), closed, s0, tuple(kinks))


def lemniscate(centre: tuple[float, float], a: float, n: int = 1200) -> SampledCurve:
    """Bernoulli's lemniscate (a figure-eight crossing itself at right angles), resampled evenly."""
    t = np.linspace(0.0, 2 * np.pi, 20 * n, endpoint=False)
    den = 1 + np.sin(t) ** 2
    dense = np.stack([a * np.cos(t) / den, a * np.sin(t) * np.cos(t) / den], axis=-1)
    seg = np.linalg.norm(np.diff(np.vstack([dense, dense[:1]]), axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    even = np.linspace(0.0, cum[-1], n, endpoint=False)
    closed_dense = np.vstack([dense, dense[:1]])
    xy = np.stack([np.interp(even, cum, closed_dense[:, i]) for i in range(2)], axis=-1)
    return sampled_from_xy(xy + np.asarray(centre), closed=True)


def crossing_lines_scene() -> tuple[list[CordInput], tuple[float, float, float, float]]:
    """A horizontal cord (below) and a vertical cord (above) crossing at (2, 2)."""
    n = 401
    horizontal = sampled_from_xy(np.stack([np.linspace(0, 4, n), np.full(n, 2.0)], -1), False)
    vertical = sampled_from_xy(np.stack([np.full(n, 2.0), np.linspace(0, 4, n)], -1), False)
    cords = [
        CordInput(horizontal, np.array([2.0]), np.array([False])),
        CordInput(vertical, np.array([2.0]), np.array([True])),
    ]
    return cords, (0, 0, 4, 4)


def two_circles_scene() -> tuple[list[CordInput], tuple[float, float, float, float]]:
    """Two circles of radius 1 crossing twice at right angles (d = √2 r)."""
    r, d = 1.0, np.sqrt(2.0)
    ca, cb = (1.5, 1.5), (1.5 + d, 1.5)
    a, b = circle(ca, r), circle(cb, r, phase=np.pi)
    # Circle A meets B at angles ±45° from its centre; B at 180° ± 45° (start phase π).
    sa = np.array([np.pi / 4, 7 * np.pi / 4]) * r
    sb = np.array([np.pi / 4, 7 * np.pi / 4]) * r
    cords = [
        CordInput(a, sa, np.array([True, False])),
        CordInput(b, sb, np.array([True, False])),
    ]
    return cords, (0.0, 0.0, 3.0 + d, 3.0)


def figure_eight_scene() -> tuple[list[CordInput], tuple[float, float, float, float]]:
    """One closed figure-eight cord crossing itself once (under on its second pass)."""
    a = 2.0
    curve = lemniscate((2.5, 1.0), a)
    # The self-crossing is at the centre, passed at a quarter and three quarters of the way.
    quarter = curve.length / 4
    cord = CordInput(curve, np.array([quarter, 3 * quarter]), np.array([True, False]))
    return [cord], (0.0, 0.0, 5.0, 2.0)
