"""Runs: the visible stretches of a cord, from cut to cut (docs/DESIGN.md §3 step 5).

A cord is drawn as nested filled bands: the outline band of half-width
(w + outline)/2 and, on top of it, the fill band of half-width (w − outline)/2,
so the rim left visible at each side is the outline, centred on the parallel
curves at ±w/2. Each of the four offset curves is cut on its own where it
comes within ``cut_half_length`` of the over-cord's centre line
(:func:`engine.render.occlusion.occlusion_cuts`), and both bands end on the gap
boundary, the parallel curve of the over-cord at that distance
(:func:`engine.render.cut_ends.cut_boundary`), so there is no line across a
cut end and no corner of either band pokes into the gap.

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
from dataclasses import dataclass, field, replace
from itertools import pairwise

import numpy as np

from engine.curves.sampled import SampledCurve
from engine.curves.tips import Tips

from .cut_ends import trace_ends
from .depth import depth_factors, smootherstep
from .inflate import Band, Edge, inflate
from .lookup import index_curves
from .noise import CLIP, cord_noise, jitter_curve
from .occlusion import below_crossings, occlusion_cuts, over_strands, refined_cuts
from .pieces import CordInput, Span
from .style import RenderStyle
from .tips import sharpen_tips

__all__ = [
    "Profile",
    "Run",
    "RunPolygon",
    "fill_inset",
    "local_clearances",
    "profiles",
    "run_polygons",
    "visible_runs",
]

_MIN_SPAN = 1e-6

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
            cue, weight = depth_factors(*args, style.depth)
            width, outline = width * cue, outline * weight
        if style.artifacts is not None:
            art = style.artifacts
            key = i if cord.noise_key is None else cord.noise_key
            noise, jitter = cord_noise(art, key, curve.length, curve.closed)
            room = _room(curve, (width + outline) / 2, CLIP * (art.amplitude / 2 + art.jitter))
            width = width + room * noise(s)
            curve = jitter_curve(curve, jitter, cord.tips.s, room)
        width = np.maximum(width, np.maximum(_MIN_WIDTH * w, outline + 0.01))
        moved = replace(cord, curve=curve)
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
    w, clearance = style.cord_width, style.cut_half_length
    layers = _layers(style)
    prof = profiles(cords, style) if style.hand_drawn else None
    if prof is not None:
        cords = [p.cord for p in prof]
    index = index_curves([c.curve for c in cords])
    overs = over_strands(cords, w, index)
    if prof is None:
        per_cord, local = _plain_bands(cords, layers), None
    else:
        per_cord, local = _hand_drawn_bands(prof, layers), local_clearances(prof, overs, style)
    bands = [[pc[n] for pc in per_cord] for n in range(len(layers))]
    # Closed outlines: the fill is cut one outline width farther from the over-cord
    # than the outline band, so the outline runs across every cut end as well as
    # along both sides. (Both used to end on the same gap boundary; where that
    # boundary runs along a band's side — a shallow or bending crossing — the fill
    # met the gap there and the side lost its outline.)
    inset = [fill_inset(style, prof) if name == "band" else 0.0 for name, _ in layers]
    cuts = [occlusion_cuts(cords, bands[0], clearance + inset[0], w, overs, index, local)]
    cuts.extend(
        _inner_cuts(cuts[0], cords, bands[n], extra, clearance, w, overs, index, local)
        for n, extra in enumerate(inset[1:], start=1)
    )
    # Every cord's runs and every layer's edges first, then all cut ends at once.
    pending = _cord_edges(cords, cuts, bands, layers, overs, local)
    extra_of = {name: extra for (name, _), extra in zip(layers, inset, strict=True)}
    end_clearance = _end_clearances(pending, extra_of, clearance, local)
    return _traced_polygons(pending, len(cords), index, end_clearance)


def _layers(style: RenderStyle) -> list[tuple[str, float]]:
    """The layers every run is drawn in, bottom first: ``(name, width)``, the outline
    band (if the outline has a width) and the fill (if the outline leaves one)."""
    w, ow = style.cord_width, style.outline_width
    layers = []
    if ow > 0:
        layers.append(("outline", w + ow))
    if w - ow > 0:
        layers.append(("band", w - ow))
    return layers


def _plain_bands(cords: Sequence[CordInput], layers: list[tuple[str, float]]) -> list[list[Band]]:
    """Per cord, each layer's band at its one width, sharpened at the cord's tips."""
    widths = [width for _, width in layers]
    return [
        sharpen_tips(cord.curve, cord.tips, [inflate(cord.curve, wl) for wl in widths], widths)
        for cord in cords
    ]


def _hand_drawn_bands(prof: Sequence[Profile], layers: list[tuple[str, float]]
                      ) -> list[list[Band]]:
    """Per cord, each layer's band at the profile's widths, sharpened one tip at a time;
    a cord with tips gets its bands densified for the cut search (:func:`_dense`)."""
    per_cord = []
    for p in prof:
        cord = p.cord
        widths = [
            p.width + p.outline if name == "outline" else p.width - p.outline
            for name, _ in layers
        ]
        bands_of = [inflate(cord.curve, wl) for wl in widths]
        sharp = _sharpen_each(cord.curve, cord.tips, bands_of, widths)
        per_cord.append([_dense(b) for b in sharp] if len(cord.tips) else sharp)
    return per_cord


def _inner_cuts(
    outer: list[np.ndarray],
    cords: Sequence[CordInput],
    bands: list[Band],
    extra: float,
    clearance: float,
    w: float,
    overs: list[list[tuple[int, float] | None]],
    index: Sequence,
    local: list[np.ndarray] | None,
) -> list[np.ndarray]:
    """The cuts of a layer ``extra`` inside the outline band's (``outer``) and cut
    ``extra`` farther from the over-cord.

    They start from the outline band's cuts, not from a search of their own: near a
    break two cords run close and nearly parallel, where a search at the larger
    clearance found a cut a whole cell away from the outline's.
    """
    predicted = _inset_cuts(outer, cords, overs, index, extra)
    refined = refined_cuts(
        predicted, cords, bands, index, overs,
        clearance + extra if local is None else [c + extra for c in local], w,
        bracket=2 * extra)
    # Never less than half the predicted inset beyond the outline's cut: the fill's
    # end stays inside the outline's (beside a pointed tip the distance to the
    # over-cord is not monotonic, and a crossing nearer the outline's cut exists).
    return [np.maximum(r, o + 0.5 * (p - o))
            for r, o, p in zip(refined, outer, predicted, strict=True)]


def _cord_edges(
    cords: Sequence[CordInput],
    cuts: list[list[np.ndarray]],
    bands: list[list[Band]],
    layers: list[tuple[str, float]],
    overs: list[list[tuple[int, float] | None]],
    local: list[np.ndarray] | None,
) -> list[tuple[int, _LayerEdges]]:
    """``(cord, edges)`` of every layer of every cord's runs (runs below first), the
    runs found between the outline band's cuts and the innermost layer's."""
    pending: list[tuple[int, _LayerEdges]] = []
    for i, cord in enumerate(cords):
        runs = sorted(visible_runs(cord, cuts[0][i], cuts[-1][i]), key=lambda r: r.above)
        mine = None if local is None else local[i]
        pending.extend((i, _layer_edges(name, runs, bands[n][i], n == 0, overs[i], mine))
                       for n, (name, _) in enumerate(layers))
    return pending


def _end_clearances(
    pending: list[tuple[int, _LayerEdges]],
    extra_of: dict[str, float],
    clearance: float,
    local: list[np.ndarray] | None,
) -> np.ndarray:
    """Per cut end, in the order of ``pending``, the clearance of the gap boundary it
    follows: the cut's (the style's, or its crossing's local one) plus its layer's inset."""
    if local is None:
        return np.array([clearance + extra_of[e.layer] for _, e in pending
                         for _ in range(len(e.ends))], dtype=np.float64)
    return np.array([c + extra_of[e.layer] for _, e in pending for c in e.clearances],
                    dtype=np.float64)


def _traced_polygons(
    pending: list[tuple[int, _LayerEdges]],
    count: int,
    index: Sequence,
    end_clearance: np.ndarray,
) -> list[list[RunPolygon]]:
    """Every cut end traced at once (:func:`trace_ends`), then per cord (of ``count``)
    its polygons: each run's layers in turn, runs in the order of ``pending``."""
    ends = np.concatenate([e.ends for _, e in pending]) if pending else np.zeros((0, 2, 2))
    over_of = [o for _, e in pending for o in e.overs]
    traced = trace_ends(ends, over_of, index, end_clearance)
    at = 0
    per_cord_layers: list[list[list[RunPolygon]]] = [[] for _ in range(count)]
    for i, edges in pending:
        per_cord_layers[i].append(edges.polygons(traced[at : at + len(edges.ends)]))
        at += len(edges.ends)
    return [
        [p for polys in zip(*per_layer, strict=True) for p in polys]
        for per_layer in per_cord_layers
    ]


