"""Which piece hides which where outlines overlap without their centre lines crossing.

The solver decides over/under only where centre lines cross. Bodies also
overlap where they do not cross: a serpent's wide head laid across another's
body, two coils lying side by side closer than their width, a shallow crossing
whose overlap runs on past the halfway point into the neighbouring pieces.
Without a rule these paint in arbitrary order and one is sliced by the other's
halo. This module finds every such overlap and orders it.

**Interaction.** Two pieces interact where the halo of one meets the outline
of the other (an STRtree over the halos proposes the pairs; shapely measures
the region). Neighbouring pieces of one band never interact (they join);
neighbouring pieces of a form only away from their join (a head come round
onto its own body, the head being a piece of its own: :mod:`.pieces`);
the two pieces of a crossing are ordered by the crossing.

**Zones.** Interacting pairs of the same two strands whose regions touch form
one *zone*, decided once, so a body lying over another is over it all along
the overlap — not over for one piece and sliced under by the next.

**The rule** (how a Celtic artist reads alternation): an alternating cord
undulates in depth — up at every crossing it passes over, down at every one
it passes under, level halfway between, where its state changes. So each
strand has a *height* h(σ): +1 at its above crossings, −1 at its below
crossings, linear between (0 halfway); beyond the last crossing of an open
strand it levels out to 0 over half the strand's mean crossing spacing (a
head or tail rests on the page); a strand without crossings lies at 0. Where
pieces overlap, the higher cord is over:

1. a zone that holds a crossing takes that crossing's order throughout
   (a shallow crossing's long overlap stays one crossing);
2. where both strands are space curves whose depths z (docs/DESIGN.md §2: +z
   towards the viewer) differ by more than ``depth_tol`` on average over the
   zone, the nearer is over;
3. otherwise, where the overlap lies in the head of one form (its head segment:
   more than half of the zone's area-weighted overlap) and not in the head of the
   other, the head is over — a beast's head lies on the interlace, never under a
   tail or body that does not cross it (gallery 04: a head between two tails was
   cut by both; two heads overlapping are refused, :mod:`.clashes`);
4. otherwise, where one form's tail ends inside the other piece (its point within
   the other's outline) and not the other's, the tail is under: tucked, as an artist
   ends a tail under the body it reaches (:mod:`.ends`: a form's end inside another
   form is no crossing);
5. otherwise the strand with the greater area-weighted mean height over the
   zone is over — a cord rising to an over-crossing lies over one sinking
   into an under-crossing, so the overlap continues the local alternation of
   both (above over below; of two above pieces the one nearer its crossing;
   of two below pieces the one farther from its);
6. ties (|Δh| < 0.05): a form over a band (a creature lies on the ribbon),
   then the later element over the earlier, then the higher strand index;
   within one strand the part farther along it (a form's head end) is over.

**Painter's order.** The orders are edges "over → under" between pieces;
crossing edges never form a cycle (an above piece only ever covers below
pieces). Zone edges are added strongest first (|Δ| × area), each skipped if it
would close a cycle (counted as ``dropped``); a head's or a tail's edge that would
is turned round instead (the weave already puts the other piece over: it is drawn so,
with its halo, like a tie). A topological sort that always
takes the smallest (pass, strand, piece) available keeps the old two-pass
order wherever no overlap edge says otherwise, so compositions without such
overlaps draw byte for byte as before.
"""

from __future__ import annotations

import heapq
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import shapely
from scipy.spatial import cKDTree
from shapely.geometry.base import BaseGeometry

from .build import Composition
from .ends import head_span, tail_end, tip
from .pieces import PieceGeometry, half_width, normal_slab

__all__ = ["Edge", "PaintOrder", "over_pieces", "paint_order", "strand_height"]

#: Interaction regions smaller than this (cells²) are ignored.
AREA_EPS = 1e-4
#: Mean height differences below this are ties.
HEIGHT_TIE = 0.05
#: Spacing (cells) of the points an overlap's heights are averaged over.
SPACING = 0.05
#: Default tolerance of a depth difference (cells) before depth decides.
DEPTH_TOL = 0.05
#: σ reach (cells) either side of the join of two neighbouring pieces of a form that
#: is their join, not an overlap; and the least area of an overlap elsewhere.
JOINT_REACH = 0.1
JOINT_AREA = 1e-3
#: How near (cells) a tail's point must be to another piece to end inside it.
TIP_REACH = 0.02

