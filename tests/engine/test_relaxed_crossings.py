"""The fewest non-alternating crossings: exact against brute force, unchanged where the
states alternate, bounded and deterministic."""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from engine.bands import interlace
from engine.crossings import solve_crossings
from engine.errors import CrossingConflict
from engine.grid import Grid
from engine.grid_crossings import solve_grid
from engine.intersect import find_intersections, solver_input
from engine.relaxed_crossings import solve_crossings_relaxed
from engine.tracer import trace
from tests.strategies import crossing_sequences, examples, grids, plane_curves


def _repeats(states: list[np.ndarray], curves: list[list[int]], closed: list[bool],
             near: set[int] = frozenset()) -> tuple[np.ndarray, np.ndarray]:
    """Per assignment (rows), how many passes repeat the state of the pass before them on
    their curve, and how many of those repeats lie beside no crossing in ``near``;
    ``states[c]`` is (assignments, passes of curve c). Written from the definition,
    independently of the engine."""
    total = np.zeros(states[0].shape[0], dtype=np.int64)
    costly = np.zeros_like(total)
    for along, seq, shut in zip(states, curves, closed, strict=True):
        for j in range(along.shape[1]):
            if j == 0 and not shut:
                continue
            repeat = along[:, j] == along[:, j - 1]  # j − 1 = −1 wraps: the last pass
            total += repeat
            if seq[j] not in near and seq[j - 1] not in near:
                costly += repeat
    return total, costly


def brute_force(curves: list[list[int]], closed: list[bool],
                near: set[int] = frozenset()) -> tuple[int, int]:
    """The fewest repeats over all 2^m assignments (bit i: the state of the first pass of
    intersection i met along the curves in order; its other pass has the other state),
    and of those the fewest beside no crossing in ``near``."""
    ids = sorted({x for c in curves for x in c})
    col = {x: i for i, x in enumerate(ids)}
    bits = np.array(list(itertools.product((0, 1), repeat=len(ids))), dtype=np.int8)
    seen: set[int] = set()
    states = []
    for c in curves:
        along = np.empty((bits.shape[0], len(c)), dtype=np.int8)
        for j, x in enumerate(c):
            along[:, j] = bits[:, col[x]] ^ (x in seen)
            seen.add(x)
        states.append(along)
    total, costly = _repeats(states, curves, closed, near)
    fewest = int(total.min())
    return fewest, int(costly[total == fewest].min())


def count_of(solution, curves: list[list[int]], closed: list[bool],
             near: set[int] = frozenset()) -> tuple[int, int]:
    """The engine's states counted by the same definitions, after checking that the two
    passes of every intersection differ."""
    for x in {x for c in curves for x in c}:
        assert solution.above[solution.pass_intersection == x].sum() == 1
    states = [solution.curve_states(c).astype(np.int8)[None, :] for c in range(len(curves))]
    total, costly = _repeats(states, curves, closed, near)
    return int(total[0]), int(costly[0])


@settings(max_examples=examples(0.5))
@given(crossing_sequences())
def test_fewest_matches_brute_force_on_any_combinatorics(tangle) -> None:
    curves, closed = tangle
    got = solve_crossings_relaxed(curves, closed, time_limit=30.0)
    best, _ = brute_force(curves, closed)
    assert got.minimal
    assert len(got.non_alternating) == count_of(got.solution, curves, closed)[0] == best


def _generic(curves, found, tol: float = 1e-2) -> bool:
    """Whether the crossings are in general position: apart from each other and from
    the curves' ends, not tangent, and as many when every curve moves a little (a
    touching found as one crossing, or two, is not)."""
    pts = found.point
    if not len(pts):
        return True
    ends = np.array([c.xy[k] for c in curves if not c.closed for k in (0, -1)]).reshape(-1, 2)
    apart = np.linalg.norm(pts[:, None] - pts[None], axis=2) + np.eye(len(pts)) * 1e9
    clear = np.linalg.norm(pts[:, None] - ends[None], axis=2) if ends.size else np.inf
    if not (apart.min() > tol and np.min(clear) > tol and found.angle.min() > 0.05):
        return False
    for sign in (1, -1):
        moved = [dataclasses.replace(c, xy=c.xy + sign * 1e-4 * np.array([1 + i, 2 - i]))
                 for i, c in enumerate(curves)]
        if len(find_intersections(moved)) != len(found):
            return False
    return True


