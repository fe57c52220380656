"""The ends of a composition's strands: how wide a strand is, its head, and ends that stop
on another strand without crossing it.

**Half-width.** A band reaches ``width / 2`` from its centre line; a posed form as far as
its lines reach at that arc length (a serpent's tail is thin, its head wide).

**Heads.** The head of a posed form is its head segment (:attr:`Form.head`), as the σ
interval of the strand it covers.

**A form's end that stops inside another form does not cross it.** The centre lines
of two forms can meet within the last hundredths of one: a tail's point laid on a
neck, a snout reaching into a body (gallery 04: one serpent's tail began 0.02 before
its own neck). The finder reports a crossing there, alternation may put the end over,
and its pointed halo then cuts a V into the form it barely reaches. Where the end of a
posed form (a tail's point, a snout) lies inside another form or another stretch of
itself (closer to its centre line than its half-width there), nothing of it emerges on
the far side: the intersection is dropped, and the overlap is ordered as an overlap
without a crossing (:mod:`.order`: a head lies over it, a tail's point tucks under).
It is kept where the crossings would have no alternating solution without it (a
serpent round a whole knot cord whose snout stops in its own body: the knot needs it),
and so is an end meeting the other end of an open strand (head to tail) and any
crossing of a band: a band's end is cut square and may end across, and a band's
crossings are its weave's (a tail ending inside a cord is the cord's to alternate).

**Tails and snouts.** The tail's end of a posed form is the end of the strand away
from its head; the snout, the head's end.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from engine.intersect import Intersections

from .strands import Strand

__all__ = ["half_widths", "head_piece", "head_span", "tail_end", "tip", "without_tips"]

#: Spacing (cells) of the arc-length bins a form's half-width is read in.
_BIN = 0.02


def half_widths(strand: Strand) -> Callable[[np.ndarray], np.ndarray]:
    """``h(σ)``: how far ``strand`` reaches from its centre line at arc lengths σ."""
    if strand.posed is None:
        if strand.widths is None:
            return lambda sigma: np.full(np.shape(sigma), strand.width / 2)
        grid, w = strand.curve.s, strand.widths / 2
        return lambda sigma: np.interp(sigma, grid, w)
    sig = np.concatenate([ln.sigma for ln in strand.posed.lines])
    d = np.abs(np.concatenate([ln.d for ln in strand.posed.lines]))
    n = int(np.ceil(strand.curve.length / _BIN)) + 1
    cell = np.clip(np.rint(sig / _BIN).astype(np.int64), 0, n - 1)
    reach = np.zeros(n)
    np.maximum.at(reach, cell, d)
    reach = np.maximum(reach, np.maximum(np.roll(reach, 1), np.roll(reach, -1)))

    def h(sigma: np.ndarray) -> np.ndarray:
        at = np.clip(np.rint(np.asarray(sigma) / _BIN).astype(np.int64), 0, n - 1)
        return reach[at]

    return h


def head_span(strand: Strand) -> tuple[float, float] | None:
    """σ interval of the strand covered by its form's head; None without one."""
    posed = strand.posed
    if posed is None or (k := posed.form.head) is None:
        return None
    return float(posed.knots_sigma[k]), float(posed.knots_sigma[k + 1])


def head_piece(strand: Strand, crossing_s: np.ndarray) -> float | None:
    """σ where the head becomes a piece of its own (:mod:`.pieces`): the head's start, when
    the head holds no crossing of the strand; None otherwise."""
    span = head_span(strand)
    if span is None or strand.curve.closed or span[0] <= 0.0:
        return None
    if crossing_s.size and crossing_s[-1] >= span[0]:
        return None
    return span[0]


def tail_end(strand: Strand) -> float | None:
    """σ of the strand's tail end: the end away from its form's head; None without one."""
    posed = strand.posed
    if posed is None or (k := posed.form.head) is None:
        return None
    return strand.curve.length if k == 0 else 0.0


def tip(strand: Strand, which: str) -> np.ndarray | None:
    """(2,) the point of the form's ``"tail"`` or its ``"snout"`` (the head's end of the
    strand); None without a head."""
    end = tail_end(strand)
    if end is None:
        return None
    at_start = (end == 0.0) == (which == "tail")
    return strand.curve.xy[0] if at_start else strand.curve.xy[-1]


def _distance_to(curve, sigma: float, reach: float, point: np.ndarray) -> tuple[float, float]:
    """Distance from ``point`` to the curve's samples within ``reach`` of σ, and the σ of
    the nearest."""
    s = curve.s
    if curve.closed:
        ds = np.abs(np.mod(s - sigma + curve.length / 2, curve.length) - curve.length / 2)
    else:
        ds = np.abs(s - sigma)
    near = np.flatnonzero(ds <= reach)
    if near.size == 0:
        return float("inf"), sigma
    dist = np.hypot(*(curve.xy[near] - point).T)
    j = int(np.argmin(dist))
    return float(dist[j]), float(s[near[j]])


def without_tips(found: Intersections, strands: Sequence[Strand],
                 solvable: Callable[[Intersections], bool]) -> Intersections:
    """``found`` less the intersections where a form's end stops inside another form
    (module docstring), when the rest still ``solvable``; else ``found`` as it is."""
    if not len(found):
        return found
    widths: dict[int, Callable[[np.ndarray], np.ndarray]] = {}

    def h(c: int, sigma: float) -> float:
        if c not in widths:
            widths[c] = half_widths(strands[c])
        return float(widths[c](np.array([sigma]))[0])

    drop = np.array([any(_stops_inside(found, strands, i, k, h) for k in (0, 1))
                     for i in range(len(found))])
    if not drop.any():
        return found
    keep = ~drop
    fewer = Intersections(found.curve[keep], found.s[keep], found.point[keep],
                          found.angle[keep], found.sign[keep])
    return fewer if solvable(fewer) else found


def _stops_inside(found: Intersections, strands: Sequence[Strand], i: int, k: int,
                  h: Callable[[int, float], float]) -> bool:
    """Whether pass ``k`` of intersection ``i`` is a form's end stopping inside the other."""
    c, o = int(found.curve[i, k]), int(found.curve[i, 1 - k])
    # A band's end is cut square: it may end across; and a band's crossings are its
    # weave's (a tail ending inside a cord is the cord's to alternate, defect 24).
    if strands[c].kind != "form" or strands[o].kind != "form":
        return False
    curve, other = strands[c].curve, strands[o].curve
    s, so = float(found.s[i, k]), float(found.s[i, 1 - k])
    end = 0.0 if s <= curve.length - s else curve.length
    along = abs(s - end)
    ho = h(o, so)
    # Straight strands: the end lies |sin angle| × along from the other's line.
    if along * max(float(np.sin(found.angle[i])), 0.05) > 2.0 * ho:
        return False
    reach = along + 2.0 * ho
    if not other.closed and min(so, other.length - so) <= reach:
        return False  # an end meeting an end (a form round a whole guide, head to tail)
    tip = curve.xy[0] if end == 0.0 else curve.xy[-1]
    dist, at = _distance_to(other, so, reach, tip)
    return dist < h(o, at)
