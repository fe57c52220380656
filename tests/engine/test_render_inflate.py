"""Render, inflation: parallel edges, mitred kinks, bent and pointed tips."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from engine.curves.sampled import SampledCurve
from engine.render import inflate
from engine.render.tips import sharpen_tips
from tests.engine.render_support import pointed_design_cords, segments_intersect
from tests.golden.scenes import circle, polyline_curve
from tests.strategies import examples

# --- inflation -----------------------------------------------------------------------------


@settings(max_examples=examples(0.6))
@given(
    width=st.floats(0.02, 1.0),
    extra=st.floats(0.0, 4.0),
    n=st.integers(8, 300),
    phase=st.floats(0.0, 6.3),
)
def test_edges_are_parallel_curves(width, extra, n, phase):
    radius = width / 2 + extra
    centre = np.array([0.3, -1.2])
    band = inflate(circle(tuple(centre), radius, n=n, phase=phase), width)
    inner = np.linalg.norm(band.left.xy - centre, axis=1)  # anticlockwise: left is inside
    outer = np.linalg.norm(band.right.xy - centre, axis=1)
    np.testing.assert_allclose(radius - inner, width / 2, atol=1e-9)
    np.testing.assert_allclose(outer - radius, width / 2, atol=1e-9)
    assert len(band.left.xy) == len(band.right.xy) == n


def test_variable_width_is_per_sample():
    curve = circle((0.0, 0.0), 2.0, n=64)
    widths = np.linspace(0.2, 0.6, 64)
    band = inflate(curve, widths)
    np.testing.assert_allclose(np.linalg.norm(band.right.xy, axis=1) - 2.0, widths / 2, atol=1e-12)


def test_kink_gives_outer_miter_and_clean_inner_corner():
    w = 0.4
    h = w / 2
    band = inflate(polyline_curve([(-1, 1), (0, 0), (1, 1)], step=0.05), w)
    # The V turns left at its tip: the right edge is outside, the left edge inside.
    outer, inner = band.right.xy, band.left.xy
    assert np.min(np.linalg.norm(outer - [0, -h * np.sqrt(2)], axis=1)) < 1e-12
    assert np.min(np.linalg.norm(inner - [0, h * np.sqrt(2)], axis=1)) < 1e-12
    assert not segments_intersect(inner)
    assert np.all(np.diff(inner[:, 0]) > 0) and np.all(np.diff(outer[:, 0]) > 0)
    # No inner point comes closer to the centre line than h (nothing pokes through).
    centre_dist = np.abs(np.abs(inner[:, 0]) - inner[:, 1]) / np.sqrt(2)
    assert np.all(centre_dist > h - 1e-9)


def _bent_tip(radius: float = 0.25, n: int = 40) -> SampledCurve:
    """A pointed tip whose arms bend away from it, as the pointed corner style makes them.

    Two arcs of ``radius`` (each turning left, κ > 0) meet at the origin, where
    the curve turns right by 90°: tangent (-1, 1)/√2 in, (1, 1)/√2 out.
    """
    t_in, t_out = np.array([-1.0, 1.0]) / np.sqrt(2), np.array([1.0, 1.0]) / np.sqrt(2)
    arms = []
    for tangent, sweep in ((t_in, (-np.pi / 2, 0.0)), (t_out, (0.0, np.pi / 2))):
        centre = radius * np.array([-tangent[1], tangent[0]])  # to the left of the tip
        a0 = np.arctan2(-centre[1], -centre[0])  # angle of the tip seen from the centre
        angle = a0 + np.linspace(*sweep, n)
        xy = centre + radius * np.stack([np.cos(angle), np.sin(angle)], -1)
        arms.append((xy, np.stack([-np.sin(angle), np.cos(angle)], -1)))
    xy = np.vstack([arms[0][0], arms[1][0]])
    tangent = np.vstack([arms[0][1], arms[1][1]])
    s = np.concatenate([np.arange(n), np.arange(n) + n - 1]) * (radius * np.pi / 2 / (n - 1))
    kappa = np.full(2 * n, 1 / radius)
    return SampledCurve(s, xy, tangent, kappa, False, float(s[-1]), (n - 1,))


def _centre_distance(curve: SampledCurve, pts: np.ndarray) -> np.ndarray:
    dense = curve.point_at(np.linspace(0, curve.length, 20001))
    return np.min(np.linalg.norm(pts[:, None] - dense[None], axis=-1), axis=1)


@pytest.mark.parametrize("width", [0.32, 0.36, 0.40])
def test_bent_tip_inner_corner_is_where_the_inner_arms_meet(width):
    curve, h = _bent_tip(), width / 2
    band = inflate(curve, width)
    # The tip turns right: the right edge is inside, the left edge outside.
    inner, outer = band.right.xy, band.left.xy
    assert not segments_intersect(inner) and not segments_intersect(outer)
    # Every inner point lies at h from the centre line (the tangent-line corner
    # would lie farther out, poking into the band's other side).
    np.testing.assert_allclose(_centre_distance(curve, inner), h, atol=2e-4)
    assert np.all(np.diff(band.right.u) >= 0)
    # Outside: the miter point of the two offset tangent lines (the tip points to -x).
    assert np.min(np.linalg.norm(outer - [-h * np.sqrt(2), 0], axis=1)) < 1e-12


def test_pointed_tips_sharpen_the_outline_and_keep_edges_simple():
    """At each tip the outline's outer edge reaches the tip point and the fill's
    point sits inside it; no edge crosses itself around a tip."""
    cords, style = pointed_design_cords()
    w, ow = style.cord_width, style.outline_width
    tips = [(c, k) for c in cords for k in range(len(c.tips))]
    assert tips, "the pointed design has tips"
    for cord, k in tips:
        curve, s_k = cord.curve, cord.tips.s[k]
        point, normal = cord.tips.point[k], cord.tips.normal[k]
        bands = [inflate(curve, w + ow), inflate(curve, w - ow)]
        outline, fill = sharpen_tips(curve, cord.tips, bands, [w + ow, w - ow])
        reach = 0.5
        runs = []
        for band in (outline, fill):
            for edge in (band.left, band.right):
                lag = (edge.u - s_k + curve.length / 2) % curve.length - curve.length / 2
                near = np.abs(lag) < reach
                run = edge.xy[near][np.argsort(lag[near], kind="stable")]
                assert len(run) > 10 and not segments_intersect(run)
                runs.append(run)
        outer_outline = min(runs[:2], key=lambda r: np.min(np.linalg.norm(r - point, axis=1)))
        assert np.min(np.linalg.norm(outer_outline - point, axis=1)) < 1e-12
        # the fill's point lies on the same axis, at least an outline width further in
        outer_fill = min(runs[2:], key=lambda r: np.min((r - point) @ normal))
        depth = np.min((outer_fill - point) @ normal)
        assert depth >= ow - 1e-9
        # the outline's point is where the cord comes closest to its mirror
        assert np.min((outer_outline - point) @ normal) > -1e-12