PieceId = tuple[int, int]


@dataclass(frozen=True)
class Edge:
    """``over`` is drawn over ``under`` (both (strand, piece index)).

    ``reason``: ``"crossing"``, ``"zone"`` (a zone holding a crossing), ``"depth"``,
    ``"head"``, ``"tail"``, ``"height"`` or ``"tie"``; ``strength`` orders the zone edges
    (|Δ| × area).
    """

    over: PieceId
    under: PieceId
    reason: str
    strength: float = float("inf")


@dataclass(frozen=True, eq=False)
class PaintOrder:
    """The pieces in painting order and the over/under edges that fix it."""

    order: tuple[PieceId, ...]
    edges: tuple[Edge, ...]
    dropped: tuple[Edge, ...]
    over: dict[PieceId, tuple[PieceId, ...]] = field(default_factory=dict)

    def is_over(self, a: PieceId, b: PieceId) -> bool:
        """Whether an edge puts ``a`` directly over ``b``."""
        return a in self.over.get(b, ())

    def overlaps(self) -> list[Edge]:
        """The edges that do not come from a crossing."""
        return [e for e in self.edges if e.reason != "crossing"]


def over_pieces(comp: Composition) -> dict[PieceId, PieceId]:
    """(strand, crossing index) of every below pass → (strand, crossing index) over it."""
    sol = comp.knot.solution
    pc, pi = sol.pass_curve.tolist(), sol.pass_intersection.tolist()
    start = sol.curve_start.tolist()
    passes: dict[int, list[PieceId]] = {}
    for p, (c, i) in enumerate(zip(pc, pi, strict=True)):
        passes.setdefault(i, []).append((c, p - start[c]))
    out = {}
    for p, (c, i) in enumerate(zip(pc, pi, strict=True)):
        if not sol.above[p]:
            me = (c, p - start[c])
            out[me] = next(q for q in passes[i] if q != me)
    return out


def strand_height(comp: Composition, strand: int, sigma: np.ndarray) -> np.ndarray:
    """h(σ) of the module docstring: +1 over, −1 under, linear between, level at the ends."""
    sigma = np.asarray(sigma, dtype=np.float64)
    cs = comp.crossing_s(strand)
    if cs.size == 0:
        return np.zeros(sigma.shape)
    v = np.where(comp.states(strand), 1.0, -1.0)
    curve = comp.strands[strand].curve
    length = curve.length
    if curve.closed:
        xs = np.concatenate([cs[-1:] - length, cs, cs[:1] + length])
        vs = np.concatenate([v[-1:], v, v[:1]])
        return np.interp(np.mod(sigma, length), xs, vs)
    half = 0.5 * float(np.mean(np.diff(cs))) if cs.size > 1 else 0.5
    h = np.interp(sigma, cs, v)
    before = np.clip(1.0 - (cs[0] - sigma) / half, 0.0, 1.0)
    after = np.clip(1.0 - (sigma - cs[-1]) / half, 0.0, 1.0)
    return np.where(sigma < cs[0], v[0] * before, np.where(sigma > cs[-1], v[-1] * after, h))


def _depth_at(comp: Composition, strand: int, sigma: np.ndarray) -> float | None:
    """Mean depth z of ``strand`` at ``sigma``; None for a plane curve."""
    curve = comp.strands[strand].curve
    if curve.depth is None:
        return None
    if curve.closed:
        grid = np.append(curve.s, curve.length)
        z = np.append(curve.depth, curve.depth[0])
        return float(np.mean(np.interp(np.mod(sigma, curve.length), grid, z)))
    return float(np.mean(np.interp(sigma, curve.s, curve.depth)))


def _sigmas_near(comp: Composition, piece: PieceGeometry, points: np.ndarray) -> np.ndarray:
    """σ of the centre-line samples of ``piece``'s interval nearest each of ``points``."""
    curve = comp.strands[piece.strand].curve
    s = curve.s
    if curve.closed:
        s = np.mod(s - piece.a, curve.length) + piece.a
        inside = s <= piece.b
    else:
        inside = (s >= piece.a) & (s <= piece.b)
    if not inside.any():
        return np.full(len(points), 0.5 * (piece.a + piece.b))
    _, idx = cKDTree(curve.xy[inside]).query(points)
    return s[inside][idx]