#: Largest inset of a fill's cut beyond the outline's, in outline widths (a crossing
#: at 28° needs 4; shallower ones are not drawn by a grid).
_MAX_INSET = 4.0


def _inset_cuts(
    outer: list[np.ndarray],
    cords: Sequence[CordInput],
    overs: list[list[tuple[int, float] | None]],
    index: Sequence,
    extra: float,
) -> list[np.ndarray]:
    """The cuts of an inner layer whose edges lie ``extra`` inside the outer layer's
    and which ends ``extra`` farther from the over-cord.

    Between straight strands crossing at θ (sin θ = T_o × T_u) the outer layer's edge
    at offset e is cut at (c ± e·cos θ)/|sin θ| before and after the crossing; the
    inner one, at offset e − extra and clearance c + extra, ``extra·(1 ∓ cos θ)/|sin θ|``
    farther: ``extra`` at right angles, more on the acute side. Each cut keeps the
    outer layer's curvature corrections, so the two ends stay ``extra`` apart.
    Crossings with no over-strand (symmetric cuts) are lengthened by ``extra``.
    """
    out = [o + extra for o in outer]
    ii, kk, js, s_o, s_u = below_crossings(cords, overs)
    if ii.size == 0:
        return out
    h = 1e-3

    def tangents(owner: np.ndarray, s: np.ndarray) -> np.ndarray:
        t = np.empty((s.size, 2))
        for c in np.unique(owner).tolist():
            at = owner == c
            t[at] = index[c].point_at(s[at] + h) - index[c].point_at(s[at] - h)
        return t / np.linalg.norm(t, axis=1, keepdims=True)

    t_u, t_o = tangents(ii, s_u), tangents(js, s_o)
    sin = t_o[:, 0] * t_u[:, 1] - t_o[:, 1] * t_u[:, 0]
    cos = np.sum(t_o * t_u, axis=1)
    sign = np.where(sin < 0, -1.0, 1.0)
    size = np.maximum(np.abs(sin), 1e-6)
    less = np.minimum(extra * (1 - sign * cos) / size, _MAX_INSET * extra)
    more = np.minimum(extra * (1 + sign * cos) / size, _MAX_INSET * extra)
    # [side (left, right), direction (before, after)]
    delta = np.stack([np.stack([less, more], 1), np.stack([more, less], 1)], 1)
    for i in np.unique(ii).tolist():
        mine = ii == i
        out[i][kk[mine]] = outer[i][kk[mine]] + delta[mine]
    return out


