"""The lattice-gas tracer against formulas, invariants and the literal walk."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given

from engine.chain import CHAIN_VECTORS
from engine.grid import Grid
from engine.reference_tracer import trace_naive
from engine.tracer import trace
from tests.strategies import grids


@pytest.mark.parametrize("p", range(1, 13))
@pytest.mark.parametrize("q", range(1, 13))
def test_plain_grid_has_gcd_cords_and_known_crossings(p: int, q: int) -> None:
    t = trace(Grid(p, q))
    assert len(t.cords) == math.gcd(p, q)
    assert t.crossing_count == 2 * p * q - p - q
    assert sum(c.length for c in t.cords) == 4 * p * q
    assert all(c.closed for c in t.cords)


def test_first_cord_starts_at_bottom_left_heading_north_east() -> None:
    cord = trace(Grid(3, 2)).cords[0]
    assert cord.sites[0].tolist() == [1, 0]
    assert cord.chain[0] == 1


def test_one_by_one_grid_is_a_single_free_loop() -> None:
    t = trace(Grid(1, 1))
    assert len(t.cords) == 1 and t.crossing_count == 0
    assert t.free_loops == (0,)
    assert t.cords[0].turns.tolist() == [2, 2, 2, 2]  # four left turns: a loop


def _assert_agrees_with_the_literal_walk(grid: Grid) -> None:
    fast = trace(grid)
    slow = trace_naive(grid)
    assert len(fast.cords) == len(slow)
    for cord, (sites, codes) in zip(fast.cords, slow, strict=True):
        assert cord.sites.tolist() == [list(s) for s in sites]
        assert cord.chain.tolist() == codes


@given(grids())
def test_agrees_exactly_with_the_literal_particle_walk(grid: Grid) -> None:
    _assert_agrees_with_the_literal_walk(grid)


def test_a_grid_too_wide_for_the_16_bit_diagonal_key_agrees_with_the_literal_walk() -> None:
    # p + q ≥ 16 384 puts the diagonal keys past 2¹⁶: the tracer sorts wider keys.
    p = 16_400
    breaks = [(x, 2) for x in range(3, 2 * p, 14)] + [(x, 1) for x in range(6, 2 * p, 22)]
    _assert_agrees_with_the_literal_walk(Grid.with_breaks(p, 2, breaks))


@given(grids())
def test_each_break_removes_one_crossing_and_lengths_sum_to_4pq(grid: Grid) -> None:
    t = trace(grid)
    p, q = grid.width, grid.height
    assert t.crossing_count == 2 * p * q - p - q - len(grid.breaks)
    assert sum(c.length for c in t.cords) == 4 * p * q


@given(grids())
def test_cords_are_consistent_walks(grid: Grid) -> None:
    t = trace(grid)
    mirrors_turn = set()
    for cord in t.cords:
        steps = CHAIN_VECTORS[cord.chain]
        # Each step goes from a site to the next one (cyclically).
        assert np.array_equal(np.roll(cord.sites, -1, axis=0) - cord.sites, steps)
        # Straight through crossings, ±90° at mirrors.
        assert np.all(cord.turns[cord.crossing] == 0)
        assert np.all(np.abs(cord.turns[~cord.crossing]) == 2)
        mirrors_turn.update(map(tuple, cord.sites[~cord.crossing].tolist()))
        # Free loops are exactly the cords that meet no crossing.
        assert cord.is_free_loop == (not cord.crossing.any())
    # Every crossing is passed twice, once per strand class, at its own site.
    sites = np.concatenate([c.sites for c in t.cords])
    starts = np.cumsum([0] + [c.length for c in t.cords])[:-1]
    for j in (0, 1):
        at = sites[starts[t.passes[:, j, 0]] + t.passes[:, j, 1]]
        assert np.array_equal(at, t.crossing_sites)
    strands = t.pass_strand[t.crossing_pass]
    assert np.all(strands[:, 0] == 0) and np.all(strands[:, 1] == 1)


def test_break_along_an_edge_splits_the_plait_as_expected() -> None:
    # A 2 × 1 grid is a single cord through one crossing; breaking that crossing
    # along its edge leaves two free loops, one per cell.
    assert len(trace(Grid(2, 1)).cords) == 1
    t = trace(Grid.with_breaks(2, 1, [(2, 1)]))
    assert len(t.cords) == 2 and t.free_loops == (0, 1)
    # Broken across the edge ('h' on a vertical edge) the cord survives as one
    # loop round both cells without crossing.
    t = trace(Grid.with_breaks(2, 1, [(2, 1, "h")]))
    assert len(t.cords) == 1 and t.free_loops == (0,)
    assert t.cords[0].length == 8
