"""The frustration index of a signed graph drawn in the plane, exactly: a T-join of odd faces.

The signed graph of :mod:`engine.frustration` (edges ``(a, b, need)`` asking
``y_a XOR y_b = need``), given with the cyclic order of the edge ends round
every node: each node has four *slots*, counter-clockwise, and each edge
leaves its tail ``a`` at ``tail_slot`` and reaches its head ``b`` at
``head_slot`` — the four arms of a crossing, for curves in the plane.

**Faces.** The ends of the edges (darts) turn round their nodes by the
rotation; following a dart's other end and turning on traces the faces (the
orbits of σ∘θ). The rotation is a drawing in the plane exactly when Euler's
formula holds, V − E + F = 2 for every connected graph; otherwise (a crossing
left out: the drawing is not the plane's) this module answers None.

**Odd faces.** A face is odd when the needs round its boundary sum to one.
In the plane the face boundaries generate every cycle, so bits violating a
set B of edges exist exactly when every face of the graph with B removed is
even: B, seen in the dual graph (faces joined across edges), is a T-join of
the odd faces T. The fewest violations is the smallest T-join: pair the odd
faces by a minimum-weight perfect matching of their dual distances (Dijkstra,
:func:`scipy.sparse.csgraph.shortest_path`; each edge weighs one violation,
plus an optional tie-breaking cost too small to outweigh one), solved as an integer
program by HiGHS (:func:`scipy.optimize.milp`, within ``node_limit`` and
``time_limit``), and take the symmetric difference of the matched shortest
paths. The bits then follow by propagation on a spanning forest of the rest,
and the count is checked against the matching's weight before it is called
proven. Everything but the time limit is deterministic.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import Bounds, LinearConstraint, milp
from scipy.sparse import coo_matrix, csr_matrix
from scipy.sparse.csgraph import connected_components, shortest_path

from engine.crossings import spanning_bits
from engine.frustration import NODE_LIMIT, TIME_LIMIT_S, Fewest

__all__ = ["MAX_ODD_FACES", "crossing_slots", "faces", "fewest_violations_planar"]

#: Most odd faces matched exactly (the matching has t(t − 1)/2 variables).
MAX_ODD_FACES = 400


def crossing_slots(second: np.ndarray, out: np.ndarray | bool, sign: np.ndarray) -> np.ndarray:
    """The slot, counter-clockwise round a crossing, of a pass's arm.

    Args:
        second: whether the pass is the crossing's second (pass 1, else pass 0).
        out: whether the arm leaves along the pass's tangent (else it arrives).
        sign: the crossing's sign, +1 where pass 1 crosses pass 0 from its right to
            its left (cross(T0, T1) > 0), as :class:`engine.intersect.Intersections`.

    Returns:
        0..3: counter-clockwise from pass 0's outgoing arm (+T0), the arms lie at
        +T0, +T1, −T0, −T1 when the sign is positive, +T0, −T1, −T0, +T1 otherwise.
    """
    second, out = np.asarray(second, dtype=bool), np.asarray(out, dtype=bool)
    arriving = (~out).astype(np.int64)
    ahead = np.asarray(sign) > 0
    return np.where(second, 1 + 2 * np.where(ahead, arriving, 1 - arriving), 2 * arriving)


def faces(n: int, a: np.ndarray, b: np.ndarray, tail_slot: np.ndarray,
          head_slot: np.ndarray) -> tuple[np.ndarray, int] | None:
    """The face on each side of every edge, and how many faces there are.

    Returns:
        ``(face, count)``: ``face[2k]`` is the face traced from edge k's tail end,
        ``face[2k + 1]`` from its head end; None when two ends share a slot.
    """
    e = a.shape[0]
    node = np.empty(2 * e, dtype=np.int64)
    node[0::2], node[1::2] = a, b
    slot = np.empty(2 * e, dtype=np.int64)
    slot[0::2], slot[1::2] = tail_slot, head_slot
    occupied = np.full((n, 4), -1, dtype=np.int64)
    occupied[node, slot] = np.arange(2 * e)
    if np.count_nonzero(occupied >= 0) != 2 * e:
        return None
    turn = np.arange(2 * e)  # σ: the next end counter-clockwise round the same node
    found = np.zeros(2 * e, dtype=bool)
    for step in (1, 2, 3):
        nxt = occupied[node, (slot + step) % 4]
        take = ~found & (nxt >= 0)
        turn[take] = nxt[take]
        found |= take
    face_step = turn[np.arange(2 * e) ^ 1]  # σ∘θ: to the edge's other end, then turn
    perm = coo_matrix((np.ones(2 * e), (np.arange(2 * e), face_step)), shape=(2 * e, 2 * e))
    count, face = connected_components(perm, directed=True, connection="weak")
    return face, int(count)


def fewest_violations_planar(n: int, a: np.ndarray, b: np.ndarray, need: np.ndarray,
                             tail_slot: np.ndarray, head_slot: np.ndarray, *,
                             cost: np.ndarray | None = None,
                             node_limit: int = NODE_LIMIT,
                             time_limit: float = TIME_LIMIT_S) -> Fewest | None:
    """Bits violating the fewest edges, proven, for a graph drawn in the plane.

    Args:
        n: number of nodes, each with four slots.
        a, b, need: (e,) the edges (loops allowed).
        tail_slot, head_slot: (e,) where each edge leaves ``a`` and reaches ``b``.
        cost: optional (e,) small non-negative integers that break ties: of the
            fewest violations, those of the least total cost. An edge weighs
            K + cost with K = Σ cost + 1, so no saving in cost outweighs one more
            violation.
        node_limit, time_limit: bounds of the matching's integer program.

    Returns:
        The bits (proven fewest), or None when the rotation is not a plane drawing,
        there are more than ``MAX_ODD_FACES`` odd faces, or the matching stops at a
        limit.
    """
    need = np.asarray(need, dtype=np.int8)
    e = a.shape[0]
    traced = faces(n, a, b, tail_slot, head_slot)
    if traced is None:
        return None
    face, n_faces = traced
    used = np.zeros(n, dtype=bool)
    used[a], used[b] = True, True
    graph = coo_matrix((np.ones(e), (a, b)), shape=(n, n))
    n_parts, _ = connected_components(graph, directed=False)
    n_parts -= n - int(np.count_nonzero(used))  # nodes without edges are no part
    if int(np.count_nonzero(used)) - e + n_faces != 2 * n_parts:
        return None  # not a plane drawing
    ends_need = np.repeat(need.astype(np.int64), 2)
    odd = np.flatnonzero(np.bincount(face, weights=ends_need, minlength=n_faces) % 2 == 1)
    if odd.size % 2 or odd.size > MAX_ODD_FACES:
        return None
    cost = np.zeros(e, dtype=np.int64) if cost is None else np.asarray(cost, dtype=np.int64)
    unit = int(cost.sum()) + 1
    drop = np.zeros(e, dtype=bool)
    weight = 0
    if odd.size:
        dual, across = _dual(face, unit + cost, n_faces)
        dist, pred = shortest_path(dual, method="D", directed=False, indices=odd,
                                   return_predecessors=True)
        pairs = _matching(dist[:, odd], node_limit, time_limit)
        if pairs is None:
            return None
        for i, j in pairs:
            weight += round(float(dist[i, odd[j]]))
            at = int(odd[j])
            while at != odd[i]:
                back = int(pred[i, at])
                drop[across[(min(at, back), max(at, back))]] ^= True
                at = back
    keep = ~drop
    degree = np.bincount(np.concatenate([a[keep], b[keep]]), minlength=n)
    y, _ = spanning_bits(n, a[keep], b[keep], need[keep], degree, np.zeros(n, dtype=bool))
    y = y.astype(np.int8)
    violated = (y[a] ^ y[b]) != need
    count = int(np.count_nonzero(violated))
    if count * unit + int(cost[violated].sum()) != weight:
        return None
    return Fewest(y, count, True)


def _dual(face: np.ndarray, weight: np.ndarray,
          n_faces: int) -> tuple[csr_matrix, dict[tuple[int, int], int]]:
    """The dual graph (faces joined across edges, the lightest of parallel edges, none
    from a face to itself) and, per pair of faces, the edge that joins them."""
    lo, hi = np.minimum(face[0::2], face[1::2]), np.maximum(face[0::2], face[1::2])
    edge = np.flatnonzero(lo != hi)  # an edge with one face on both sides never helps
    order = edge[np.lexsort((edge, weight[edge], hi[edge], lo[edge]))]
    first = np.ones(order.size, dtype=bool)
    first[1:] = (lo[order][1:] != lo[order][:-1]) | (hi[order][1:] != hi[order][:-1])
    order = order[first]
    dual = csr_matrix((weight[order].astype(np.float64), (lo[order], hi[order])),
                      shape=(n_faces, n_faces))
    return dual, dict(zip(zip(lo[order].tolist(), hi[order].tolist(), strict=True),
                          order.tolist(), strict=True))


def _matching(dist: np.ndarray, node_limit: int,
              time_limit: float) -> list[tuple[int, int]] | None:
    """A minimum-weight perfect matching of t points by ``dist`` (t × t), as index
    pairs; None when some pair is unreachable or the program stops at a limit."""
    t = dist.shape[0]
    i, j = np.triu_indices(t, 1)
    w = dist[i, j]
    if not np.all(np.isfinite(w)):
        return None
    if t == 2:
        return [(0, 1)]
    p = i.size
    rows = np.concatenate([i, j])
    cols = np.concatenate([np.arange(p), np.arange(p)])
    degree = LinearConstraint(coo_matrix((np.ones(2 * p), (rows, cols)), shape=(t, p)), 1, 1)
    result = milp(w, constraints=[degree], integrality=np.ones(p), bounds=Bounds(0, 1),
                  options={"node_limit": int(node_limit), "time_limit": float(time_limit),
                           "mip_rel_gap": 0.0})
    if result.status != 0 or result.x is None:
        return None
    chosen = np.flatnonzero(result.x > 0.5)
    return [(int(i[k]), int(j[k])) for k in chosen]
