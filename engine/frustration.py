"""The frustration index of a signed graph: the fewest edges an assignment of bits violates.

A signed graph here is n nodes and edges ``(a, b, need)`` asking
``y_a XOR y_b = need`` of one bit y per node (arrays ``a``, ``b``, ``need`` of
length e; an edge may join a node to itself, and is then violated exactly when
its need is 1). :func:`fewest_violations` looks for bits violating as few edges
as possible, and says whether that is proven; :mod:`engine.planar_frustration`
does it exactly for a graph drawn in the plane; :mod:`engine.relaxed_crossings`
builds the graph from crossings.

**Upper bound.** A deterministic local search (single flips, best gain
first, lowest node on ties) from the caller's start.

**Exact.** The integer program (HiGHS through :func:`scipy.optimize.milp`): a
binary y per node and a binary violation f per edge held above
``|y_a − y_b|`` (need 0) or ``|1 − y_a − y_b|`` (need 1) by two rows each,
minimise Σ f; the odd cycles the caller knows (cycles whose needs sum to one:
every assignment violates one of their edges) are added as cuts
``Σ_{e ∈ C} f_e ≥ 1``, which tighten its relaxation. It runs within
``node_limit`` branch-and-bound nodes (a deterministic bound) and
``time_limit`` seconds (a safety net).

**Deterministic.** Everything but the time limit is. Past a limit the answer
is the local search's — computed before the program starts — so a slow machine
gives a possibly worse but reproducible answer, marked not proven.
"""

from __future__ import annotations

import heapq
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import Bounds, LinearConstraint, milp
from scipy.sparse import coo_matrix

__all__ = [
    "NODE_LIMIT",
    "TIME_LIMIT_S",
    "Fewest",
    "fewest_violations",
    "local_search",
    "violations",
]

#: Branch-and-bound nodes the integer program may explore (deterministic).
NODE_LIMIT = 20_000
#: Wall-clock seconds the integer program may take (a safety net).
TIME_LIMIT_S = 2.0


@dataclass(frozen=True, eq=False)
class Fewest:
    """The bits found and what is known of them.

    Attributes:
        y: (n,) int8 bits.
        count: edges they violate.
        proven: no assignment violates fewer.
    """

    y: np.ndarray
    count: int
    proven: bool


def violations(y: np.ndarray, a: np.ndarray, b: np.ndarray, need: np.ndarray) -> int:
    """How many edges the bits ``y`` violate."""
    return int(np.count_nonzero((y[a] ^ y[b]) != need))


def fewest_violations(n: int, a: np.ndarray, b: np.ndarray, need: np.ndarray,
                      start: np.ndarray, *, cycles: Sequence[np.ndarray] = (),
                      node_limit: int = NODE_LIMIT,
                      time_limit: float = TIME_LIMIT_S) -> Fewest:
    """Bits violating the fewest edges (see the module docstring).

    Args:
        n: number of nodes.
        a, b, need: (e,) the edges.
        start: (n,) bits to start the local search from.
        cycles: odd cycles known in advance (edge indices), added as cuts.
        node_limit, time_limit: bounds of the integer program.
    """
    need = np.asarray(need, dtype=np.int8)
    fixed = a == b
    loops = int(np.count_nonzero(fixed & (need == 1)))  # violated whatever the bits
    y = local_search(n, a, b, need, start)
    best = Fewest(y, violations(y, a, b, need), False)
    if best.count == loops:
        return Fewest(y, best.count, True)
    # Loops leave the program; a cycle through a violated one needs no cut.
    keep = np.flatnonzero(~fixed)
    renumber = np.full(a.shape[0], -1, dtype=np.int64)
    renumber[keep] = np.arange(keep.size)
    cuts = [renumber[c[~fixed[c]]] for c in cycles
            if c.size and not np.any(fixed[c] & (need[c] == 1))]
    got = _integer_program(n, a[keep], b[keep], need[keep], [c for c in cuts if c.size],
                           node_limit, time.monotonic() + time_limit)
    if got is None:
        return best
    return Fewest(got, violations(got, a, b, need), True)


def _cut_rows(cuts: list[np.ndarray], e: int, offset: int) -> LinearConstraint:
    """``Σ_{e ∈ C} f_e ≥ 1`` for every cut C, f at columns ``offset`` on."""
    r = np.concatenate([np.full(c.size, i) for i, c in enumerate(cuts)])
    c = np.concatenate(cuts) + offset
    return LinearConstraint(coo_matrix((np.ones(r.size), (r, c)),
                                       shape=(len(cuts), offset + e)), 1.0, np.inf)