def _region_points(region: BaseGeometry, fallback: BaseGeometry) -> np.ndarray:
    """Points spread over the boundary of ``region`` (every :data:`SPACING`)."""
    geom = region if not region.is_empty else fallback
    pts = shapely.get_coordinates(shapely.segmentize(geom.boundary, SPACING))
    if len(pts) == 0:
        pts = np.asarray(geom.representative_point().coords)
    return pts


def _adjacent(comp: Composition, a: PieceId, b: PieceId, counts: Sequence[int]) -> bool:
    if a[0] != b[0]:
        return False
    n = counts[a[0]]
    gap = abs(a[1] - b[1])
    if comp.strands[a[0]].curve.closed:
        gap = min(gap, n - gap)
    return gap <= 1


@dataclass
class _Pair:
    p: PieceId  # lower (strand, piece)
    q: PieceId
    region: BaseGeometry
    area: float
    sp_all: np.ndarray  # σ on p's strand nearest points of the region
    sq_all: np.ndarray
    crossing: PieceId | None = None  # the over piece, for a crossing pair
    #: whether p's (q's) tail ends in p's (q's) piece, inside the other piece's outline
    tucked: tuple[bool, bool] = (False, False)

    @property
    def sp(self) -> float:
        return float(np.mean(self.sp_all))

    @property
    def sq(self) -> float:
        return float(np.mean(self.sq_all))


def _pairs(comp: Composition, pieces: Sequence[Sequence[PieceGeometry]],
           crossing_over: dict[frozenset, PieceId]) -> list[_Pair]:
    flat = [p for row in pieces for p in row]
    ids = [(p.strand, k) for row in pieces for k, p in enumerate(row)]
    counts = [len(row) for row in pieces]
    out = []
    for u, v in _touching(flat):
        a, b = ids[u], ids[v]
        pair = _pair(comp, flat[u], flat[v], a, b, crossing_over.get(frozenset((a, b))), counts)
        if pair is not None:
            out.append(pair)
    return out


def _touching(flat: Sequence[PieceGeometry]) -> list[tuple[int, int]]:
    """``(u, v)``, u < v, of every two pieces where one's halo meets the other's outline
    (an STRtree over the halos), each once, in the order first proposed."""
    tree = shapely.STRtree([p.halo for p in flat])
    left, right = tree.query([p.outline for p in flat], predicate="intersects")
    return list(dict.fromkeys((min(u, v), max(u, v))
                              for u, v in zip(left.tolist(), right.tolist(), strict=True)
                              if u != v))


def _pair(comp: Composition, pa: PieceGeometry, pb: PieceGeometry, a: PieceId, b: PieceId,
          over: PieceId | None, counts: Sequence[int]) -> _Pair | None:
    """The pieces ``a`` and ``b`` (``over``: the over piece of their crossing, if they
    are one) as an interacting pair; None where they do not interact: neighbours of one
    band, neighbours of a form that meet only at their join, or a negligible overlap."""
    joint = over is None and _adjacent(comp, a, b, counts)
    if joint and comp.strands[a[0]].kind != "form":
        return None
    region = shapely.union(pa.halo.intersection(pb.outline), pb.halo.intersection(pa.outline))
    if joint:
        # Neighbours of one form overlap where they join; anywhere else the form lies on
        # itself (a head come round onto its own body) and that is ordered too.
        region = _away_from_joint(comp, pa, pb, region)
        if region.area < JOINT_AREA:
            return None
    area = float(region.area)
    if area < AREA_EPS and over is None:
        return None
    pts = _region_points(region, pa.outline.intersection(pb.outline))
    return _Pair(a, b, region, area, _sigmas_near(comp, pa, pts), _sigmas_near(comp, pb, pts),
                 over, (_tail_inside(comp, pa, pb), _tail_inside(comp, pb, pa)))


