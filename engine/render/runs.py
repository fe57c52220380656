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

Hand-drawn styles (``RenderStyle.artifacts`` or ``RenderStyle.depth``) vary
the widths along each cord (:func:`profiles`): ``w(s) = d(s)·w + W_s``, the
outline ``ow(s)``, the outline band inflated at ``w(s) + ow(s)`` and the fill
at ``w(s) − ow(s)``, per sample; the jitter moves the centre line itself.
Each crossing then has its own clearance, half the over-cord's widest local
outline width near the crossing plus the gap (:func:`local_clearances`), used
for the cuts and for the gap boundary alike, so the gap stays at least
``gap`` wide. With neither set the arithmetic is exactly the plain one.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from itertools import pairwise

import numpy as np

from engine.curves.sampled import SampledCurve
from engine.curves.tips import Tips

from .depth import depth_cue, line_weight, smootherstep
from .inflate import Band, Edge, inflate
from .lookup import CurveIndex, index_curves
from .noise import CLIP, cord_noise, jitter_curve
from .pieces import CordInput, Span, occlusion_cuts, over_strands
from .style import RenderStyle
from .tips import sharpen_tips

__all__ = [
    "BOUNDARY_STEP",
    "Profile",
    "Run",
    "RunPolygon",
    "cut_boundary",
    "local_clearances",
    "profiles",
    "run_polygons",
    "visible_runs",
]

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
        run: the :class:`Run` the polygon draws (shared by its layers).
    """

    layer: str
    state: str
    parts: tuple[np.ndarray, ...]
    over: tuple[tuple[int, float] | None, tuple[int, float] | None] = (None, None)
    run: Run | None = None


@dataclass(frozen=True, eq=False)
class Profile:
    """One cord as a hand-drawn style draws it.

    Attributes:
        cord: the cord, its centre line moved by the jitter (same arc-length
            parameter, same crossings).
        width: (N,) the band width per sample, ``d(s)·w + W_s``.
        outline: (N,) the outline width per sample (thicker near above
            crossings with a depth line weight).
    """

    cord: CordInput
    width: np.ndarray
    outline: np.ndarray

    def outer_width(self) -> np.ndarray:
        """(N,) width of the outline band, ``width + outline``."""
        return self.width + self.outline


#: Narrowest band (in cord widths) a hand-drawn width may reach.
_MIN_WIDTH = 0.25


def profiles(cords: Sequence[CordInput], style: RenderStyle) -> list[Profile]:
    """Per cord, its hand-drawn :class:`Profile` (``style.artifacts`` and/or ``style.depth``).

    Cord i's noise is drawn with key ``cords[i].noise_key`` (default i), see
    :func:`engine.render.noise.cord_noise`.
    """
    w, ow = style.cord_width, style.outline_width
    out = []
    for i, cord in enumerate(cords):
        curve, s = cord.curve, cord.curve.s
        args = (s, cord.crossing_s, cord.above, curve.length, curve.closed)
        width = np.full(s.shape, float(w))
        outline = np.full(s.shape, float(ow))
        if style.depth is not None:
            width = width * depth_cue(*args, style.depth)
            outline = outline * line_weight(*args, style.depth)
        if style.artifacts is not None:
            art = style.artifacts
            key = i if cord.noise_key is None else cord.noise_key
            noise, jitter = cord_noise(art, key, curve.length, curve.closed)
            room = _room(curve, (width + outline) / 2, CLIP * (art.amplitude / 2 + art.jitter))
            width = width + room * noise(s)
            curve = jitter_curve(curve, jitter, cord.tips.s, room)
        width = np.maximum(width, np.maximum(_MIN_WIDTH * w, outline + 0.01))
        moved = CordInput(
            curve, cord.crossing_s, cord.above, cord.tips, cord.noise_key, cord.sleeve_lines
        )
        out.append(Profile(moved, width, outline))
    return out


#: Arc length (cells) over which the noise fades out towards a tight turn.
_FADE = 0.5


def _room(curve: SampledCurve, half: np.ndarray, budget: float) -> np.ndarray:
    """Per sample, the share (0…1) of the noise the radius condition leaves room for.

    The inner edge of a turn stays inside the radius of curvature 1/|κ| while
    its offset, ``half`` plus the noise's largest offset per side (``budget``,
    half the width noise plus the jitter), is less than 1/|κ| — and the
    jitter's own curvature adds to κ. So the noise is left out of every tight
    turn, where the plain headroom ``1/|κ| − half`` is under three budgets (a
    pen round a tight bend is steady), and fades in with smootherstep over
    :data:`_FADE` of arc length from there: a fade along the arc length, not
    with κ, so the jitter adds little curvature of its own.
    """
    n = len(curve)
    if budget <= 0:
        return np.ones(n)
    with np.errstate(divide="ignore"):
        headroom = 1.0 / np.abs(curve.kappa) - half
    tight = curve.s[headroom < 3 * budget]
    if tight.size == 0:
        return np.ones(n)
    # Distances to the tight samples before and after; the product of the two
    # fades is smooth between two tight turns (a min of distances would kink).
    at = np.searchsorted(tight, curve.s)
    if curve.closed:
        ext = np.concatenate([tight[-1:] - curve.length, tight, tight[:1] + curve.length])
        before, after = curve.s - ext[at], ext[at + 1] - curve.s
    else:
        before = np.where(at > 0, curve.s - tight[np.clip(at - 1, 0, None)], np.inf)
        nxt = tight[np.clip(at, None, tight.size - 1)]
        after = np.where(at < tight.size, nxt - curve.s, np.inf)
    fade = [smootherstep((np.abs(d) - _FADE / 5) / (0.8 * _FADE)) for d in (before, after)]
    return fade[0] * fade[1]


def local_clearances(
    prof: Sequence[Profile],
    overs: list[list[tuple[int, float] | None]],
    style: RenderStyle,
) -> list[np.ndarray]:
    """Per cord, (m,) the clearance at each crossing for varying widths.

    At a below crossing with an over-strand ``(j, s_o)``: half the widest
    outline band of cord j within ``cut_half_length + 0.05`` of ``s_o``, plus
    the gap, so the gap left is nowhere narrower than ``style.gap``. Elsewhere
    (no over-strand found, or above) half the widest outline band of all cords
    plus the gap.
    """
    reach = style.cut_half_length + 0.05
    outer = [p.outer_width() for p in prof]
    widest = max((float(o.max()) for o in outer), default=style.cord_width) / 2 + style.gap
    out = []
    for i, p in enumerate(prof):
        c = np.full(p.cord.crossing_s.shape, widest)
        for k, over in enumerate(overs[i]):
            if over is None or p.cord.above[k]:
                continue
            j, s_o = over
            curve = prof[j].cord.curve
            d = np.abs(curve.s - s_o)
            if curve.closed:
                d = np.mod(d, curve.length)
                d = np.minimum(d, curve.length - d)
            near = d <= reach
            if near.any():
                c[k] = float(outer[j][near].max()) / 2 + style.gap
        out.append(c)
    return out


def _sharpen_each(
    curve: SampledCurve, tips: Tips, bands: list[Band], widths: list[np.ndarray]
) -> list[Band]:
    """:func:`sharpen_tips` one tip at a time, with the layers' widths at that tip."""
    for k in range(len(tips)):
        one = Tips(tips.s[k : k + 1], tips.point[k : k + 1], tips.normal[k : k + 1])
        at = [float(np.interp(tips.s[k], curve.s, wl)) for wl in widths]
        bands = sharpen_tips(curve, one, bands, at)
    return bands


