"""Clipping sleeve lines to a visible run (:mod:`engine.render.sleeves`).

A line keeps to its run's fill: where a cut has a known over-strand it ends on
the gap boundary the fill ends on, moved in by the stroke's cap — measured only
near that end, against only the over-strand's passage through the crossing —
and, the fill polygon being known, keeps its cap from the fill's boundary there;
elsewhere it ends at the fill's arc length. A line leaving its run is split,
pieces shorter than half the cord width dropped; a mark is kept or dropped whole.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from engine.elements.frame import curve_frame

from .pieces import CordInput
from .runs import Run, RunPolygon
from .tips import TIP_REACH

__all__ = ["Placed", "clip_lines", "distance_to_polyline"]

#: A placed interior line: points, their σ, closed, and its mark number (None: no mark).
Placed = tuple[np.ndarray, np.ndarray, bool, int | None]

#: Arc-length step (cells) of the over-cord polyline the gap test measures against:
#: measured to its nearest vertex, a distance ~0.3 away is overestimated by at most
#: (step/2)²/(2·0.3) ≈ 1e-5.
_OVER_STEP = 0.005
#: Shortest stretch of a line (not of a mark) drawn, in cord widths: a shorter one
#: left by a cut reads as a stray dot or dash, not as a line.
_MIN_LINE = 0.5

def distance_to_polyline(pts: np.ndarray, line: np.ndarray) -> np.ndarray:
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


def clip_lines(
    lines: list[Placed],
    run: Run,
    cord: CordInput,
    overs: list[tuple[int, float] | None],
    clearance: np.ndarray,
    cords: Sequence[CordInput],
    cap: float,
    w: float,
    half: float | np.ndarray,
    fill: RunPolygon | None = None,
) -> list[np.ndarray]:
    """The pieces of ``lines`` inside ``run``'s fill and outside its gaps.

    ``clearance``: per crossing, how far from the over-cord's centre line the
    run's fill ends (the cut's clearance plus the fill's inset); ``half``: the
    fill's half-width (one value, or one per sample of the cord); ``fill``: the
    run's fill polygon as drawn, if known: near each cut end the lines also keep
    their cap from its boundary there (the end and the edges beside it), where a
    hand-drawn band's edges wander nearer the over-cord than its end.
    """
    if run.loop:
        return [piece for xy, _, closed, _ in lines
                for piece in _split(xy, np.ones(len(xy), bool), closed)]
    lo, hi, ends = _span(run, cord, overs, clearance, cap)
    gaps = _gaps(ends, run, cord, overs, clearance, cords, cap, w, half, fill)
    kept = []
    whole: dict[int, bool] = {}  # mark → every point of every line of it kept
    for xy, sigma, _closed, mark in lines:
        found = _kept(xy, sigma, cord.curve, lo, hi, gaps, cap)
        keep = None if found is None else found[1]
        if found is not None and mark is not None and fill is not None:
            keep = _clear_of_tip_corner(xy, found, cord, fill, cap)
        if mark is not None:
            whole[mark] = whole.get(mark, True) and keep is not None and bool(keep.all())
        kept.append(keep)
    return _drawn(lines, kept, whole, w)


def _drawn(lines: list[Placed], kept: list[np.ndarray | None], whole: dict[int, bool],
           w: float) -> list[np.ndarray]:
    """What is drawn of the lines: a line's stretches that are kept, each at least
    half a cord width (``w``) long; a mark's lines whole, if all of them are kept."""
    out: list[np.ndarray] = []
    for (xy, _, closed, mark), keep in zip(lines, kept, strict=True):
        if keep is None:
            continue
        if mark is None:
            out.extend(p for p in _split(xy, keep, closed) if _length(p) >= _MIN_LINE * w)
        elif whole[mark]:
            out.append(np.vstack([xy, xy[:1]]) if closed else xy)
    return out


