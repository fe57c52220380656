"""Pieces: a cord split into one piece per crossing, with real gaps (docs/DESIGN.md §3 step 5).

A cord's crossing state changes halfway (in arc length) between consecutive
crossings, so the cord is split there: each piece holds one crossing and its
state. Where the cord is *below*, a stretch around the crossing is removed — a
real cut, not a painter's halo — so the picture does not depend on the order
in which cords are painted. Adjacent pieces overlap by :data:`PIECE_OVERLAP`.
The SVG writer does not draw pieces one by one: it draws whole runs from cut
to cut (:mod:`engine.render.runs`), classed by the piece at their middle.

How much is cut: each edge of the under-cord stops where it comes within
``RenderStyle.cut_half_length`` = (w + outline)/2 + gap of the over-cord's
centre line (:func:`engine.render.occlusion.occlusion_cuts`), so the clear gap to the over-cord's
outline is ``gap`` even where the strands are curved or cross at an angle.
Where strands cross straight at 90° this is the arc-length interval
``s_c ± cut_half_length`` on both edges (:func:`symmetric_cuts`), the fallback
when the over-strand cannot be found.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from engine.curves.sampled import SampledCurve
from engine.curves.tips import Tips
from engine.errors import GeometryError

__all__ = [
    "EDGE_SIDES",
    "PIECE_OVERLAP",
    "CordInput",
    "Piece",
    "Span",
    "split_pieces",
    "symmetric_cuts",
]

#: Arc length (cell units) by which adjacent pieces of one cord overlap. Each
#: piece's antialiased end then lies inside its neighbour's interior (at
#: 50 px per cell, one pixel).
PIECE_OVERLAP = 0.02

_MIN_SPAN = 1e-6
#: The names of a band's two edges, in the order cut arrays index them.
EDGE_SIDES = ("left", "right")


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
        noise_key: which hand-drawn noise the cord gets (with
            ``RenderStyle.artifacts``): its functions are drawn from
            ``default_rng([seed, noise_key])``; None uses the cord's index.
        sleeve_lines: the interior lines of the sleeves along the cord (objects
            with ``xy`` (k, 2), ``sigma`` (k,) arc lengths on ``curve`` and
            ``closed``, e.g. :class:`engine.elements.sleeve.FittedLine`), drawn
            when ``RenderStyle.sleeves`` is set; empty by default.
        sleeve_plan: the sleeves to lay along the cord over its visible runs
            (an :class:`engine.elements.sleeve_layout.SleevePlan`), fitted by
            the renderer once the runs are known, in place of ``sleeve_lines``;
            None by default.

    Raises:
        GeometryError: if the arrays disagree in shape or order.
    """

    curve: SampledCurve
    crossing_s: np.ndarray
    above: np.ndarray
    tips: Tips = field(default_factory=Tips.none)
    noise_key: int | None = None
    sleeve_lines: tuple[Any, ...] = ()
    sleeve_plan: Any = None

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
        cuts: (m, 2, 2) per-edge cut offsets, from :func:`engine.render.occlusion.occlusion_cuts`.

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
    cut_rows: list[tuple[float, ...]] = [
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
