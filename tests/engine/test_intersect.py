"""Crossings between and within sampled curves."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from engine.crossings import solve_crossings
from engine.guides import plane_from_curvature, resample_points
from engine.intersect import find_intersections, solver_input
from engine.knotwork import build
from schemas.design import DesignGenotype
from tests.strategies import examples


def circle(cx: float, cy: float, r: float):
    return plane_from_curvature([1.0 / r], 2 * math.pi * r, start=(cx, cy - r), closed=True)


def test_two_circles_cross_twice():
    a, b = circle(0, 0, 1), circle(1, 0, 1)
    inter = find_intersections([a, b])
    assert len(inter) == 2
    pts = inter.point[np.argsort(inter.point[:, 1])]
    np.testing.assert_allclose(pts, [[0.5, -math.sqrt(3) / 2], [0.5, math.sqrt(3) / 2]], atol=1e-3)
    np.testing.assert_allclose(inter.angle, math.pi / 3, atol=0.03)
    assert inter.curve.tolist() == [[0, 1], [0, 1]]
    # the arc lengths name the points
    for k in range(2):
        np.testing.assert_allclose(a.point_at(inter.s[k, 0]), inter.point[k], atol=1e-3)
        np.testing.assert_allclose(b.point_at(inter.s[k, 1]), inter.point[k], atol=1e-3)


def test_figure_eight_crosses_itself_once():
    t = np.linspace(0, 2 * np.pi, 3000, endpoint=False)
    eight = resample_points(np.stack([np.sin(t), np.sin(t) * np.cos(t)], 1), closed=True)
    inter = find_intersections([eight])
    assert len(inter) == 1
    np.testing.assert_allclose(inter.point[0], [0, 0], atol=1e-6)
    assert inter.curve[0].tolist() == [0, 0]
    assert inter.s[0, 1] - inter.s[0, 0] == pytest.approx(eight.length / 2, rel=1e-3)
    assert abs(inter.angle[0] - math.pi / 2) < 0.01
    si = solver_input(inter, [eight])
    assert si.sequences == [[0, 0]]
    sol = solve_crossings(si.sequences, si.closed)
    assert sol.curve_states(0).tolist() in ([True, False], [False, True])


@settings(max_examples=examples(0.2))
@given(n=st.integers(1, 12), amp=st.floats(0.3, 2.0), off=st.floats(-0.2, 0.2))
def test_line_crosses_sine_n_times(n, amp, off):
    x = np.linspace(0, n * math.pi, 200 * n + 1)
    # a sine with n half-waves starting slightly off zero so the ends do not touch the line
    sine = resample_points(np.stack([x, amp * np.sin(x + 0.5)], 1), closed=False)
    line = resample_points(np.array([[-1.0, off], [n * math.pi + 1, off]]), closed=False)
    inter = find_intersections([line, sine])
    expected = int(np.count_nonzero(np.diff(np.sign(amp * np.sin(x + 0.5) - off)) != 0))
    assert len(inter) == expected
    np.testing.assert_allclose(inter.point[:, 1], off, atol=1e-9)
    # ordered along the line
    assert np.all(np.diff(inter.s[:, 0]) > 0)


@pytest.mark.parametrize(
    "grid",
    [
        {"width": 6, "height": 4, "breaks": [{"at": [6, 3]}, {"at": [3, 4], "mirror": "h"}]},
        {"width": 5, "height": 5},
        {"width": 2, "height": 7},
        {"width": 4, "height": 4, "breaks": [{"at": [4, 3]}, {"at": [3, 2]}]},
    ],
)
def test_traced_knot_cords_cross_at_their_sites_at_right_angles(grid):
    knot = build(DesignGenotype.model_validate({"grid": grid}))
    curves = [c.curve for c in knot.curves]
    inter = find_intersections(curves)
    assert len(inter) == knot.trace.crossing_count
    sites = knot.trace.crossing_sites * 0.5
    dist = np.linalg.norm(inter.point[:, None] - sites[None], axis=2)
    assert dist.min(axis=1).max() < 1e-6
    assert sorted(dist.argmin(axis=1).tolist()) == list(range(len(sites)))
    np.testing.assert_allclose(inter.angle, math.pi / 2, atol=math.radians(0.5))
    si = solver_input(inter, curves)
    sol = solve_crossings(si.sequences, si.closed)
    for c, seq in enumerate(si.sequences):
        assert len(seq) == int(sol.curve_count[c])
        assert np.all(np.diff(si.crossing_s[c]) > 0)


def test_no_curves_no_intersections():
    assert len(find_intersections([])) == 0
    assert len(find_intersections([circle(0, 0, 1)])) == 0