def fill_inset(style: RenderStyle, prof: Sequence[Profile] | None = None) -> float:
    """How much farther from the over-cord the fill is cut than the outline band: the
    outline's width (its widest, with a depth line weight), so the rim left across a
    cut end is at least as wide as the rim along the sides. ``prof``: the cords'
    :func:`profiles` when the style is hand-drawn."""
    if style.outline_width <= 0 or style.cord_width <= style.outline_width:
        return 0.0
    if prof is None:
        return style.outline_width
    return max((float(p.outline.max()) for p in prof), default=style.outline_width)


@dataclass(eq=False)
class _LayerEdges:
    """One layer of one cord's runs: edges sliced, cut ends still to trace."""

    layer: str
    runs: list[Run]
    band: Band
    left: np.ndarray
    left_at: list[int]
    right: np.ndarray
    right_at: list[int]
    ends: np.ndarray  # (2 per run that is not a loop, 2, 2): its stop end, then its start end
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
        return _LayerEdges(layer, runs, band, empty, [0], empty, [0], np.zeros((0, 2, 2)), [])
    left, lo = band.slices("left", [sp.left[0] for sp in spans], [sp.left[1] for sp in spans])
    right, ro = band.slices(
        "right", [sp.right[0] for sp in spans], [sp.right[1] for sp in spans]
    )
    # Per run: the stop end from left[-1] to right[-1], the start end from right[0] to left[0].
    ends = np.stack(
        [left[lo[1:] - 1], right[ro[1:] - 1], right[ro[:-1]], left[lo[:-1]]], axis=1
    ).reshape(-1, 2, 2)
    over_of, clear_of = _end_cuts([runs[r] for r in arcs], overs, local)
    return _LayerEdges(
        layer, runs, band, left, lo.tolist(), right, ro.tolist(), ends, over_of, clear_of
    )