def _span(run: Run, cord: CordInput, overs: list[tuple[int, float] | None],
          clearance: np.ndarray, cap: float
          ) -> tuple[float, float, list[tuple[int, float]]]:
    """``(lo, hi, ends)``: the σ span of the run the lines may fill, and its cut ends as
    ``(cut, its crossing's σ as this run counts it)``, start first.

    Where the run's fill is cut at a crossing with a known over-strand, the lines end
    on the same gap boundary moved in by the stroke's cap (:func:`_gaps`), so the span
    reaches the crossing; elsewhere — an open cord's end, a cut with no over-strand
    (symmetric) — it ends at the same arc length as the fill, less the cap.
    """
    curve, s = cord.curve, cord.crossing_s
    lo = max(run.inner.left[0], run.inner.right[0]) + cap
    hi = min(run.inner.left[1], run.inner.right[1]) - cap
    ends: list[tuple[int, float]] = []
    if run.start_cut is not None:
        k = run.start_cut
        lo = float(s[k]) if overs[k] is not None else float(s[k] + clearance[k] + cap)
        ends.append((k, float(s[k])))
    if run.stop_cut is not None:
        k = run.stop_cut
        shift = float(curve.length) if (curve.closed and run.start_cut is not None
                                        and s[k] <= s[run.start_cut]) else 0.0
        at = float(s[k] + shift)
        hi = at if overs[k] is not None else float(at - clearance[k] - cap)
        ends.append((k, at))
    return lo, hi, ends


@dataclass(frozen=True, eq=False)
class _Gap:
    """The gap of one cut end: the run's points within ``reach`` (along the cord) of the
    crossing at σ ``at`` keep ``safe`` from the over-strand's passage (``over_line``,
    its points) and the cap from the fill's ``border`` there."""

    at: float
    reach: float
    over_line: cKDTree
    safe: float
    border: list[np.ndarray]


def _gaps(
    ends: list[tuple[int, float]],
    run: Run,
    cord: CordInput,
    overs: list[tuple[int, float] | None],
    clearance: np.ndarray,
    cords: Sequence[CordInput],
    cap: float,
    w: float,
    half: float | np.ndarray,
    fill: RunPolygon | None,
) -> list[_Gap]:
    """The gap of every cut end with a known over-strand.

    The gap of a cut is where this run's end passes under the over-strand: only the
    run's points near that end (within ``reach`` of the crossing along this cord) are
    measured, against only the over-strand's passage through the crossing (within
    ``reach`` of it along the over-cord). Farther on, the same over-cord may come back
    beside or under this run (a tight border loops round within a cell and a half),
    and measuring against it there cut the sleeve lines of a piece into dashes where
    the piece is itself above.
    """
    gaps = []
    borders = _borders(fill, run, w + float(np.max(clearance, initial=0.0)))
    for (k, at_s), corners, border in zip(ends, _corners(run, cord.curve, half, ends), borders,
                                          strict=True):
        over = overs[k]
        if over is None:
            continue
        j, s_o = over
        oc = cords[j].curve
        reach = float(clearance[k]) + cap + w
        a, b = s_o - reach, s_o + reach
        if not oc.closed:
            a, b = max(a, 0.0), min(b, float(oc.length))
        t = np.linspace(a, b, max(2, int(np.ceil((b - a) / _OVER_STEP)) + 1))
        over_line = cKDTree(oc.point_at(t))
        # The fill's end runs straight from one edge's cut to the other's, which may
        # stand a little farther from the over-cord than the clearance (hand-drawn
        # widths, a bending over-cord): the lines end clear of both corners.
        end = max(float(clearance[k]), float(over_line.query(corners)[0].max()))
        gaps.append(_Gap(at_s, reach, over_line, end + cap, border))
    return gaps


def _kept(xy: np.ndarray, sigma: np.ndarray, curve: Any, lo: float, hi: float,
          gaps: list[_Gap], cap: float) -> tuple[np.ndarray, np.ndarray] | None:
    """σ of a line's points as the run counts them, and which points are kept: inside
    the span ``[lo, hi]`` and clear of the ``gaps``. None: the line lies nowhere near."""
    length = float(curve.length)
    s0, s1 = float(sigma.min()), float(sigma.max())
    turns = (-length, 0.0, length) if curve.closed else (0.0,)
    if not any(s0 + turn <= hi and s1 + turn >= lo for turn in turns):
        return None
    if curve.closed:
        # σ of every point as this run counts it (the turn that puts it inside).
        u = np.full(len(sigma), np.nan)
        for turn in (-length, 0.0, length):
            v = sigma + turn
            u = np.where(np.isnan(u) & (v >= lo) & (v <= hi), v, u)
        keep = ~np.isnan(u)
    else:
        u = sigma
        keep = (sigma >= lo) & (sigma <= hi)
    for gap in gaps:
        _clear_of_gap(gap, xy, u, keep, cap)
    return u, keep


