"""Overlaps without crossings: which piece hides which, in filled and line-art output."""

from __future__ import annotations

import re

import numpy as np
import shapely

from engine.composition import (
    build_composition,
    cut_lines,
    render_composition_svg,
    strand_pieces,
)
from engine.composition.order import paint_order, strand_height
from engine.elements import builtin_form
from engine.elements.form import form_to_dict

SERPENT = form_to_dict(builtin_form("serpent"))


def band(points, width=0.5) -> dict:
    return {"type": "guide", "width": width,
            "guide": {"type": "polyline", "points": points, "smoothing": 0.0}}


def snake(points, scale=1.0) -> dict:
    return {"type": "form", "form": SERPENT, "scale": scale,
            "guide": {"type": "polyline", "points": points, "smoothing": 0.0}}


#: A and B run side by side, overlapping by 0.1 (half-widths 0.25, 0.4 apart);
#: C crosses A only, near B but not touching it.
SIDE_BY_SIDE = {"elements": [band([[0, 0], [4, 0]]), band([[0, 0.4], [4, 0.4]]),
                             band([[1, -1.5], [1, 0.02]], width=0.3)]}


def _order(doc: dict):
    comp = build_composition(doc)
    st = comp.genotype.style
    pieces = strand_pieces(comp, outline_width=st.outline_width, gap=st.gap)
    return comp, pieces, paint_order(comp, pieces)


def test_height_follows_alternation():
    comp = build_composition(SIDE_BY_SIDE)
    assert len(comp.knot.intersections) == 1
    h = strand_height(comp, 0, np.array([0.0, 0.5, 0.75, 1.0, 1.25, 1.5, 4.0]))
    above = comp.states(0)[0]
    sign = 1.0 if above else -1.0
    assert np.allclose(h, sign * np.array([0.0, 0.0, 0.5, 1.0, 0.5, 0.0, 0.0]))
    assert np.all(strand_height(comp, 1, np.linspace(0, 4, 9)) == 0.0)  # crosses nothing


def test_the_strand_rising_to_an_over_crossing_lies_over_the_level_one():
    for flip in (False, True):
        comp, _pieces, order = _order({**SIDE_BY_SIDE, "flip": flip})
        a_above = bool(comp.states(0)[0])
        assert a_above != flip
        overlaps = order.overlaps()
        assert [e.reason for e in overlaps] == ["height"]
        e = overlaps[0]
        # A is over B where A goes over C, under B where A goes under C.
        assert (e.over[0], e.under[0]) == ((0, 1) if a_above else (1, 0))
        assert not order.dropped
        # Painter's order: the under piece first.
        assert order.order.index(e.under) < order.order.index(e.over)


def test_two_forms_overlapping_without_crossing_later_over_and_cut_in_lines():
    # Side by side, the second 2.5 cells behind so that the heads stay apart (a head on
    # a head is refused: test_composition_heads). Each head is a piece of its own.
    doc = {"elements": [snake([[0, 0], [9, 0]]), snake([[-2.5, 0.3], [6.5, 0.3]])]}
    comp, pieces, order = _order(doc)
    assert len(comp.knot.intersections) == 0
    edges = order.overlaps()
    assert {(e.reason, e.over, e.under) for e in edges} == {
        ("tie", (1, 0), (0, 0)), ("tie", (1, 1), (0, 0))}
    svg = render_composition_svg(doc)
    # The over form has a halo (one per piece) and comes after the under form.
    assert svg.count('class="halo"') == 2
    first = svg.index('data-strand="0"')
    halo = svg.index('class="halo"')
    assert first < halo < svg.index('data-strand="1"')
    # Line art: no line of the under form shows inside the over form's outline,
    # and its outline is cut (there is a gap), not merely drawn across.
    lines_doc = {**doc, "style": {"output": "lines"}}
    comp, pieces, order = _order(lines_doc)
    kept = cut_lines(comp, pieces, outline_width=0.04, gap=0.08, order=order)
    over_outline = shapely.union_all([p.outline for p in pieces[1]]).buffer(-1e-4)
    over_halo = shapely.union_all([p.halo for p in pieces[1]]).buffer(-1e-4)
    under_lines = [g for _, _, g in kept[0]]
    visible = shapely.union_all(under_lines)
    pts = shapely.get_coordinates(shapely.segmentize(visible, 0.01))
    assert not shapely.contains_xy(over_halo, pts[:, 0], pts[:, 1]).any()
    raw = shapely.union_all([shapely.LineString(ln.xy) for ln in pieces[0][0].lines])
    assert raw.intersection(over_outline).length > 1.0  # there was something to hide
    svg_lines = render_composition_svg(lines_doc)
    assert svg_lines == render_composition_svg(lines_doc)
    assert not re.search(r'fill="#', svg_lines)


def test_a_crossing_zone_keeps_its_crossing_order_past_halfway():
    # Two bands crossing at a shallow angle: the overlap runs far past the
    # halfway points into the neighbouring pieces, which keep the crossing's order.
    a = band([[-3, 0], [3, 0]], width=0.4)
    b = band([[-3, -0.5], [3, 0.5]], width=0.4)
    c = band([[-2, -1], [-2, 1]], width=0.2)  # gives A another crossing, so A has two pieces
    _comp, _pieces, order = _order({"elements": [a, b, c]})
    cross = [e for e in order.edges if e.reason == "crossing" and {e.over[0], e.under[0]} == {0, 1}]
    assert len(cross) == 1
    zone = [e for e in order.edges if e.reason == "zone"]
    assert zone, "the shallow crossing's overlap spills into the next piece"
    for e in zone:
        assert e.over[0] == cross[0].over[0] and e.under[0] == cross[0].under[0]


def test_without_overlaps_the_two_pass_order_is_kept():
    a = band([[0, 0], [4, 0]], width=0.3)
    b = band([[1, -1], [1, 1], [3, 1], [3, -1]], width=0.3)
    _comp, pieces, order = _order({"elements": [a, b]})
    assert not order.overlaps()
    old = [(s, k) for s, row in enumerate(pieces) for k, p in enumerate(row) if p.state != "above"]
    old += [(s, k) for s, row in enumerate(pieces) for k, p in enumerate(row) if p.state == "above"]
    assert list(order.order) == old
