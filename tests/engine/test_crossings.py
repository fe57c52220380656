"""The general crossing solver: alternation, agreement with the checkerboard, conflicts."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from engine.crossings import solve_crossings, state_at
from engine.errors import CrossingConflict
from engine.grid import Grid
from engine.grid_crossings import checkerboard_above, solve_grid
from engine.tracer import trace
from tests.strategies import examples, grids


def _assert_alternating(solution, closed_counts) -> None:
    for curve, n in enumerate(closed_counts):
        states = solution.curve_states(curve)
        assert len(states) == n
        if n:
            assert np.all(states[1:] != states[:-1])
            assert states[0] != states[-1]  # closed: wraps around too


@given(grids(max_size=10))
def test_states_alternate_and_agree_with_the_checkerboard(grid: Grid) -> None:
    t = trace(grid)
    solution = solve_grid(t)
    counts = np.bincount(t.pass_cord, minlength=len(t.cords))
    _assert_alternating(solution, counts)
    pair = t.crossing_pass
    assert np.all(solution.above[pair[:, 0]] != solution.above[pair[:, 1]])
    board = checkerboard_above(t)
    assert np.array_equal(solution.above, board[t.pass_crossing, t.pass_strand])


@settings(max_examples=examples(0.5))
@given(grids(max_size=8))
def test_flip_is_the_mirror_image(grid: Grid) -> None:
    t = trace(grid)
    assert np.array_equal(solve_grid(t, flip=True).above, ~solve_grid(t).above)


def test_general_solver_matches_grid_solver_from_plain_sequences() -> None:
    # Feed the grid's crossing sequences to the list-based entry point: the same
    # curves from "outside" the grid must get the same answer.
    t = trace(Grid(5, 3))
    curves = [t.pass_crossing[t.pass_cord == c].tolist() for c in range(len(t.cords))]
    board = checkerboard_above(t)
    first = [bool(board[seq[0], t.pass_strand[t.pass_cord == c][0]]) for c, seq in
             enumerate(curves)]
    solution = solve_crossings(curves, [True] * len(curves), first_above=first)
    assert np.array_equal(solution.above, solve_grid(t).above)


def test_open_tangle_without_alternating_solution_names_its_intersections() -> None:
    # A: a straight stroke crossing B twice (intersections 1, 2). B bulges over
    # A, and C cuts through the bulge (intersection 3) between B's two crossings
    # with A. Along A the states at 1 and 2 differ; along B they must be equal.
    with pytest.raises(CrossingConflict) as info:
        solve_crossings([[1, 2], [1, 3, 2], [3]], [False, False, False])
    assert set(info.value.intersections) == {1, 2}
    assert set(info.value.curves) == {0, 1}
    assert "reservation" in str(info.value)


def test_open_tangle_with_a_solution_is_solved() -> None:
    # Three open strokes crossing pairwise once (a triangle): always solvable.
    solution = solve_crossings([[1, 2], [1, 3], [2, 3]], [False] * 3)
    for i in (1, 2, 3):
        states = solution.above[solution.pass_intersection == i]
        assert states.sum() == 1


def test_closed_curve_with_odd_passes_conflicts() -> None:
    with pytest.raises(CrossingConflict) as info:
        solve_crossings([[0, 1, 2], [0, 1, 2]], [True, True])
    assert info.value.curves == (0, 1)


def test_an_open_curve_ending_inside_a_closed_one_is_part_of_its_conflict() -> None:
    # Closed curve 0 crosses itself (5) and closed curve 1 twice (6, 7), evenly; open
    # curve 2 crosses it once (8) and ends inside: that crossing makes 0's count odd.
    with pytest.raises(CrossingConflict) as info:
        solve_crossings([[5, 6, 5, 7, 8], [6, 7], [8]], [True, True, False])
    assert info.value.curves == (0, 2)
    assert info.value.intersections == (8,)
    assert "curve(s) [2]" in str(info.value)


def test_each_intersection_must_be_met_twice() -> None:
    with pytest.raises(ValueError, match="exactly two"):
        solve_crossings([[0, 1], [0]], [False, False])


@given(st.lists(st.floats(0.1, 5.0), min_size=2, max_size=8))
def test_states_change_halfway_between_intersections(gaps: list[float]) -> None:
    s = np.cumsum(gaps[:-1])
    length = float(np.sum(gaps))
    k = s.shape[0]
    above = (np.arange(k) % 2 == 0)
    mids = 0.5 * (s[1:] + s[:-1])
    eps = 1e-6
    closed_states = state_at(s, s, above, length, closed=True)
    assert np.array_equal(closed_states, above)
    if k > 1:
        assert np.array_equal(state_at(mids - eps, s, above, length, True), above[:-1])
        assert np.array_equal(state_at(mids + eps, s, above, length, True), above[1:])
    # Open: the first and last states extend to the ends.
    assert state_at(np.array([0.0]), s, above, length, closed=False)[0] == above[0]
    assert state_at(np.array([length]), s, above, length, closed=False)[0] == above[-1]