def _clear_of_gap(gap: _Gap, xy: np.ndarray, u: np.ndarray, keep: np.ndarray,
                  cap: float) -> None:
    """Drop (in ``keep``) the points near the gap's crossing that lie in the gap or
    within the cap of the fill's border there."""
    at = np.flatnonzero(keep & (np.abs(u - gap.at) <= gap.reach))
    if at.size:
        keep[at] = gap.over_line.query(xy[at])[0] >= gap.safe
    for part in gap.border:
        at = np.flatnonzero(keep & (np.abs(u - gap.at) <= gap.reach))
        if at.size and len(part) > 1:
            keep[at] = distance_to_polyline(xy[at], part) >= cap


def _clear_of_tip_corner(xy: np.ndarray, found: tuple[np.ndarray, np.ndarray],
                         cord: CordInput, fill: RunPolygon, cap: float) -> np.ndarray:
    """A mark's line kept whole only if it keeps its cap inside the fill as drawn, where
    it lies beside a pointed tip: there the fill turns a corner, whose inside a V on the
    leg can reach."""
    u, keep = found
    if keep.all() and _near_tip(cord, u):
        keep &= min(float(distance_to_polyline(xy, ring).min())
                    for ring in _rings(fill)) >= cap
    return keep


def _near_tip(cord: CordInput, u: np.ndarray) -> bool:
    """Whether any of the arc lengths ``u`` lies within a tip's reach."""
    if not len(cord.tips):
        return False
    length = float(cord.curve.length)
    rel = np.abs(u[:, None] - cord.tips.s[None, :])
    if cord.curve.closed:
        rel = np.minimum(rel % length, length - rel % length)
    return bool((rel < TIP_REACH).any())


def _rings(fill: RunPolygon) -> list[np.ndarray]:
    """The fill's boundary as closed polylines (two for a loop's annulus)."""
    if fill.state == "loop":
        return [np.vstack([e, e[:1]]) for e in fill.parts]
    ring = np.vstack(fill.parts)
    return [np.vstack([ring, ring[:1]])]


def _borders(fill: RunPolygon | None, run: Run, reach: float) -> list[list[np.ndarray]]:
    """Per end of the run (start first), the fill's boundary there: the end and each
    edge from its corner for ``reach`` of its length (none without ``fill``)."""
    count = (run.start_cut is not None) + (run.stop_cut is not None)
    if fill is None or fill.state == "loop":
        return [[] for _ in range(count)]
    left, stop, right, start = fill.parts  # right runs from the stop end to the start
    out = []
    if run.start_cut is not None:
        out.append([start, _reach(left, reach), _reach(right[::-1], reach)])
    if run.stop_cut is not None:
        out.append([stop, _reach(left[::-1], reach), _reach(right, reach)])
    return out


def _reach(edge: np.ndarray, reach: float) -> np.ndarray:
    """The edge from its first point for ``reach`` of its length."""
    along = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(edge, axis=0).T))])
    return edge[: int(np.searchsorted(along, reach, side="right")) + 1]


def _corners(
    run: Run, curve: Any, half: float | np.ndarray, ends: list[tuple[int, float]]
) -> list[np.ndarray]:
    """Per end of the run (start first), the (2, 2) points where its fill's two edges
    are cut."""
    out = []
    for n, _ in enumerate(ends):
        start = n == 0 and run.start_cut is not None
        at = np.array([run.inner.left[0 if start else 1], run.inner.right[0 if start else 1]])
        p, _, normal = curve_frame(curve, at)
        h = np.interp(at, curve.s, half, period=curve.length if curve.closed else None) \
            if np.ndim(half) else np.full(2, float(half))
        out.append(p + np.array([1.0, -1.0])[:, None] * h[:, None] * normal)
    return out


def _length(xy: np.ndarray) -> float:
    return float(np.sum(np.hypot(*np.diff(xy, axis=0).T)))
