"""Solve alternating crossings for any set of curves (seed §2; docs/DESIGN.md §2, §3 step 4).

Each curve, closed or open, meets a sequence of intersections; every
intersection is met by exactly two *passes* (two curves, or one curve twice).
A solution gives every pass a state, above or below, such that the two passes of
an intersection differ and states alternate along every curve.

Alternation makes the state of pass k on curve c equal ``x_c XOR (k mod 2)``,
with one unknown bit ``x_c`` per curve. An intersection between pass k of curve
c and pass k' of curve c' then says ``x_c XOR x_c' = 1 XOR ((k + k') mod 2)`` —
a parity constraint on an edge of the curve graph. A breadth-first spanning
forest of that graph (SciPy, compiled) fixes every bit from one free bit per
connected group of curves; checking every intersection against it is one
vectorised pass. Everything is linear in the number of intersections.

A closed curve with an odd number of passes, or a cycle of constraints with odd
total parity (possible for tangles of open curves), has no solution: the seed's
"needed reservation is already taken". :class:`engine.errors.CrossingConflict`
then names the intersections and curves involved.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import breadth_first_order, connected_components

from engine.errors import CrossingConflict

__all__ = ["CrossingSolution", "Spanning", "solve_crossings", "solve_passes", "spanning_bits",
           "spanning_states", "state_at"]


@dataclass(frozen=True, eq=False)
class CrossingSolution:
    """States of every pass.

    Attributes:
        pass_curve: (P,) curve of each pass; passes are grouped by curve, in order
            along it.
        pass_intersection: (P,) intersection of each pass.
        above: (P,) bool, True where the pass is above.
        curve_start: (C,) index of each curve's first pass in the pass arrays.
        curve_count: (C,) number of passes of each curve.
    """

    pass_curve: np.ndarray
    pass_intersection: np.ndarray
    above: np.ndarray
    curve_start: np.ndarray
    curve_count: np.ndarray

    def curve_states(self, curve: int) -> np.ndarray:
        """(k,) bool states of one curve's passes, in order along it."""
        s = int(self.curve_start[curve])
        return self.above[s : s + int(self.curve_count[curve])]

    def flipped(self) -> CrossingSolution:
        """The mirror image: every state inverted."""
        return CrossingSolution(
            self.pass_curve, self.pass_intersection, ~self.above, self.curve_start, self.curve_count
        )


def solve_crossings(
    curves: Sequence[Sequence[int]],
    closed: Sequence[bool],
    *,
    first_above: Sequence[bool] | np.ndarray | None = None,
) -> CrossingSolution:
    """Solve alternating states for curves given as intersection sequences.

    Args:
        curves: for each curve, the ids of the intersections it meets, in order.
            Every id must occur exactly twice over all curves.
        closed: for each curve, whether it is closed (its last pass is followed
            by its first).
        first_above: for each curve, the preferred state of its first pass. Only
            the first curve of each connected group is free to follow it (the
            rest is forced); default True.

    Raises:
        CrossingConflict: when no alternating assignment exists.
        ValueError: when an intersection is not met exactly twice.
    """
    counts = np.array([len(c) for c in curves], dtype=np.int64)
    flat = [np.asarray(c, dtype=np.int64).reshape(-1) for c in curves]
    ids = np.concatenate(flat) if flat else np.zeros(0, dtype=np.int64)
    pass_curve = np.repeat(np.arange(len(curves)), counts)
    return solve_passes(pass_curve, ids, np.asarray(closed, dtype=bool), first_above=first_above)


