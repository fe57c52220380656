"""Cut ends: the gap boundary an under-cord's band ends on (docs/DESIGN.md §3 step 5).

Where a cord passes under another, each of its offset curves is cut where it
comes within the clearance of the over-cord's centre line; the polygon's end
then follows the over-cord's parallel curve at that distance — the gap
boundary — from one side's cut point to the other's. :func:`cut_boundary`
traces one end; :func:`trace_ends` traces many at once and takes the closed
form (the straight segment) wherever the over-cord is straight within reach.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from engine.curves.sampled import SampledCurve

from .lookup import CurveIndex

__all__ = ["BOUNDARY_STEP", "cut_boundary", "trace_ends"]

#: Arc-length step (cell units) of the points written along a cut end.
BOUNDARY_STEP = 0.01


def trace_ends(
    ends: np.ndarray,
    overs: Sequence[tuple[int, float] | None],
    index: Sequence[CurveIndex],
    clearance: float | np.ndarray,
) -> list[np.ndarray]:
    """:func:`cut_boundary` of many cut ends ``ends[n] = (p, q)`` at once.

    Where there is no over-strand, or the over-cord is straight (κ = 0) over
    the whole reach :func:`cut_boundary` searches, the end is the straight
    segment ``[p, q]``: the gap boundary is a straight line through both, and
    the points traced along it are collinear (the writer keeps only p and q).
    Elsewhere the boundary is traced as :func:`cut_boundary` does, for all
    ends on one over-cord together.

    Args:
        ends: (n, 2, 2) the end points of each cut end.
        overs: per end, the over-strand ``(cord, arc length)`` or None.
        index: the cords' :class:`engine.render.lookup.CurveIndex`.
        clearance: ``RenderStyle.cut_half_length``, or (n,) one per end
            (:func:`local_clearances` of each end's crossing).
    """
    out = list(ends)
    per_end = np.broadcast_to(np.asarray(clearance, dtype=np.float64), (len(ends),))
    with_over = [n for n, o in enumerate(overs) if o is not None]
    if not with_over:
        return out
    cn = np.array(with_over)
    js = np.array([overs[n][0] for n in with_over])  # type: ignore[index]
    s_o = np.array([overs[n][1] for n in with_over])  # type: ignore[index]
    c_end = per_end[cn]
    reach = 2 * c_end + np.linalg.norm(ends[cn, 1] - ends[cn, 0], axis=1)
    for j in np.unique(js).tolist():
        at = js == j
        straight = index[j].straight(s_o[at] - reach[at], s_o[at] + reach[at])
        bent = np.flatnonzero(at)[~straight]
        if bent.size:
            arcs = _trace_on(index[j], ends[cn[bent]], s_o[bent], reach[bent], c_end[bent])
            for n, arc in zip(cn[bent].tolist(), arcs, strict=True):
                out[n] = arc
    return out


def _trace_on(
    over: CurveIndex,
    ends: np.ndarray,
    s_over: np.ndarray,
    reach: np.ndarray,
    clearance: np.ndarray,
) -> list[np.ndarray]:
    """:func:`cut_boundary` of the ends ``(p, q)`` on one over-cord, the same arithmetic batched.

    ``clearance``: (n,) per end.
    """
    curve = over.curve
    # The search windows: [a, the samples strictly inside, b] as _window makes them.
    a, b = s_over - reach, s_over + reach
    if curve.closed:
        turns = np.arange(np.floor(a.min() / curve.length), np.floor(b.max() / curve.length) + 1)
        s = (curve.s[None, :] + curve.length * turns[:, None]).ravel()
        kappa = np.tile(curve.kappa, turns.size)
    else:
        s, kappa = curve.s, curve.kappa
        a, b = np.maximum(a, 0.0), np.minimum(b, curve.length)
    lo = np.searchsorted(s, a, side="right")
    hi = np.searchsorted(s, b, side="left")
    inner = np.maximum(hi - lo, 0)
    width = int(inner.max()) + 2
    col = np.arange(width)[None, :]
    t = s[np.clip(lo[:, None] + col - 1, 0, len(s) - 1)]
    t[:, 0] = a
    real = inner + 2  # points of each window
    t = np.where(col < real[:, None] - 1, t, b[:, None])  # b at the end, then padded with b
    line = over.point_at(t)  # (n, width, 2)
    feet = [_feet(line, t, real, ends[:, e]) for e in (0, 1)]
    (tp, dp, sp, okp), (tq, dq, sq, okq) = feet
    good = (b > a) & okp & okq & (sp == sq)
    good &= (np.abs(dp - clearance) <= 1e-2) & (np.abs(dq - clearance) <= 1e-2)
    clearance = clearance[good]
    out = [np.stack([p, q]) for p, q in ends]
    rows = np.flatnonzero(good)
    if rows.size == 0:
        return out
    tp, tq, sp = tp[rows], tq[rows], sp[rows]
    k = np.maximum(2, np.ceil(np.abs(tq - tp) / BOUNDARY_STEP).astype(np.int64) + 1)
    # np.linspace(tp, tq, k), row by row: arange(k)·step + tp, the last set to tq.
    step = (tq - tp) / (k - 1)
    owner = np.repeat(np.arange(rows.size), k)
    offsets = np.concatenate([[0], np.cumsum(k)])
    idx = np.arange(int(offsets[-1])) - offsets[owner]
    tt = idx * step[owner] + tp[owner]
    tt[offsets[1:] - 1] = tq
    h = BOUNDARY_STEP / 8
    at, ahead, behind = np.split(over.point_at(np.concatenate([tt, tt + h, tt - h])), 3)
    tangent = ahead - behind
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=-1)
    arc = at + (sp[owner] * clearance[owner])[:, None] * normal
    arc[offsets[:-1]] = ends[rows, 0]
    arc[offsets[1:] - 1] = ends[rows, 1]
    # The parallel at ``clearance`` can only cross itself (a swallowtail) where
    # the over-cord bends towards its side at about 1/clearance: elsewhere the
    # loop search finds nothing (a third of it leaves room for the end points).
    cols = np.arange(width + 2)[None, :]
    near = np.clip(lo[rows, None] - 2 + cols, 0, len(s) - 1)
    bend = sp[:, None] * kappa[near] * clearance[:, None]
    bends = np.any((bend > 1 / 3) & (cols < real[rows, None] + 2), axis=1)
    for m, r in enumerate(rows.tolist()):
        piece = arc[offsets[m] : offsets[m + 1]]
        out[r] = _without_loops(piece) if bends[m] else piece
    return out


def _feet(
    line: np.ndarray, t: np.ndarray, real: np.ndarray, x: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_foot` of each point ``x[n]`` on its padded polyline ``line[n]`` (``real[n]`` points).

    Returns:
        ``(parameter, distance, side, found)`` per row; found is False where
        the nearest point is an end of the polyline.
    """
    a, d = line[:, :-1], np.diff(line, axis=1)
    dd = np.einsum("nij,nij->ni", d, d)
    rel = x[:, None, :] - a
    f = np.clip(np.einsum("nij,nij->ni", rel, d) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    foot = a + f[..., None] * d
    dist = np.linalg.norm(x[:, None, :] - foot, axis=-1)
    segs = real - 1
    dist = np.where(np.arange(d.shape[1])[None, :] < segs[:, None], dist, np.inf)
    i = np.argmin(dist, axis=1)
    rows = np.arange(len(x))
    fi = f[rows, i]
    found = ~(((i == 0) & (fi == 0.0)) | ((i == segs - 1) & (fi == 1.0)))
    di, ri = d[rows, i], rel[rows, i]
    side = np.where(di[:, 0] * ri[:, 1] - di[:, 1] * ri[:, 0] > 0, 1.0, -1.0)
    param = t[rows, i] + fi * (t[rows, i + 1] - t[rows, i])
    return param, dist[rows, i], side, found


def cut_boundary(
    p: np.ndarray,
    q: np.ndarray,
    over: SampledCurve,
    s_over: float,
    clearance: float,
    index: CurveIndex | None = None,
) -> np.ndarray:
    """Points from ``p`` to ``q`` along the gap boundary of a crossing.

    The gap boundary is the parallel curve at ``clearance`` of the over-cord's
    centre line, on the side of ``p`` and ``q``; both ends are cut points of an
    under-cord's edges, so they lie on it.

    Args:
        p, q: the two end points (2,), near the crossing at ``s_over``.
        over: the over-cord's centre line.
        s_over: arc length of the crossing on ``over``.
        clearance: ``RenderStyle.cut_half_length``.
        index: a :class:`engine.render.lookup.CurveIndex` of ``over`` (cached
            interpolation), if there is one.

    Returns:
        (K, 2) points, ``p`` first and ``q`` last, every one at ``clearance``
        from the over-cord's centre line; just ``[p, q]`` when the two are not
        on one side of the over-cord at about ``clearance`` (no boundary to
        follow).
    """
    chord = np.stack([p, q])
    point_at = over.point_at if index is None else index.point_at
    reach = 2 * clearance + float(np.linalg.norm(q - p))
    t = _window(over, s_over - reach, s_over + reach)
    if t.size < 2:
        return chord
    line = point_at(t)  # the centre line's own vertices: exactly its polyline
    feet = [_foot(line, t, x) for x in (p, q)]
    if any(f is None for f in feet):
        return chord
    (tp, dp, sp), (tq, dq, sq) = feet  # type: ignore[misc]
    if sp != sq or abs(dp - clearance) > 1e-2 or abs(dq - clearance) > 1e-2:
        return chord
    k = max(2, int(np.ceil(abs(tq - tp) / BOUNDARY_STEP)) + 1)
    tt = np.linspace(tp, tq, k)
    h = BOUNDARY_STEP / 8
    at, ahead, behind = np.split(point_at(np.concatenate([tt, tt + h, tt - h])), 3)
    tangent = ahead - behind
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=-1)
    arc = at + sp * clearance * normal
    arc[0], arc[-1] = p, q
    # Where the over-cord bends tighter than ``clearance`` (near a pointed tip)
    # the parallel curve on the inside forms a swallowtail: cut its loops off.
    return _without_loops(arc)


def _without_loops(xy: np.ndarray) -> np.ndarray:
    """The polyline with every loop between two crossing segments cut out.

    Each crossing found (the one reaching farthest along, for the earliest
    segment) replaces the stretch between the two segments by the crossing
    point; repeated until the polyline is simple. Most arcs have no loop:
    GEOS's simplicity test (shapely) says so for a fraction of the all-pairs
    search's cost, and leaves the arc exactly as the search would.
    """
    import shapely  # here: compositions' line art loads it anyway, grids need it only here

    if len(xy) < 4 or shapely.is_simple(shapely.linestrings(xy)):
        return xy
    while len(xy) >= 4:
        a, d = xy[:-1], np.diff(xy, axis=0)
        p, r = a[:, None], d[:, None]
        q, t = a[None], d[None]
        den = r[..., 0] * t[..., 1] - r[..., 1] * t[..., 0]
        w = q - p
        with np.errstate(divide="ignore", invalid="ignore"):
            f = (w[..., 0] * t[..., 1] - w[..., 1] * t[..., 0]) / den
            g = (w[..., 0] * r[..., 1] - w[..., 1] * r[..., 0]) / den
        n = len(d)
        later = np.arange(n)[None, :] > np.arange(n)[:, None] + 1  # non-adjacent pairs i < j
        hit = later & (np.abs(den) > 1e-15) & (f > 0) & (f < 1) & (g > 0) & (g < 1)
        if not hit.any():
            break
        i = int(np.flatnonzero(hit.any(axis=1))[0])
        j = int(np.flatnonzero(hit[i])[-1])
        point = xy[i] + f[i, j] * d[i]
        xy = np.vstack([xy[: i + 1], point, xy[j + 1 :]])
    return xy


def _window(curve: SampledCurve, a: float, b: float) -> np.ndarray:
    """The curve's sample arc lengths within ``[a, b]`` (unrolled when closed), plus a and b."""
    s = curve.s
    if curve.closed:
        turns = np.arange(np.floor(a / curve.length), np.floor(b / curve.length) + 1)
        s = (s[None, :] + curve.length * turns[:, None]).ravel()
    else:
        a, b = max(a, 0.0), min(b, curve.length)
    inside = s[(s > a) & (s < b)]
    return np.concatenate([[a], inside, [b]]) if b > a else np.empty(0)


def _foot(line: np.ndarray, t: np.ndarray, x: np.ndarray) -> tuple[float, float, float] | None:
    """Nearest point of the polyline ``line`` (parameters ``t``) to ``x``.

    Returns:
        ``(parameter, distance, side)`` with side +1 left of the line, -1 right;
        None if the nearest point is an end of the polyline.
    """
    a, d = line[:-1], np.diff(line, axis=0)
    dd = np.einsum("ij,ij->i", d, d)
    f = np.clip(np.einsum("ij,ij->i", x - a, d) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    foot = a + f[:, None] * d
    dist = np.linalg.norm(x - foot, axis=1)
    i = int(np.argmin(dist))
    if (i == 0 and f[i] == 0.0) or (i == len(d) - 1 and f[i] == 1.0):
        return None
    side = 1.0 if d[i, 0] * (x - a[i])[1] - d[i, 1] * (x - a[i])[0] > 0 else -1.0
    return float(t[i] + f[i] * (t[i + 1] - t[i])), float(dist[i]), side
