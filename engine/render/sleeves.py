"""Sleeve lines on rendered cords (issue 4, "Sleeves"; seed §3, Figure 7).

A knotwork cord carries the plan of its sleeves (``CordInput.sleeve_plan``, an
:class:`engine.elements.sleeve_layout.SleevePlan`), laid out here over what is
visible of it (:func:`laid_lines`): the gaps between its runs' visible spans —
where both edges of a run's fill are drawn — are hidden, so the marks (chevrons)
of every visible piece are evenly spaced over it and all of one size, none laid
where a gap would swallow it. (A cord may instead carry lines already fitted,
``CordInput.sleeve_lines``.) The exterior lines are the band's edges, which the
band renderer draws as the outline rims, so only the *interior* lines are
stroked: one stroke set per visible run, drawn on top of that run's fill.

Each line is clipped to its run. Where a cut has a known over-strand the line
ends on the gap boundary the fill itself ends on, moved in by the stroke's cap:
a point is kept when it is at least the fill's clearance (the cut's, plus the
fill's inset; no less than the fill's cut corners stand off) plus the cap from
the over-cord's centre line — measured only for the run's points near that end
(within a reach of the crossing along the cord), against only the over-strand's
passage through that crossing. (Measured against the over-cord a cell and a half
either way, as it first was, the same cord coming back beside or under the piece
— a 2 × 20 border loops round within that — cut a double line into four dashes
on every straight piece and left dots on the loops.) With the run's fill polygon
known (the scene passes it) the points near a cut end also keep their cap from
the fill's boundary there. Elsewhere (an open end, a cut without an
over-strand) the line ends at the fill's arc length. A line leaving its run is
split into several polylines, and a piece shorter than half the cord width (a
dot, a dash) is not drawn — except the lines of a *mark*
(:mod:`engine.elements.sleeve`), which are kept whole or dropped whole with
their mark, so a gap never leaves half a V or a sliver of an arm.

Lines keep inside a fill too narrow for them and their stroke (thin cords, a
thick interior stroke): a line is drawn no farther out than the fill's
half-width less the cap, a mark is narrowed across (every mark of a plain cord
alike). At a pointed tip the lines follow the band's straight legs
(:mod:`engine.render.sleeve_tips`); a mark there is drawn only if it lies inside
the fill as drawn.

With a hand-drawn style (artifacts or depth) the lines follow the varying band:
a point at offset ``d`` from the centre line is placed at
``c'(σ) + d·w(σ)/w·N'(σ)`` on the profiled centre line ``c'``; a mark moves
rigidly with the frame at its centre, its offsets across the cord scaled by
``w(σ_c)/w``.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from engine.elements.frame import curve_frame

from .lookup import index_curves
from .occlusion import over_strands
from .pieces import CordInput
from .runs import Run, RunPolygon, fill_inset, local_clearances, profiles
from .sleeve_clip import Placed, clip_lines
from .sleeve_tips import TipZone, sharpen_lines, tip_zones
from .style import RenderStyle

__all__ = ["laid_lines", "place_lines", "sleeve_strokes"]

#: How much closer than its fill's edge less its cap a line's centre stays where the
#: fill is too narrow for it (cells): the edge and the line are both thinned for
#: output, and a hand-drawn band's legs at a pointed tip take its width at the tip.
_ROOM_MARGIN = 0.005


def place_lines(
    cord: CordInput,
    moved: CordInput | None,
    width: np.ndarray | None,
    w: float,
    zones: Sequence[TipZone] = (),
    room: float | np.ndarray | None = None,
) -> list[Placed]:
    """The cord's interior sleeve lines as ``(xy, sigma, closed, mark)``.

    ``moved`` and ``width``: the cord as a hand-drawn profile draws it (its
    centre line and (N,) widths); None for the exact band. ``zones``: the cord's
    pointed tips as its band is sharpened (:func:`engine.render.sleeve_tips.tip_zones`
    of the drawn centre line), where the lines are moved onto the tips' legs.
    ``room``: how far from the drawn centre line a line's centre may lie (the
    fill's half-width less the stroke's cap; one value or one per sample): a line
    farther out is drawn at that distance, a mark is narrowed across to fit, so
    no stroke pokes out of a narrow fill onto its outline. None: as fitted.
    """
    curve = cord.curve if moved is None else moved.curve
    hand = moved is not None and width is not None
    placed: list[tuple[Any, np.ndarray, np.ndarray, Any]] = []
    for line in cord.sleeve_lines:
        one = _laid(cord, curve, line, width, w, room, hand)
        if one is not None:
            placed.append(one)
    # One room for the whole cord: every mark narrowed alike, so all keep one size.
    shrinks = [g[5] for _, _, _, g in placed if g is not None]
    least = min(shrinks, default=1.0) if room is not None and not np.ndim(room) else None
    return [_finished(curve, zones, line, sigma, xy, glyph, least)
            for line, sigma, xy, glyph in placed]


def _laid(
    cord: CordInput,
    curve: Any,
    line: Any,
    width: np.ndarray | None,
    w: float,
    room: float | np.ndarray | None,
    hand: bool,
) -> tuple[Any, np.ndarray, np.ndarray, Any] | None:
    """``(line, sigma, xy, glyph)``: an interior line on the drawn centre line ``curve``,
    a mark's as a glyph still to narrow (:func:`_glyph`), any other moved onto the
    hand-drawn band and kept to the ``room``; None for an exterior line or a point."""
    if getattr(line, "exterior", False):
        return None
    xy = np.asarray(line.xy, dtype=np.float64)
    sigma = np.asarray(line.sigma, dtype=np.float64)
    if len(xy) < 2:
        return None
    mark = getattr(line, "mark", None)
    centre = getattr(line, "centre", None)
    if mark is not None and centre is not None:
        return (line, sigma, *_glyph(cord, curve, xy, centre, width, w, room))
    if hand or room is not None:
        period = curve.length if curve.closed else None
        p, _, n = curve_frame(cord.curve, sigma)
        d = np.einsum("ij,ij->i", xy - p, n)
        if hand and width is not None:  # (hand implies a width: said again for mypy)
            d = d * np.interp(sigma, curve.s, width, period=period) / w
            p, _, n = curve_frame(curve, sigma)
        if room is not None:
            fit = np.interp(sigma, curve.s, room, period=period) if np.ndim(room) else room
            d = np.sign(d) * np.minimum(np.abs(d), np.maximum(fit, 0.0))
        xy = p + d[:, None] * n
    return (line, sigma, xy, None)


def _finished(curve: Any, zones: Sequence[TipZone], line: Any, sigma: np.ndarray,
              xy: np.ndarray, glyph: Any, least: float | None) -> Placed:
    """A laid line as placed: a mark's glyph narrowed (by its own shrink, or the cord's
    ``least``), then moved onto the legs of the pointed tips (``zones``)."""
    if glyph is not None:
        (a, b, p, t, n), shrink = glyph[:5], glyph[5] if least is None else least
        xy = p + a[:, None] * t + (b * shrink)[:, None] * n
    mark = getattr(line, "mark", None)
    if zones:
        xy, sigma = sharpen_lines(curve, list(zones), xy, sigma,
                                  getattr(line, "centre", None) if mark is not None else None)
    return (xy, sigma, bool(line.closed), mark)


def _glyph(
    cord: CordInput,
    curve: Any,
    xy: np.ndarray,
    centre: float,
    width: np.ndarray | None,
    w: float,
    room: float | np.ndarray | None,
) -> tuple[np.ndarray, tuple]:
    """A mark's line as a rigid glyph on the drawn centre line: its points ``(a, b)``
    along and across the frame at the mark's centre (across scaled by the hand-drawn
    width there), that frame ``p, t, n``, and how much to narrow it across so that it
    keeps to ``room`` (1: not at all). Returns the points as placed unnarrowed, and
    ``(a, b, p, t, n, shrink)``."""
    period = curve.length if curve.closed else None
    at = np.array([centre])
    p, t, n = curve_frame(cord.curve, at)
    rel = xy - p
    a, b = rel @ t[0], rel @ n[0]
    if width is not None and curve is not cord.curve:
        b = b * float(np.interp(centre, curve.s, width, period=period)) / w
        p, t, n = curve_frame(curve, at)
    placed = p + a[:, None] * t + b[:, None] * n
    shrink = 1.0
    if room is not None and b.size:
        # How far past its room each point of the rigid V lies from the centre line
        # (measured across the cord where the point is: a V on a bend stands off the
        # curve's outer side), taken off its width.
        here = centre + a
        q, _, m = curve_frame(curve, here)
        fit = np.interp(here, curve.s, room, period=period) if np.ndim(room) \
            else np.full(here.shape, float(room))
        over = float(np.max(np.abs(np.einsum("ij,ij->i", placed - q, m)) - fit))
        widest = float(np.abs(b).max())
        if over > 0.0 and widest > 0.0:
            shrink = max(widest - over, 0.0) / widest
    return placed, (a, b, p, t, n, shrink)


def laid_lines(cord: CordInput, runs: Sequence[Run]) -> tuple[Any, ...]:
    """The cord's interior sleeve lines: its plan (``CordInput.sleeve_plan``) fitted
    over the visible spans of its ``runs``, or else its ``sleeve_lines``."""
    if cord.sleeve_plan is None:
        return tuple(cord.sleeve_lines)
    return tuple(cord.sleeve_plan.fit(_hidden(runs, cord.curve), interior=True))


def _hidden(runs: Sequence[Run], curve: Any) -> np.ndarray:
    """(k, 2) arc-length intervals of a cord outside its runs' visible spans (where
    both edges of the fill are drawn): the gaps round its below crossings."""
    if not runs or any(r.loop for r in runs):
        return np.zeros((0, 2))
    length = float(curve.length)
    spans = sorted((max(r.inner.left[0], r.inner.right[0]),
                    min(r.inner.left[1], r.inner.right[1])) for r in runs)
    if curve.closed:
        spans = sorted((a % length, a % length + (b - a)) for a, b in spans)
        after = [(spans[-1][1], spans[0][0] + length)]
        before: list[tuple[float, float]] = []
    else:
        before, after = [(-1.0, spans[0][0])], [(spans[-1][1], length + 1.0)]
    between = [(b, a) for (_, b), (a, _) in itertools.pairwise(spans)]
    return np.array(before + between + after, dtype=np.float64).reshape(-1, 2)


@dataclass(frozen=True, eq=False)
class _DrawnCords:
    """The cords as their bands are drawn, what the sleeve lines follow and keep inside.

    Per cord: ``placed``, the cord as drawn (moved by a hand-drawn style's jitter);
    ``moved`` and ``widths``, its hand-drawn centre line and widths (None: the exact
    band); ``outlines``, the outline band's width; ``overs``, each crossing's
    over-strand; ``clear``, per crossing how far from the over-cord the fill ends;
    ``halves``, the fill's half-width (one value, or one per sample).
    """

    placed: list[CordInput]
    moved: list[Any]
    widths: list[Any]
    outlines: list[Any]
    overs: list[list[tuple[int, float] | None]]
    clear: list[np.ndarray]
    halves: list[Any]


def _drawn_cords(cords: Sequence[CordInput], style: RenderStyle) -> _DrawnCords:
    """:class:`_DrawnCords` for ``style``: its profiles if it is hand-drawn."""
    w = style.cord_width
    if style.hand_drawn:
        prof = profiles(cords, style)
        placed = [p.cord for p in prof]
        overs = over_strands(placed, w, index_curves([c.curve for c in placed]))
        inset = fill_inset(style, prof)
        return _DrawnCords(
            placed, list(placed), [p.width for p in prof], [p.width + p.outline for p in prof],
            overs, [c + inset for c in local_clearances(prof, overs, style)],
            [np.maximum(p.width - p.outline, 0.0) / 2 for p in prof])
    placed = list(cords)
    overs = over_strands(placed, w, index_curves([c.curve for c in placed]))
    inset = fill_inset(style)
    return _DrawnCords(
        placed, [None] * len(cords), [None] * len(cords),
        [w + style.outline_width] * len(cords), overs,
        [np.full(c.crossing_s.shape, style.cut_half_length + inset) for c in placed],
        [max(w - style.outline_width, 0.0) / 2] * len(cords))


def sleeve_strokes(
    cords: Sequence[CordInput],
    style: RenderStyle,
    runs: Sequence[Sequence[Run]],
    fills: Sequence[Sequence[RunPolygon | None]] | None = None,
) -> list[list[list[np.ndarray]]]:
    """Per cord, per run (``runs[i]``), the interior sleeve polylines to stroke.

    ``fills``: per cord, per run, its fill polygon as drawn (or None), which the
    lines keep their caps inside near the cut ends. Empty lists when
    ``style.sleeves`` is None or a cord has no sleeves.
    """
    if style.sleeves is None or not any(c.sleeve_lines or c.sleeve_plan is not None
                                        for c in cords):
        return [[[] for _ in r] for r in runs]
    w = style.cord_width
    cap = style.sleeves.interior_width / 2
    drawn = _drawn_cords(cords, style)
    out: list[list[list[np.ndarray]]] = []
    for i, cord in enumerate(cords):
        laid = laid_lines(cord, runs[i])
        if not laid:
            out.append([[] for _ in runs[i]])
            continue
        placed = drawn.placed[i]
        zones = tip_zones(placed.curve, placed.tips, drawn.outlines[i])
        lines = place_lines(replace(cord, sleeve_lines=laid), drawn.moved[i], drawn.widths[i],
                            w, zones, room=drawn.halves[i] - cap - _ROOM_MARGIN)
        fill_of = [None] * len(runs[i]) if fills is None else fills[i]
        out.append([clip_lines(lines, run, placed, drawn.overs[i], drawn.clear[i], drawn.placed,
                               cap, w, drawn.halves[i], fill)
                    for run, fill in zip(runs[i], fill_of, strict=True)])
    return out
