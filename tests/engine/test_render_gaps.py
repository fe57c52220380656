"""Render, pieces and gaps: pieces split between crossings, cuts, the gap boundary, clean
gaps in the picture; the batch paths of the cut ends."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import cKDTree

from engine.curves.sampled import SampledCurve
from engine.render import (
    CordInput,
    RenderStyle,
    inflate,
    occlusion_cuts,
    over_strands,
    render_png,
    render_svg,
    run_polygons,
    split_pieces,
)
from engine.render.runs import _states_at, fill_inset
from tests.engine.render_support import (
    CROSSING_SCENES,
    NONE,
    STYLE,
    cut_ends,
    line_distance,
    over_line,
    pixels,
    tail,
)
from tests.golden.scenes import circle, crossing_lines_scene, two_circles_scene
from tests.strategies import examples

# --- pieces and gaps -----------------------------------------------------------------------


@settings(max_examples=examples(0.6))
@given(st.lists(st.floats(0.0, 1.0), min_size=1, max_size=12, unique=True),
       st.lists(st.floats(-0.5, 1.5), min_size=1, max_size=8), st.booleans(), st.data())
def test_the_state_of_a_run_is_its_nearest_crossings(fractions, where, closed, data):
    # Against the literal rule: the state of the crossing at the least (circular)
    # distance, the first such on a tie.
    curve = circle((0.0, 0.0), 1.0)
    if not closed:  # the same arc, open: its length ends at the last sample
        curve = SampledCurve(curve.s, curve.xy, curve.tangent, curve.kappa, False,
                             float(curve.s[-1]))
    length = curve.length
    s = np.unique(np.round(np.array(fractions) * length, 6))
    above = np.array(data.draw(st.lists(st.booleans(), min_size=s.size, max_size=s.size)))
    cord = CordInput(curve, s, above)
    u = np.array(where) * length
    got = _states_at(cord, u)
    for value, state in zip(u.tolist(), got, strict=True):
        uu = value % length if closed else value
        gap = np.abs(s - uu)
        if closed:
            gap = np.minimum(gap, length - gap)
        assert state == bool(above[int(np.argmin(gap))])


def test_pieces_split_halfway_and_overlap():
    curve = circle((0.0, 0.0), 1.0)
    s = np.array([0.5, 2.0, 4.0])
    pieces = split_pieces(CordInput(curve, s, np.array([True, False, True])), 0.28, overlap=0.02)
    assert [p.crossing for p in pieces] == [0, 1, 2]
    assert pieces[0].stop == pytest.approx(1.25 + 0.01)
    assert pieces[1].start == pytest.approx(1.25 - 0.01)
    assert pieces[2].stop - pieces[0].start == pytest.approx(curve.length + 0.02)
    assert pieces[1].spans[0].left == pytest.approx((1.24, 2.0 - 0.28))
    assert pieces[1].spans[1].right == pytest.approx((2.0 + 0.28, 3.01))
    assert [len(p.spans) for p in pieces] == [1, 2, 1]


def test_free_loop_is_one_closed_piece():
    (piece,) = split_pieces(CordInput(circle((0, 0), 1.0), *NONE), 0.28)
    assert piece.loop and piece.crossing == -1


def test_straight_crossing_cuts_exactly_the_arc_length_interval():
    cords, _ = crossing_lines_scene()
    bands = [inflate(c.curve, STYLE.cord_width) for c in cords]
    cuts = occlusion_cuts(cords, bands, STYLE.cut_half_length, STYLE.cord_width)
    np.testing.assert_allclose(cuts[0][0], STYLE.cut_half_length, atol=1e-6)
    under = split_pieces(cords[0], STYLE.cut_half_length, cuts=cuts[0])[0]
    h = STYLE.cut_half_length
    assert [v for sp in under.spans for v in sp.left + sp.right] == pytest.approx(
        [0.0, 2.0 - h, 0.0, 2.0 - h, 2.0 + h, 4.0, 2.0 + h, 4.0], abs=1e-6
    )
    over = split_pieces(cords[1], STYLE.cut_half_length, cuts=cuts[1])[0]
    assert [sp.left for sp in over.spans] == [(0.0, 4.0)]


def test_gap_is_absent_inside_and_present_outside_the_cut():
    cords, _ = crossing_lines_scene()
    px = 400  # pixels per cell: bounds 4 cells + margins 0.5
    image = pixels(render_png(render_svg(cords, STYLE, (0, 0, 4, 4)), 5 * px))

    def at(x: float, y: float) -> np.ndarray:
        return image[round((4.5 - y) * px), round((x + 0.5) * px)]

    h, bg = STYLE.cut_half_length, np.array([0xF4, 0xEC, 0xD8])
    under, over = np.array([0x3D, 0x8A, 0x6C]), np.array([0xE2, 0xB0, 0x3C])
    for side in (-1, 1):
        # Inside the clear gap (between the over-cord's outline and the cut end): vellum.
        for x in np.linspace(
            2 + STYLE.cord_width / 2 + STYLE.outline_width + 0.01, 2 + h - 0.01, 4
        ):
            for y in (2.0, 2.1, 1.9):
                assert np.abs(at(2 + side * (x - 2), y) - bg).max() <= 2
        # Just outside the cut: the under-cord's outline, closing its end; one outline
        # width farther, its fill.
        outline = np.array([int(STYLE.outline[k:k + 2], 16) for k in (1, 3, 5)])
        assert np.abs(at(2 + side * (h + 0.01), 2.0) - outline).max() <= 2
        assert np.abs(at(2 + side * (h + STYLE.outline_width + 0.01), 2.0) - under).max() <= 2
    for y in (1.5, 1.9, 2.0, 2.1, 2.5):  # the above cord is continuous
        assert np.abs(at(2.0, y) - over).max() <= 2


@pytest.mark.parametrize("scene", sorted(CROSSING_SCENES))
def test_band_ends_lie_on_the_gap_boundary(scene):
    """The outline band ends on the parallel of the over-cord at cut_half_length, the
    fill one outline width farther (a closed outline across the end)."""
    cords, _ = CROSSING_SCENES[scene]()
    h = STYLE.cut_half_length
    ends = 0
    for cut in cut_ends(run_polygons(cords, STYLE)):
        # The end joins the two edges.
        np.testing.assert_array_equal(cut.end[0], cut.edges[0][0])
        np.testing.assert_array_equal(cut.end[-1], cut.edges[1][0])
        if cut.over is None:
            continue
        d = line_distance(over_line(cords, *cut.over), cut.end)
        if cut.layer == "outline":
            np.testing.assert_allclose(d, h, atol=1e-3)
        else:
            # One outline width farther out (engine.render.occlusion.refined_cuts);
            # where a bracket finds no crossing, the straight-strand prediction, which
            # still leaves at least half the rim across the end.
            ow = fill_inset(STYLE)
            assert d.min() >= h + ow / 2 and d.max() <= h + ow + 0.02, (d.min(), d.max())
            assert abs(np.median(d) - (h + ow)) < 1e-3
        ends += 1
    below = sum(int(np.sum(~c.above)) for c in cords)
    assert ends == 2 * 2 * below  # two ends per cut, for the outline and the fill


@pytest.mark.parametrize("scene", sorted(CROSSING_SCENES))
def test_no_polygon_point_enters_the_gap(scene):
    """Near every cut, the under-cord's polygons keep cut_half_length from the over-cord."""
    cords, _ = CROSSING_SCENES[scene]()
    h = STYLE.cut_half_length
    checked = 0
    for cut in cut_ends(run_polygons(cords, STYLE)):
        if cut.over is None:
            continue
        # The end and the edges' tails beside it, within ~0.3 of the cut (crossings of
        # a grid lie √2/2 apart along a cord).
        near = np.vstack([tail(xy, 0.3) for xy in (*cut.edges, cut.end)])
        line = over_line(cords, *cut.over, reach=0.6, n=4801)
        assert line_distance(line, near).min() >= h - 1e-3
        checked += 1
    assert checked