def _end_cuts(
    arcs: list[Run], overs: list[tuple[int, float] | None], local: np.ndarray | None
) -> tuple[list[tuple[int, float] | None], list[float]]:
    """Per end of the runs ``arcs`` (stop, then start): the over-strand its cut follows
    and, with ``local`` clearances, its clearance (None and 0 at an open cord's end)."""
    cut_of = [k for run in arcs for k in (run.stop_cut, run.start_cut)]
    over_of = [overs[k] if k is not None else None for k in cut_of]
    if local is None:
        return over_of, []
    return over_of, [float(local[k]) if k is not None else 0.0 for k in cut_of]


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
    # Plain floats: one run costs a few additions, not numpy scalar arithmetic.
    at = s.tolist()
    edges = (outer_cuts.tolist(), inner_cuts.tolist())
    kept: list[tuple[Span, Span, int | None, int | None]] = []
    for start, stop, shift in _run_bounds(below, curve.closed, length):
        spans = [_edge_spans(cuts, at, start, stop, shift, length) for cuts in edges]
        if any(b - a <= _MIN_SPAN for sp in spans for a, b in (sp.left, sp.right)):
            continue
        kept.append((spans[0], spans[1], start, stop))
    middles = np.array([(outer.left[0] + outer.left[1]) / 2 for outer, _, _, _ in kept])
    states = _states_at(cord, middles)
    return [Run(outer, inner, state, start, stop)
            for (outer, inner, start, stop), state in zip(kept, states, strict=True)]


def _run_bounds(below: list[int], closed: bool, length: float
                ) -> list[tuple[int | None, int | None, float]]:
    """``(start, stop, shift of stop)`` of every run: the below crossings it lies between
    (None at an open cord's end); a closed cord's last run ends past its length."""
    if closed:
        bounds: list[tuple[int | None, int | None, float]] = []
        for n, k in enumerate(below):
            nxt = below[(n + 1) % len(below)]
            bounds.append((k, nxt, length if nxt <= k else 0.0))
        return bounds
    ends: list[int | None] = [None, *below, None]
    return [(a, b, 0.0) for a, b in pairwise(ends)]


def _edge_spans(cuts: list, at: list[float], start: int | None, stop: int | None,
                shift: float, length: float) -> Span:
    """A run's interval on each edge of one layer, from its start cut to its stop cut
    (``cuts``: the layer's offsets per crossing, ``at``: the crossings' arc lengths)."""
    side_spans = []
    for side in (0, 1):
        a = 0.0 if start is None else at[start] + cuts[start][side][1]
        b = length if stop is None else at[stop] + shift - cuts[stop][side][0]
        side_spans.append((a, b))
    return Span(*side_spans)


def _states_at(cord: CordInput, u: np.ndarray) -> list[bool]:
    """The crossing state of the piece holding each arc length ``u`` (its nearest
    crossing, the lower-numbered one on a tie): the two crossings either side of
    ``u``, found by bisection (crossing arc lengths strictly increase)."""
    s, length, m = cord.crossing_s, cord.curve.length, cord.crossing_s.size
    if u.size == 0:
        return []
    closed = cord.curve.closed
    uu = u % length if closed else u
    right = np.searchsorted(s, uu)
    if closed:
        pair = np.stack([(right - 1) % m, right % m], axis=1)
    else:
        pair = np.stack([np.clip(right - 1, 0, m - 1), np.clip(right, 0, m - 1)], axis=1)
    pair.sort(axis=1)  # lower index first: it wins a tie, as argmin's first minimum
    gap = np.abs(s[pair] - uu[:, None])
    if closed:
        gap = np.minimum(gap, length - gap)
    nearest = np.where(gap[:, 1] < gap[:, 0], pair[:, 1], pair[:, 0])
    return cord.above[nearest].tolist()
