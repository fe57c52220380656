"""Every crossing between and within sampled curves (docs/DESIGN.md §3 step 4).

Each curve is its polyline of samples (closed curves include the segment from
the last sample back to the first). Candidate segment pairs come from a
``scipy.spatial.cKDTree`` of segment midpoints: two segments can meet only if
their midpoints lie within the longest segment length of each other. Each
candidate is then tested exactly, all at once in numpy (the parametric
segment–segment test). Neighbouring segments of one curve are skipped, as are
parallel (overlapping) segments; a crossing through a shared sample, found
from two segment pairs, is merged into one.

Every intersection is met by two *passes* (curve, arc length): the solver's
input (:func:`solver_input`) lists per curve the intersection ids in order of
arc length, a self-crossing appearing twice.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from engine.curves.sampled import SampledCurve
from engine.errors import GeometryError

__all__ = ["MAX_CROSSINGS", "Intersections", "SolverInput", "find_intersections", "solver_input"]

_EPS = 1e-9

#: Most crossings solved among one set of curves: a 200 × 200 knotwork has 80 000. Past
#: it, the solver and the renderer would need memory and time out of all proportion.
MAX_CROSSINGS = 100_000


@dataclass(frozen=True, eq=False)
class Intersections:
    """The crossings of a set of curves; intersection i has id i.

    Attributes:
        curve: (m, 2) int64 the curves of the two passes (``curve[i, 0] ≤ curve[i, 1]``;
            for a self-crossing ``s[i, 0] < s[i, 1]``).
        s: (m, 2) arc lengths of the two passes on their curves.
        point: (m, 2) the crossing points.
        angle: (m,) the angle between the two strands, radians in [0, π/2].
        sign: (m,) +1 where pass 1 crosses pass 0 from its right to its left
            (cross(T0, T1) > 0), −1 otherwise.
    """

    curve: np.ndarray
    s: np.ndarray
    point: np.ndarray
    angle: np.ndarray
    sign: np.ndarray

    def __len__(self) -> int:
        return int(self.curve.shape[0])

    @property
    def ids(self) -> np.ndarray:
        return np.arange(len(self), dtype=np.int64)


@dataclass(frozen=True, eq=False)
class SolverInput:
    """Input of :func:`engine.crossings.solve_crossings`, plus the arc lengths.

    Attributes:
        sequences: per curve, the intersection ids it meets in order of arc length.
        crossing_s: per curve, the matching arc lengths (for ``CordInput``).
        closed: per curve, whether it is closed.
    """

    sequences: list[list[int]]
    crossing_s: list[np.ndarray]
    closed: list[bool]


def _segments(
    curves: Sequence[SampledCurve],
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, list[int]]:
    p0, p1, cid, sidx, s0, s1, nseg = [], [], [], [], [], [], []
    for c, cur in enumerate(curves):
        xy, s = np.asarray(cur.xy, dtype=np.float64), np.asarray(cur.s, dtype=np.float64)
        if cur.closed:
            a, b = xy, np.roll(xy, -1, axis=0)
            sa, sb = s, np.append(s[1:], cur.length)
        else:
            a, b, sa, sb = xy[:-1], xy[1:], s[:-1], s[1:]
        p0.append(a)
        p1.append(b)
        cid.append(np.full(a.shape[0], c, dtype=np.int64))
        sidx.append(np.arange(a.shape[0], dtype=np.int64))
        s0.append(sa)
        s1.append(sb)
        nseg.append(a.shape[0])
    if not p0:
        z = np.zeros((0, 2))
        return z, z, np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0), np.zeros(0), []
    return (np.concatenate(p0), np.concatenate(p1), np.concatenate(cid), np.concatenate(sidx),
            np.concatenate(s0), np.concatenate(s1), nseg)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def find_intersections(curves: Sequence[SampledCurve], *, tol: float = 1e-7,
                       max_crossings: int = MAX_CROSSINGS) -> Intersections:
    """Every crossing between any two curves and of every curve with itself.

    Args:
        curves: the curves (their sample polylines are intersected).
        tol: arc-length tolerance under which two hits on the same pair of curves
            are one crossing (and a curve meeting itself at the same arc length is
            not a crossing).
        max_crossings: refuse (:class:`GeometryError`) curves that cross more often.

    Returns:
        The intersections, sorted by (first curve, its arc length).
    """
    p0, p1, cid, sidx, s0, s1, nseg = _segments(curves)
    empty = Intersections(np.zeros((0, 2), np.int64), np.zeros((0, 2)), np.zeros((0, 2)),
                          np.zeros(0), np.zeros(0, np.int8))
    if p0.shape[0] < 2:
        return empty
    d = p1 - p0
    seglen = np.hypot(d[:, 0], d[:, 1])
    tree = cKDTree(0.5 * (p0 + p1))
    pairs = tree.query_pairs(float(seglen.max()) * (1.0 + 1e-9) + 1e-12, output_type="ndarray")
    if pairs.size == 0:
        return empty
    lengths = np.array([c.length for c in curves])
    closed = np.array([c.closed for c in curves], dtype=bool)
    i, j = pairs[:, 0], pairs[:, 1]
    same = cid[i] == cid[j]
    n_of = np.asarray(nseg, dtype=np.int64)[cid[i]]
    closed_of = closed[cid[i]]
    gap = np.abs(sidx[i] - sidx[j])
    gap = np.where(closed_of, np.minimum(gap, n_of - gap), gap)
    keep = ~(same & (gap <= 1))
    i, j = i[keep], j[keep]
    r, q = d[i], d[j]
    den = _cross(r, q)
    w = p0[j] - p0[i]
    ok = np.abs(den) > 1e-300
    den = np.where(ok, den, 1.0)
    t = _cross(w, q) / den
    u = _cross(w, r) / den
    hit = ok & (t >= -_EPS) & (t <= 1 + _EPS) & (u >= -_EPS) & (u <= 1 + _EPS)
    i, j, t, u = i[hit], j[hit], np.clip(t[hit], 0, 1), np.clip(u[hit], 0, 1)
    ca, cb = cid[i], cid[j]
    sa = s0[i] + t * (s1[i] - s0[i])
    sb = s0[j] + u * (s1[j] - s0[j])
    for arr, cc in ((sa, ca), (sb, cb)):
        wrap = closed[cc] & (arr >= lengths[cc] - tol)
        arr[wrap] = 0.0
    ta, tb = r[hit] / seglen[i, None], q[hit] / seglen[j, None]
    pt = p0[i] + t[:, None] * r[hit]
    # Canonical order of the two passes.
    swap = (ca > cb) | ((ca == cb) & (sa > sb))
    ca, cb = np.where(swap, cb, ca), np.where(swap, ca, cb)
    sa, sb = np.where(swap, sb, sa), np.where(swap, sa, sb)
    ta, tb = np.where(swap[:, None], tb, ta), np.where(swap[:, None], ta, tb)
    # A curve meeting itself at (almost) one arc length: a shared sample, not a crossing.
    far = ~((ca == cb) & (np.minimum(sb - sa, np.where(closed[ca], lengths[ca] - (sb - sa),
                                                       np.inf)) < tol))
    ca, cb, sa, sb, ta, tb, pt = ca[far], cb[far], sa[far], sb[far], ta[far], tb[far], pt[far]
    order = np.lexsort((sb, sa, cb, ca))
    ca, cb, sa, sb, ta, tb, pt = (x[order] for x in (ca, cb, sa, sb, ta, tb, pt))
    if ca.size:
        new = np.ones(ca.size, dtype=bool)
        new[1:] = ((ca[1:] != ca[:-1]) | (cb[1:] != cb[:-1]) | (np.abs(np.diff(sa)) > tol)
                   | (np.abs(np.diff(sb)) > tol))
        ca, cb, sa, sb, ta, tb, pt = (x[new] for x in (ca, cb, sa, sb, ta, tb, pt))
    if ca.size > max_crossings:
        raise GeometryError(f"the curves cross {ca.size} times: at most {max_crossings} "
                            "crossings are solved (shorten or spread the curves)",
                            limit=max_crossings)
    cr = _cross(ta, tb)
    dot = np.abs(np.sum(ta * tb, axis=1))
    angle = np.arctan2(np.abs(cr), dot)
    return Intersections(
        curve=np.stack([ca, cb], axis=1),
        s=np.stack([sa, sb], axis=1),
        point=pt,
        angle=angle,
        sign=np.where(cr > 0, 1, -1).astype(np.int8),
    )


def solver_input(inter: Intersections, curves: Sequence[SampledCurve]) -> SolverInput:
    """Per curve the intersection ids in order of arc length, and closed flags."""
    ids = np.repeat(inter.ids, 2)
    cur = inter.curve.reshape(-1)
    s = inter.s.reshape(-1)
    order = np.lexsort((s, cur))
    ids, cur, s = ids[order], cur[order], s[order]
    bounds = np.searchsorted(cur, np.arange(len(curves) + 1))
    seqs = [ids[bounds[c]: bounds[c + 1]].tolist() for c in range(len(curves))]
    arcs = [s[bounds[c]: bounds[c + 1]].copy() for c in range(len(curves))]
    return SolverInput(seqs, arcs, [bool(c.closed) for c in curves])