def _dense(band: Band, step: float = 0.02) -> Band:
    """The band with points added along its long straight stretches (a sharpened
    tip's sides), at most ``step`` apart: the same polylines, but the cut
    search, which measures at the points, stays accurate on them."""
    edges = []
    for edge in (band.left, band.right):
        eu, exy = edge.u, edge.xy
        if band.closed:  # the stretch from the last point round to the first
            eu, exy = np.append(eu, eu[0] + band.length), np.vstack([exy, exy[:1]])
        du = np.diff(eu)
        long = np.linalg.norm(np.diff(exy, axis=0), axis=1)
        extra = np.maximum(0, np.ceil(long / step).astype(np.int64) - 1)
        if not extra.any():
            edges.append(edge)
            continue
        seg = np.repeat(np.arange(du.size), extra)
        f = (np.arange(extra.sum()) - np.repeat(np.cumsum(extra) - extra, extra) + 1) / (
            np.repeat(extra, extra) + 1
        )
        u = eu[seg] + f * du[seg]
        xy = exy[seg] + f[:, None] * (exy[seg + 1] - exy[seg])
        if band.closed:
            u = np.where(u >= band.length, u - band.length, u)
        order = np.argsort(np.concatenate([edge.u, u]), kind="stable")
        edges.append(
            Edge(np.concatenate([edge.u, u])[order], np.concatenate([edge.xy, xy])[order])
        )
    return Band(edges[0], edges[1], band.closed, band.length)


