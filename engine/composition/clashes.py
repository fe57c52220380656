"""Overlaps no rule can draw, refused before anything is drawn (issue 10, items 6 and 7).

Crossings are solved (:mod:`.build`), and overlaps without a crossing are ordered piece
by piece (:mod:`.order`). Two kinds of overlap are left that no order draws well:

* **a head on a head** — two forms' heads (:func:`.ends.head_span`: a serpent's rigid
  head, its neck and face) whose outlines come closer than the gap: whichever lay
  over, the other's would be cut by its halo (gallery 04 drew one serpent's snout on
  another's neck, behind its eye). Heads lie over tails and bodies (:mod:`.order`);
  between two heads there is no good choice, so the composition says where;
* **a form lying on itself within one piece** — two stretches of one posed form, apart
  along it, whose outlines overlap with no crossing between them to split them into
  pieces (a hairpin tighter than the body, a coil on its neighbour): a piece is
  painted whole, so nothing can say which stretch is over.

Both raise :class:`engine.errors.OverlapConflict`, naming the elements and where the
overlaps are, so ``/info`` never reports a drawing as solved that is not.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import shapely
from scipy.spatial import cKDTree
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from engine.elements.pose import outline_loops
from engine.errors import OverlapConflict

from .ends import head_piece, head_span
from .ring_clip import clip_ring
from .strands import Strand

__all__ = ["AREA", "WINDOW", "check_overlaps"]

#: Overlaps smaller than this (cells²) are touches, not overlaps.
AREA = 1e-4
#: σ length of the windows a form's outline is cut into to find it lying on itself.
WINDOW = 0.25
#: Every how many outline points (0.01 cells apart along the form) a window keeps.
_DECIMATE = 3


def _clipped(xy: np.ndarray, sig: np.ndarray, a: float, b: float) -> BaseGeometry:
    ring = clip_ring(xy, sig, a, b)
    if len(ring) < 3:
        return Polygon()
    poly = Polygon(ring)
    return poly if poly.is_valid else shapely.make_valid(poly)


def _outline(strand: Strand, a: float, b: float) -> BaseGeometry:
    assert strand.posed is not None
    parts = [_clipped(xy, sg, a, b) for xy, sg in outline_loops(strand.posed.lines)]
    return shapely.union_all(parts) if parts else Polygon()


def _point(geom: BaseGeometry) -> tuple[float, float]:
    p = geom.representative_point()
    return round(float(p.x), 4), round(float(p.y), 4)


def _heads_on_heads(strands: Sequence[Strand], gap: float) -> None:
    heads = []
    for i, strand in enumerate(strands):
        span = head_span(strand)
        if span is not None:
            heads.append((i, _outline(strand, *span).buffer(gap / 2)))
    if len(heads) < 2:
        return
    tree = shapely.STRtree([g for _, g in heads])
    left, right = tree.query([g for _, g in heads], predicate="intersects")
    for u, v in zip(left.tolist(), right.tolist(), strict=True):
        if v <= u:
            continue
        (i, a), (j, b) = heads[u], heads[v]
        ea, eb = strands[i].element, strands[j].element
        if ea == eb:
            continue
        region = a.intersection(b)
        if region.area > AREA:
            x, y = _point(region)
            raise OverlapConflict(
                f"the heads of elements {ea} and {eb} overlap at ({x:.3g}, {y:.3g}) (closer "
                f"than the gap {gap:.3g}): whichever lay over would cut into the other's; "
                "move one (offset, start, end) or make them smaller (scale)",
                [ea, eb], {ea: [(x, y)], eb: [(x, y)]})


def _piece_index(strand: Strand, crossing_s: np.ndarray, sigma: np.ndarray) -> np.ndarray:
    """Which piece of the strand (:mod:`.pieces`) holds each σ."""
    mids = 0.5 * (crossing_s[1:] + crossing_s[:-1]) if crossing_s.size > 1 else np.zeros(0)
    k = np.searchsorted(mids, sigma)
    h = head_piece(strand, crossing_s)
    if h is not None:
        k = k + (sigma >= h)
    return k


def _on_itself(strand: Strand, crossing_s: np.ndarray) -> tuple[float, float] | None:
    """Where the posed form of ``strand`` lies on itself within one piece; None if nowhere.

    Candidates first, from the centre line: samples closer than twice the form's
    half-width, apart along it by three windows or more, in one piece. Only their
    windows are cut from the outline and measured.
    """
    assert strand.posed is not None
    curve = strand.curve
    # Samples 0.05 apart: an overlap's centres are within twice the half-width, plus that.
    reach = 2.0 * max(float(np.abs(ln.d).max()) for ln in strand.posed.lines) + 0.05
    step = max(1, round(0.05 / max(float(np.median(np.diff(curve.s))), 1e-6)))
    sig, xy = curve.s[::step], curve.xy[::step]
    near = cKDTree(xy).query_pairs(reach, output_type="ndarray")
    if not len(near):
        return None
    wa, wb = (np.floor(sig[near[:, k]] / WINDOW).astype(np.int64) for k in (0, 1))
    pieces = _piece_index(strand, crossing_s, sig)
    keep = (np.abs(wa - wb) >= 3) & (pieces[near[:, 0]] == pieces[near[:, 1]])
    candidates = sorted({(min(a, b), max(a, b))
                         for a, b in zip(wa[keep].tolist(), wb[keep].tolist(), strict=True)})
    if not candidates:
        return None
    # The loops chained once, every few points kept (a chord of 0.03 cells strays
    # 0.001 from a bend of radius 0.1): a window clips a ring of hundreds of points.
    loops = [(xy_[::_DECIMATE], sg[::_DECIMATE]) for xy_, sg in outline_loops(strand.posed.lines)]
    made: dict[int, BaseGeometry] = {}

    def window(k: int) -> BaseGeometry:
        if k not in made:
            a = k * WINDOW
            made[k] = shapely.union_all([_clipped(x, g, a, a + WINDOW) for x, g in loops])
        return made[k]

    for u, v in candidates:
        region = window(u).intersection(window(v))
        if region.area > AREA:
            return _point(region)
    return None


def check_overlaps(strands: Sequence[Strand], crossing_s: Sequence[np.ndarray],
                   gap: float) -> None:
    """Refuse the overlaps of the module docstring.

    Args:
        strands: the composition's strands.
        crossing_s: per strand, the arc lengths of its crossings (sorted).
        gap: the clear gap drawn round an element that lies over another.

    Raises:
        OverlapConflict: naming the elements and where.
    """
    for i, strand in enumerate(strands):
        if strand.posed is None:
            continue
        at = _on_itself(strand, crossing_s[i])
        if at is not None:
            e = strand.element
            raise OverlapConflict(
                f"elements[{e}]: the form lies on itself at ({at[0]:.3g}, {at[1]:.3g}) "
                "without crossing itself there, so nothing says which part is over: pose it "
                "on a guide whose turns keep its body apart, or smaller (scale)",
                [e], {e: [at]})
    _heads_on_heads(strands, gap)
