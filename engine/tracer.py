"""The lattice-gas particle: trace every cord of a grid with breaks (seed §2).

The particle moves diagonally from site to site, one *step* per side of the
diamond that joins the four edge midpoints of a cell, and treats breaks and the
border as mirrors (docs/DESIGN.md §2). Each cell has four diamond sides and every side
is walked exactly once, so the cords of a p × q grid have 4pq steps in all.

Between two mirrors the particle runs straight along a diagonal through
crossings only, so the walk is traced at the level of these *runs*: a mirror's
*junction* (the pair of arms its mirror joins; a break has one on each side, a
border site one) leads, along the diagonal of each arm, to the next mirror on
that diagonal. Finding those next mirrors is a sort of the mirror sites by
diagonal (numpy); the cycles of junctions are followed in a short loop over
mirrors only — 4(p + q) of them on a plain grid — and the runs are then expanded
into steps, sites, chain codes and turns with array operations. The work is
O(4pq) array operations plus O(#mirrors) interpreted steps.

A cord starts at its first junction in (Y, X) order and leaves it by the arm of
lower chain code, so the first cord of every grid starts at site (1, 0) heading
north-east (chain code 1).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import depth_first_order

from engine.chain import CHAIN_VECTORS, turn_between
from engine.grid import MIRROR_H, Grid

__all__ = ["Cord", "Trace", "trace"]


@dataclass(frozen=True, eq=False)
class Cord:
    """One cord (closed or open walk of the particle).

    Attributes:
        index: position of the cord in :attr:`Trace.cords`.
        closed: True when the walk returns to its start (always, on a grid).
        sites: (n, 2) int32 doubled-coordinate sites; step k leaves ``sites[k]``
            for ``sites[k + 1]`` (cyclically when closed).
        chain: (n,) uint8 chain code of each step.
        turns: (n,) int8 turn taken at ``sites[k]`` from step k − 1 to step k, in
            units of 45° (0 straight through a crossing, ±2 at a mirror),
            positive anticlockwise.
        crossing: (n,) bool, True where ``sites[k]`` is a crossing.
    """

    index: int
    closed: bool
    sites: np.ndarray
    chain: np.ndarray
    turns: np.ndarray
    crossing: np.ndarray

    @property
    def length(self) -> int:
        """Length of the cord in steps."""
        return int(self.chain.shape[0])

    @property
    def is_free_loop(self) -> bool:
        """A cord that meets no crossing; it cannot appear in a PD code."""
        return not bool(self.crossing.any())


@dataclass(frozen=True, eq=False)
class Trace:
    """Every cord of a grid and the crossings between them.

    A *pass* is one visit of a cord to a crossing; every crossing has two.
    Passes are numbered in cord order and, within a cord, in walking order.

    Attributes:
        grid: the traced grid.
        cords: the cords, in order of their first junction.
        pass_cord: (P,) int32 cord of each pass.
        pass_position: (P,) int32 step position of the pass on its cord.
        pass_crossing: (P,) int32 crossing of each pass; crossings are numbered
            in (X, Y) order of their sites.
        pass_strand: (P,) int8 0 for the strand running south-west ↔ north-east
            (chain codes 1 and 5), 1 for the other.
        crossing_pass: (m, 2) int32 the pass of strand 0 and of strand 1 at each
            crossing.
    """

    grid: Grid
    cords: tuple[Cord, ...]
    pass_cord: np.ndarray
    pass_position: np.ndarray
    pass_crossing: np.ndarray
    pass_strand: np.ndarray
    crossing_pass: np.ndarray

    @property
    def crossing_count(self) -> int:
        return int(self.crossing_pass.shape[0])

    @cached_property
    def crossing_sites(self) -> np.ndarray:
        """(m, 2) int64 sites of the crossings, in crossing order."""
        return np.argwhere(self.grid.crossing_mask())

    @cached_property
    def passes(self) -> np.ndarray:
        """(m, 2, 2): ``passes[i, j] = (cord, position)`` of strand j at crossing i."""
        return np.stack(
            [self.pass_cord[self.crossing_pass], self.pass_position[self.crossing_pass]], axis=-1
        )

    @cached_property
    def free_loops(self) -> tuple[int, ...]:
        """Indices of the cords that meet no crossing."""
        return tuple(c.index for c in self.cords if c.is_free_loop)


# The two junctions a mirror can hold, as pairs of arm chain codes (lower first):
# 'h' pairs (sx, sy) ↔ (−sx, sy): the arms above (NE 1, NW 3) and below (SW 5, SE 7);
# 'v' pairs (sx, sy) ↔ (sx, −sy): the arms right (NE 1, SE 7) and left (NW 3, SW 5).
# Indexed [is 'h', slot, arm].
_JUNCTION_ARMS = np.array([((1, 7), (3, 5)), ((1, 3), (5, 7))], dtype=np.int8)


def _mirror_junctions(grid: Grid) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every junction of every mirror, sorted by (Y, X) and then by slot.

    A break holds both its junctions; a border mirror only the one whose arms
    point into the grid (slot 0 is the upper or right one).

    Returns:
        x, y: (J,) int32 the junction's mirror site.
        arms: (J, 2) int8 the chain codes of its two arms, lower first.
    """
    xs, ys, mirror = grid.mirror_sites()
    is_h = mirror == MIRROR_H
    inside = np.empty((xs.shape[0], 2), dtype=bool)
    inside[:, 0] = np.where(is_h, ys != 2 * grid.height, xs != 2 * grid.width)
    inside[:, 1] = np.where(is_h, ys != 0, xs != 0)
    # Mirrors in order, each's slots in order: the (Y, X, slot) order, no sort.
    kept = np.flatnonzero(inside.ravel())
    m, slot = kept >> 1, kept & 1
    arms = _JUNCTION_ARMS[is_h[m].view(np.int8), slot]
    return xs[m].astype(np.int32), ys[m].astype(np.int32), arms


