"""Compositions: crossings solved over every element, conflicts named, two outputs."""

from __future__ import annotations

import re
import uuid

import numpy as np
import pytest
import shapely
from pydantic import ValidationError
from shapely.geometry import Point

from engine.composition import (
    build_composition,
    cut_lines,
    render_composition_png,
    render_composition_svg,
    strand_pieces,
)
from engine.composition.order import over_pieces, paint_order
from engine.composition.strands import gather_strands
from engine.errors import CelticError, CompositionConflict, CrossingConflict
from engine.intersect import find_intersections
from schemas.composition import MAX_ELEMENTS, CompositionGenotype
from tests.engine.composition_support import (
    PLAIN_DESIGN,
    SERPENT,
    TANGLE,
    self_tangle,
    snake,
)


def polyline(points, **kw) -> dict:
    return {"type": "guide", "guide": {"type": "polyline", "points": points, "smoothing": 0.0},
            **kw}


def test_solvable_tangle_of_snakes_alternates_along_every_snake():
    comp = build_composition(TANGLE)
    assert [s.element for s in comp.strands] == [0, 1, 2]
    assert all(s.kind == "form" and not s.curve.closed for s in comp.strands)
    assert len(comp.knot.intersections) > 6
    # The snakes cross each other, not only themselves.
    cc = comp.knot.intersections.curve
    assert np.any(cc[:, 0] != cc[:, 1])
    for i in range(3):
        st = comp.states(i)
        assert st.size >= 2
        assert np.all(st[1:] != st[:-1]), f"snake {i} does not alternate: {st}"
    # The two passes of every intersection differ.
    sol = comp.knot.solution
    for x in range(len(comp.knot.intersections)):
        assert sol.above[sol.pass_intersection == x].sum() == 1


def test_impossible_tangle_names_the_elements():
    # A crosses B twice in a row along A, while B meets C between them: B's
    # passes with A are two apart along B, one apart along A — an odd cycle.
    a = polyline([[-2, 0], [2, 0]])
    b = polyline([[-1, 1], [-1, -1], [1, -1], [1, 1]])
    c = polyline([[0, -2], [0, -0.5]])
    with pytest.raises(CompositionConflict) as info:
        build_composition({"elements": [a, b, c]})
    err = info.value
    assert isinstance(err, CrossingConflict)
    assert err.elements == (0, 1, 2)
    assert len(err.intersections) == 2 and len(err.between) == 1
    assert "elements [0, 1, 2]" in str(err)
    assert "elements 0 and 1" in str(err) and "elements 1 and 2" in str(err)
    assert len(err.points) == 2 and np.allclose([y for _, y in err.points], 0.0, atol=1e-6)
    # Without C it solves.
    build_composition({"elements": [a, b]})


def test_a_tangle_beside_a_plain_design_is_named_alone():
    # The solver meets the contradiction on the design's cords (the tangle ends inside
    # one, crossing it an odd number of times), but the design solves on its own and
    # the tangle does not: the tangle is the cause, the design innocent.
    comp = CompositionGenotype.model_validate({"elements": [PLAIN_DESIGN, self_tangle((1, 1))]})
    strands = list(gather_strands(comp))
    cc = find_intersections([s.curve for s in strands]).curve
    elements = {tuple(sorted({strands[int(c)].element for c in pair})) for pair in cc}
    assert (0, 1) in elements  # the tangle does cross the design
    with pytest.raises(CompositionConflict) as info:
        build_composition(comp)
    err = info.value
    assert err.elements == (1,) and err.alone == (1,)
    assert "element 1 has no alternating solution on its own" in str(err)
    assert set(err.sites) == {1} and len(err.sites[1]) >= 2  # X, and Y between its passes
    assert all(strands[c].element == 1 for c in err.curves)
    # On its own it is just as impossible; the design alone solves.
    with pytest.raises(CompositionConflict):
        build_composition({"elements": [self_tangle()]})
    build_composition({"elements": [PLAIN_DESIGN]})


def test_an_open_strand_ending_inside_a_cord_is_named_with_the_design():
    # Neither conflicts on its own: the guide crosses each closed cord once (it ends
    # inside), so the cords cannot alternate. Both elements are the cause together.
    stroke = polyline([[-1, 0.9], [0.9, 0.9]])
    with pytest.raises(CompositionConflict) as info:
        build_composition({"elements": [PLAIN_DESIGN, stroke]})
    err = info.value
    assert err.elements == (0, 1) and err.alone == ()
    assert "elements [0, 1]" in str(err) and "odd number" in str(err)
    assert err.sites[0] == err.sites[1] and len(err.sites[0]) == 2
    build_composition({"elements": [PLAIN_DESIGN, polyline([[-1, 0.9], [3, 0.9]])]})


