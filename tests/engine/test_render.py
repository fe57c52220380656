"""Render: inflation, pieces and gaps, SVG and PNG output, golden pictures."""

from __future__ import annotations

import io
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from engine.errors import CelticError
from engine.render import (
    MAX_PNG_WIDTH,
    CordInput,
    RenderStyle,
    inflate,
    occlusion_cuts,
    render_png,
    render_svg,
    split_pieces,
)
from tests.golden.compare import (
    assert_png_matches,
    assert_svg_matches,
    canonical_svg,
    png_rms,
)
from tests.golden.scenes import (
    circle,
    figure_eight_scene,
    polyline_curve,
    sampled_from_xy,
    two_circles_scene,
)

SVG_NS = "{http://www.w3.org/2000/svg}"
STYLE = RenderStyle()
NONE = (np.array([]), np.array([], dtype=bool))


def _pixels(png: bytes) -> np.ndarray:
    from PIL import Image

    with Image.open(io.BytesIO(png)) as im:
        return np.asarray(im.convert("RGB"), dtype=np.int16)


def _segments_intersect(poly: np.ndarray) -> bool:
    """Whether any two non-adjacent segments of an open polyline cross."""
    a, b = poly[:-1], poly[1:]
    for i in range(len(a)):
        for j in range(i + 2, len(a)):
            d1, d2 = b[i] - a[i], b[j] - a[j]
            den = d1[0] * d2[1] - d1[1] * d2[0]
            if abs(den) < 1e-12:
                continue
            w = a[j] - a[i]
            t = (w[0] * d2[1] - w[1] * d2[0]) / den
            u = (w[0] * d1[1] - w[1] * d1[0]) / den
            if 1e-9 < t < 1 - 1e-9 and 1e-9 < u < 1 - 1e-9:
                return True
    return False


def _crossing_lines() -> list[CordInput]:
    """A horizontal cord (below) and a vertical cord (above) crossing at (2, 2)."""
    n = 401
    horizontal = sampled_from_xy(np.stack([np.linspace(0, 4, n), np.full(n, 2.0)], -1), False)
    vertical = sampled_from_xy(np.stack([np.full(n, 2.0), np.linspace(0, 4, n)], -1), False)
    return [
        CordInput(horizontal, np.array([2.0]), np.array([False])),
        CordInput(vertical, np.array([2.0]), np.array([True])),
    ]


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
    assert not _segments_intersect(inner)
    assert np.all(np.diff(inner[:, 0]) > 0) and np.all(np.diff(outer[:, 0]) > 0)
    # No inner point comes closer to the centre line than h (nothing pokes through).
    centre_dist = np.abs(np.abs(inner[:, 0]) - inner[:, 1]) / np.sqrt(2)
    assert np.all(centre_dist > h - 1e-9)


def test_closed_polyline_square_has_square_edges():
    band = inflate(polyline_curve([(0, 0), (2, 0), (2, 2), (0, 2)], 0.1, closed=True), 0.4)
    for edge, lo, hi in ((band.left, 0.2, 1.8), (band.right, -0.2, 2.2)):
        np.testing.assert_allclose(edge.xy.min(axis=0), [lo, lo], atol=1e-12)
        np.testing.assert_allclose(edge.xy.max(axis=0), [hi, hi], atol=1e-12)
        on_box = np.isclose(edge.xy, lo) | np.isclose(edge.xy, hi)
        assert np.all(on_box.any(axis=1))
        assert np.sum(on_box.all(axis=1)) == 4  # exactly one point per corner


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
    cords = _crossing_lines()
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
    cords = _crossing_lines()
    px = 400  # pixels per cell: bounds 4 cells + margins 0.5
    image = _pixels(render_png(render_svg(cords, STYLE, (0, 0, 4, 4)), 5 * px))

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


def _drawn_edges(cord, band, cuts, crossing):
    for piece in split_pieces(cord, STYLE.cut_half_length, cuts=cuts):
        for span in piece.spans if piece.crossing == crossing else ():
            yield from band.slice(*span.left, right=span.right)


