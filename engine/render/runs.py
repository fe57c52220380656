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
    overs = over_strands(cords, w)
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
    cuts = [occlusion_cuts(cords, b, clearance, w, overs) for b in bands]
    out = []
    for i, cord in enumerate(cords):
        polygons = []
        for run in sorted(visible_runs(cord, cuts[0][i], cuts[-1][i]), key=lambda r: r.above):
            state = "loop" if run.loop else "above" if run.above else "below"
            for n, (name, _) in enumerate(layers):
                span = run.outer if n == 0 else run.inner
                polygons.append(
                    _polygon(name, state, run, span, bands[n][i], cords, overs[i], clearance)
                )
        out.append(polygons)
    return out


def _polygon(
    layer: str,
    state: str,
    run: Run,
    span: Span,
    band: Band,
    cords: Sequence[CordInput],
    overs: list[tuple[int, float] | None],
    clearance: float,
) -> RunPolygon:
    if run.loop:
        return RunPolygon(layer, state, (band.left.xy, band.right.xy))
    left, right = band.slice(*span.left, right=span.right)

    def across(k: int | None, p: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, tuple | None]:
        over = overs[k] if k is not None else None
        if over is None:
            return np.stack([p, q]), None
        j, s_over = over
        return cut_boundary(p, q, cords[j].curve, s_over, clearance), over

    stop, stop_over = across(run.stop_cut, left[-1], right[-1])
    start, start_over = across(run.start_cut, right[0], left[0])
    return RunPolygon(layer, state, (left, stop, right[::-1], start), (stop_over, start_over))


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
    p: np.ndarray, q: np.ndarray, over: SampledCurve, s_over: float, clearance: float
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

    Returns:
        (K, 2) points, ``p`` first and ``q`` last, every one at ``clearance``
        from the over-cord's centre line; just ``[p, q]`` when the two are not
        on one side of the over-cord at about ``clearance`` (no boundary to
        follow).
    """
    chord = np.stack([p, q])
    reach = 2 * clearance + float(np.linalg.norm(q - p))
    t = _window(over, s_over - reach, s_over + reach)
    if t.size < 2:
        return chord
    line = over.point_at(t)  # the centre line's own vertices: exactly its polyline
    feet = [_foot(line, t, x) for x in (p, q)]
    if any(f is None for f in feet):
        return chord
    (tp, dp, sp), (tq, dq, sq) = feet  # type: ignore[misc]
    if sp != sq or abs(dp - clearance) > 1e-2 or abs(dq - clearance) > 1e-2:
        return chord
    k = max(2, int(np.ceil(abs(tq - tp) / BOUNDARY_STEP)) + 1)
    tt = np.linspace(tp, tq, k)
    h = BOUNDARY_STEP / 8
    at, ahead, behind = np.split(over.point_at(np.concatenate([tt, tt + h, tt - h])), 3)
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