def _tail_inside(comp: Composition, piece: PieceGeometry, other: PieceGeometry) -> bool:
    """Whether ``piece`` holds its form's tail end and the tail's point lies inside
    ``other``'s outline: the tail stops there."""
    strand = comp.strands[piece.strand]
    end, at = tail_end(strand), tip(strand, "tail")
    if end is None or at is None or not piece.a <= end <= piece.b:
        return False
    return bool(shapely.dwithin(other.outline, shapely.Point(at), TIP_REACH))


def _away_from_joint(comp: Composition, pa: PieceGeometry, pb: PieceGeometry,
                     region: BaseGeometry) -> BaseGeometry:
    """``region`` less the join of two neighbouring pieces of one form (a slab across
    the centre line where one ends and the next begins)."""
    first, second = (pa, pb) if pa.a <= pb.a else (pb, pa)
    at = 0.5 * (first.b + second.a)
    strand = comp.strands[pa.strand]
    slab = normal_slab(strand.curve, at - JOINT_REACH, at + JOINT_REACH,
                       half_width(strand) + JOINT_REACH + 0.1)
    return region.difference(slab)


def _zones(pairs: Sequence[_Pair]) -> list[list[int]]:
    """Indices of pairs grouped: same two strands, regions touching."""
    parent = list(range(len(pairs)))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    by_strands: dict[tuple[int, int], list[int]] = {}
    for i, pair in enumerate(pairs):
        by_strands.setdefault((pair.p[0], pair.q[0]), []).append(i)
    for group in by_strands.values():
        if len(group) < 2:
            continue
        regions = [pairs[i].region.buffer(1e-6) for i in group]
        tree = shapely.STRtree(regions)
        left, right = tree.query(regions, predicate="intersects")
        for u, v in zip(left.tolist(), right.tolist(), strict=True):
            ru, rv = find(group[u]), find(group[v])
            if ru != rv:
                parent[max(ru, rv)] = min(ru, rv)
    zones: dict[int, list[int]] = {}
    for i in range(len(pairs)):
        zones.setdefault(find(i), []).append(i)
    return [zones[k] for k in sorted(zones)]


def _sigma_distance(pair: _Pair, other: _Pair) -> float:
    """How far apart along their strands two pairs of the same two strands lie."""
    straight = abs(pair.sp - other.sp) + abs(pair.sq - other.sq)
    if pair.p[0] != pair.q[0]:
        return straight
    return min(straight, abs(pair.sp - other.sq) + abs(pair.sq - other.sp))


def _tie_over_p(comp: Composition, pair: _Pair) -> bool:
    """Rule 6: whether p is over q in a tie."""
    a, b = comp.strands[pair.p[0]], comp.strands[pair.q[0]]
    if a.kind != b.kind:
        return a.kind == "form"
    if pair.p[0] != pair.q[0]:
        return (a.element, pair.p[0]) > (b.element, pair.q[0])
    return pair.sp > pair.sq


def _in_head(comp: Composition, strand: int, sigma: np.ndarray) -> float:
    """The share of the arc lengths ``sigma`` of ``strand`` that lie in its form's head."""
    span = head_span(comp.strands[strand])
    if span is None:
        return 0.0
    return float(np.mean((sigma >= span[0]) & (sigma <= span[1])))


def _decide(comp: Composition, pairs: Sequence[_Pair], zone: Sequence[int],
            depth_tol: float) -> list[Edge]:
    """The edges of one zone: every crossing pair ordered by its crossing; in a zone
    that holds a crossing every other pair takes the side of the crossing nearest it
    (rule 1); a zone without one is decided as a whole by rules 2–6."""
    crossings = [i for i in zone if pairs[i].crossing is not None]
    rest = [i for i in zone if pairs[i].crossing is None]
    out = [_crossing_edge(pairs[i]) for i in crossings]
    if not rest:
        return out
    if crossings:
        return out + [_zone_edge(pairs, i, crossings) for i in rest]
    return _overlap_edges(comp, [pairs[i] for i in rest], depth_tol)


def _crossing_edge(pair: _Pair) -> Edge:
    """A crossing pair's edge: its over piece over the other."""
    assert pair.crossing is not None
    return Edge(pair.crossing, _crossing_under(pair), "crossing")


def _crossing_under(pair: _Pair) -> PieceId:
    """The under piece of a crossing pair."""
    return pair.q if pair.crossing == pair.p else pair.p