def solve_passes(
    pass_curve: np.ndarray,
    pass_intersection: np.ndarray,
    closed: np.ndarray,
    *,
    first_above: Sequence[bool] | np.ndarray | None = None,
    pairs: np.ndarray | None = None,
) -> CrossingSolution:
    """The array form of :func:`solve_crossings`.

    Args:
        pass_curve: (P,) non-decreasing curve index of each pass.
        pass_intersection: (P,) intersection id of each pass (each id twice).
        closed: (C,) whether each curve is closed.
        first_above: (C,) preferred state of each curve's first pass.
        pairs: optional (m, 2) indices of the two passes of every intersection,
            when the caller knows them (saves a sort); validated cheaply.
    """
    span = spanning_states(pass_curve, pass_intersection, closed, first_above=first_above,
                           pairs=pairs)
    sol = span.solution
    if span.odd_closed.size:
        raise _odd_closed_conflict(span.odd_closed, sol.pass_curve, sol.pass_intersection)
    if span.broken.size:
        ids, involved = _odd_cycle(int(span.broken[0]), span.c1, span.c2, span.need, span.x,
                                   span.pred, sol.pass_intersection[span.p1])
        raise CrossingConflict(
            f"no alternating solution: around intersections {ids} a needed reservation is "
            f"already taken (an odd cycle of constraints through curves {involved}); "
            f"{span.broken.size} intersection(s) in conflict",
            intersections=ids,
            curves=involved,
        )
    return sol


@dataclass(frozen=True, eq=False)
class Spanning:
    """The spanning-forest assignment, before it is checked: what :func:`solve_passes`
    returns when it holds, and where it fails when it does not.

    Attributes:
        solution: every pass's state ``x_c XOR (k mod 2)``; where the assignment
            fails, the two passes of a ``broken`` intersection have the same state.
        p1, p2: (m,) the first and second pass of every intersection (by pass index).
        c1, c2: (m,) their curves.
        need: (m,) int8, the parity ``x_c1 XOR x_c2`` each intersection asks for.
        x: (C,) int8, the bit of every curve.
        pred: (C,) the spanning forest's predecessor of every curve (−1 at roots).
        broken: indices (into ``p1``) of the intersections the bits do not satisfy.
        odd_closed: closed curves meeting an odd number of passes.
    """

    solution: CrossingSolution
    p1: np.ndarray
    p2: np.ndarray
    c1: np.ndarray
    c2: np.ndarray
    need: np.ndarray
    x: np.ndarray
    pred: np.ndarray
    broken: np.ndarray
    odd_closed: np.ndarray


def spanning_states(
    pass_curve: np.ndarray,
    pass_intersection: np.ndarray,
    closed: np.ndarray,
    *,
    first_above: Sequence[bool] | np.ndarray | None = None,
    pairs: np.ndarray | None = None,
) -> Spanning:
    """One bit per curve from a breadth-first spanning forest, and where it fails.

    Takes the arguments of :func:`solve_passes`; never raises a conflict (the
    caller decides: :func:`solve_passes` raises, :mod:`engine.frustration` repairs).

    Raises:
        ValueError: when an intersection is not met exactly twice.
    """
    pass_curve = np.asarray(pass_curve)
    inter = np.asarray(pass_intersection)
    n_curves = int(closed.shape[0])
    counts = np.bincount(pass_curve, minlength=n_curves)
    start = np.cumsum(counts) - counts
    index_on_curve = np.arange(pass_curve.shape[0], dtype=np.int64) - start[pass_curve]
    parity = (index_on_curve & 1).astype(np.int8)
    odd_closed = np.flatnonzero(closed & (counts % 2 == 1))

    if pairs is None:
        order = np.argsort(inter, kind="stable")
        ranked = inter[order]
        if inter.size % 2 or not (
            np.array_equal(ranked[0::2], ranked[1::2]) and np.all(ranked[2::2] != ranked[1:-1:2])
        ):
            raise ValueError("every intersection must be met by exactly two passes")
        p1, p2 = order[0::2], order[1::2]
    else:
        p1, p2 = pairs[:, 0], pairs[:, 1]
        if 2 * p1.shape[0] != inter.shape[0] or np.any(inter[p1] != inter[p2]) or np.any(p1 == p2):
            raise ValueError("pairs must name the two passes of every intersection")
    c1, c2 = pass_curve[p1], pass_curve[p2]
    # x_c1 XOR x_c2 must equal this for the two passes to differ.
    need = (1 ^ parity[p1] ^ parity[p2]).astype(np.int8)

    x, pred = spanning_bits(n_curves, c1, c2, need, counts, first_above)
    above = (x[pass_curve] ^ parity).astype(bool)
    broken = np.flatnonzero(above[p1] == above[p2])
    return Spanning(CrossingSolution(pass_curve, inter, above, start, counts), p1, p2, c1, c2,
                    need, x, pred, broken, odd_closed)