def run_polygons(cords: Sequence[CordInput], style: RenderStyle) -> list[list[RunPolygon]]:
    """Per cord, the polygons to fill, in painting order.

    Runs below at their middle come first, then runs above; each run gives
    its outline polygon, then its fill polygon on top. A zero outline width
    leaves only the fill (of half-width w/2); an outline as wide as the cord
    leaves only the outline. A hand-drawn style varies the widths and moves
    the lines (see the module docstring).
    """
    w, ow, clearance = style.cord_width, style.outline_width, style.cut_half_length
    layers = []
    if ow > 0:
        layers.append(("outline", w + ow))
    if w - ow > 0:
        layers.append(("band", w - ow))
    prof = profiles(cords, style) if style.hand_drawn else None
    if prof is not None:
        cords = [p.cord for p in prof]
    index = index_curves([c.curve for c in cords])
    overs = over_strands(cords, w, index)
    local = None
    if prof is None:
        per_cord = [
            sharpen_tips(
                cord.curve,
                cord.tips,
                [inflate(cord.curve, width) for _, width in layers],
                [width for _, width in layers],
            )
            for cord in cords
        ]
    else:
        per_cord = []
        for cord, p in zip(cords, prof, strict=True):
            widths = [
                p.width + p.outline if name == "outline" else p.width - p.outline
                for name, _ in layers
            ]
            bands_of = [inflate(cord.curve, wl) for wl in widths]
            sharp = _sharpen_each(cord.curve, cord.tips, bands_of, widths)
            per_cord.append([_dense(b) for b in sharp] if len(cord.tips) else sharp)
        local = local_clearances(prof, overs, style)
    bands = [[pc[n] for pc in per_cord] for n in range(len(layers))]
    cuts = [occlusion_cuts(cords, b, clearance, w, overs, index, local) for b in bands]
    # Every cord's runs and every layer's edges first, then all cut ends at once.
    pending = []
    for i, cord in enumerate(cords):
        runs = sorted(visible_runs(cord, cuts[0][i], cuts[-1][i]), key=lambda r: r.above)
        for n, (name, _) in enumerate(layers):
            pending.append(
                (
                    i,
                    _layer_edges(
                        name, runs, bands[n][i], n == 0, overs[i],
                        None if local is None else local[i],
                    ),
                )
            )
    ends = np.concatenate([e.ends for _, e in pending]) if pending else np.zeros((0, 2, 2))
    over_of = [o for _, e in pending for o in e.overs]
    if local is None:
        end_clearance: float | np.ndarray = clearance
    else:
        end_clearance = np.array([c for _, e in pending for c in e.clearances], dtype=np.float64)
    traced = trace_ends(ends, over_of, index, end_clearance)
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
    clearances: list[float] = field(default_factory=list)  # per end, with local clearances

    def polygons(self, traced: Sequence[np.ndarray]) -> list[RunPolygon]:
        out: list[RunPolygon] = []
        lo, ro, arc = self.left_at, self.right_at, 0
        for run in self.runs:
            if run.loop:
                out.append(
                    RunPolygon(
                        self.layer, "loop", (self.band.left.xy, self.band.right.xy), run=run
                    )
                )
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
                RunPolygon(
                    self.layer, state, parts, (self.overs[2 * n], self.overs[2 * n + 1]), run
                )
            )
        return out


def _layer_edges(
    layer: str,
    runs: list[Run],
    band: Band,
    outer: bool,
    overs: list[tuple[int, float] | None],
    local: np.ndarray | None = None,
) -> _LayerEdges:
    """Slice the edges of one layer of one cord's runs, all at once.

    ``local``: the cord's per-crossing clearances, recorded per cut end.
    """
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
    clear_of = (
        []
        if local is None
        else [
            float(local[k]) if k is not None else 0.0
            for r in arcs
            for k in (runs[r].stop_cut, runs[r].start_cut)
        ]
    )
    return _LayerEdges(
        layer, runs, band, arcs, left, lo.tolist(), right, ro.tolist(), ends, over_of, clear_of
    )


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