@settings(max_examples=examples(0.5))
@given(plane_curves(), st.randoms(use_true_random=False))
def test_fewest_matches_brute_force_for_curves_in_the_plane(curves, rng) -> None:
    found = find_intersections(curves)
    assume(1 <= len(found) <= 12)
    inputs = solver_input(found, curves)
    # Crossings beside which a break is preferred, of equally few (a composition's
    # crossings between two elements).
    near = {x for x in range(len(found)) if rng.random() < 0.3}
    got = solve_crossings_relaxed(inputs.sequences, inputs.closed, sign=found.sign,
                                  break_near=np.isin(np.arange(len(found)), list(near)))
    best = brute_force(inputs.sequences, inputs.closed, near)
    assert got.minimal
    counted = count_of(got.solution, inputs.sequences, inputs.closed, near)
    assert len(got.non_alternating) == counted[0] == best[0]
    if _generic(curves, found):
        # Drawn in the plane, every conflicting group is solved as a plane graph (a
        # degenerate drawing — a triple point, a touching — is left to the program),
        # and of the fewest breaks it takes the fewest away from the crossings named.
        assert set(got.methods) <= {"plane"}
        assert counted == best
    try:
        strict = solve_crossings(inputs.sequences, inputs.closed)
    except CrossingConflict:
        assert best[0] >= 1
    else:  # where the states alternate, they are today's
        assert best[0] == 0 and got.methods == ()
        assert np.array_equal(got.solution.above, strict.above)


@settings(max_examples=examples(0.5))
@given(grids(max_size=8))
def test_grids_alternate_with_exactly_todays_states(grid: Grid) -> None:
    t = trace(grid)
    curves = [t.pass_crossing[t.pass_cord == c].tolist() for c in range(len(t.cords))]
    closed = [True] * len(curves)
    first = solve_grid(t).curve_states
    prefer = [bool(first(c)[0]) if len(seq) else True for c, seq in enumerate(curves)]
    got = solve_crossings_relaxed(curves, closed, first_above=prefer)
    assert got.minimal and got.non_alternating.size == 0 and got.methods == ()
    assert np.array_equal(got.solution.above, solve_grid(t).above)


@settings(max_examples=examples(0.2))
@given(plane_curves(closed=True))
def test_closed_curves_in_the_plane_alternate_as_before(curves) -> None:
    # Closed curves drawn in the plane always alternate (in general position: a tangency
    # found as one crossing does not): relaxed or not, the same knot.
    assume(_generic(curves, find_intersections(curves)))
    knot = interlace(curves)
    relaxed = interlace(curves, relaxed=True)
    assert relaxed.non_alternating().size == 0 and relaxed.minimal
    assert np.array_equal(relaxed.solution.above, knot.solution.above)


def test_the_open_tangle_breaks_once() -> None:
    # A crosses B at 1 and 2; C cuts B between them (the solver's conflict example).
    got = solve_crossings_relaxed([[1, 2], [1, 3, 2], [3]], [False] * 3)
    assert got.minimal and len(got.non_alternating) == 1


def test_each_odd_closed_curve_breaks_at_least_once() -> None:
    # Two closed curves crossing three times: three passes each, one repeat each.
    got = solve_crossings_relaxed([[0, 1, 2], [0, 1, 2]], [True, True])
    assert got.minimal
    curves = got.solution.pass_curve[got.non_alternating]
    assert sorted(curves.tolist()) == [0, 1]
    # A closed curve crossed once by an open one: its lone pass follows itself.
    lone = solve_crossings_relaxed([[0], [0]], [True, False])
    assert lone.minimal and lone.non_alternating.tolist() == [0]


def test_first_curves_keep_their_preferred_first_state() -> None:
    for prefer in (True, False):
        got = solve_crossings_relaxed([[1, 2], [1, 3, 2], [3]], [False] * 3,
                                      first_above=[prefer] * 3)
        assert bool(got.solution.curve_states(0)[0]) is prefer


def test_past_its_limits_the_search_answers_the_local_search_not_proven() -> None:
    # Two groups: closed curves crossing five times (odd), and a closed curve crossing
    # itself around another's crossings.
    curves, closed = [[0, 1, 2, 3, 4], [0, 1, 2, 3, 4], [5, 6, 5, 7], [6, 7]], [True] * 4
    exact = solve_crossings_relaxed(curves, closed)
    small = solve_crossings_relaxed(curves, closed, max_exact=1)
    assert exact.minimal and exact.methods == ("integer-program", "integer-program")
    assert not small.minimal and small.methods == ("local-search", "local-search")
    fewest, _ = brute_force(curves, closed)
    assert len(small.non_alternating) >= len(exact.non_alternating) == fewest
    # The local search's answer is one answer, every time.
    again = solve_crossings_relaxed(curves, closed, max_exact=1)
    assert np.array_equal(again.solution.above, small.solution.above)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_same_tangle_same_states(seed: int) -> None:
    # Far inside the limits (the clock never decides), the answer is one answer.
    rng = np.random.default_rng(seed)
    passes = rng.permutation(np.repeat(np.arange(16), 2))
    curves = [passes[:13].tolist(), passes[13:24].tolist(), passes[24:].tolist()]
    one = solve_crossings_relaxed(curves, [True, False, True])
    two = solve_crossings_relaxed(curves, [True, False, True])
    assert one.minimal and two.minimal and one.methods == two.methods
    assert np.array_equal(one.solution.above, two.solution.above)