@pytest.mark.parametrize("scene", [two_circles_scene, figure_eight_scene])
def test_curved_crossings_keep_the_clear_gap(scene):
    """Every drawn under-edge point near a crossing is ≥ cut_half_length from the over-cord."""
    cords, _ = scene()
    bands = [inflate(c.curve, STYLE.cord_width) for c in cords]
    cuts = occlusion_cuts(cords, bands, STYLE.cut_half_length, STYLE.cord_width)
    for i, cord in enumerate(cords):
        for k in np.flatnonzero(~cord.above):
            p = cord.curve.point_at(cord.crossing_s[k])
            # The over strand: the pass through this point that is above (maybe this cord's own).
            (j, s_over), *_ = [
                (j, s)
                for j, c in enumerate(cords)
                for s in c.crossing_s[c.above]
                if np.linalg.norm(c.curve.point_at(s) - p) < 1e-6
            ]
            line = cords[j].curve.point_at(np.linspace(s_over - 1.0, s_over + 1.0, 4001))
            for edge in _drawn_edges(cord, bands[i], cuts[i], k):
                close = edge[np.linalg.norm(edge - p, axis=1) < 0.6]
                if close.size:
                    d = np.min(np.linalg.norm(close[:, None] - line[None], axis=-1), axis=1)
                    assert d.min() >= STYLE.cut_half_length - 2e-3


def test_piece_boundaries_leave_no_seam():
    """A cord split into above pieces renders like the same cord drawn in one piece."""
    curve = circle((1.5, 1.5), 1.0)
    whole = render_svg([CordInput(curve, *NONE)], STYLE, (0, 0, 3, 3))
    split = render_svg(
        [CordInput(curve, np.array([0.1, 1.7, 3.3, 5.0]), np.ones(4, bool))], STYLE, (0, 0, 3, 3)
    )
    assert np.abs(_pixels(render_png(whole, 800)) - _pixels(render_png(split, 800))).max() <= 2


def test_picture_does_not_depend_on_cord_order():
    cords, bounds = two_circles_scene()
    green, yellow = STYLE.palette[:2]
    ab = render_svg(cords, RenderStyle(palette=(green, yellow)), bounds)
    ba = render_svg(cords[::-1], RenderStyle(palette=(yellow, green)), bounds)
    assert np.abs(_pixels(render_png(ab, 600)) - _pixels(render_png(ba, 600))).max() <= 2


# --- SVG -----------------------------------------------------------------------------------


def test_svg_is_well_formed_with_cell_unit_viewbox_and_one_group_per_cord():
    cords, (x0, y0, x1, y1) = two_circles_scene()
    cords = [*cords, CordInput(circle((1.0, 1.0), 0.5), *NONE)]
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
    assert [g.get("id") for g in groups] == ["cord-0", "cord-1", "cord-2"]
    assert all(g.get("class") == "cord" for g in groups)
    assert [g.get("fill") for g in groups] == list(STYLE.palette[:3])
    for g in groups:
        classes = [p.get("class") for p in g.findall(f"{SVG_NS}path")]
        bands = [c for c in classes if c.startswith("band")]
        # fills first, below pieces before above pieces; then the edges
        assert classes == bands + ["edge"] * (len(classes) - len(bands))
        assert bands == sorted(bands, key=lambda c: c != "band below")
    loop = groups[2].find(f"{SVG_NS}path")
    assert loop.get("fill-rule") == "evenodd" and loop.get("d").count("Z") == 2


def test_svg_y_is_flipped():
    root = ET.fromstring(
        render_svg([CordInput(circle((1.0, 3.0), 0.5), *NONE)], STYLE, (0, 0, 2, 4))
    )
    numbers = [
        float(v) for v in root.find(f"{SVG_NS}g/{SVG_NS}path").get("d").split() if v not in "MLZ"
    ]
    ys = np.array(numbers[1::2])
    assert ys.min() == pytest.approx(-3.0 - 0.5 - STYLE.cord_width / 2, abs=1e-3)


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
    assert_svg_matches("scene", svg.replace("/>", " />").replace("0.6801 ", "0.68012 "), **kw)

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

    moved = svg.replace("0.6801 -1.5082", "0.6901 -1.5082", 1)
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

    radius, w = 1.0, STYLE.cord_width
    svg = render_svg([CordInput(circle((1.5, 1.5), radius, n=4000), *NONE)], STYLE, (0, 0, 3, 3))
    d = ET.fromstring(svg).find(f"{SVG_NS}g/{SVG_NS}path").get("d")
    for sub, r in zip(d.split("Z")[:2], (radius - w / 2, radius + w / 2), strict=True):
        xy = np.array([float(v) for v in sub.split() if v not in "ML"]).reshape(-1, 2)
        xy[:, 1] = -xy[:, 1]
        assert 20 < len(xy) < 400  # thinned from 4000 samples
        closed = np.vstack([xy, xy[:1]])
        mids = (closed[1:] + closed[:-1]) / 2
        for p in (closed, mids):
            assert np.all(np.abs(np.linalg.norm(p - 1.5, axis=1) - r) <= 2 * SIMPLIFY_TOLERANCE)
