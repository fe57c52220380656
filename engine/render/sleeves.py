"""Sleeve lines on rendered cords (issue 4, "Sleeves"; seed §3, Figure 7).

A knotwork cord carries the lines of the sleeves fitted along it
(``CordInput.sleeve_lines``, from :func:`engine.elements.sleeve.sleeve_lines`).
Their exterior lines are the band's edges, which the band renderer already
draws as the outline rims, so only the *interior* lines are stroked here: one
stroke set per visible run, drawn on top of that run's fill polygon.

Each line is clipped to its run by arc length: a point is kept when its
``sigma`` lies inside the run's interval — from the start cut's crossing plus
its clearance to the stop cut's crossing minus its clearance, the stroke's
round cap added — and, where the over-strand of a cut is known, when it is at
least the clearance (plus the cap) from the over-cord's centre line, the gap
boundary the band itself ends on. So no interior line enters a gap. A line
leaving its run is split into several polylines — except the lines of a
*mark* (a chevron: :mod:`engine.elements.sleeve`), which are kept whole or
dropped whole with their mark, so a gap never leaves half a V or a sliver of
an arm.

With a hand-drawn style (artifacts or depth) the lines follow the varying band:
a point at offset ``d`` from the centre line is placed at
``c'(σ) + d·w(σ)/w·N'(σ)`` on the profiled centre line ``c'``; a mark moves
rigidly with the frame at its centre, its offsets across the cord scaled by
``w(σ_c)/w``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from engine.elements.frame import curve_frame

from .lookup import index_curves
from .occlusion import over_strands
from .pieces import CordInput
from .runs import Run, local_clearances, profiles
from .style import RenderStyle

__all__ = ["place_lines", "sleeve_strokes"]

#: Arc-length step (cells) of the over-cord polyline the gap test measures against.
_OVER_STEP = 0.005


#: A placed interior line: points, their σ, closed, and its mark number (None: no mark).
Placed = tuple[np.ndarray, np.ndarray, bool, int | None]


def place_lines(
    cord: CordInput, moved: CordInput | None, width: np.ndarray | None, w: float
) -> list[Placed]:
    """The cord's interior sleeve lines as ``(xy, sigma, closed, mark)``.

    ``moved`` and ``width``: the cord as a hand-drawn profile draws it (its
    centre line and (N,) widths); None for the exact band, which keeps ``xy``.
    """
    out: list[Placed] = []
    for line in cord.sleeve_lines:
        if getattr(line, "exterior", False):
            continue
        xy = np.asarray(line.xy, dtype=np.float64)
        sigma = np.asarray(line.sigma, dtype=np.float64)
        if len(xy) < 2:
            continue
        mark = getattr(line, "mark", None)
        centre = getattr(line, "centre", None)
        if moved is not None and width is not None:
            curve = moved.curve
            period = curve.length if curve.closed else None
            if mark is not None and centre is not None:
                at = np.array([centre])
                p, t, n = curve_frame(cord.curve, at)
                p2, t2, n2 = curve_frame(curve, at)
                scale = float(np.interp(centre, curve.s, width, period=period)) / w
                rel = xy - p
                a, b = rel @ t[0], rel @ n[0]
                xy = p2 + a[:, None] * t2 + (b * scale)[:, None] * n2
            else:
                p, _, n = curve_frame(cord.curve, sigma)
                d = np.einsum("ij,ij->i", xy - p, n)
                scale = np.interp(sigma, curve.s, width, period=period) / w
                p2, _, n2 = curve_frame(curve, sigma)
                xy = p2 + (d * scale)[:, None] * n2
        out.append((xy, sigma, bool(line.closed), mark))
    return out


def _distance_to_polyline(pts: np.ndarray, line: np.ndarray) -> np.ndarray:
    """(k,) distance of every point to the polyline ``line`` (n, 2)."""
    a, d = line[:-1], np.diff(line, axis=0)
    dd = np.einsum("ij,ij->i", d, d)
    rel = pts[:, None, :] - a[None]
    f = np.clip(np.einsum("kij,ij->ki", rel, d) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    foot = a[None] + f[..., None] * d[None]
    return np.linalg.norm(pts[:, None, :] - foot, axis=-1).min(axis=1)


def _split(xy: np.ndarray, keep: np.ndarray, closed: bool) -> list[np.ndarray]:
    """The stretches of ``xy`` where ``keep`` holds, each of two points or more."""
    if keep.all():
        return [np.vstack([xy, xy[:1]]) if closed else xy]
    if not keep.any():
        return []
    edges = np.diff(np.concatenate([[0], keep.astype(np.int8), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    pieces = [xy[a:b] for a, b in zip(starts.tolist(), stops.tolist(), strict=True)]
    if closed and keep[0] and keep[-1] and len(pieces) > 1:
        pieces = [np.vstack([pieces[-1], pieces[0]]), *pieces[1:-1]]
    return [p for p in pieces if len(p) >= 2]


def _clip(
    lines: list[Placed],
    run: Run,
    cord: CordInput,
    overs: list[tuple[int, float] | None],
    clearance: np.ndarray,
    cords: Sequence[CordInput],
    cap: float,
) -> list[np.ndarray]:
    """The pieces of ``lines`` inside ``run`` and outside its gaps."""
    if run.loop:
        return [piece for xy, _, closed, _ in lines
                for piece in _split(xy, np.ones(len(xy), bool), closed)]
    curve, s = cord.curve, cord.crossing_s
    length = float(curve.length)
    lo, hi = -np.inf, np.inf
    ends = []
    if run.start_cut is not None:
        k = run.start_cut
        lo = float(s[k] + clearance[k] + cap)
        ends.append(k)
    if run.stop_cut is not None:
        k = run.stop_cut
        shift = length if (curve.closed and run.start_cut is not None
                           and s[k] <= s[run.start_cut]) else 0.0
        hi = float(s[k] + shift - clearance[k] - cap)
        ends.append(k)
    # The band's own fill edges start and stop no earlier / later than these.
    lo = max(lo, run.inner.left[0], run.inner.right[0])
    hi = min(hi, run.inner.left[1], run.inner.right[1])
    gaps = []
    for k in dict.fromkeys(ends):
        over = overs[k]
        if over is None:
            continue
        j, s_o = over
        oc = cords[j].curve
        reach = 2 * float(clearance[k]) + 1.0
        a, b = s_o - reach, s_o + reach
        if not oc.closed:
            a, b = max(a, 0.0), min(b, float(oc.length))
        t = np.linspace(a, b, max(2, int(np.ceil((b - a) / _OVER_STEP)) + 1))
        gaps.append((oc.point_at(t), float(clearance[k]) + cap))
    kept = []
    whole: dict[int, bool] = {}  # mark → every point of every line of it kept
    for xy, sigma, _closed, mark in lines:
        if curve.closed:
            keep = np.zeros(len(sigma), dtype=bool)
            for turn in (-length, 0.0, length):
                keep |= (sigma + turn >= lo) & (sigma + turn <= hi)
        else:
            keep = (sigma >= lo) & (sigma <= hi)
        for over_line, safe in gaps:
            at = np.flatnonzero(keep)
            if at.size:
                keep[at] = _distance_to_polyline(xy[at], over_line) >= safe
        if mark is not None:
            whole[mark] = whole.get(mark, True) and bool(keep.all())
        kept.append(keep)
    out = []
    for (xy, _, closed, mark), keep in zip(lines, kept, strict=True):
        if mark is None:
            out.extend(_split(xy, keep, closed))
        elif whole[mark]:
            out.append(np.vstack([xy, xy[:1]]) if closed else xy)
    return out


def sleeve_strokes(
    cords: Sequence[CordInput], style: RenderStyle, runs: Sequence[Sequence[Run]]
) -> list[list[list[np.ndarray]]]:
    """Per cord, per run (``runs[i]``), the interior sleeve polylines to stroke.

    Empty lists when ``style.sleeves`` is None or a cord has no sleeve lines.
    """
    if style.sleeves is None or not any(c.sleeve_lines for c in cords):
        return [[[] for _ in r] for r in runs]
    w = style.cord_width
    cap = style.sleeves.interior_width / 2
    moved: list[Any] = [None] * len(cords)
    widths: list[Any] = [None] * len(cords)
    if style.hand_drawn:
        prof = profiles(cords, style)
        placed = [p.cord for p in prof]
        moved, widths = placed, [p.width for p in prof]
        overs = over_strands(placed, w, index_curves([c.curve for c in placed]))
        clear = local_clearances(prof, overs, style)
    else:
        placed = list(cords)
        overs = over_strands(placed, w, index_curves([c.curve for c in placed]))
        clear = [np.full(c.crossing_s.shape, style.cut_half_length) for c in placed]
    out = []
    for i, cord in enumerate(cords):
        lines = place_lines(cord, moved[i], widths[i], w)
        out.append([_clip(lines, run, placed[i], overs[i], clear[i], placed, cap)
                    for run in runs[i]])
    return out
