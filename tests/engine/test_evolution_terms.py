"""Fitness terms on cases whose values are known in closed form."""

from __future__ import annotations

import math

import numpy as np
import pytest

from engine.curves.sampled import SampledCurve
from engine.evolution import terms as T
from engine.evolution.evaluate import evaluate
from engine.evolution.terms.grid_fit import mirror_segments
from engine.guides.resample import resample_points
from engine.knotwork import build
from schemas.design import DesignGenotype


def circle(r: float, centre=(0.0, 0.0), n: int = 720) -> SampledCurve:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    pts = np.column_stack([centre[0] + r * np.cos(t), centre[1] + r * np.sin(t)])
    return resample_points(pts, closed=True, spacing=0.01)


def line(a, b, n: int = 200) -> SampledCurve:
    return resample_points(np.linspace(a, b, n), closed=False, spacing=0.01)


@pytest.mark.parametrize("r", [0.5, 1.0, 3.0])
def test_bending_energy_of_a_circle_is_one_over_r_squared(r):
    assert T.bending_energy([circle(r)]) == pytest.approx(1 / r**2, rel=1e-3)
    assert T.smoothness([circle(r)]) == pytest.approx(0.0, abs=1e-3)


def test_smoothness_of_a_clothoid_is_a_squared():
    # κ(s) = a s: θ = a s²/2; integrate the Fresnel curve densely.
    a, length = 0.8, 3.0
    s = np.linspace(0, length, 6001)
    th = a * s**2 / 2
    ds = s[1] - s[0]
    x = np.concatenate([[0], np.cumsum((np.cos(th[1:]) + np.cos(th[:-1])) / 2 * ds)])
    y = np.concatenate([[0], np.cumsum((np.sin(th[1:]) + np.sin(th[:-1])) / 2 * ds)])
    curve = resample_points(np.column_stack([x, y]), closed=False, spacing=0.01)
    inner = SampledCurve(curve.s[20:-20], curve.xy[20:-20], curve.tangent[20:-20],
                         curve.kappa[20:-20], False, float(curve.s[-21] - curve.s[20]))
    assert T.smoothness([inner]) == pytest.approx(a * a, rel=2e-2)
    # and ∫κ² ds / L = a² L² / 3 on [0, L]
    assert T.bending_energy([curve]) == pytest.approx(a * a * length**2 / 3, rel=1e-2)


def test_min_radius_against_half_the_width():
    assert T.min_radius_cost([circle(0.5)], 0.36) == 0.0
    assert T.min_radius_cost([circle(0.1)], 0.36) == pytest.approx(1 - 0.1 / 0.18, rel=1e-3)
    assert T.min_radius_cost([line((0, 0), (3, 1))], 0.36) == 0.0


def test_straight_lines_cost_nothing_in_curvature():
    c = T.curvature_cost([line((0, 0), (4, 0))], 0.3)
    assert c["bending_energy"] == pytest.approx(0, abs=1e-9)
    assert c["curvature"] == pytest.approx(0, abs=1e-6)


def test_clearance_from_a_mirror_line():
    segs = np.array([[[0.0, 0.0], [10.0, 0.0]]])
    at = lambda d: line((1, d), (9, d))  # noqa: E731
    assert T.clearance_cost([at(0.5)], segs, 0.25) == 0.0
    assert T.clearance_cost([at(0.2)], segs, 0.25) == pytest.approx(1 - 0.2 / 0.25, rel=1e-6)


def test_fill_of_an_annulus_is_2_pi_r_w():
    r, w = 1.0, 0.3
    frame = (-2.0, -2.0, 2.0, 2.0)
    fill = 2 * np.pi * r * w / 16
    # cost |fill − target| / target is 0 at the true fill, and 1 at target = fill / 2.
    assert T.fill_cost([circle(r)], w, frame, fill) == pytest.approx(0, abs=5e-3)
    assert T.fill_cost([circle(r)], w, frame, fill / 2) == pytest.approx(1, rel=1e-2)