def _odd_closed_conflict(odd_closed: np.ndarray, pass_curve: np.ndarray,
                         inter: np.ndarray) -> CrossingConflict:
    """The conflict of closed curves that meet an odd number of passes, with its cause.

    A closed curve's self-crossings give it two passes each, and two closed curves
    cross an even number of times: an odd count comes from a curve (an open one,
    ending inside it) that crosses it an odd number of times. Those curves, and
    their crossings with it, are the conflict — not the closed curve alone.
    """
    odd = set(odd_closed.tolist())
    passes: dict[int, list[int]] = {}
    for c, x in zip(pass_curve.tolist(), inter.tolist(), strict=True):
        passes.setdefault(x, []).append(c)
    between: dict[tuple[int, int], list[int]] = {}  # (closed curve, other curve) → ids
    for x, (a, b) in passes.items():
        for c, other in ((a, b), (b, a)):
            if c in odd and other != c:
                between.setdefault((c, other), []).append(x)
    odd_pairs = {pair: ids for pair, ids in between.items() if len(ids) % 2}
    crossing = sorted({other for _, other in odd_pairs} - odd)
    ids = sorted({x for found in odd_pairs.values() for x in found}) or sorted(
        {x for x, cs in passes.items() if odd & set(cs)})
    by = f" (crossed an odd number of times by curve(s) {crossing})" if crossing else ""
    return CrossingConflict(
        f"closed curve(s) {sorted(odd)} meet an odd number of intersections{by}, "
        "so their states cannot alternate",
        intersections=ids,
        curves=sorted(odd | set(crossing)),
    )


def _odd_cycle(
    edge: int,
    c1: np.ndarray,
    c2: np.ndarray,
    need: np.ndarray,
    x: np.ndarray,
    pred: np.ndarray,
    edge_id: np.ndarray,
) -> tuple[list[int], list[int]]:
    """The intersections and curves of one contradictory cycle through ``edge``.

    The cycle is the failing intersection plus the spanning-tree path between its
    two curves; each tree step is represented by an intersection that agrees with
    the assignment.
    """
    a, b = int(c1[edge]), int(c2[edge])

    def ancestors(v: int) -> list[int]:
        chain = [v]
        while pred[chain[-1]] >= 0:
            chain.append(int(pred[chain[-1]]))
        return chain

    up_a, up_b = ancestors(a), ancestors(b)
    common = next(v for v in up_a if v in set(up_b))
    path = up_a[: up_a.index(common) + 1] + up_b[: up_b.index(common)][::-1]
    ids = [int(edge_id[edge])]
    for u, v in itertools.pairwise(path):
        ok = ((c1 == u) & (c2 == v)) | ((c1 == v) & (c2 == u))
        ok &= (x[c1] ^ x[c2]) == need
        ids.append(int(edge_id[np.flatnonzero(ok)[0]]))
    return sorted(set(ids)), sorted(set(path))


