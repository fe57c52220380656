"""Guide curves: curvature dynamics against closed forms, splines, walks, spirals, schema."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import ValidationError
from scipy.special import fresnel

from engine.errors import GeometryError
from engine.guide_curves import build_guide
from engine.guides import (
    GOLDEN_B,
    PHI,
    catmull_rom_spline,
    frenet_serret,
    lattice_walk,
    plane_from_curvature,
    uniform_bspline,
)
from engine.knotwork import build
from schemas.design import DesignGenotype
from schemas.guide import GuideCurveGenotype
from tests.strategies import examples


def guide(doc: dict):
    return build_guide(GuideCurveGenotype.model_validate(doc))


def check_sampled(c, spacing=0.02):
    """Equal arc-length spacing ≤ spacing, unit tangents agreeing with the positions."""
    ds = np.diff(c.s)
    assert ds.max() <= spacing * (1 + 1e-9)
    np.testing.assert_allclose(ds, ds[0], rtol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(c.tangent, axis=1), 1, atol=1e-9)
    chord = np.diff(c.xy, axis=0)
    np.testing.assert_allclose(np.linalg.norm(chord, axis=1), ds, rtol=5e-3)
    mid = 0.5 * (c.tangent[1:] + c.tangent[:-1])
    assert np.min(np.sum(mid * chord, axis=1) / np.linalg.norm(chord, axis=1)
                  / np.linalg.norm(mid, axis=1)) > 0.999


# -- curvature ---------------------------------------------------------------------


@settings(max_examples=examples(0.25))
@given(k=st.floats(0.2, 5.0), heading=st.floats(-180, 180), sign=st.sampled_from([-1, 1]))
def test_constant_curvature_is_a_circle(k, heading, sign):
    kk = sign * k
    c = guide({"type": "curvature", "kappa": [kk] * 5, "length": 2 * math.pi / k,
               "heading": heading, "start": [1, 2], "closed": True})
    check_sampled(c)
    h = math.radians(heading)
    centre = np.array([1, 2]) + (1 / kk) * np.array([-math.sin(h), math.cos(h)])
    np.testing.assert_allclose(np.linalg.norm(c.xy - centre, axis=1), 1 / k, atol=1e-9)
    np.testing.assert_allclose(c.kappa, kk, atol=1e-9)
    assert c.closed and c.length == pytest.approx(2 * math.pi / k)


def test_linear_curvature_is_the_clothoid():
    length = 4.0
    c = plane_from_curvature(np.linspace(0, length, 17), length)
    S, C = fresnel(c.s / math.sqrt(math.pi))
    ref = math.sqrt(math.pi) * np.stack([C, S], axis=1)
    np.testing.assert_allclose(c.xy, ref, atol=1e-12)
    np.testing.assert_allclose(c.kappa, c.s, atol=1e-12)
    np.testing.assert_allclose(np.arctan2(c.tangent[:, 1], c.tangent[:, 0]),
                               np.angle(np.exp(0.5j * c.s**2)), atol=1e-12)


def test_curvature_spline_is_g2():
    rng = np.random.default_rng(5)
    c = plane_from_curvature(rng.uniform(-2, 2, 12), 8.0)
    # curvature continuous: steps bounded by a smooth derivative times the spacing
    assert np.abs(np.diff(c.kappa)).max() < 0.2
    check_sampled(c)


@pytest.mark.parametrize(("k", "tau"), [(1.0, 0.5), (0.5, 1.0), (2.0, 0.1)])
def test_constant_curvature_and_torsion_give_a_helix(k, tau):
    w2 = k * k + tau * tau
    fc = frenet_serret([k], [tau], 4 * math.pi / math.sqrt(w2))
    axis = np.array([tau, 0.0, k]) / math.sqrt(w2)  # (τ T0 + κ B0)/ω with T0 = x, B0 = z
    centre = fc.X[0] + (k / w2) * np.array([0.0, 1.0, 0.0])
    rel = fc.X - centre
    radial = rel - np.outer(rel @ axis, axis)
    np.testing.assert_allclose(np.linalg.norm(radial, axis=1), k / w2, atol=1e-8)
    # one turn (arc length 2π/ω) advances by the pitch along the axis
    along = rel @ axis - (rel[0] @ axis)
    turn = np.argmin(np.abs(fc.s - 2 * math.pi / math.sqrt(w2)))
    assert along[turn] == pytest.approx(2 * math.pi * tau / w2, abs=1e-6)
    # the frame stays orthonormal
    np.testing.assert_allclose(np.sum(fc.T * fc.N, axis=1), 0, atol=1e-8)
    np.testing.assert_allclose(np.linalg.norm(fc.B, axis=1), 1, atol=1e-8)


def test_space_curve_keeps_depth():
    c = guide({"type": "curvature", "kappa": [1.0], "torsion": [0.5], "length": 6.0})
    assert c.depth is not None and c.depth.shape == c.s.shape
    assert c.depth[0] == pytest.approx(0, abs=1e-9) and np.ptp(c.depth) > 0.5
    check_sampled(c)


def test_curvature_that_does_not_close_is_refused():
    with pytest.raises(GeometryError, match="closed"):
        guide({"type": "curvature", "kappa": [1.0], "length": 5.0, "closed": True})


# -- splines and polylines ---------------------------------------------------------

P = np.array([[0, 0], [1, 2], [3, 2.5], [4, 0], [6, 1], [7, 3]], dtype=float)


def test_clamped_bspline_ends_on_its_end_control_points_and_stays_in_the_hull():
    c = guide({"type": "spline", "points": P.tolist(), "degree": 3})
    np.testing.assert_allclose(c.xy[0], P[0], atol=1e-12)
    np.testing.assert_allclose(c.xy[-1], P[-1], atol=1e-12)
    # tangent to the control polygon at the ends
    d0 = (P[1] - P[0]) / np.linalg.norm(P[1] - P[0])
    np.testing.assert_allclose(c.tangent[0], d0, atol=1e-9)
    assert np.all(c.xy.min(axis=0) >= P.min(axis=0) - 1e-9)
    assert np.all(c.xy.max(axis=0) <= P.max(axis=0) + 1e-9)
    check_sampled(c)


def test_periodic_cubic_bspline_at_knots_is_the_one_four_one_average():
    spl = uniform_bspline(P, 3, closed=True)
    n = len(P)
    for i in range(n):
        # the knot at parameter i (domain [0, n]) sits at (P_i + 4 P_{i+1} + P_{i+2}) / 6
        expect = (P[i % n] + 4 * P[(i + 1) % n] + P[(i + 2) % n]) / 6
        np.testing.assert_allclose(spl(float(i)), expect, atol=1e-12)
    c = guide({"type": "spline", "points": P.tolist(), "closed": True})
    assert c.closed and np.linalg.norm(c.xy[0] - c.xy[-1]) < 0.021


def test_catmull_rom_passes_through_every_point():
    for closed in (False, True):
        spl = catmull_rom_spline(P, closed)
        np.testing.assert_allclose(spl(spl.x)[: len(P)], P, atol=1e-12)
        c = guide({"type": "spline", "points": P.tolist(), "method": "catmull-rom",
                   "closed": closed})
        assert np.min(np.linalg.norm(c.xy[:, None] - P[None], axis=2), axis=0).max() < 0.011


def test_spline_depth_from_z():
    pts = np.c_[P, np.linspace(0, 1, len(P))]
    c = guide({"type": "spline", "points": pts.tolist()})
    assert c.depth[0] == pytest.approx(0) and c.depth[-1] == pytest.approx(1)
    assert np.all(np.diff(c.depth) >= -1e-12)


def test_polyline_smoothing_interpolates_at_zero_and_smooths_noise():
    rng = np.random.default_rng(2)
    th = np.linspace(0, 2 * np.pi, 80, endpoint=False)
    ring = 3 * np.stack([np.cos(th), np.sin(th)], 1)
    exact = guide({"type": "polyline", "points": ring.tolist(), "smoothing": 0, "closed": True})
    assert np.min(np.linalg.norm(exact.xy[:, None] - ring[None], axis=2), axis=0).max() < 0.011
    noisy = ring + rng.normal(0, 0.03, ring.shape)
    sm = guide({"type": "polyline", "points": noisy.tolist(), "smoothing": 0.3, "closed": True})
    raw = guide({"type": "polyline", "points": noisy.tolist(), "smoothing": 0, "closed": True})
    assert np.std(sm.kappa) < 0.5 * np.std(raw.kappa)
    np.testing.assert_allclose(np.linalg.norm(sm.xy, axis=1), 3, atol=0.1)


# -- lattice walks -----------------------------------------------------------------


@given(seed=st.integers(0, 2**32), w=st.integers(2, 12), h=st.integers(2, 12),
       moves=st.floats(0, 1), closed=st.booleans())
def test_lattice_walks_are_seeded_legal_and_inside(seed, w, h, moves, closed):
    a = lattice_walk(w, h, 40, seed, random_moves=moves, closed=closed)
    b = lattice_walk(w, h, 40, seed, random_moves=moves, closed=closed)
    np.testing.assert_array_equal(a.points, b.points)
    assert np.all(a.points >= 0) and np.all(a.points[:, 0] < w) and np.all(a.points[:, 1] < h)
    steps = np.diff(a.points, axis=0)
    assert np.all(np.abs(steps).max(axis=1) == 1)  # Moore moves
    turns = (np.diff(a.codes.astype(int)) % 8)
    assert not np.any(turns == 4)  # never reverses
    if closed:
        assert a.points[0].tolist() == a.points[-1].tolist()


def test_lattice_other_seed_differs_and_curve_stays_in_grid():
    a = lattice_walk(10, 8, 60, 1, random_moves=0.4)
    b = lattice_walk(10, 8, 60, 2, random_moves=0.4)
    assert not np.array_equal(a.points, b.points)
    doc = {"type": "lattice", "width": 10, "height": 8, "steps": 60, "seed": 1,
           "random_moves": 0.4}
    c1, c2 = guide(doc), guide(doc)
    np.testing.assert_array_equal(c1.xy, c2.xy)
    assert np.all(c1.xy >= 0) and np.all(c1.xy[:, 0] <= 10) and np.all(c1.xy[:, 1] <= 8)
    closed = guide({**doc, "closed": True})
    assert closed.closed
    check_sampled(c1)


# -- spirals -----------------------------------------------------------------------


def test_golden_spiral_grows_by_phi_per_quarter_turn():
    c = guide({"type": "spiral", "form": "golden", "turns": 3, "scale": 10, "center": [2, 1]})
    rel = c.xy - [2, 1]
    r = np.linalg.norm(rel, axis=1)
    ang = np.unwrap(np.arctan2(rel[:, 1], rel[:, 0]))
    assert r[-1] == pytest.approx(10, rel=1e-9)
    for q in (0.5, 1.0, 1.5, 2.0):
        a0 = ang[0] + 2 * math.pi * q
        r0 = np.exp(np.interp(a0, ang, np.log(r)))
        r1 = np.exp(np.interp(a0 + math.pi / 2, ang, np.log(r)))
        assert r1 / r0 == pytest.approx(PHI, rel=1e-4)
    # curvature form: κ(s) = 1 / (b s') with s' the arc length from the pole
    s_pole = r * math.sqrt(1 + GOLDEN_B**2) / GOLDEN_B
    np.testing.assert_allclose(c.kappa, 1 / (GOLDEN_B * s_pole), rtol=1e-6)


def test_triskele_has_threefold_symmetry_and_no_kinks():
    c = guide({"type": "spiral", "form": "triskele", "turns": 1.25, "scale": 9,
               "center": [1, -2], "rotation": 10})
    assert c.closed
    rel = c.xy - [1, -2]
    for k in (1, 2):
        a = 2 * math.pi * k / 3
        rot = rel @ np.array([[math.cos(a), math.sin(a)], [-math.sin(a), math.cos(a)]])
        shift = round(k * len(c) / 3)
        # rotated samples lie on the curve, a third of the way along
        d = np.linalg.norm(np.roll(rel, -shift, axis=0) - rot, axis=1)
        assert d.max() < 0.03
    # G2 to sampling accuracy: no jumps of heading or curvature
    dth = np.arccos(np.clip(np.sum(c.tangent * np.roll(c.tangent, -1, 0), axis=1), -1, 1))
    assert dth.max() < 0.2
    assert np.abs(np.diff(c.kappa)).max() < 1.0
    from engine.intersect import find_intersections

    assert len(find_intersections([c])) == 0


# -- mirror curves -----------------------------------------------------------------


def test_mirror_guide_is_the_design_cord():
    design = {"grid": {"width": 4, "height": 3, "breaks": [{"at": [4, 3]}]}}
    knot = build(DesignGenotype.model_validate(design))
    for cord in range(len(knot.curves)):
        c = guide({"type": "mirror", "design": design, "cord": cord})
        np.testing.assert_array_equal(c.xy, knot.curves[cord].curve.xy)
        assert c.closed == knot.curves[cord].curve.closed
    with pytest.raises(GeometryError, match="cord"):
        guide({"type": "mirror", "design": design, "cord": 99})


def test_mirror_by_id_needs_a_resolver():
    doc = GuideCurveGenotype.model_validate(
        {"type": "mirror", "design_id": "6f1c0c4e-3f7e-4c4b-9a57-2a8c2b0e2d11"})
    with pytest.raises(GeometryError, match="design_id"):
        build_guide(doc)
    design = DesignGenotype.model_validate({"grid": {"width": 2, "height": 2}})
    c = build_guide(doc, resolve=lambda _id: design)
    assert c.closed


# -- schema ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("doc", "field"),
    [
        ({"type": "curvature", "kappa": [1, float("nan")], "length": 1}, "kappa"),
        ({"type": "curvature", "kappa": [1], "length": -1}, "length"),
        ({"type": "curvature", "kappa": [0.0, 1.0], "torsion": [1], "length": 1}, "kappa"),
        ({"type": "curvature", "kappa": [1] * 4097, "length": 1}, "kappa"),
        ({"type": "curvature", "kappa": [1], "length": 1, "colour": "red"}, "colour"),
        ({"type": "spline", "points": [[0, 0], [1, 1, 1]]}, "points"),
        ({"type": "spline", "points": [[0, 0], [1, 1]], "degree": 3}, "points"),
        ({"type": "spline", "points": [[0, 0], [1, 1]], "method": "bezier"}, "method"),
        ({"type": "polyline", "points": [[0, 0], [1, 1]], "smoothing": 2}, "smoothing"),
        ({"type": "mirror", "cord": 0}, "design"),
        ({"type": "lattice", "width": 1, "height": 4, "steps": 3}, "width"),
        ({"type": "lattice", "width": 4, "height": 4, "steps": 3, "start": [9, 0]}, "start"),
        ({"type": "spiral", "form": "quadskele"}, "form"),
        ({"type": "spiral", "turns": 0}, "turns"),
        ({"type": "circle"}, "type"),
    ],
)
def test_schema_errors_name_the_field(doc, field):
    with pytest.raises(ValidationError) as err:
        GuideCurveGenotype.model_validate(doc)
    text = str(err.value)
    assert field in text


def test_schema_defaults_and_round_trip():
    g = GuideCurveGenotype.model_validate({"type": "spiral", "form": "triskele"})
    assert g.root.width == 0.3 and g.root.turns > 0
    again = GuideCurveGenotype.model_validate(g.model_dump(mode="json"))
    assert again == g
    lat = GuideCurveGenotype.model_validate({"type": "lattice", "width": 5, "height": 4,
                                             "steps": 10})
    assert lat.root.cord_width == 0.3