# The order in which a break's four arms are read along the diagonals: the
# south-west arm before the north-east one, the south-east before the north-west.
_ARM_RANK = np.array([0, 2, 0, 3, 0, 0, 0, 1], dtype=np.int64)


def _next_mirror(x: np.ndarray, y: np.ndarray, arms: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For each junction arm, the junction and arm slot reached along its diagonal.

    Each arm is a (site, direction) end of a run; the run's other end is the arm
    on the same diagonal, next in the arm's direction, pointing back. Arm ends
    are grouped by diagonal with a stable radix sort on a 16-bit diagonal key
    (rising or falling, and X − Y or X + Y), which keeps the junctions' (Y, X)
    order: X increasing along a rising diagonal, decreasing along a falling one.
    A break's four arms are first put in :data:`_ARM_RANK` order, so that every
    diagonal then reads its run ends in pairs: (east arm, west arm of the next
    mirror) rising, (west arm, east arm of the next mirror down) falling.

    Returns:
        (J, 2) next junction, (J, 2) the slot by which the run arrives there, and
        (J, 2) the run lengths in steps.
    """
    n_j = x.shape[0]
    flat_x, flat_y = np.repeat(x, 2), np.repeat(y, 2)
    flat_arm = arms.ravel()
    # Codes 1 and 5 (NE, SW) run along rising diagonals (X − Y constant), 3 and 7
    # along falling ones (X + Y constant); 1 and 7 leave eastwards.
    rising = (flat_arm == 1) | (flat_arm == 5)
    east = (flat_arm == 1) | (flat_arm == 7)
    # A break's two junctions are consecutive and share a site.
    pair = np.zeros(n_j, dtype=bool)
    pair[:-1] = (x[1:] == x[:-1]) & (y[1:] == y[:-1])
    in_break = np.repeat(pair | np.roll(pair, 1), 2)
    block = np.repeat(np.arange(n_j) - np.roll(pair, 1), 2) * 2  # first arm of the site
    read = np.arange(2 * n_j)
    read[np.where(in_break, block + _ARM_RANK[flat_arm], read)] = np.arange(2 * n_j)
    # Rising keys X − Y + 2q in [0, 2p + 2q], falling ones X + Y past them: below
    # 2¹⁶ (numpy's radix sort) up to 2000 × 2000.
    q2, span = int(y.max(initial=0)), int(x.max(initial=0)) + int(y.max(initial=0)) + 1
    family = np.where(rising, flat_x - flat_y + q2, flat_x + flat_y + span)
    key_type = np.uint16 if 2 * span < 1 << 16 else np.uint32
    order = read[np.argsort(family.astype(key_type)[read], kind="stable")]
    a, b = order[0::2], order[1::2]
    if not (np.all(east[a] == rising[a]) and np.all(east[b] != east[a])
            and np.all(rising[a] == rising[b])):  # pragma: no cover - invariant
        raise AssertionError("unmatched run ends")
    other = np.empty(2 * n_j, dtype=np.int64)
    other[a], other[b] = b, a
    length = np.abs(flat_x[other] - flat_x)
    return (other >> 1).reshape(n_j, 2), (other & 1).reshape(n_j, 2), length.reshape(n_j, 2)


def _cycles(next_j: np.ndarray, next_slot: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The cords as cycles of junctions, followed in compiled code.

    Leaving junction j by slot e, the particle arrives at ``next_j[j, e]`` by slot
    ``next_slot[j, e]`` and leaves it by the other slot, so every junction has
    two neighbours and the cords are the cycles of that graph. The cord through
    j0, the lowest junction on it, leaves j0 by slot 0, and cords come in order
    of j0 (the literal walk's order: from each junction not yet seen).

    One depth-first search (scipy.sparse.csgraph) walks exactly those. It starts
    on a chain of roots, root i joined to junction i and then to root i + 1, so
    it enters each cord at its lowest junction and goes round it — from any
    other junction of the cord the only unseen neighbour is the next one —
    before the chain moves on (a single root joined to every junction would be
    rescanned after every cord). It takes the neighbours in the order listed,
    slot 0 first; a cord walked the other way anyway (the search's order is not
    promised) is reversed behind j0. The slot by which each junction is left is
    then the one not leading back to the junction before.

    Returns:
        ``(junction, slot, runs per cord)``: the runs of every cord in order.
    """
    n_j = next_j.shape[0]
    chain = np.arange(n_j)
    roots = np.stack([chain, chain + n_j + 1], axis=1).ravel()[:-1]  # the last has no next
    indices = np.concatenate([next_j.ravel(), roots]).astype(np.int32)
    indptr = np.concatenate([np.arange(0, 4 * n_j, 2), [4 * n_j - 1]]).astype(np.int32)
    graph = csr_matrix((np.ones(indices.shape[0]), indices, indptr), shape=(2 * n_j, 2 * n_j))
    order, before = depth_first_order(graph, n_j, directed=True, return_predecessors=True)
    junction = order[order < n_j].astype(np.int64)
    first = np.flatnonzero(before[junction] >= n_j)
    runs_per_cord = np.diff(np.append(first, n_j))
    # A cord of three or more junctions walked away from slot 0 is reversed
    # behind its start: position o + i goes to o + L − i.
    lowest = junction[first]
    wrong = (runs_per_cord > 2) & (junction[np.minimum(first + 1, n_j - 1)] != next_j[lowest, 0])
    if wrong.any():
        cord = np.repeat(np.arange(first.shape[0]), runs_per_cord)
        offset = np.arange(n_j) - first[cord]
        flip = wrong[cord] & (offset > 0)
        place = np.arange(n_j)
        place[flip] = (first[cord] + runs_per_cord[cord] - offset)[flip]
        walked = np.empty_like(junction)
        walked[place] = junction
        junction = walked
    start = np.zeros(n_j, dtype=bool)
    start[first] = True
    came_from = np.roll(junction, 1)
    # Arrival slot: the one leading back to the junction before; where both do
    # (a cord of two junctions), the run from its start arrives by next_slot.
    back = next_j[junction]
    arrival = np.where(back[:, 0] == back[:, 1], next_slot[came_from, 0], back[:, 1] == came_from)
    slot = np.where(start, 0, 1 - arrival)
    return junction, slot, runs_per_cord.astype(np.int64)


def trace(grid: Grid) -> Trace:
    """Trace every cord of ``grid``.

    Returns:
        A :class:`Trace`: cords with their sites, chain codes and turns, and the
        two passes of every crossing.
    """
    jx, jy, arms = _mirror_junctions(grid)
    next_j, next_slot, run_len = _next_mirror(jx, jy, arms)

    rj, re, runs_per_cord = _cycles(next_j, next_slot)

    # Runs: where they start, which way they go, how many steps they take.
    run_steps = run_len[rj, re].astype(np.int32)
    run_code = arms[rj, re].astype(np.uint8)
    run_x, run_y = jx[rj], jy[rj]
    first_run = np.cumsum(runs_per_cord) - runs_per_cord
    # The turn at a run's start is from the previous run of its cord (cyclic).
    prev_run = np.arange(rj.shape[0]) - 1
    prev_run[first_run] = first_run + runs_per_cord - 1
    run_turn = turn_between(run_code[prev_run], run_code)

    # Expand runs into steps (this is the O(4pq) part) with per-run values
    # repeated over their steps, no per-step gathers: along a run starting at
    # step s0, a coordinate is (start − s0·d) + k·d at step k. Both coordinates
    # are computed at once as one int64 per step, X + 2³²·Y, which *is* the
    # (X, Y) int32 pair in little-endian memory: the arithmetic is exact modulo
    # 2⁶⁴ and every final X lies in [0, 2³¹).
    n_runs = rj.shape[0]
    n_steps = int(run_steps.sum())
    step_of_run = np.cumsum(run_steps) - run_steps
    codes = np.repeat(run_code, run_steps)
    vec = CHAIN_VECTORS[run_code]
    packed_d = vec[:, 0] + (vec[:, 1] << 32)
    packed_start = run_x.astype(np.int64) + (run_y.astype(np.int64) << 32)
    packed = np.repeat(packed_start - step_of_run * packed_d, run_steps)
    packed += np.arange(n_steps, dtype=np.int64) * np.repeat(packed_d, run_steps)
    if np.little_endian:
        sites = packed.view(np.int32).reshape(n_steps, 2)
    else:  # pragma: no cover - no big-endian machine runs this
        sites = np.stack([packed & 0xFFFFFFFF, packed >> 32], axis=1).astype(np.int32)
    turns = np.zeros(n_steps, dtype=np.int8)
    turns[step_of_run] = run_turn
    is_crossing = np.ones(n_steps, dtype=bool)  # inside a run, between its two mirrors
    is_crossing[step_of_run] = False

    steps_per_cord = np.add.reduceat(run_steps.astype(np.int64), first_run)
    cord_start = np.cumsum(steps_per_cord) - steps_per_cord

    # Passes: the crossing visits in cord order, L − 1 per run of L steps (its
    # inner sites); pass t of run r is step t + r + 1. Crossings are numbered in
    # (X, Y) order of their sites, looked up by the site's flat index.
    inner = run_steps - 1
    n_pass = int(inner.sum())
    t = np.arange(n_pass, dtype=np.int32)
    cross_steps = t + np.repeat(np.arange(1, n_runs + 1, dtype=np.int32), inner)
    run_cord = np.repeat(np.arange(runs_per_cord.shape[0], dtype=np.int32), runs_per_cord)
    pass_cord = np.repeat(run_cord, inner)
    pass_position = cross_steps - np.repeat(cord_start.astype(np.int32)[run_cord], inner)
    mask = grid.crossing_mask()
    column = mask.shape[1]
    flat_d = (vec[:, 0] * column + vec[:, 1]).astype(np.int32)
    flat_start = run_x * np.int32(column) + run_y
    first_inner = np.arange(1, n_runs + 1, dtype=np.int32) - step_of_run.astype(np.int32)
    flat = np.repeat(flat_start + first_inner * flat_d, inner)
    flat += t * np.repeat(flat_d, inner)
    crossing_id = np.cumsum(mask.ravel(), dtype=np.int32) - 1
    pass_crossing = crossing_id[flat]
    rising = (run_code == 1) | (run_code == 5)
    pass_strand = np.repeat((~rising).view(np.int8), inner)
    crossing_pass = np.empty(n_pass, dtype=np.int32)
    crossing_pass[2 * pass_crossing + pass_strand] = np.arange(n_pass, dtype=np.int32)

    cords = tuple(
        Cord(
            index=k,
            closed=True,
            sites=sites[s : s + m],
            chain=codes[s : s + m],
            turns=turns[s : s + m],
            crossing=is_crossing[s : s + m],
        )
        for k, (s, m) in enumerate(zip(cord_start.tolist(), steps_per_cord.tolist(), strict=True))
    )
    return Trace(
        grid=grid,
        cords=cords,
        pass_cord=pass_cord,
        pass_position=pass_position,
        pass_crossing=pass_crossing,
        pass_strand=pass_strand,
        crossing_pass=crossing_pass.reshape(-1, 2),
    )