def spanning_bits(
    n_curves: int,
    c1: np.ndarray,
    c2: np.ndarray,
    need: np.ndarray,
    counts: np.ndarray,
    first_above: Sequence[bool] | np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray]:
    """One bit per node (a curve) satisfying the parity edges of a spanning forest.

    Edge i asks ``x[c1[i]] XOR x[c2[i]] = need[i]``; only the forest's edges are
    sure to hold (the caller checks the rest). The root of each connected group
    (its lowest index) takes its ``first_above`` bit (default 1), unless it has
    no edges (``counts`` 0): then every node keeps its own.

    Returns:
        The bits and the forest's predecessor of every node (−1 at roots).
    """
    prefer = np.ones(n_curves, dtype=np.int8)
    if first_above is not None:
        prefer = np.asarray(first_above, dtype=np.int8)
    x = prefer.copy()
    pred_all = np.full(n_curves, -1, dtype=np.int64)
    if c1.size == 0:
        return x, pred_all
    lo, hi = np.minimum(c1, c2), np.maximum(c1, c2)
    # Parallel constraints merge into one graph edge whose value packs how many
    # there are (low bits) and how many are odd (high bits); any disagreement
    # between them is caught by the final check.
    packed = need.astype(np.int64) << 32 | 1
    merged = coo_matrix((packed, (lo, hi)), shape=(n_curves, n_curves)).tocsr()
    ones = merged
    n_groups, group = connected_components(ones, directed=False)
    # The first curve (lowest index) of each group is its root.
    roots = np.full(n_groups, n_curves, dtype=np.int64)
    np.minimum.at(roots, group, np.arange(n_curves))
    for root in roots.tolist():
        if counts[root] == 0:
            continue  # a curve without intersections keeps its preference
        visit, pred = breadth_first_order(ones, root, directed=False, return_predecessors=True)
        child = visit[1:]
        parent = pred[child]
        a, b = np.minimum(child, parent), np.maximum(child, parent)
        value = _entries(merged, a, b).astype(np.int64)
        n_par, n_odd = value & 0xFFFFFFFF, value >> 32
        edge = (2 * n_odd > n_par).astype(np.int8)
        rel = np.zeros(n_curves, dtype=np.int8)
        # Propagate along the BFS order: parents come before their children.
        parent_l, edge_l = parent.tolist(), edge.tolist()
        rel_l = rel.tolist()
        for v, u, e in zip(child.tolist(), parent_l, edge_l, strict=True):
            rel_l[v] = rel_l[u] ^ e
        rel = np.array(rel_l, dtype=np.int8)
        x[visit] = prefer[root] ^ rel[visit]
        pred_all[child] = parent
    return x, pred_all


def _entries(matrix, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """Dense values of a sparse matrix at (rows[i], cols[i])."""
    got = matrix[rows, cols]
    got = got.toarray() if hasattr(got, "toarray") else np.asarray(got)
    return got.ravel()


def state_at(s: np.ndarray, crossing_s: np.ndarray, above: np.ndarray, length: float,
             closed: bool) -> np.ndarray:
    """Crossing state as a function of arc length along one curve.

    The state of the pass at ``crossing_s[k]`` holds from halfway after the
    previous intersection to halfway before the next one (seed §2: transitions
    occur halfway between intersections). On an open curve the first and last
    states extend to its ends.

    Args:
        s: arc lengths to evaluate.
        crossing_s: (k,) increasing arc lengths of the curve's intersections.
        above: (k,) their states.
        length: the curve's length.
        closed: whether the curve is closed.

    Returns:
        bool array like ``s``; all False when the curve meets no intersection.
    """
    s = np.asarray(s, dtype=np.float64)
    if crossing_s.size == 0:
        return np.zeros(s.shape, dtype=bool)
    if closed:
        s = np.mod(s, length)
        nxt = np.append(crossing_s[1:], crossing_s[0] + length)
        cuts = 0.5 * (crossing_s + nxt)  # transition after each pass
        # A point before the first cut belongs to pass 0 unless it lies before
        # the wrapped-around transition from the last pass.
        wrap = cuts[-1] - length
        idx = np.searchsorted(cuts, s, side="right")
        idx = np.where(s < wrap, crossing_s.size - 1, idx % crossing_s.size)
        return above[idx]
    cuts = 0.5 * (crossing_s[1:] + crossing_s[:-1])
    return above[np.searchsorted(cuts, s, side="right")]
