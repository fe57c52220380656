"""PD codes checked against spherogram, an independent knot-theory library."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from engine.chain import CHAIN_VECTORS
from engine.grid import Grid
from engine.grid_crossings import solve_grid
from engine.pd import pd_code
from engine.tracer import trace
from tests.strategies import examples, grids

spherogram = pytest.importorskip("spherogram")


def _pd(grid: Grid, flip: bool = False) -> list[tuple[int, int, int, int]]:
    t = trace(grid)
    return pd_code(t, solve_grid(t, flip=flip))


def _alexander(link) -> dict[int, int]:
    """The Alexander polynomial from knot Floer homology (its graded Euler characteristic)."""
    poly: dict[int, int] = {}
    for (a, m), rank in link.knot_floer_homology()["ranks"].items():
        poly[a] = poly.get(a, 0) + (-1) ** m * rank
    return {a: int(c) for a, c in sorted(poly.items()) if c}


def test_rg_2_3_is_the_knot_7_4() -> None:
    link = spherogram.Link(_pd(Grid(2, 3)))
    assert len(link.link_components) == 1
    link.simplify("global")
    assert len(link.crossings) == 7  # reduced alternating: crossing number 7 (Tait)
    # 4t − 7 + 4t⁻¹ is 7_4's Alexander polynomial and no other 7-crossing knot's.
    assert _alexander(link) == {-1: 4, 0: -7, 1: 4}
    alexander = _alexander(link)
    assert abs(sum(c * (-1) ** a for a, c in alexander.items())) == 15  # determinant |Δ(−1)|


def test_rg_2_2_is_a_two_component_link_with_four_crossings() -> None:
    link = spherogram.Link(_pd(Grid(2, 2)))
    assert len(link.link_components) == 2
    assert len(link.crossings) == 4
    assert link.is_alternating()
    assert abs(link.linking_number()) == 2  # the (2, 4) torus link, Solomon's knot


def test_labels_run_consecutively_along_components() -> None:
    pd = _pd(Grid(3, 4))
    labels = sorted(x for row in pd for x in row)
    n = len(pd)
    assert labels == sorted(list(range(1, 2 * n + 1)) * 2)
    for a, _b, c, _d in pd:  # the under-strand goes from a to the next label
        assert c == a + 1 or (c < a)


def test_flip_gives_the_mirror_image() -> None:
    link = spherogram.Link(_pd(Grid(2, 3)))
    mirror = spherogram.Link(_pd(Grid(2, 3), flip=True))
    assert link.writhe() == -mirror.writhe() != 0


def _geometric_writhe(grid: Grid) -> int:
    """Sum of crossing signs from the strands' directions and the states.

    A crossing is positive when the over-strand, turned anticlockwise by less
    than 180°, meets the direction of the under-strand: cross(over, under) > 0.
    """
    t = trace(grid)
    solution = solve_grid(t)
    lengths = np.array([c.length for c in t.cords])
    chain = np.concatenate([c.chain for c in t.cords])
    step = (np.cumsum(lengths) - lengths)[t.pass_cord] + t.pass_position
    direction = CHAIN_VECTORS[chain[step]]
    pair = t.crossing_pass
    over = np.where(solution.above[pair[:, 0]], pair[:, 0], pair[:, 1])
    under = np.where(solution.above[pair[:, 0]], pair[:, 1], pair[:, 0])
    o, u = direction[over], direction[under]
    return int(np.sign(o[:, 0] * u[:, 1] - o[:, 1] * u[:, 0]).sum())


@settings(max_examples=examples(0.4), suppress_health_check=[HealthCheck.too_slow])
@given(grids(max_size=6, min_size=2))
def test_random_layouts_match_spherogram(grid: Grid) -> None:
    t = trace(grid)
    pd = pd_code(t, solve_grid(t))
    components = len(t.cords) - len(t.free_loops)
    if not pd:
        assert components == 0
        return
    link = spherogram.Link(pd)
    assert len(link.link_components) == components
    assert link.is_alternating()
    # spherogram reads crossing signs from our counter-clockwise order; they must
    # match the signs computed from the geometry (handedness of the PD code).
    assert link.writhe() == _geometric_writhe(grid)