@pytest.mark.parametrize("scene", ["straight", "two-circles"])
def test_gap_pixels_are_background_and_cut_ends_are_closed(scene):
    """In the gap: vellum only; just past the cut: the cord's outline across its end;
    one outline width farther: the cord's fill."""
    cords, bounds = CROSSING_SCENES[scene]()
    x0, _, x1, y1 = bounds
    m, px = STYLE.margin, 240  # pixels per cell
    image = pixels(render_png(render_svg(cords, STYLE, bounds), round((x1 - x0 + 2 * m) * px)))
    rows, cols = np.mgrid[0 : image.shape[0], 0 : image.shape[1]]
    xy = np.stack([x0 - m + (cols + 0.5) / px, y1 + m - (rows + 0.5) / px], -1).reshape(-1, 2)
    colours = image.reshape(-1, 3)
    bg = np.array([0xF4, 0xEC, 0xD8])
    outline = np.array([int(STYLE.outline[k:k + 2], 16) for k in (1, 3, 5)])
    w, ow, h, one = STYLE.cord_width, STYLE.outline_width, STYLE.cut_half_length, 1.5 / px
    overs = over_strands(cords, w)
    checked = 0
    for i, cord in enumerate(cords):
        fill = np.array([int(STYLE.colour_of(i)[k : k + 2], 16) for k in (1, 3, 5)])
        for k in np.flatnonzero(~cord.above):
            p = cord.curve.point_at(cord.crossing_s[k])
            near = np.linalg.norm(xy - p, axis=1) < 0.45
            pts, col = xy[near], colours[near]
            # Dense samples: the distance to them is the distance to the line within 1e-6.
            d_over, _ = cKDTree(over_line(cords, *overs[i][k], reach=0.8, n=3201)).query(pts)
            s_c = cord.crossing_s[k]
            under = cord.curve.point_at(np.linspace(s_c - 0.8, s_c + 0.8, 3201))
            d_under, _ = cKDTree(under).query(pts)
            gap = (d_over > (w + ow) / 2 + one) & (d_over < h - one)
            assert gap.sum() > 100
            assert np.abs(col[gap] - bg).max() <= 2
            inside = d_under < (w - ow) / 2 - 4 * one  # off the corners of the end
            # (The fill's end lies between h + ow/2 and h + ow + 0.02 on bends: see
            # test_band_ends_lie_on_the_gap_boundary.)
            rim = (d_over > h + one) & (d_over < h + ow / 2 - one) & inside
            assert rim.sum() > 20
            assert np.abs(col[rim] - outline).max() <= 2  # a line across the cut end
            far = h + ow + 0.02
            beyond = (d_over > far + one) & (d_over < far + 4 * one) & inside
            assert beyond.sum() > 20
            assert np.abs(col[beyond] - fill).max() <= 2
            checked += 1
    assert checked


