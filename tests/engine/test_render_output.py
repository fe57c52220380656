"""Render, output: the SVG document, PNG, golden pictures and their comparator, thinning."""

from __future__ import annotations

import io
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from pydantic import ValidationError

from engine.errors import CelticError
from engine.render import (
    MAX_PNG_WIDTH,
    CordInput,
    RenderStyle,
    render_png,
    render_svg,
    run_polygons,
)
from schemas.style import Style
from tests.engine.render_support import CROSSING_SCENES, NONE, STYLE
from tests.golden.compare import assert_png_matches, assert_svg_matches, canonical_svg, png_rms
from tests.golden.scenes import circle, figure_eight_scene, two_circles_scene

SVG_NS = "{http://www.w3.org/2000/svg}"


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
    # A style is checked once, by the document's schema; the engine's RenderStyle is
    # made from a checked one (engine.adapters.from_schemas.render_style).
    with pytest.raises(ValidationError):
        Style(**bad)


def test_render_style_defaults_are_the_documents():
    # One source of defaults (schemas.defaults): an engine call that leaves the style
    # out draws what a document that leaves it out does.
    from engine.knotwork import _render_style
    from schemas.design import DesignGenotype

    design = DesignGenotype.model_validate({"grid": {"width": 1, "height": 1}})
    assert RenderStyle() == _render_style(design)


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



# --- batch thinning ------------------------------------------------------------------------


@pytest.mark.parametrize("scene", sorted(CROSSING_SCENES))
def test_batch_thinning_keeps_the_vertices_of_thinning_each_part(scene):
    from engine.render.thin import simplify as _simplify
    from engine.render.thin import simplify_many as _simplify_many

    cords, _ = CROSSING_SCENES[scene]()
    parts = [part for polys in run_polygons(cords, STYLE) for p in polys for part in p.parts]
    parts += [np.zeros((1, 2)), np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]])]
    xy, offsets = _simplify_many(parts)
    for n, part in enumerate(parts):
        np.testing.assert_array_equal(xy[offsets[n] : offsets[n + 1]], _simplify(part))
