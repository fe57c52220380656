"""Pieces: a cord split into one piece per crossing, with real gaps (DESIGN.md §3 step 5).

A cord's crossing state changes halfway (in arc length) between consecutive
crossings, so the cord is split there: each piece holds one crossing and its
state. Where the cord is *below*, a stretch around the crossing is removed — a
real cut, not a painter's halo — so the picture does not depend on the order
in which cords are painted. Adjacent pieces overlap by :data:`PIECE_OVERLAP`.
The SVG writer does not draw pieces one by one: it draws whole runs from cut
to cut (:mod:`engine.render.runs`), classed by the piece at their middle.

How much is cut: each edge of the under-cord stops where it comes within
``RenderStyle.cut_half_length`` = (w + outline)/2 + gap of the over-cord's
centre line (:func:`occlusion_cuts`), so the clear gap to the over-cord's
outline is ``gap`` even where the strands are curved or cross at an angle.
Where strands cross straight at 90° this is the arc-length interval
``s_c ± cut_half_length`` on both edges (:func:`symmetric_cuts`), the fallback
when the over-strand cannot be found.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from engine.curves.sampled import SampledCurve
from engine.curves.tips import Tips
from engine.errors import GeometryError

from .inflate import Band

__all__ = [
    "PIECE_OVERLAP",
    "CordInput",
    "Piece",
    "Span",
    "occlusion_cuts",
    "over_strands",
    "split_pieces",
    "symmetric_cuts",
]

#: Arc length (cell units) by which adjacent pieces of one cord overlap. Each
#: piece's antialiased end then lies inside its neighbour's interior (at
#: 50 px per cell, one pixel).
PIECE_OVERLAP = 0.02

_MIN_SPAN = 1e-6
_SIDES = ("left", "right")


@dataclass(frozen=True, eq=False)
class CordInput:
    """One cord to render.

    Attributes:
        curve: the centre line, closed or open.
        crossing_s: (m,) arc lengths of the crossings this cord passes, strictly
            increasing, within ``[0, curve.length]``. A cord crossing itself
            lists that crossing twice, once for each pass.
        above: (m,) bool, True where this cord is above at that crossing.
        tips: where the band comes to a point (pointed corner style).

    Raises:
        GeometryError: if the arrays disagree in shape or order.
    """

    curve: SampledCurve
    crossing_s: np.ndarray
    above: np.ndarray
    tips: Tips = field(default_factory=Tips.none)

    def __post_init__(self) -> None:
        s = np.asarray(self.crossing_s, dtype=np.float64).reshape(-1)
        above = np.asarray(self.above, dtype=bool).reshape(-1)
        if s.shape != above.shape:
            raise GeometryError(f"{s.size} crossings but {above.size} above/below states")
        if np.any(np.diff(s) <= 0):
            raise GeometryError("crossing arc lengths must be strictly increasing")
        if s.size and (s[0] < 0 or s[-1] > self.curve.length):
            raise GeometryError("crossing arc lengths must lie within the curve")
        object.__setattr__(self, "crossing_s", s)
        object.__setattr__(self, "above", above)


@dataclass(frozen=True)
class Span:
    """A stretch of band to draw: arc-length intervals of its ``left`` and ``right`` edges.

    The two differ only at cut ends that are slanted (the over-cord is curved
    or crosses at an angle).
    """

    left: tuple[float, float]
    right: tuple[float, float]


@dataclass(frozen=True)
class Piece:
    """A stretch of a cord around one crossing.

    Attributes:
        start, stop: arc-length interval of the piece, including the overlap with
            its neighbours. For a closed cord it may reach outside
            ``[0, length]`` (unrolled).
        crossing: index into ``crossing_s`` of the crossing it holds; -1 for a
            cord that crosses nothing.
        above: the crossing state (True for a cord that crosses nothing).
        spans: what is actually drawn: the piece minus the cuts of every below
            crossing that reaches into it; empty spans dropped.
        loop: True for a closed cord that crosses nothing: one closed band.
    """

    start: float
    stop: float
    crossing: int
    above: bool
    spans: tuple[Span, ...]
    loop: bool = False


def symmetric_cuts(cord: CordInput, cut_half_length: float) -> np.ndarray:
    """Cuts of ``cut_half_length`` before and after every crossing, on both edges.

    Returns:
        (m, 2, 2) arc-length offsets ≥ 0: ``[crossing, edge (left, right),
        (before, after)]``. Rows of above crossings are ignored by
        :func:`split_pieces`.
    """
    return np.full((cord.crossing_s.size, 2, 2), float(cut_half_length))


def over_strands(cords: Sequence[CordInput], width: float) -> list[list[tuple[int, float] | None]]:
    """The over-strand of every below crossing: ``(cord index, arc length)`` of it.

    The over-strand of a below crossing is the above crossing (of any cord,
    itself included) nearest to it, within ``width / 2``.

    Returns:
        Per cord, per crossing: the over-strand, or None for an above crossing
        and for a below crossing without one.
    """
    out: list[list[tuple[int, float] | None]] = [[None] * c.crossing_s.size for c in cords]
    over = [(j, k) for j, c in enumerate(cords) for k in np.flatnonzero(c.above)]
    if not over:
        return out
    tree = cKDTree(np.array([cords[j].curve.point_at(cords[j].crossing_s[k]) for j, k in over]))
    for i, cord in enumerate(cords):
        for k in np.flatnonzero(~cord.above):
            dist, idx = tree.query(cord.curve.point_at(float(cord.crossing_s[k])))
            if dist <= width / 2:
                j, kk = over[idx]
                out[i][k] = (j, float(cords[j].crossing_s[kk]))
    return out


def occlusion_cuts(
    cords: Sequence[CordInput],
    bands: Sequence[Band],
    clearance: float,
    width: float,
    overs: list[list[tuple[int, float] | None]] | None = None,
) -> list[np.ndarray]:
    """Cuts where each under-cord's edges come within ``clearance`` of the over-cord.

    The over-strand of a below crossing is found by :func:`over_strands`;
    where there is none the symmetric cut is kept.

    Args:
        cords: all cords of the picture.
        bands: their inflated bands, same order (any half-width up to about
            ``width / 2``: each band's own edges are cut).
        clearance: distance from the over-cord's centre line at which an
            under-cord's edge may show again: ``RenderStyle.cut_half_length``.
        width: the cord width w.
        overs: the result of :func:`over_strands`, if already known.

    Returns:
        Per cord, the (m, 2, 2) offsets of :func:`symmetric_cuts`.
    """
    cuts = [symmetric_cuts(c, clearance) for c in cords]
    if overs is None:
        overs = over_strands(cords, width)
    # Longest cut looked for along the under-strand: a 90° crossing needs
    # ``clearance``; shallower ones need more (first try a short window, cheaper).
    reaches = (1.5 * clearance + width / 2, 2 * (clearance + width))
    spacing = width / 64  # over-line sampling: distance error ≤ spacing²/(8·clearance)
    for i, cord in enumerate(cords):
        for k, found_over in enumerate(overs[i]):
            if found_over is None or cord.above[k]:
                continue
            s_c = float(cord.crossing_s[k])
            j, s_o = found_over
            todo = {(side, direction) for side in (0, 1) for direction in (0, 1)}
            for reach in reaches:
                span = reach + width
                n_line = int(np.ceil(2 * span / spacing)) + 1
                line = cKDTree(cords[j].curve.point_at(np.linspace(s_o - span, s_o + span, n_line)))
                for side, name in enumerate(_SIDES):
                    u, xy = bands[i].window(name, s_c - reach, s_c + reach)
                    d, _ = line.query(xy)
                    for direction in (0, 1):
                        if (side, direction) not in todo:
                            continue
                        found = _first_clear(u, d, s_c, clearance, before=direction == 0)
                        if found is not None:
                            cuts[i][k, side, direction] = found
                            todo.discard((side, direction))
                if not todo:
                    break
    return cuts


def _first_clear(
    u: np.ndarray, d: np.ndarray, s_c: float, clearance: float, before: bool
) -> float | None:
    """Offset from ``s_c`` to where ``d`` first reaches ``clearance``, walking away from it."""
    side = u <= s_c if before else u >= s_c
    uu, dd = u[side], d[side]
    if before:
        uu, dd = uu[::-1], dd[::-1]
    if uu.size < 2 or dd[0] >= clearance:
        return None
    clear = np.flatnonzero(dd >= clearance)
    if clear.size == 0:
        return None
    q = clear[0]
    f = (clearance - dd[q - 1]) / (dd[q] - dd[q - 1])
    return float(abs(uu[q - 1] + f * (uu[q] - uu[q - 1]) - s_c))


def split_pieces(
    cord: CordInput,
    cut_half_length: float,
    overlap: float = PIECE_OVERLAP,
    cuts: np.ndarray | None = None,
) -> list[Piece]:
    """Split ``cord`` into pieces, in arc-length order.

    Args:
        cord: the cord and its crossings.
        cut_half_length: half the arc length removed around each below crossing
            when ``cuts`` is not given.
        overlap: arc length by which adjacent pieces overlap.
        cuts: (m, 2, 2) per-edge cut offsets, from :func:`occlusion_cuts`.

    Returns:
        One :class:`Piece` per crossing (ordered by ``crossing``), or a single
        piece for a cord that crosses nothing.
    """
    curve, s, above = cord.curve, cord.crossing_s, cord.above
    length, m = float(curve.length), s.size
    if m == 0:
        whole = (0.0, length)
        return [Piece(0.0, length, -1, True, (Span(whole, whole),), loop=curve.closed)]
    if cuts is None:
        cuts = symmetric_cuts(cord, cut_half_length)
    half = overlap / 2
    below = np.flatnonzero(~above)
    # Per cut: (start, end) on the left edge, then on the right edge.
    cut_rows = [
        (s[k] - cuts[k, 0, 0], s[k] + cuts[k, 0, 1], s[k] - cuts[k, 1, 0], s[k] + cuts[k, 1, 1])
        for k in below
    ]
    if curve.closed:
        following = np.append(s[1:], s[0] + length)
        ends = (s + following) / 2  # piece k ends halfway to crossing k + 1
        starts = np.roll(ends, 1)
        starts[0] -= length
        starts, ends = starts - half, ends + half
        cut_rows = [tuple(v + t for v in row) for t in (-length, 0.0, length) for row in cut_rows]
    else:
        mids = (s[1:] + s[:-1]) / 2
        starts = np.concatenate([[0.0], mids - half])
        ends = np.concatenate([mids + half, [length]])
    cut_rows.sort(key=lambda r: min(r[0], r[2]))
    return [
        Piece(float(a), float(b), k, bool(above[k]), _subtract(float(a), float(b), cut_rows))
        for k, (a, b) in enumerate(zip(starts, ends, strict=True))
    ]


def _subtract(a: float, b: float, cuts: list[tuple[float, ...]]) -> tuple[Span, ...]:
    """[a, b] minus the cuts (sorted), each edge cut at its own arc lengths.

    The order of spans is decided on the union of the two edges' cuts; a span
    is dropped when either of its edges is empty.
    """
    spans: list[Span] = []
    lo_l = lo_r = a
    for l0, l1, r0, r1 in cuts:
        if max(l1, r1) <= min(lo_l, lo_r) or min(l0, r0) >= b:
            continue
        if l0 - lo_l > _MIN_SPAN and r0 - lo_r > _MIN_SPAN:
            spans.append(Span((lo_l, min(l0, b)), (lo_r, min(r0, b))))
        lo_l, lo_r = max(lo_l, l1), max(lo_r, r1)
    if b - lo_l > _MIN_SPAN and b - lo_r > _MIN_SPAN:
        spans.append(Span((lo_l, b), (lo_r, b)))
    return tuple(spans)