def _integer_program(n: int, a: np.ndarray, b: np.ndarray, need: np.ndarray,
                     cuts: list[np.ndarray], node_limit: int,
                     deadline: float) -> np.ndarray | None:
    """The bits from the integer program, or None when it stops at a limit.

    Variables: y (n binaries) then f (e binaries). Edge e asks
    ``y_a XOR y_b = need``; ``f_e`` is held above its violation by two rows:
    ``f ± (y_a − y_b) ≥ 0`` when need is 0, ``f ± (y_a + y_b − 1) ≥ 0`` when
    it is 1; every cut found is kept. The first node is fixed at 0 (the
    complement of any assignment violates the same edges).
    """
    left = deadline - time.monotonic()
    e = a.shape[0]
    if e == 0:
        return np.zeros(n, dtype=np.int8)
    if left <= 0:
        return None
    idx = np.arange(e)
    one = need == 1
    # need 1: f ≥ 1 − y_a − y_b → f + y_a + y_b ≥ 1;  f ≥ y_a + y_b − 1 → f − y_a − y_b ≥ −1
    # need 0: f ≥ y_b − y_a     → f − y_a + y_b ≥ 0;  f ≥ y_a − y_b     → f + y_a − y_b ≥ 0
    sa = np.where(one, 1.0, -1.0)
    rows = np.concatenate([2 * idx] * 3 + [2 * idx + 1] * 3)
    cols = np.concatenate([n + idx, a, b] * 2)
    vals = np.concatenate([np.ones(e), sa, np.ones(e), np.ones(e), -sa, -np.ones(e)])
    lo = np.empty(2 * e)
    lo[0::2] = np.where(one, 1.0, 0.0)
    lo[1::2] = np.where(one, -1.0, 0.0)
    constraints = [LinearConstraint(coo_matrix((vals, (rows, cols)), shape=(2 * e, n + e)),
                                    lo, np.inf)]
    if cuts:
        constraints.append(_cut_rows(cuts, e, n))
    upper = np.ones(n + e)
    upper[0] = 0.0
    result = milp(np.concatenate([np.zeros(n), np.ones(e)]), constraints=constraints,
                  integrality=np.ones(n + e), bounds=Bounds(np.zeros(n + e), upper),
                  options={"node_limit": int(node_limit), "time_limit": left,
                           "mip_rel_gap": 0.0})
    if result.status != 0 or result.x is None:
        return None
    return np.rint(result.x[:n]).astype(np.int8)


def local_search(n: int, a: np.ndarray, b: np.ndarray, need: np.ndarray,
                 y0: np.ndarray) -> np.ndarray:
    """Single flips from ``y0`` while one lowers the violations: best gain first,
    lowest node on ties; deterministic. (No flip changes a loop's violation.)"""
    y_l = np.asarray(y0, dtype=np.int8).tolist()
    moving = a != b
    a, b, need = a[moving], b[moving], need[moving]
    if a.size == 0:
        return np.array(y_l, dtype=np.int8)
    ends = np.concatenate([a, b])
    order = np.argsort(ends, kind="stable")
    other_l = np.concatenate([b, a])[order].tolist()
    want_l = np.concatenate([need, need])[order].tolist()
    start_l = np.searchsorted(ends[order], np.arange(n + 1)).tolist()

    def gain(v: int) -> int:
        # violated incident edges become satisfied by flipping v, satisfied ones violated
        g = 0
        for k in range(start_l[v], start_l[v + 1]):
            g += 1 if (y_l[v] ^ y_l[other_l[k]]) != want_l[k] else -1
        return g

    gains = [gain(v) for v in range(n)]
    heap = [(-g, v) for v, g in enumerate(gains) if g > 0]
    heapq.heapify(heap)
    while heap:
        g, v = heapq.heappop(heap)
        if -g != gains[v] or gains[v] <= 0:
            continue
        y_l[v] ^= 1
        for u in sorted({v, *(other_l[k] for k in range(start_l[v], start_l[v + 1]))}):
            gains[u] = gain(u)
            if gains[u] > 0:
                heapq.heappush(heap, (-gains[u], u))
    return np.array(y_l, dtype=np.int8)
