"""The lattice-gas particle: trace every cord of a grid with breaks (seed §2).

The particle moves diagonally from site to site, one *step* per side of the
diamond that joins the four edge midpoints of a cell, and treats breaks and the
border as mirrors (DESIGN.md §2). Each cell has four diamond sides and every side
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
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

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
_JUNCTION_ARMS = {MIRROR_H: ((1, 3), (5, 7)), 3: ((1, 7), (3, 5))}


def _mirror_junctions(grid: Grid) -> tuple[np.ndarray, np.ndarray]:
    """Every junction of every mirror, sorted by (Y, X) and then by arm pair.

    Returns:
        site: (J, 2) the junction's mirror site.
        arms: (J, 2) the chain codes of its two arms, lower first.
    """
    xs, ys, mirror = grid.mirror_sites()
    at = np.stack([xs, ys], axis=1)
    limit = np.array([2 * grid.width, 2 * grid.height])
    # (M, slot, arm) chain codes of both candidate junctions of every mirror.
    table = np.array([_JUNCTION_ARMS[3], _JUNCTION_ARMS[MIRROR_H]])  # by is-'h'
    arms = table[(mirror == MIRROR_H).astype(np.int64)]
    ends = at[:, None, None, :] + CHAIN_VECTORS[arms]
    inside = np.all((ends >= 0) & (ends <= limit), axis=(2, 3))  # (M, slot)
    # Mirrors in order, each's slots in order: the (Y, X, slot) order, no sort.
    keep = inside.ravel()
    return np.repeat(at, 2, axis=0)[keep], arms.reshape(-1, 2)[keep]


def _next_mirror(site: np.ndarray, arms: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each junction arm, the junction and arm slot reached along its diagonal.

    Returns:
        (J, 2) next junction and (J, 2) the slot by which the run arrives there,
        plus the run lengths as a third (J, 2) array.
    """
    n_j = site.shape[0]
    flat_site = np.repeat(site, 2, axis=0)
    flat_arm = arms.ravel()
    step = CHAIN_VECTORS[flat_arm]
    # Diagonal key: X − Y is constant along NE/SW runs, X + Y along NW/SE runs.
    rising = step[:, 0] == step[:, 1]
    family = np.where(rising, flat_site[:, 0] - flat_site[:, 1], flat_site[:, 0] + flat_site[:, 1])
    # Each arm is a (site, direction) end of a run; the run's other end is the
    # arm on the same diagonal, next in the arm's direction, pointing back.
    # Sort arm ends by (rising, family, X, westward first): along a diagonal the
    # ends then read east-arm, (west-arm, east-arm) per inner mirror, west-arm,
    # so each eastward arm is followed by the westward arm it runs into.
    # One int64 key sorts faster than a four-key lexsort (keys are unique: one arm
    # per site and direction). Families run over [−2q, 2p + 2q], X over [0, 2p].
    p2 = int(site[:, 0].max(initial=0)) + 1
    q2 = int(site[:, 1].max(initial=0)) + 1
    span_f, span_x = p2 + 2 * q2 + 1, p2 + 1
    key = (rising.astype(np.int64) * span_f + (family + q2)) * span_x + flat_site[:, 0]
    order = np.argsort(2 * key + (step[:, 0] > 0))
    east = step[order, 0] > 0
    # In sorted order, within one diagonal, arms alternate east (leaving X
    # upwards) then west (arriving from X below) along increasing X.
    a, b = order[0::2], order[1::2]
    if not (np.all(east[0::2]) and not np.any(east[1::2])):  # pragma: no cover - invariant
        raise AssertionError("unmatched run ends")
    other = np.empty(2 * n_j, dtype=np.int64)
    other[a], other[b] = b, a
    length = np.abs(flat_site[other, 0] - flat_site[:, 0])
    return (other // 2).reshape(n_j, 2), (other % 2).reshape(n_j, 2), length.reshape(n_j, 2)


def _cycles(next_j: np.ndarray, next_slot: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The cords as cycles of junctions, with array operations only.

    Leaving junction j by slot e, the particle arrives at ``next_j[j, e]`` by slot
    ``next_slot[j, e]`` and leaves it by the other slot: a permutation of the 2J
    states (j, e). Each cord is one of its cycles, walked once each way; the cord
    is the cycle through (j0, 0) for j0 the lowest junction on it, and cords come
    in order of j0 (the literal walk's order: from each junction not yet seen).
    The position of a state along its cycle is found by list ranking (pointer
    jumping: log₂ of the longest cord rounds over all states), not by a loop.

    Returns:
        ``(junction, slot, runs per cord)``: the runs of every cord in order.
    """
    n_state = 2 * next_j.shape[0]
    succ = (2 * next_j + (1 - next_slot)).ravel()
    _, label = connected_components(
        coo_matrix((np.ones(n_state, dtype=np.int8), (np.arange(n_state), succ)),
                   shape=(n_state, n_state)), directed=True, connection="weak")
    # The lowest junction of each cycle, and whether the cycle holds its slot 0.
    lowest = np.full(label.max() + 1, n_state, dtype=np.int64)
    # Assigned in reverse, the last write to each cycle is its lowest state.
    lowest[label[::-1]] = np.arange(n_state - 1, -1, -1, dtype=np.int64) // 2
    kept = label[2 * lowest] == np.arange(lowest.size)
    state = np.flatnonzero(kept[label])
    # List ranking: the distance of every kept state from its cycle's first state.
    first = 2 * lowest[label[state]]
    index_of = np.full(n_state, -1, dtype=np.int64)
    index_of[state] = np.arange(state.size)
    nxt = index_of[succ[state]]
    nxt[succ[state] == first] = -1  # the cycle's last state points to nothing
    to_end = (nxt >= 0).astype(np.int64)
    more = np.flatnonzero(nxt >= 0)
    while more.size:
        ahead = nxt[more]
        to_end[more] += to_end[ahead]  # read before written: one synchronous round
        nxt[more] = nxt[ahead]  # −1 where the state ahead was the last
        more = more[nxt[more] >= 0]
    cycle = label[state]
    size = np.bincount(cycle, minlength=lowest.size)
    position = size[cycle] - 1 - to_end
    # Cords in order of their lowest junction, each's states by position: placed
    # by a scatter (offset of the cord + position), not a sort of all states.
    kept_cycles = np.flatnonzero(kept)
    by_lowest = kept_cycles[np.argsort(lowest[kept_cycles], kind="stable")]
    runs_per_cord = size[by_lowest]
    offset = np.zeros(lowest.size, dtype=np.int64)
    offset[by_lowest] = np.cumsum(runs_per_cord) - runs_per_cord
    ordered = np.empty(state.size, dtype=np.int64)
    ordered[offset[cycle] + position] = state
    return ordered // 2, ordered % 2, runs_per_cord.astype(np.int64)


def trace(grid: Grid) -> Trace:
    """Trace every cord of ``grid``.

    Returns:
        A :class:`Trace`: cords with their sites, chain codes and turns, and the
        two passes of every crossing.
    """
    site, arms = _mirror_junctions(grid)
    next_j, next_slot, run_len = _next_mirror(site, arms)

    rj, re, runs_per_cord = _cycles(next_j, next_slot)

    # Runs: where they start, which way they go, how many steps they take.
    run_steps = run_len[rj, re].astype(np.int32)
    run_code = arms[rj, re].astype(np.uint8)
    run_x, run_y = site[rj, 0].astype(np.int32), site[rj, 1].astype(np.int32)
    first_run = np.cumsum(runs_per_cord) - runs_per_cord
    # The turn at a run's start is from the previous run of its cord (cyclic).
    prev_run = np.arange(rj.shape[0]) - 1
    prev_run[first_run] = first_run + runs_per_cord - 1
    run_turn = turn_between(run_code[prev_run], run_code)

    # Expand runs into steps (1-D int32 arrays: this is the O(4pq) part).
    n_steps = int(run_steps.sum())
    run_of_step = np.repeat(np.arange(rj.shape[0], dtype=np.int32), run_steps)
    step_of_run = (np.cumsum(run_steps) - run_steps).astype(np.int32)
    offset = np.arange(n_steps, dtype=np.int32) - step_of_run[run_of_step]
    codes = run_code[run_of_step]
    dx, dy = CHAIN_VECTORS[:, 0].astype(np.int32), CHAIN_VECTORS[:, 1].astype(np.int32)
    sites = np.empty((n_steps, 2), dtype=np.int32)
    xs, ys = sites[:, 0], sites[:, 1]
    np.add(run_x[run_of_step], offset * dx[codes], out=xs)
    np.add(run_y[run_of_step], offset * dy[codes], out=ys)
    turns = np.zeros(n_steps, dtype=np.int8)
    turns[step_of_run] = run_turn
    is_crossing = offset > 0  # inside a run, between its two mirrors

    steps_per_cord = np.add.reduceat(run_steps.astype(np.int64), first_run)
    cord_start = np.cumsum(steps_per_cord) - steps_per_cord
    cord_of_step = np.repeat(np.arange(runs_per_cord.shape[0], dtype=np.int32), steps_per_cord)
    pos = np.arange(n_steps, dtype=np.int32) - cord_start.astype(np.int32)[cord_of_step]

    # Passes: the crossing visits in cord order; crossings numbered in (X, Y) order.
    mask = grid.crossing_mask()
    crossing_id = (np.cumsum(mask.ravel(), dtype=np.int32) - 1).reshape(mask.shape)
    cross_steps = np.flatnonzero(is_crossing)
    pass_crossing = crossing_id[xs[cross_steps], ys[cross_steps]]
    code_at = codes[cross_steps]
    pass_strand = ((code_at != 1) & (code_at != 5)).astype(np.int8)
    crossing_pass = np.empty(pass_crossing.shape[0], dtype=np.int32)
    crossing_pass[2 * pass_crossing + pass_strand] = np.arange(cross_steps.shape[0], dtype=np.int32)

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
        pass_cord=cord_of_step[cross_steps],
        pass_position=pos[cross_steps],
        pass_crossing=pass_crossing,
        pass_strand=pass_strand,
        crossing_pass=crossing_pass.reshape(-1, 2),
    )
