"""Runs: the visible stretches of a cord, from cut to cut (DESIGN.md §3 step 5).

A cord is drawn as nested filled bands: the outline band of half-width
(w + outline)/2 and, on top of it, the fill band of half-width (w − outline)/2,
so the rim left visible at each side is the outline, centred on the parallel
curves at ±w/2. Each of the four offset curves is cut on its own where it
comes within ``cut_half_length`` of the over-cord's centre line
(:func:`engine.render.pieces.occlusion_cuts`), and both bands end on the gap
boundary, the parallel curve of the over-cord at that distance
(:func:`cut_boundary`), so there is no line across a cut end and no corner of
either band pokes into the gap.

A run is everything between two consecutive below crossings of a cord (or
between a below crossing and an open cord's end): it is drawn as one polygon
pair, so there are no seams inside it. A closed cord that is never below is a
single loop, drawn as two annuli.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from itertools import pairwise

import numpy as np

from engine.curves.sampled import SampledCurve

from .inflate import Band, inflate
from .lookup import CurveIndex, index_curves
from .pieces import CordInput, Span, occlusion_cuts, over_strands
from .style import RenderStyle
from .tips import sharpen_tips

__all__ = ["BOUNDARY_STEP", "Run", "RunPolygon", "cut_boundary", "run_polygons", "visible_runs"]

_MIN_SPAN = 1e-6
#: Arc-length step (cell units) of the points written along a cut end.
BOUNDARY_STEP = 0.01


@dataclass(frozen=True)
class Run:
    """A visible stretch of a cord.

    Attributes:
        outer: arc-length intervals of the outline band's edges.
        inner: arc-length intervals of the fill band's edges.
        above: the crossing state at the middle of the run (True for a cord
            that crosses nothing).
        start_cut, stop_cut: index into ``crossing_s`` of the below crossing
            where the run starts / stops; None at an open cord's end.
        loop: True for a closed cord that is never below: one closed run.
    """

    outer: Span
    inner: Span
    above: bool
    start_cut: int | None
    stop_cut: int | None
    loop: bool = False


@dataclass(frozen=True, eq=False)
class RunPolygon:
    """One filled polygon of a run, as drawn.

    Attributes:
        layer: ``"outline"`` (half-width (w + outline)/2, outline colour) or
            ``"band"`` (half-width (w − outline)/2, the cord's colour).
        state: ``"below"`` or ``"above"`` (the run's :attr:`Run.above`), or
            ``"loop"`` for a closed run.
        parts: for a loop, the two closed edges ``(left, right)`` of an annulus;
            otherwise ``(left, stop end, right reversed, start end)``, each (K, 2),
            which chained (the ends share their end points with the edges) are
            the polygon's boundary. A cut end runs along the gap boundary; an
            open cord's end is the straight segment across.
        over: ``(stop, start)``: the over-strand ``(cord, arc length)`` whose
            gap boundary each end follows, None at an open end or where no
            over-strand was found (straight end).
    """

    layer: str
    state: str
    parts: tuple[np.ndarray, ...]
    over: tuple[tuple[int, float] | None, tuple[int, float] | None] = (None, None)


def run_polygons(cords: Sequence[CordInput], style: RenderStyle) -> list[list[RunPolygon]]:
    """Per cord, the polygons to fill, in painting order.

    Runs below at their middle come first, then runs above; each run gives
    its outline polygon, then its fill polygon on top. A zero outline width
    leaves only the fill (of half-width w/2); an outline as wide as the cord
    leaves only the outline.
    """
    w, ow, clearance = style.cord_width, style.outline_width, style.cut_half_length
    layers = []
    if ow > 0:
        layers.append(("outline", w + ow))
    if w - ow > 0:
        layers.append(("band", w - ow))
    index = index_curves([c.curve for c in cords])
    overs = over_strands(cords, w, index)
    per_cord = [
        sharpen_tips(
            cord.curve,
            cord.tips,
            [inflate(cord.curve, width) for _, width in layers],
            [width for _, width in layers],
        )
        for cord in cords
    ]
    bands = [[pc[n] for pc in per_cord] for n in range(len(layers))]
    cuts = [occlusion_cuts(cords, b, clearance, w, overs, index) for b in bands]
    # Every cord's runs and every layer's edges first, then all cut ends at once.
    pending = []
    for i, cord in enumerate(cords):
        runs = sorted(visible_runs(cord, cuts[0][i], cuts[-1][i]), key=lambda r: r.above)
        for n, (name, _) in enumerate(layers):
            pending.append((i, _layer_edges(name, runs, bands[n][i], n == 0, overs[i])))
    ends = np.concatenate([e.ends for _, e in pending]) if pending else np.zeros((0, 2, 2))
    over_of = [o for _, e in pending for o in e.overs]
    traced = trace_ends(ends, over_of, index, clearance)
    out: list[list[RunPolygon]] = [[] for _ in cords]
    at = 0
    per_cord_layers: list[list[list[RunPolygon]]] = [[] for _ in cords]
    for i, edges in pending:
        per_cord_layers[i].append(edges.polygons(traced[at : at + len(edges.ends)]))
        at += len(edges.ends)
    for i, per_layer in enumerate(per_cord_layers):
        out[i] = [p for polys in zip(*per_layer, strict=True) for p in polys]
    return out


@dataclass(eq=False)
class _LayerEdges:
    """One layer of one cord's runs: edges sliced, cut ends still to trace."""

    layer: str
    runs: list[Run]
    band: Band
    arcs: list[int]
    left: np.ndarray
    left_at: list[int]
    right: np.ndarray
    right_at: list[int]
    ends: np.ndarray  # (2·len(arcs), 2, 2): per run its stop end, then its start end
    overs: list[tuple[int, float] | None]

    def polygons(self, traced: Sequence[np.ndarray]) -> list[RunPolygon]:
        out: list[RunPolygon] = []
        lo, ro, arc = self.left_at, self.right_at, 0
        for run in self.runs:
            if run.loop:
                out.append(RunPolygon(self.layer, "loop", (self.band.left.xy, self.band.right.xy)))
                continue
            n = arc
            arc += 1
            parts = (
                self.left[lo[n] : lo[n + 1]],
                traced[2 * n],
                self.right[ro[n] : ro[n + 1]][::-1],
                traced[2 * n + 1],
            )
            state = "above" if run.above else "below"
            out.append(
                RunPolygon(self.layer, state, parts, (self.overs[2 * n], self.overs[2 * n + 1]))
            )
        return out


def _layer_edges(
    layer: str,
    runs: list[Run],
    band: Band,
    outer: bool,
    overs: list[tuple[int, float] | None],
) -> _LayerEdges:
    """Slice the edges of one layer of one cord's runs, all at once."""
    arcs = [r for r, run in enumerate(runs) if not run.loop]
    spans = [runs[r].outer if outer else runs[r].inner for r in arcs]
    if not arcs:
        empty = np.zeros((0, 2))
        return _LayerEdges(layer, runs, band, arcs, empty, [0], empty, [0], np.zeros((0, 2, 2)), [])
    left, lo = band.slices("left", [sp.left[0] for sp in spans], [sp.left[1] for sp in spans])
    right, ro = band.slices(
        "right", [sp.right[0] for sp in spans], [sp.right[1] for sp in spans]
    )
    # Per run: the stop end from left[-1] to right[-1], the start end from right[0] to left[0].
    ends = np.stack(
        [left[lo[1:] - 1], right[ro[1:] - 1], right[ro[:-1]], left[lo[:-1]]], axis=1
    ).reshape(-1, 2, 2)
    over_of = [
        overs[k] if k is not None else None
        for r in arcs
        for k in (runs[r].stop_cut, runs[r].start_cut)
    ]
    return _LayerEdges(
        layer, runs, band, arcs, left, lo.tolist(), right, ro.tolist(), ends, over_of
    )


def trace_ends(
    ends: np.ndarray,
    overs: Sequence[tuple[int, float] | None],
    index: Sequence[CurveIndex],
    clearance: float,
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
        clearance: ``RenderStyle.cut_half_length``.
    """
    out = list(ends)
    with_over = [n for n, o in enumerate(overs) if o is not None]
    if not with_over:
        return out
    cn = np.array(with_over)
    js = np.array([overs[n][0] for n in with_over])  # type: ignore[index]
    s_o = np.array([overs[n][1] for n in with_over])  # type: ignore[index]
    reach = 2 * clearance + np.linalg.norm(ends[cn, 1] - ends[cn, 0], axis=1)
    for j in np.unique(js).tolist():
        at = js == j
        straight = index[j].straight(s_o[at] - reach[at], s_o[at] + reach[at])
        bent = np.flatnonzero(at)[~straight]
        if bent.size:
            arcs = _trace_on(index[j], ends[cn[bent]], s_o[bent], reach[bent], clearance)
            for n, arc in zip(cn[bent].tolist(), arcs, strict=True):
                out[n] = arc
    return out


def _trace_on(
    over: CurveIndex, ends: np.ndarray, s_over: np.ndarray, reach: np.ndarray, clearance: float
) -> list[np.ndarray]:
    """:func:`cut_boundary` of the ends ``(p, q)`` on one over-cord, the same arithmetic batched."""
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
    arc = at + (sp[owner] * clearance)[:, None] * normal
    arc[offsets[:-1]] = ends[rows, 0]
    arc[offsets[1:] - 1] = ends[rows, 1]
    # The parallel at ``clearance`` can only cross itself (a swallowtail) where
    # the over-cord bends towards its side at about 1/clearance: elsewhere the
    # loop search finds nothing (a third of it leaves room for the end points).
    cols = np.arange(width + 2)[None, :]
    near = np.clip(lo[rows, None] - 2 + cols, 0, len(s) - 1)
    bend = sp[:, None] * kappa[near] * clearance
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


def visible_runs(cord: CordInput, outer_cuts: np.ndarray, inner_cuts: np.ndarray) -> list[Run]:
    """The runs of ``cord``, in arc-length order.

    Args:
        cord: the cord and its crossings.
        outer_cuts, inner_cuts: (m, 2, 2) cut offsets of the outline band's and
            the fill band's edges (see :func:`engine.render.pieces.symmetric_cuts`).

    Returns:
        The runs; a run that one of the four edges would not reach (cuts that
        overlap) is dropped. For a closed cord the intervals may reach past
        ``length`` (unrolled).
    """
    curve, s, above = cord.curve, cord.crossing_s, cord.above
    length = float(curve.length)
    below = [int(k) for k in np.flatnonzero(~above)]
    whole = Span((0.0, length), (0.0, length))
    if not below:
        return [Run(whole, whole, True, None, None, loop=curve.closed)]
    bounds: list[tuple[int | None, int | None, float]] = []  # (start, stop, shift of stop)
    if curve.closed:
        for n, k in enumerate(below):
            nxt = below[(n + 1) % len(below)]
            bounds.append((k, nxt, length if nxt <= k else 0.0))
    else:
        ends: list[int | None] = [None, *below, None]
        bounds = [(a, b, 0.0) for a, b in pairwise(ends)]
    runs = []
    for start, stop, shift in bounds:
        spans = []
        for cuts in (outer_cuts, inner_cuts):
            side_spans = []
            for side in (0, 1):
                a = 0.0 if start is None else s[start] + cuts[start, side, 1]
                b = length if stop is None else s[stop] + shift - cuts[stop, side, 0]
                side_spans.append((float(a), float(b)))
            spans.append(Span(*side_spans))
        if any(b - a <= _MIN_SPAN for sp in spans for a, b in (sp.left, sp.right)):
            continue
        middle = (spans[0].left[0] + spans[0].left[1]) / 2
        runs.append(Run(spans[0], spans[1], _state_at(cord, middle), start, stop))
    return runs


def _state_at(cord: CordInput, u: float) -> bool:
    """The crossing state of the piece holding arc length ``u`` (its nearest crossing)."""
    s, length = cord.crossing_s, cord.curve.length
    if cord.curve.closed:
        gap = np.abs(s - u % length)
        gap = np.minimum(gap, length - gap)
    else:
        gap = np.abs(s - u)
    return bool(cord.above[int(np.argmin(gap))])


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
    point; repeated until the polyline is simple.
    """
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
