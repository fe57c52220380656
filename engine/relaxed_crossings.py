"""Crossings for tangles with no alternating solution: the fewest non-alternating crossings.

:func:`engine.crossings.solve_passes` refuses a tangle whose states cannot
alternate. :func:`solve_fewest_non_alternating` draws it anyway: it never fails,
and breaks alternation at as few places as it can.

**Counting.** A pass is *non-alternating* when its state equals the state of
the previous pass on the same curve (on a closed curve the first pass follows
the last). An alternating solution has none. A closed curve meeting an odd
number of passes has at least one, whatever the states.

**The problem, exactly.** Give every intersection one unknown bit y, the state
of its first pass; its second pass has the opposite state, so the two passes
of an intersection always differ. Two consecutive passes p, q along a curve
should differ too: for intersections i, j that asks
``y_i XOR y_j = 1 XOR second(p) XOR second(q)``, a soft edge of a signed graph
on the intersections, and the fewest violated soft edges is its frustration
index. A soft edge between the two passes of one intersection (a curve
crossing itself at once, a kink) is satisfied whatever the bits; the lone pass
of a closed curve follows itself and is non-alternating whatever they are.

**Solved** — per conflicting group, the first that answers:

1. ``plane``: given the crossings' signs (curves in the plane), the graph is
   drawn in the plane and the answer is a smallest T-join of its odd faces,
   exact and fast (:mod:`engine.planar_frustration`); it declines when the
   rotation is not a plane drawing (a crossing left out of the sequences).
2. ``integer-program``: the integer program over the bits
   (:func:`engine.frustration.fewest_violations`, every odd closed curve a cut),
   for groups of at most ``max_exact`` intersections; proven unless it stops at
   its node or time limit, when its local search answers.
3. ``local-search``: single flips from the spanning assignment, not proven.

**Only where it conflicts.** The spanning-forest assignment of
:func:`engine.crossings.spanning_states` is kept for every connected group of
curves it satisfies — every alternating design comes out byte for byte as
:func:`~engine.crossings.solve_passes` gives it — and only the groups it cannot
satisfy (a broken intersection, or an odd closed curve) are solved again, each
on its own, starting from the spanning assignment. All of them share one
``time_limit``: each search gets what is left of it, and once it is spent the
local search answers. Each solved group is then flipped as a whole (which
changes no count) so that its first curve's first pass keeps its preferred
state, as :func:`~engine.crossings.solve_passes` would give it.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from engine.crossings import CrossingSolution, spanning_states
from engine.frustration import NODE_LIMIT, TIME_LIMIT_S, fewest_violations, local_search
from engine.planar_frustration import crossing_slots, fewest_violations_planar

__all__ = [
    "MAX_EXACT_INTERSECTIONS",
    "RelaxedSolution",
    "non_alternating_passes",
    "previous_pass",
    "solve_crossings_relaxed",
    "solve_fewest_non_alternating",
]

#: Most intersections in one conflicting group the exact search takes on.
MAX_EXACT_INTERSECTIONS = 5000


@dataclass(frozen=True, eq=False)
class RelaxedSolution:
    """States that alternate wherever they can.

    Attributes:
        solution: every pass's state (the two passes of an intersection differ).
        non_alternating: sorted pass indices whose state equals the previous
            pass's on their curve (empty for an alternating solution).
        minimal: whether no states have fewer (proven; True when there are none).
    """

    solution: CrossingSolution
    non_alternating: np.ndarray
    minimal: bool
    #: per conflicting group, what solved it: "plane", "integer-program", "local-search"
    methods: tuple[str, ...] = ()


def previous_pass(curve_start: np.ndarray, curve_count: np.ndarray,
                  closed: np.ndarray) -> np.ndarray:
    """(P,) index of the pass before each pass on its curve: −1 for the first pass of
    an open curve; on a closed curve the first pass follows the last (itself when alone)."""
    counts = np.asarray(curve_count, dtype=np.int64)
    start = np.asarray(curve_start, dtype=np.int64)
    prev = np.arange(int(counts.sum()), dtype=np.int64) - 1
    has = counts > 0
    firsts = start[has]
    prev[firsts] = np.where(np.asarray(closed, dtype=bool)[has], firsts + counts[has] - 1, -1)
    return prev


def non_alternating_passes(solution: CrossingSolution, closed: np.ndarray) -> np.ndarray:
    """Sorted indices of the passes whose state equals the previous pass's on their curve."""
    prev = previous_pass(solution.curve_start, solution.curve_count, closed)
    q = np.flatnonzero(prev >= 0)
    return q[solution.above[q] == solution.above[prev[q]]]


def solve_crossings_relaxed(
    curves: Sequence[Sequence[int]],
    closed: Sequence[bool],
    *,
    first_above: Sequence[bool] | np.ndarray | None = None,
    sign: np.ndarray | None = None,
    break_near: np.ndarray | None = None,
    max_exact: int = MAX_EXACT_INTERSECTIONS,
    node_limit: int = NODE_LIMIT,
    time_limit: float = TIME_LIMIT_S,
) -> RelaxedSolution:
    """:func:`solve_fewest_non_alternating` for curves given as intersection sequences
    (the arguments of :func:`engine.crossings.solve_crossings`)."""
    counts = np.array([len(c) for c in curves], dtype=np.int64)
    flat = [np.asarray(c, dtype=np.int64).reshape(-1) for c in curves]
    ids = np.concatenate(flat) if flat else np.zeros(0, dtype=np.int64)
    pass_curve = np.repeat(np.arange(len(curves)), counts)
    return solve_fewest_non_alternating(
        pass_curve, ids, np.asarray(closed, dtype=bool), first_above=first_above, sign=sign,
        break_near=break_near, max_exact=max_exact, node_limit=node_limit,
        time_limit=time_limit)