def test_piece_boundaries_leave_no_seam():
    """A cord split into above pieces renders like the same cord drawn in one piece."""
    curve = circle((1.5, 1.5), 1.0)
    whole = render_svg([CordInput(curve, *NONE)], STYLE, (0, 0, 3, 3))
    split = render_svg(
        [CordInput(curve, np.array([0.1, 1.7, 3.3, 5.0]), np.ones(4, bool))], STYLE, (0, 0, 3, 3)
    )
    assert np.abs(pixels(render_png(whole, 800)) - pixels(render_png(split, 800))).max() <= 2


def test_picture_does_not_depend_on_cord_order():
    cords, bounds = two_circles_scene()
    green, yellow = STYLE.palette[:2]
    ab = render_svg(cords, RenderStyle(palette=(green, yellow)), bounds)
    ba = render_svg(cords[::-1], RenderStyle(palette=(yellow, green)), bounds)
    assert np.abs(pixels(render_png(ab, 600)) - pixels(render_png(ba, 600))).max() <= 2



# --- batch paths of the cut ends ----------------------------------------------------------


@pytest.mark.parametrize("scene", ["two-circles", "figure-eight", "pointed-4x4"])
def test_batch_cut_ends_are_the_traced_gap_boundary(scene):
    from engine.render.cut_ends import cut_boundary, trace_ends
    from engine.render.lookup import index_curves

    cords, _ = CROSSING_SCENES[scene]()
    index = index_curves([c.curve for c in cords])
    h = STYLE.cut_half_length
    polys = [p for polygons in run_polygons(cords, STYLE) for p in polygons if p.state != "loop"]
    ends = np.array([[p.parts[0][-1], p.parts[2][0]] for p in polys])
    overs = [p.over[0] for p in polys]
    for end, traced, over in zip(ends, trace_ends(ends, overs, index, h), overs, strict=True):
        if over is None:
            continue
        want = cut_boundary(end[0], end[1], cords[over[0]].curve, over[1], h)
        np.testing.assert_allclose(traced, want, atol=1e-12)


@pytest.mark.parametrize("angle", [90.0, 70.0, 50.0])
def test_straight_crossing_closed_form_matches_the_search(angle):
    """At a crossing of straight strands the closed-form cut is what the search finds."""
    from engine.render.lookup import index_curves
    from engine.render.occlusion import _searched_cuts, _straight_cuts

    def straight(direction: np.ndarray) -> SampledCurve:  # through (2, 2), κ = 0 exactly
        s = np.linspace(0.0, 4.0, 401)
        xy = 2.0 + (s - 2.0)[:, None] * direction
        return SampledCurve(s, xy, np.tile(direction, (401, 1)), np.zeros(401), False, 4.0)

    a = np.radians(angle)
    horizontal, slanted = straight(np.array([1.0, 0.0])), straight(np.array([np.cos(a), np.sin(a)]))
    s_over = 2.0
    cords = [
        CordInput(horizontal, np.array([2.0]), np.array([False])),
        CordInput(slanted, np.array([s_over]), np.array([True])),
    ]
    bands = [inflate(c.curve, STYLE.cord_width) for c in cords]
    index = index_curves([c.curve for c in cords])
    rows = (np.array([0]), np.array([0]), np.array([1]), np.array([s_over]))
    args = (cords, bands, index, STYLE.cut_half_length, STYLE.cord_width)
    exact, searched = _straight_cuts(*rows, *args), _searched_cuts(*rows, *args)
    assert not np.isnan(exact).any()
    np.testing.assert_allclose(exact, searched, atol=5e-5)
    if angle == 90.0:
        np.testing.assert_allclose(exact, STYLE.cut_half_length, atol=1e-9)