def test_knot_design_and_snake_solve_and_render():
    design = {"type": "design", "design": {"grid": {"width": 2, "height": 3}}, "offset": [1, 0]}
    guide = {"type": "spline", "points": [[0.0, 0.2], [1.5, 1.0], [2.0, 2.0], [2.5, 2.6],
                                          [4.0, 2.9]]}
    comp = build_composition({"elements": [design, snake(guide, scale=0.4)]})
    assert {s.element for s in comp.strands} == {0, 1}
    snake_i = next(i for i, s in enumerate(comp.strands) if s.kind == "form")
    st = comp.states(snake_i)
    assert st.size >= 2 and np.all(st[1:] != st[:-1])
    cc = comp.knot.intersections.curve
    assert np.any((cc == snake_i).any(axis=1) & (cc != snake_i).any(axis=1))
    svg = render_composition_svg(comp)
    assert 'class="band fill' in svg and 'class="form fill' in svg
    assert svg.index('class="pass below"') < svg.index('class="pass above"') \
        < svg.index('class="halo"')
    png = render_composition_png(comp, 200)
    assert png[:8] == b"\x89PNG\r\n\x1a\n"


def _lines_doc(doc: dict) -> dict:
    return {**doc, "style": {"output": "lines"}}


def test_lines_output_has_no_fills_and_cuts_hidden_lines():
    doc = _lines_doc(TANGLE)
    svg = render_composition_svg(doc)
    assert "<rect" not in svg and "clip" not in svg.lower()
    assert not re.search(r'fill="#', svg)
    tags = re.findall(r"<(\w+)", svg)
    assert set(tags) <= {"svg", "g", "path"}
    comp = build_composition(doc)
    pieces = strand_pieces(comp, outline_width=0.04, gap=0.08)
    kept = cut_lines(comp, pieces, outline_width=0.04, gap=0.08)
    over = over_pieces(comp)
    order = paint_order(comp, pieces)
    checked = 0
    for (si, k), (oj, ok) in over.items():
        outline = pieces[oj][ok].outline
        x = comp.strands[si].curve.point_at(comp.crossing_s(si)[k])
        near = Point(x).buffer(0.6)
        for pi, _, geom in kept[si]:
            if (si, pi) == (oj, ok):
                continue  # the over-piece's own lines (a snake passing over itself)
            if order.is_over((si, pi), (oj, ok)):
                continue  # a neighbour the overlap rule puts over the over-piece
            vis = geom.intersection(near)
            if vis.is_empty:
                continue
            pts = shapely.get_coordinates(shapely.segmentize(vis, 0.005))
            inside = shapely.contains_xy(outline.buffer(-1e-4), pts[:, 0], pts[:, 1])
            assert not inside.any(), f"a below line of strand {si} shows inside {oj}"
            checked += len(pts)
    assert checked > 100


@pytest.mark.slow
def test_same_genotype_same_bytes():
    for doc in (TANGLE, _lines_doc(TANGLE)):
        assert render_composition_svg(doc) == render_composition_svg(doc)


def test_open_form_round_a_closed_guide():
    guide = {"type": "mirror", "design": {"grid": {"width": 3, "height": 4}}, "cord": 0}
    comp = build_composition({"elements": [snake(guide, scale=0.6)]})
    st = comp.states(0)
    assert st.size == 34 and np.all(st[1:] != st[:-1])
    assert "form exterior" in render_composition_svg(comp)


def test_validation_names_fields():
    form = {"type": "form", "form": SERPENT, "form_id": str(uuid.uuid4()),
            "guide": {"type": "polyline", "points": [[0, 0], [9, 0]]}}
    with pytest.raises(ValidationError, match="form_id"):
        CompositionGenotype.model_validate({"elements": [form]})
    with pytest.raises(ValidationError, match=r"colour|extra"):
        CompositionGenotype.model_validate({"elements": [polyline([[0, 0], [1, 1]])],
                                            "style": {"colour": "#000000"}})
    with pytest.raises(ValidationError, match="elements"):
        CompositionGenotype.model_validate({"elements": [polyline([[0, 0], [1, 1]])]
                                            * (MAX_ELEMENTS + 1)})
    with pytest.raises(ValidationError, match="type"):
        CompositionGenotype.model_validate({"elements": [{"type": "sleeve"}]})
    with pytest.raises(ValidationError, match="end"):
        CompositionGenotype.model_validate({"elements": [
            snake({"type": "polyline", "points": [[0, 0], [9, 0]]}, start=2.0, end=1.0)]})
    with pytest.raises(CelticError, match=r"^/style/output: "):
        build_composition({"elements": [polyline([[0, 0], [1, 1]])],
                           "style": {"output": "dots"}})
    unresolved = {"type": "design", "design_id": str(uuid.uuid4())}
    with pytest.raises(CelticError, match=r"elements\[0\]\.design_id"):
        build_composition({"elements": [unresolved]})
    too_short = snake({"type": "polyline", "points": [[0, 0], [1, 0]]})
    with pytest.raises(CelticError, match=r"elements\[0\]"):
        build_composition({"elements": [too_short]})
