"""Inflation: a centre line becomes a band (docs/DESIGN.md §4, "Inflation").

The band's edges are the parallel curves ``c(s) ± ½·w(s)·N(s)``. Between
samples the curve is smooth and the offset of every sample is kept; at a kink
(a pointed tip, stored as two samples at one point with different tangents,
see :mod:`engine.curves.sampled`) each edge is joined by intersecting the two
offset tangent lines:

* on the **outer** side of the turn the intersection is the miter point and is
  inserted between the two offset samples;
* on the **inner** side the two offset arms (which may bend near a tip) are
  intersected as polylines: everything beyond their intersection point is
  dropped and the point inserted, so the inner edge has a clean corner and
  never crosses itself. Only where the arms do not meet within reach (a
  near-cusp) is the intersection of the offset tangent lines used instead,
  with the samples beyond the kink's bisector dropped.

An :class:`Edge` keeps, for every point, the centre-line arc length ``u`` it
belongs to, so a band can be cut at any arc length (:meth:`Band.slice`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from engine.curves.sampled import SampledCurve
from engine.errors import GeometryError

from .lookup import ranges

__all__ = ["MITER_LIMIT", "Band", "Edge", "inflate"]

#: Longest miter, in half-widths, before the outer corner is bevelled instead
#: (a 90° tip needs √2; only near-cusps exceed this).
MITER_LIMIT = 4.0

_SAME_POINT = 1e-9


@dataclass(frozen=True, eq=False)
class Edge:
    """One side of a band: points ``xy`` (K, 2) with centre-line arc lengths ``u`` (K,).

    ``u`` is non-decreasing; K differs from the centre line's sample count by
    the miter points inserted and the inner-corner samples dropped at kinks.
    """

    u: np.ndarray
    xy: np.ndarray


@dataclass(frozen=True, eq=False)
class Band:
    """An inflated cord: its ``left`` and ``right`` edges (left of the direction of travel)."""

    left: Edge
    right: Edge
    closed: bool
    length: float
    _unrolled: dict = field(default_factory=dict, init=False, repr=False)

    def slice(
        self, a: float, b: float, right: tuple[float, float] | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """The two edges between centre-line arc lengths ``a < b``.

        For a closed band the arc lengths may lie outside ``[0, length]`` (the
        band is unrolled periodically) as long as ``b - a <= 2·length``; for an
        open band they are clipped to ``[0, length]``.

        Args:
            a, b: the interval of the left edge (and of the right edge unless
                ``right`` is given).
            right: a different ``(a, b)`` for the right edge (slanted cut ends).

        Returns:
            ``(left, right)``, each (K, 2), running forward, with the end points
            interpolated exactly at the interval's ends.
        """
        ra, rb = right if right is not None else (a, b)
        return self._slice_edge("left", a, b), self._slice_edge("right", ra, rb)

    def points_at(self, side: str, u: np.ndarray) -> np.ndarray:
        """Points of edge ``side`` at centre-line arc lengths ``u`` (N,) in ``[0, length]``."""
        uu, xy = self._periodic(side)
        return np.stack([np.interp(u, uu, xy[:, 0]), np.interp(u, uu, xy[:, 1])], axis=-1)

    def slices(
        self, side: str, a: Sequence[float] | np.ndarray, b: Sequence[float] | np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Many slices of edge ``side`` at once, each exactly as :meth:`slice` cuts it.

        Args:
            a, b: (n,) the intervals.

        Returns:
            ``(xy, offsets)``: the slices' points concatenated, (K, 2), and
            (n + 1,) offsets, slice i being ``xy[offsets[i]:offsets[i + 1]]``.
        """
        u, xy = self._periodic(side)
        a = np.asarray(a, dtype=np.float64)
        b = np.asarray(b, dtype=np.float64)
        if self.closed:
            shift = np.floor(a / self.length) * self.length
        else:
            shift = np.zeros_like(a)
            a, b = np.maximum(a, 0.0), np.minimum(b, self.length)
        a, b = a - shift, b - shift
        lo = np.searchsorted(u, a, side="right")
        hi = np.searchsorted(u, b, side="left")
        inner = np.maximum(hi - lo, 0)
        count = inner + 2
        offsets = np.concatenate([[0], np.cumsum(count)])
        out = np.empty((int(offsets[-1]), 2))
        first, last = offsets[:-1], offsets[1:] - 1
        out[first, 0], out[first, 1] = np.interp(a, u, xy[:, 0]), np.interp(a, u, xy[:, 1])
        out[last, 0], out[last, 1] = np.interp(b, u, xy[:, 0]), np.interp(b, u, xy[:, 1])
        out[ranges(first + 1, inner)] = xy[ranges(lo, inner)]
        return out, offsets

    def _slice_edge(self, side: str, a: float, b: float) -> np.ndarray:
        u, xy, shift = self._located(side, a)
        if not self.closed:
            a, b = max(a, 0.0), min(b, self.length)
        a, b = a - shift, b - shift
        lo = np.searchsorted(u, a, side="right")
        hi = np.searchsorted(u, b, side="left")
        ends = np.array([a, b])
        end_xy = np.stack([np.interp(ends, u, xy[:, 0]), np.interp(ends, u, xy[:, 1])], axis=-1)
        return np.vstack([end_xy[:1], xy[lo:hi], end_xy[1:]])

    def _located(self, side: str, a: float) -> tuple[np.ndarray, np.ndarray, float]:
        """The edge's arrays and the whole number of turns to subtract from ``a``."""
        u, xy = self._periodic(side)
        shift = float(np.floor(a / self.length) * self.length) if self.closed else 0.0
        return u, xy, shift

    def _periodic(self, side: str) -> tuple[np.ndarray, np.ndarray]:
        """The edge's arrays, repeated over [-length, 3·length) for a closed band (cached)."""
        if side not in self._unrolled:
            edge: Edge = getattr(self, side)
            if self.closed:
                # Close the loop with its first point at u = length, then repeat.
                u1 = np.append(edge.u, edge.u[0] + self.length)
                xy1 = np.vstack([edge.xy, edge.xy[:1]])
                u = np.concatenate([u1 + k * self.length for k in range(-1, 3)])
                xy = np.vstack([xy1] * 4)
            else:
                u, xy = edge.u, edge.xy
            self._unrolled[side] = (u, xy)
        return self._unrolled[side]


