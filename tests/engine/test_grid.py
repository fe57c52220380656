"""Grids built three ways — a mapping, tuples, arrays — are the same grid, and all
refuse the same bad breaks with the same message."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given

from engine.errors import GridError
from engine.grid import MIRROR_H, MIRROR_V, Grid
from engine.tracer import trace
from tests.strategies import grids


@given(grids())
def test_the_three_constructions_agree(grid: Grid) -> None:
    xy = np.array(list(grid.breaks), dtype=np.int64).reshape(-1, 2)
    kinds = np.array([MIRROR_H if grid.breaks[tuple(s)] == "h" else MIRROR_V
                      for s in xy.tolist()], dtype=np.int8)
    from_arrays = Grid.from_arrays(grid.width, grid.height, xy[::-1], kinds[::-1])
    from_tuples = Grid.with_breaks(grid.width, grid.height,
                                   [(x, y, grid.breaks[(x, y)]) for x, y in xy.tolist()])
    from_dict = Grid(grid.width, grid.height, dict(grid.breaks))
    for other in (from_arrays, from_tuples, from_dict):
        assert other == grid
        assert dict(other.breaks) == dict(grid.breaks)
        assert np.array_equal(other.site_kinds(), grid.site_kinds())
    a, b = trace(from_arrays), trace(grid)
    assert [c.sites.tolist() for c in a.cords] == [c.sites.tolist() for c in b.cords]


def test_default_kinds_follow_the_edge() -> None:
    grid = Grid.from_arrays(3, 2, np.array([[2, 1], [3, 2]]))
    assert dict(grid.breaks) == {(2, 1): "v", (3, 2): "h"}
    assert Grid.with_breaks(3, 2, [(2, 1), (3, 2)]) == grid
    assert len(grid.breaks) == 2 and (2, 1) in grid.breaks and (1, 1) not in grid.breaks


@pytest.mark.parametrize(("sites", "message"), [
    ([(2, 2)], r"\(2, 2\) is not a site"),
    ([(0, 1)], r"site \(0, 1\) is on the border"),
    ([(9, 2)], r"outside the 3 × 2 grid"),
    ([(2, 1), (3, 2), (2, 1)], r"duplicate break at \(2, 1\)"),
])
def test_bad_breaks_are_refused_alike(sites, message) -> None:
    with pytest.raises(GridError, match=message):
        Grid.with_breaks(3, 2, sites)
    with pytest.raises(GridError, match=message):
        Grid.from_arrays(3, 2, np.array(sites))
    if len(set(sites)) == len(sites):
        with pytest.raises(GridError, match=message):
            Grid(3, 2, {s: "h" for s in sites})


def test_bad_kinds_are_refused() -> None:
    with pytest.raises(GridError, match="unknown mirror kind 'x' at \\(2, 1\\)"):
        Grid.with_breaks(3, 2, [(2, 1, "x")])
    with pytest.raises(GridError, match="unknown mirror kind 'x'"):
        Grid(3, 2, {(2, 1): "x"})
    with pytest.raises(GridError, match="MIRROR_H or MIRROR_V"):
        Grid.from_arrays(3, 2, np.array([[2, 1]]), np.array([7]))