def solve_fewest_non_alternating(
    pass_curve: np.ndarray,
    pass_intersection: np.ndarray,
    closed: np.ndarray,
    *,
    first_above: Sequence[bool] | np.ndarray | None = None,
    pairs: np.ndarray | None = None,
    sign: np.ndarray | None = None,
    break_near: np.ndarray | None = None,
    max_exact: int = MAX_EXACT_INTERSECTIONS,
    node_limit: int = NODE_LIMIT,
    time_limit: float = TIME_LIMIT_S,
) -> RelaxedSolution:
    """States with the fewest non-alternating passes (see the module docstring).

    Takes the arguments of :func:`engine.crossings.solve_passes`, plus the
    search's bounds (``node_limit`` per program, ``time_limit`` seconds for the
    whole solve); the solution equals that function's whenever it has one.

    Args:
        sign: optional, by intersection id: +1 where its second pass crosses its
            first from right to left (:attr:`engine.intersect.Intersections.sign`)
            — curves in the plane, solved exactly as a plane graph
            (:mod:`engine.planar_frustration`) when the drawing is consistent.
        break_near: optional, by intersection id: the crossings beside which
            alternation had better break, of the solutions with equally few (a
            composition names those between two elements, so that each element's
            own weave stays alternating where it can); honoured by the plane path.

    Raises:
        ValueError: when an intersection is not met exactly twice.
    """
    closed = np.asarray(closed, dtype=bool)
    span = spanning_states(pass_curve, pass_intersection, closed, first_above=first_above,
                           pairs=pairs)
    sol = span.solution
    if not span.broken.size and not span.odd_closed.size:
        return RelaxedSolution(sol, np.zeros(0, dtype=np.int64), True)

    n_curves = int(closed.shape[0])
    m = int(span.p1.shape[0])
    graph = coo_matrix((np.ones(m), (span.c1, span.c2)), shape=(n_curves, n_curves))
    _, group = connected_components(graph, directed=False)
    bad = np.union1d(group[span.c1[span.broken]], group[span.odd_closed])

    n_pass = int(sol.pass_curve.shape[0])
    node = np.empty(n_pass, dtype=np.int64)  # the intersection (row of p1) of every pass
    node[span.p1] = np.arange(m)
    node[span.p2] = np.arange(m)
    second = np.zeros(n_pass, dtype=np.int8)
    second[span.p2] = 1
    prev = previous_pass(sol.curve_start, sol.curve_count, closed)
    q = np.flatnonzero(prev >= 0)  # one soft edge (prev[q], q) per pass with a predecessor
    p = prev[q]
    edge_need = (1 ^ second[p] ^ second[q]).astype(np.int8)
    edge_group = group[sol.pass_curve[q]]
    pass_group = group[sol.pass_curve]
    inter_group = group[span.c1]

    slot = None  # (P, 2): each pass's outgoing and arriving arm round its crossing
    if sign is not None:
        crossing_sign = np.asarray(sign)[sol.pass_intersection]
        slot = np.stack([crossing_slots(second, True, crossing_sign),
                         crossing_slots(second, False, crossing_sign)], axis=1)
    cost = None  # per soft edge: 0 beside a crossing named in break_near, else 1
    if break_near is not None:
        near = np.asarray(break_near, dtype=bool)[sol.pass_intersection]
        cost = (~(near[p] | near[q])).astype(np.int64)
    above = sol.above.copy()
    y_all = above[span.p1].astype(np.int8)  # the spanning start: y = state of the first pass
    prefer = (np.ones(n_curves, dtype=bool) if first_above is None
              else np.asarray(first_above, dtype=bool))
    minimal = True
    methods: list[str] = []
    deadline = time.monotonic() + time_limit
    for g in bad.tolist():
        rows = np.flatnonzero(inter_group == g)
        local = np.full(m, -1, dtype=np.int64)
        local[rows] = np.arange(rows.size)
        in_g = np.flatnonzero(edge_group == g)
        a, b, need = local[node[p[in_g]]], local[node[q[in_g]]], edge_need[in_g]
        on_curve = sol.pass_curve[q[in_g]]
        found, method = None, "plane"
        if slot is not None and time.monotonic() < deadline:
            found = fewest_violations_planar(rows.size, a, b, need, slot[p[in_g], 0],
                                             slot[q[in_g], 1], cost=None if cost is None
                                             else cost[in_g], node_limit=node_limit,
                                             time_limit=deadline - time.monotonic())
        if found is None and rows.size <= max_exact and time.monotonic() < deadline:
            odd = [np.flatnonzero(on_curve == c) for c in span.odd_closed.tolist()
                   if group[c] == g]
            found = fewest_violations(rows.size, a, b, need, y_all[rows], cycles=odd,
                                      node_limit=node_limit,
                                      time_limit=deadline - time.monotonic())
            method = "integer-program" if found.proven else "local-search"
        if found is None:
            method = "local-search"
            y, proven = local_search(rows.size, a, b, need, y_all[rows]), False
        else:
            y, proven = found.y, found.proven
        minimal &= proven
        methods.append(method)
        root = int(np.flatnonzero(group == g)[0])
        first_pass = int(sol.curve_start[root])
        if bool(y[local[node[first_pass]]] ^ second[first_pass]) != bool(prefer[root]):
            y = (1 - y).astype(np.int8)
        y_all[rows] = y
        passes = np.flatnonzero(pass_group == g)
        above[passes] = (y_all[node[passes]] ^ second[passes]).astype(bool)
    relaxed = CrossingSolution(sol.pass_curve, sol.pass_intersection, above, sol.curve_start,
                               sol.curve_count)
    return RelaxedSolution(relaxed, non_alternating_passes(relaxed, closed), minimal,
                           tuple(methods))