def _oriented(pair: _Pair, p_over: bool) -> tuple[PieceId, PieceId]:
    """``(over, under)`` of the pair."""
    return (pair.p, pair.q) if p_over else (pair.q, pair.p)


def _zone_edge(pairs: Sequence[_Pair], i: int, crossings: Sequence[int]) -> Edge:
    """Rule 1 for pair ``i``: the side of the zone's crossing pair nearest it along
    their strands (then in the plane, then the first)."""
    pair = pairs[i]
    near = min(crossings, key=lambda c: (_sigma_distance(pair, pairs[c]),
                                         pairs[c].region.distance(pair.region), c))
    over, under = _oriented(pair, _p_over_as_crossing(pair, pairs[near]))
    return Edge(over, under, "zone", 1e6 + pair.area)


def _p_over_as_crossing(pair: _Pair, crossing: _Pair) -> bool:
    """Whether ``pair``'s p is over its q on the side the ``crossing`` pair takes."""
    crossing_over, crossing_under = crossing.crossing, _crossing_under(crossing)
    assert crossing_over is not None
    if pair.p[0] != pair.q[0]:
        return crossing_over[0] == pair.p[0]
    if crossing_over in (pair.p, pair.q) or crossing_under in (pair.p, pair.q):
        # A piece of the crossing itself keeps its side all along the zone (no
        # σ matching, which is ambiguous where a form's head meets its tail).
        return pair.p == crossing_over or pair.q == crossing_under
    # One strand with itself: p is over if it lies nearer (in σ) the crossing's over pass.
    over_sigma = crossing.sp if crossing_over == crossing.p else crossing.sq
    under_sigma = crossing.sq if crossing_over == crossing.p else crossing.sp
    return (abs(pair.sp - over_sigma) + abs(pair.sq - under_sigma)
            <= abs(pair.sp - under_sigma) + abs(pair.sq - over_sigma))


def _overlap_edges(comp: Composition, rest: Sequence[_Pair], depth_tol: float) -> list[Edge]:
    """Rules 2–6 for a zone without a crossing: one side for every pair of it, by the
    first rule that decides; the edges' strength is the rule's |Δ| × the zone's area."""
    area = np.array([pair.area for pair in rest])
    weight = area / max(float(area.sum()), 1e-12)
    reason, diff = (_by_depth(comp, rest, weight, depth_tol) or _by_head(comp, rest, weight)
                    or _by_tail(rest) or _by_height(comp, rest, weight) or ("tie", 0.0))
    p_over = _tie_over_p(comp, rest[0]) if reason == "tie" else diff > 0
    strength = (abs(diff) if reason != "tie" else 0.0) * float(area.sum())
    return [Edge(*_oriented(pair, p_over), reason, strength) for pair in rest]


def _by_depth(comp: Composition, rest: Sequence[_Pair], weight: np.ndarray,
              depth_tol: float) -> tuple[str, float] | None:
    """Rule 2: the weighted mean depth of p less q's, if both are space curves and it
    exceeds ``depth_tol``."""
    zp = [_depth_at(comp, pair.p[0], pair.sp_all) for pair in rest]
    zq = [_depth_at(comp, pair.q[0], pair.sq_all) for pair in rest]
    if not all(z is not None for z in zp + zq):
        return None
    dz = float(np.dot(weight, np.array(zp, dtype=float) - np.array(zq, dtype=float)))
    return ("depth", dz) if abs(dz) > depth_tol else None


def _by_head(comp: Composition, rest: Sequence[_Pair], weight: np.ndarray
             ) -> tuple[str, float] | None:
    """Rule 3: the weighted share of p in its head less q's, if the overlap lies in the
    head of one and not of the other."""
    hp = float(np.dot(weight, [_in_head(comp, pair.p[0], pair.sp_all) for pair in rest]))
    hq = float(np.dot(weight, [_in_head(comp, pair.q[0], pair.sq_all) for pair in rest]))
    return ("head", hp - hq) if (hp > 0.5) != (hq > 0.5) else None