def test_coverage_counts_touched_cells():
    band = line((0.1, 0.5), (3.9, 0.5))
    assert T.coverage([band], 0.2, (0, 0, 4, 1)) == 1.0
    assert T.coverage([band], 0.2, (0, 0, 4, 2)) == 0.5


def test_break_symmetry():
    assert T.break_symmetry(3, 3, []) == 0.0
    # one break left of centre, its mirror image right of centre: mirror-symmetric
    assert T.break_symmetry(3, 3, [(2, 3, "v"), (4, 3, "v")]) == 0.0
    assert T.break_symmetry(3, 3, [(1, 2, "h")]) == 1.0
    # half the pattern maps onto itself: Jaccard 1/3 under the best symmetry
    assert T.break_symmetry(4, 3, [(2, 3, "v"), (6, 3, "v"), (1, 2, "h")]) == pytest.approx(
        1 - 2 / 4)


def test_single_cord_and_score():
    assert T.single_cord_cost(1) == 0.0
    assert T.single_cord_cost(6) == 5.0
    assert T.score(0.0) == 1.0
    assert T.score(1.0) == 0.5


def test_novelty_of_clones_and_of_opposite_corners():
    assert np.allclose(T.novelty([[0.3, 0.3]] * 4, [0, 0], [1, 1]), 0.0)
    v = T.novelty([[0.0], [1.0]], [0.0], [1.0], k=1)
    assert np.allclose(v, 1.0)
    assert T.score(T.novelty_cost(0.25)) == pytest.approx(0.25)


def test_shape_symmetry_of_a_centred_circle_and_a_hook():
    assert T.shape_symmetry([circle(1.0)], 0.3) < 0.01
    hook = line((0, 0), (3, 0))
    bent = resample_points(np.array([[0, 0], [3, 0], [3, 1.5]]), closed=False, spacing=0.01)
    assert T.shape_symmetry([bent], 0.3) > T.shape_symmetry([hook], 0.3)


@pytest.mark.parametrize("p,q", [(2, 3), (3, 5), (4, 6), (6, 6)])
def test_plain_grids_hit_their_sites_and_count_gcd_cords(p, q):
    design = DesignGenotype.model_validate({"grid": {"width": p, "height": q}})
    knot = build(design)
    pos, ang = T.site_errors(knot.curves, knot.trace.cords)
    assert pos.size == 2 * (2 * p * q - p - q)  # two passes through every crossing
    assert pos.max() < 1e-9 and ang.max() < 1e-9
    costs = evaluate("design", design.model_dump(mode="json"),
                     ["single_cord", "grid_fit", "symmetry"])["costs"]
    assert costs["single_cord"] == math.gcd(p, q) - 1
    assert costs["clearance"] == 0.0
    assert costs["symmetry"] == 0.0


def test_a_shifted_cord_shows_its_site_error():
    design = DesignGenotype.model_validate({"grid": {"width": 3, "height": 2}})
    knot = build(design)
    cc = knot.curves[0]
    moved = SampledCurve(cc.curve.s, cc.curve.xy + np.array([0.05, 0.0]), cc.curve.tangent,
                         cc.curve.kappa, cc.curve.closed, cc.curve.length)
    shifted = type(cc)(moved, cc.site_s, cc.segment_bounds, cc.tips)
    pos, _ = T.site_errors([shifted], knot.trace.cords[:1])
    assert np.allclose(pos, 0.05)
    assert T.endpoint_cost(pos, np.zeros_like(pos), 0.25) == pytest.approx(0.2)


def test_mirror_segments_of_a_break_and_the_border():
    segs = mirror_segments(2, 1, [(2, 1, "v")])
    assert segs.shape == (5, 2, 2)
    assert np.allclose(segs[0], [[1.0, 0.0], [1.0, 1.0]])


def test_a_failed_build_costs_the_most_and_says_why():
    res = evaluate("guide", {"type": "spline", "points": [[0, 0], [0, 0]]}, ["curvature"])
    assert res["error"]
    assert res["costs"]["curvature"] > 10