def inflate(curve: SampledCurve, width: float | np.ndarray) -> Band:
    """Inflate ``curve`` into a band of (possibly varying) ``width``.

    Args:
        curve: the centre line, y up, cell units.
        width: band width w, a float or one value per sample (N,), > 0.

    Returns:
        The :class:`Band`. Edge samples lie at exactly w/2 from their centre-line
        sample along ±N, except the corner points at kinks.

    Raises:
        GeometryError: if a width is not positive or a listed kink is not a
            pair of samples at one point.
    """
    n = len(curve)
    half = np.broadcast_to(np.asarray(width, dtype=np.float64) / 2, (n,))
    if n < 2 or not np.all(half > 0):
        raise GeometryError("inflate needs at least two samples and a positive width")
    offset = half[:, None] * curve.normal
    sides = {}
    for name, sign in (("left", 1.0), ("right", -1.0)):
        sides[name] = _edge(curve, curve.xy + sign * offset, sign, half)
    return Band(sides["left"], sides["right"], curve.closed, float(curve.length))


def _kink_pairs(curve: SampledCurve) -> list[tuple[int, int]]:
    """Normalise ``curve.kinks`` to (first, second) sample index pairs."""
    n = len(curve)
    pairs = []
    for k in sorted(set(curve.kinks)):
        for a in (k, k - 1):
            b = a + 1
            if curve.closed:
                a, b = a % n, b % n
            elif a < 0 or b >= n:
                continue
            if np.linalg.norm(curve.xy[a] - curve.xy[b]) <= _SAME_POINT:
                pairs.append((a, b))
                break
        else:
            raise GeometryError(f"kink at sample {k} is not two samples at one point")
    return sorted(set(pairs))


def _cross(p: np.ndarray, q: np.ndarray) -> float:
    return float(p[0] * q[1] - p[1] * q[0])


