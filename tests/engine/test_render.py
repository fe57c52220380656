"""Render: inflation, pieces and gaps, SVG and PNG output, golden pictures."""

from __future__ import annotations

import io
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import cKDTree

from engine.curves.sampled import SampledCurve
from engine.errors import CelticError
from engine.render import (
    MAX_PNG_WIDTH,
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
from engine.render.tips import sharpen_tips
from tests.engine.render_support import (
    CROSSING_SCENES,
    NONE,
    STYLE,
    cut_ends,
    line_distance,
    over_line,
    pixels,
    pointed_design_cords,
    segments_intersect,
    tail,
)
from tests.golden.compare import (
    assert_png_matches,
    assert_svg_matches,
    canonical_svg,
    png_rms,
)
from tests.golden.scenes import (
    circle,
    crossing_lines_scene,
    figure_eight_scene,
    polyline_curve,
    two_circles_scene,
)

SVG_NS = "{http://www.w3.org/2000/svg}"


# --- inflation -----------------------------------------------------------------------------


@settings(max_examples=60, deadline=None)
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


# --- pieces and gaps -----------------------------------------------------------------------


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
        assert np.abs(at(2 + side * (h + 0.01), 2.0) - under).max() <= 2  # just outside: cord
    for y in (1.5, 1.9, 2.0, 2.1, 2.5):  # the above cord is continuous
        assert np.abs(at(2.0, y) - over).max() <= 2


@pytest.mark.parametrize("scene", sorted(CROSSING_SCENES))
def test_band_ends_lie_on_the_gap_boundary(scene):
    """Both nested polygons end on the parallel of the over-cord at cut_half_length."""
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
        np.testing.assert_allclose(d, h, atol=1e-3)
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
def test_gap_pixels_are_background_and_cut_ends_have_no_line(scene):
    """In the gap: vellum only (no outline pixel); just past the cut: the cord's fill."""
    cords, bounds = CROSSING_SCENES[scene]()
    x0, _, x1, y1 = bounds
    m, px = STYLE.margin, 240  # pixels per cell
    image = pixels(render_png(render_svg(cords, STYLE, bounds), round((x1 - x0 + 2 * m) * px)))
    rows, cols = np.mgrid[0 : image.shape[0], 0 : image.shape[1]]
    xy = np.stack([x0 - m + (cols + 0.5) / px, y1 + m - (rows + 0.5) / px], -1).reshape(-1, 2)
    colours = image.reshape(-1, 3)
    bg = np.array([0xF4, 0xEC, 0xD8])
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
            beyond = (d_over > h + one) & (d_over < h + 4 * one) & (d_under < (w - ow) / 2 - one)
            assert beyond.sum() > 20
            assert np.abs(col[beyond] - fill).max() <= 2  # no line across the cut end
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


# --- SVG -----------------------------------------------------------------------------------


def test_svg_is_well_formed_with_cell_unit_viewbox_and_one_group_per_cord():
    cords, (x0, y0, x1, y1) = two_circles_scene()
    # A third cord that is a free loop, a fourth below three times in a row (no
    # over-strand drawn: the symmetric cuts), so it has runs below and above.
    alone = CordInput(
        circle((1.0, 1.0), 1.0), np.array([0.5, 2.0, 3.5, 5.0]), np.array([0, 1, 0, 0], bool)
    )
    cords = [*cords, CordInput(circle((1.0, 1.0), 0.5), *NONE), alone]
    root = ET.fromstring(render_svg(cords, STYLE, (x0, y0, x1, y1)))
    assert root.tag == SVG_NS + "svg" and root.get("version") == "1.1"
    m = STYLE.margin
    view = [float(v) for v in root.get("viewBox").split()]
    np.testing.assert_allclose(
        view, [x0 - m, -(y1 + m), x1 - x0 + 2 * m, y1 - y0 + 2 * m], atol=1e-4
    )
    ratio = float(root.get("width")) / view[2]
    assert ratio == pytest.approx(float(root.get("height")) / view[3], rel=1e-4)
    groups = root.findall(f"{SVG_NS}g")
    assert [g.get("id") for g in groups] == ["cord-0", "cord-1", "cord-2", "cord-3"]
    assert all(g.get("class") == "cord" for g in groups)
    assert [g.get("fill") for g in groups] == list(STYLE.palette[:4])
    for g in groups:
        paths = g.findall(f"{SVG_NS}path")
        classes = [p.get("class").split() for p in paths]
        # Per run: the outline, then the fill on top; runs below before runs above.
        assert [c[0] for c in classes] == ["outline", "band"] * (len(classes) // 2)
        assert all(a[1] == b[1] for a, b in zip(classes[::2], classes[1::2], strict=True))
        states = [c[1] for c in classes]
        assert states == sorted(states, key=lambda c: c != "below")
        assert all(p.get("fill") == STYLE.outline for p in paths[::2])
        assert all(p.get("fill") is None and p.get("stroke") is None for p in paths[1::2])
        assert all(p.get("d").count("Z") == 1 for p in paths if "loop" not in p.get("class"))
    # One below crossing: a single run, from the cut round to the cut, above at its middle.
    assert [p.get("class") for p in groups[0].findall(f"{SVG_NS}path")] == [
        "outline above",
        "band above",
    ]
    assert [p.get("class") for p in groups[3].findall(f"{SVG_NS}path")] == [
        "outline below",
        "band below",
        "outline below",
        "band below",
        "outline above",
        "band above",
    ]
    loops = groups[2].findall(f"{SVG_NS}path")
    assert [p.get("class") for p in loops] == ["outline loop", "band loop"]
    assert all(p.get("fill-rule") == "evenodd" and p.get("d").count("Z") == 2 for p in loops)


def test_svg_y_is_flipped():
    root = ET.fromstring(
        render_svg([CordInput(circle((1.0, 3.0), 0.5), *NONE)], STYLE, (0, 0, 2, 4))
    )
    numbers = [
        float(v) for v in root.find(f"{SVG_NS}g/{SVG_NS}path").get("d").split() if v not in "MLZ"
    ]
    ys = np.array(numbers[1::2])
    # The first path is the outline annulus, reaching (w + outline)/2 out.
    assert ys.min() == pytest.approx(
        -3.0 - 0.5 - (STYLE.cord_width + STYLE.outline_width) / 2, abs=1e-3
    )


def test_svg_is_deterministic_in_pairs():
    cords, bounds = figure_eight_scene()
    assert render_svg(cords, STYLE, bounds) == render_svg(*figure_eight_scene()[:1], STYLE, bounds)
    other = RenderStyle(palette=("#aa3322", "#112233"))
    assert render_svg(cords, STYLE, bounds) != render_svg(cords, other, bounds)


def test_svg_rejects_empty_bounds():
    with pytest.raises(CelticError):
        render_svg([], STYLE, (0, 0, 0, 1))


@pytest.mark.parametrize(
    "bad",
    [{"cord_width": 0}, {"gap": -0.1}, {"palette": ()}, {"outline": "black"}, {"corner": "x"}],
)
def test_style_rejects_bad_values(bad):
    with pytest.raises(CelticError):
        RenderStyle(**bad)


# --- PNG -----------------------------------------------------------------------------------


def test_png_has_requested_width_and_is_deterministic():
    cords, bounds = two_circles_scene()
    svg = render_svg(cords, STYLE, bounds)
    png = render_png(svg, 321)
    from PIL import Image

    with Image.open(io.BytesIO(png)) as im:
        assert im.width == 321
    assert render_png(svg, 321) == png
    assert render_png(render_svg(cords, RenderStyle(palette=("#aa3322",)), bounds), 321) != png


@pytest.mark.parametrize("size", [0, MAX_PNG_WIDTH + 1, 2.5, True])
def test_png_rejects_bad_sizes(size):
    with pytest.raises(ValueError):
        render_png('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1 1"/>', size)


# --- golden pictures -----------------------------------------------------------------------

SCENES = {"two-circles": two_circles_scene, "figure-eight": figure_eight_scene}


@pytest.mark.golden
@pytest.mark.parametrize("name", sorted(SCENES))
def test_golden_scene(name):
    cords, bounds = SCENES[name]()
    svg = render_svg(cords, STYLE, bounds)
    assert_svg_matches(name, svg)
    assert_png_matches(name, render_png(svg, 600))


@pytest.mark.golden
def test_comparator_fails_when_it_should(tmp_path):
    refs, fails = tmp_path / "refs", tmp_path / "failures"
    cords, (x0, y0, x1, y1) = two_circles_scene()
    svg = render_svg(cords, STYLE, (x0, y0, x1, y1))
    refs.mkdir()
    (refs / "scene.svg").write_text(svg)
    (refs / "scene.png").write_bytes(render_png(svg, 400))
    kw = {"references": refs, "failures": fails, "store": False}

    assert_svg_matches("scene", svg, **kw)
    assert_png_matches("scene", render_png(svg, 400), **kw)
    # Reformatting and sub-tolerance noise pass.
    assert_svg_matches("scene", svg.replace("/>", " />").replace("0.7000 ", "0.70002 "), **kw)

    shifted = render_svg(cords, STYLE, (x0 + 0.02, y0, x1 + 0.02, y1))  # ~1.5 px at 400 px
    with pytest.raises(AssertionError, match="RMS"):
        assert_png_matches("scene", render_png(shifted, 400), **kw)
    assert (fails / "scene.diff.png").exists() and (fails / "scene.actual.png").exists()

    recoloured = render_svg(
        cords, RenderStyle(palette=(STYLE.palette[0], "#c5502e")), (x0, y0, x1, y1)
    )
    with pytest.raises(AssertionError, match="RMS"):
        assert_png_matches("scene", render_png(recoloured, 400), **kw)
    with pytest.raises(AssertionError, match="sizes"):
        assert_png_matches("scene", render_png(svg, 401), **kw)

    moved = svg.replace("0.7000 -1.5000", "0.7100 -1.5000", 1)
    assert moved != svg
    with pytest.raises(AssertionError, match=r"first at element \d+: <path"):
        assert_svg_matches("scene", moved, **kw)
    with pytest.raises(AssertionError, match="fill"):
        assert_svg_matches("scene", recoloured, **kw)
    assert (fails / "scene.svg").exists()


def test_canonical_svg_ignores_attribute_order_and_whitespace():
    ns = 'xmlns="http://www.w3.org/2000/svg"'
    a = f'<svg {ns}><path d="M 1 2  L 3 4" fill="red"/></svg>'
    b = f'<svg {ns}>\n  <path fill="red" d="M 1.0000 2 L 3 4.0"/></svg>'
    assert canonical_svg(a) == canonical_svg(b)
    a, b = (x.replace("<svg ", '<svg width="8" height="8" viewBox="0 0 8 8" ') for x in (a, b))
    assert png_rms(render_png(a, 10), render_png(b, 10)) == 0.0


def test_written_polylines_stay_within_tolerance_of_the_band():
    """The SVG thins polylines, but every written chord stays on the parallel curve."""
    from engine.render.svg import SIMPLIFY_TOLERANCE

    radius, w, ow = 1.0, STYLE.cord_width, STYLE.outline_width
    svg = render_svg([CordInput(circle((1.5, 1.5), radius, n=4000), *NONE)], STYLE, (0, 0, 3, 3))
    outline, fill = ET.fromstring(svg).findall(f"{SVG_NS}g/{SVG_NS}path")
    subpaths = [
        (sub, radius + sign * half)
        for path, half in ((outline, (w + ow) / 2), (fill, (w - ow) / 2))
        for sub, sign in zip(path.get("d").split("Z")[:2], (-1, 1), strict=True)
    ]
    for sub, r in subpaths:
        xy = np.array([float(v) for v in sub.split() if v not in "ML"]).reshape(-1, 2)
        xy[:, 1] = -xy[:, 1]
        assert 20 < len(xy) < 400  # thinned from 4000 samples
        closed = np.vstack([xy, xy[:1]])
        mids = (closed[1:] + closed[:-1]) / 2
        for p in (closed, mids):
            assert np.all(np.abs(np.linalg.norm(p - 1.5, axis=1) - r) <= 2 * SIMPLIFY_TOLERANCE)


# --- batch paths ---------------------------------------------------------------------------


@pytest.mark.parametrize("scene", sorted(CROSSING_SCENES))
def test_batch_thinning_keeps_the_vertices_of_thinning_each_part(scene):
    from engine.render.svg import _simplify, _simplify_many

    cords, _ = CROSSING_SCENES[scene]()
    parts = [part for polys in run_polygons(cords, STYLE) for p in polys for part in p.parts]
    parts += [np.zeros((1, 2)), np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]])]
    xy, offsets = _simplify_many(parts)
    for n, part in enumerate(parts):
        np.testing.assert_array_equal(xy[offsets[n] : offsets[n + 1]], _simplify(part))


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