def _by_tail(rest: Sequence[_Pair]) -> tuple[str, float] | None:
    """Rule 4: −1 if only p's tail is tucked into the other, +1 if only q's."""
    tp = any(pair.tucked[0] for pair in rest)
    tq = any(pair.tucked[1] for pair in rest)
    return ("tail", -1.0 if tp else 1.0) if tp != tq else None


def _by_height(comp: Composition, rest: Sequence[_Pair], weight: np.ndarray
               ) -> tuple[str, float] | None:
    """Rule 5: the weighted mean height of p less q's, unless a tie."""
    hp = np.array([strand_height(comp, pair.p[0], pair.sp_all).mean() for pair in rest])
    hq = np.array([strand_height(comp, pair.q[0], pair.sq_all).mean() for pair in rest])
    dh = float(np.dot(weight, hp - hq))
    return ("height", dh) if abs(dh) >= HEIGHT_TIE else None


def _reaches(succ: dict[PieceId, set[PieceId]], start: PieceId, goal: PieceId) -> bool:
    stack, seen = [start], {start}
    while stack:
        v = stack.pop()
        if v == goal:
            return True
        for w in succ.get(v, ()):
            if w not in seen:
                seen.add(w)
                stack.append(w)
    return False


def paint_order(comp: Composition, pieces: Sequence[Sequence[PieceGeometry]], *,
                depth_tol: float = DEPTH_TOL) -> PaintOrder:
    """Every piece's place in the painter's order, overlaps without crossings ordered.

    See the module docstring for the rule.
    """
    crossing_over = {frozenset((under, over)): over for under, over in over_pieces(comp).items()}
    pairs = _pairs(comp, pieces, crossing_over)
    found = {frozenset((pair.p, pair.q)) for pair in pairs}
    edges: list[Edge] = [Edge(over, under, "crossing") for key, over in crossing_over.items()
                         if key not in found for under in key if under != over]
    for zone in _zones(pairs):
        edges.extend(_decide(comp, pairs, zone, depth_tol))
    kept, dropped, succ = _without_cycles(edges)
    over: dict[PieceId, list[PieceId]] = {}
    for e in kept:
        over.setdefault(e.under, []).append(e.over)
    return PaintOrder(tuple(_painting_order(pieces, kept, succ)), tuple(kept), tuple(dropped),
                      {k: tuple(sorted(v)) for k, v in over.items()})


def _without_cycles(edges: list[Edge]
                    ) -> tuple[list[Edge], list[Edge], dict[PieceId, set[PieceId]]]:
    """The edges kept, strongest first, and those dropped for closing a cycle; and the
    kept edges as successors under → over ("must be drawn before")."""
    edges = sorted(edges, key=lambda e: (e.reason != "crossing", -e.strength, e.over, e.under))
    succ: dict[PieceId, set[PieceId]] = {}
    kept, dropped = [], []
    for e in edges:
        if e.reason != "crossing" and _reaches(succ, e.over, e.under):
            dropped.append(e)
            if e.reason in ("head", "tail"):
                # The order already puts the other piece over (the weave around it
                # says so): drawn that way, with its halo, as a tie would have been.
                e = Edge(e.under, e.over, "tie", 0.0)
            else:
                continue
        succ.setdefault(e.under, set()).add(e.over)
        kept.append(e)
    return kept, dropped, succ


def _painting_order(pieces: Sequence[Sequence[PieceGeometry]], kept: Sequence[Edge],
                    succ: dict[PieceId, set[PieceId]]) -> list[PieceId]:
    """The topological sort of the module docstring: always the smallest (pass, strand,
    piece) whose unders are all drawn."""
    indeg: dict[PieceId, int] = {}
    for e in kept:
        indeg[e.over] = indeg.get(e.over, 0) + 1

    def key(pid: PieceId) -> tuple[int, int, int]:
        return (int(pieces[pid[0]][pid[1]].state == "above"), pid[0], pid[1])

    ready = [key(pid) for pid in ((s, k) for s, row in enumerate(pieces)
                                  for k in range(len(row))) if indeg.get(pid, 0) == 0]
    heapq.heapify(ready)
    order = []
    while ready:
        _, s, k = heapq.heappop(ready)
        order.append((s, k))
        for w in sorted(succ.get((s, k), ())):
            indeg[w] -= 1
            if indeg[w] == 0:
                heapq.heappush(ready, key(w))
    return order