def _edge(curve: SampledCurve, pts: np.ndarray, sign: float, half: np.ndarray) -> Edge:
    """Join one offset side at the kinks of ``curve``; see the module docstring."""
    n = len(curve)
    keep = np.ones(n, dtype=bool)
    inserts: list[tuple[int, float, np.ndarray]] = []
    tangent, xy = curve.tangent, curve.xy
    pairs = _kink_pairs(curve)
    kinked = {i for pair in pairs for i in pair}
    for a, b in pairs:
        ta, tb, centre = tangent[a], tangent[b], xy[a]
        turn = _cross(ta, tb)  # > 0: the curve turns left at the tip
        if abs(turn) < 1e-9:
            continue  # straight on (nothing to join) or a cusp (left as it is)
        position = b if b > a else n
        pa, pb = pts[a], pts[b]
        corner = pa + (_cross(pb - pa, tb) / turn) * ta
        if sign * turn < 0:  # outer side: miter point between the two offsets
            if np.linalg.norm(corner - centre) <= MITER_LIMIT * half[a]:
                inserts.append((position, float(curve.s[a]), corner))
            continue
        met = _arms_meet(curve, pts, a, b, (MITER_LIMIT + 2) * half[a], kinked)
        if met is not None:
            dropped, corner = met
            keep[dropped] = False
        else:
            _drop_beyond_bisector(curve, pts, keep, a, b, ta + tb)
        inserts.append((position, float(curve.s[a]), corner))
    if not inserts:
        return Edge(curve.s.copy(), pts)
    positions = [p for p, _, _ in inserts]
    u = np.insert(curve.s, positions, [s for _, s, _ in inserts])
    out = np.insert(pts, positions, np.array([c for _, _, c in inserts]), axis=0)
    kept = np.insert(keep, positions, True)
    u, out = u[kept], out[kept]
    # Offsets that land exactly on a corner point duplicate it: keep one.
    moved = np.concatenate([[True], np.linalg.norm(np.diff(out, axis=0), axis=1) > _SAME_POINT])
    return Edge(u[moved], out[moved])


def _arm(curve: SampledCurve, start: int, step: int, reach: float, stop: set[int]) -> np.ndarray:
    """Sample indices from ``start`` walking by ``step`` for about ``reach`` of arc length.

    The walk wraps around a closed curve, ends at an open curve's end and
    before any other kink sample (in ``stop``).
    """
    n, s = len(curve), curve.s
    out = [start]
    travelled = 0.0
    i = start
    while travelled < reach and len(out) < n // 2:
        j = i + step
        if curve.closed:
            j %= n
        elif not 0 <= j < n:
            break
        if j in stop:
            break
        ds = abs(s[j] - s[i])
        travelled += ds if ds < curve.length / 2 else curve.length - ds
        out.append(j)
        i = j
    return np.array(out)


def _arms_meet(
    curve: SampledCurve, pts: np.ndarray, a: int, b: int, reach: float, kinked: set[int]
) -> tuple[np.ndarray, np.ndarray] | None:
    """Where the inner offset arms of the kink (a, b) cross, as polylines.

    The incoming arm runs back from ``a``, the outgoing one forward from ``b``.
    Of their crossings within ``reach`` the farthest from the kink is taken, so
    no loop is left between the arms.

    Returns:
        ``(dropped, point)``: the sample indices between the crossing and the
        kink, and the crossing point; None if the arms do not cross.
    """
    arm_a = _arm(curve, a, -1, reach, kinked - {a})
    arm_b = _arm(curve, b, +1, reach, kinked - {b})
    if len(arm_a) < 2 or len(arm_b) < 2:
        return None
    pa, pb = pts[arm_a], pts[arm_b]
    p, r = pa[:-1, None], (pa[1:] - pa[:-1])[:, None]  # (i, 1, 2)
    q, t = pb[None, :-1], (pb[1:] - pb[:-1])[None]  # (1, j, 2)
    den = r[..., 0] * t[..., 1] - r[..., 1] * t[..., 0]
    w = q - p
    with np.errstate(divide="ignore", invalid="ignore"):
        f = (w[..., 0] * t[..., 1] - w[..., 1] * t[..., 0]) / den
        g = (w[..., 0] * r[..., 1] - w[..., 1] * r[..., 0]) / den
    hit = (np.abs(den) > 1e-15) & (f >= 0) & (f <= 1) & (g >= 0) & (g <= 1)
    if not hit.any():
        return None
    ii, jj = np.nonzero(hit)
    best = int(np.argmax(ii + jj))
    i, j = int(ii[best]), int(jj[best])
    point = pa[i] + f[i, j] * (pa[i + 1] - pa[i])
    return np.concatenate([arm_a[: i + 1], arm_b[: j + 1]]), point


def _drop_beyond_bisector(
    curve: SampledCurve, pts: np.ndarray, keep: np.ndarray, a: int, b: int, bisector: np.ndarray
) -> None:
    """Fallback inner join: drop offset samples beyond the kink's bisector (in ``keep``)."""
    n, centre = len(curve), curve.xy[a]
    i, steps = a, 0
    while steps < n and keep[i] and (pts[i] - centre) @ bisector > 0:
        keep[i] = False
        i, steps = (i - 1) % n, steps + 1
        if not curve.closed and i == n - 1:
            break
    j, steps = b, 0
    while steps < n and keep[j] and (pts[j] - centre) @ bisector < 0:
        keep[j] = False
        j, steps = (j + 1) % n, steps + 1
        if not curve.closed and j == 0:
            break
