"""Heads over heads (issue 10, item 7): heads lie whole over what they do not cross.

Defect 17-docs-04-tangle (the README's gallery 04 as it was): a serpent's head rose
between two tails that both began at its neck, and was clipped by a straight V — the
halos of the two tails, one of them over the neck at a "crossing" 0.02 from the tail's
point; another serpent's head lay under that head's snout. Measured here from the
geometry: what part of each head is left once everything is painted in order.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon

from engine.composition import build_composition, strand_pieces
from engine.composition.order import paint_order
from engine.composition.ring_clip import clip_ring
from engine.elements.pose import outline_loops
from engine.errors import OverlapConflict
from tests.engine.composition_support import lattice, snake

ROOT = Path(__file__).resolve().parents[2]


def _doc(path: str) -> dict:
    return json.loads((ROOT / path).read_text())["genotype"]


REPORTED = _doc("tests/defects/17-docs-04-tangle.json")
#: The two serpents of the report whose tails begin at one cell, one's neck passing there.
TAILS_AND_HEAD = {"elements": [REPORTED["elements"][0], REPORTED["elements"][3]]}


def _head(strand) -> Polygon:
    """The outline of the strand's head segment (the segment named ``head``)."""
    posed = strand.posed
    k = next(i for i, g in enumerate(posed.form.segments) if g.name == "head")
    a, b = posed.knots_sigma[k], posed.knots_sigma[k + 1]
    parts = [shapely.make_valid(Polygon(ring)) for xy, sg in outline_loops(posed.lines)
             if len(ring := clip_ring(xy, sg, a, b)) >= 3]
    return shapely.union_all(parts)


def _painted(comp, pieces, order, si):
    """What is left of strand ``si``'s fills once everything is painted in order."""
    covers = {e.over for e in order.edges}
    region = Polygon()
    for pid in order.order:
        p = pieces[pid[0]][pid[1]]
        if p.state == "above" or pid in covers:
            region = region.difference(p.halo)
        region = region.union(p.fill) if pid[0] == si else region.difference(p.outline)
    return region


def _heads_hidden(comp) -> dict[int, float]:
    """Per form strand, the area of its head that is not painted."""
    st = comp.genotype.style
    pieces = strand_pieces(comp, outline_width=st.outline_width, gap=st.gap)
    order = paint_order(comp, pieces)
    out = {}
    for si, strand in enumerate(comp.strands):
        if strand.posed is not None:
            head = _head(strand)
            out[si] = head.difference(_painted(comp, pieces, order, si)).area
    return out


def test_a_head_between_two_tails_lies_whole_over_both():
    comp = build_composition(TAILS_AND_HEAD)
    # The second serpent's tail began 0.02 before its own neck: its point stops inside
    # the neck, and is no crossing.
    ends = comp.knot.intersections.s[(comp.knot.intersections.curve == 1).all(axis=1)]
    assert not (ends < 0.05).any()
    hidden = _heads_hidden(comp)
    assert hidden[1] < 1e-4, hidden  # was 0.05 cells², cut by the V of the two tails
    st = comp.genotype.style
    pieces = strand_pieces(comp, outline_width=st.outline_width, gap=st.gap)
    order = paint_order(comp, pieces)
    head = (1, len(pieces[1]) - 1)  # a head holding no crossing is a piece of its own
    assert pieces[1][-1].crossing == -1 and pieces[1][-1].state == "free"
    under = {e.under for e in order.edges if e.over == head and e.reason == "head"}
    assert {(0, 0), (1, 0)} <= under  # both tails' pieces


def test_the_reported_tangle_is_refused_where_two_heads_overlap():
    with pytest.raises(OverlapConflict) as info:
        build_composition(REPORTED)
    err = info.value
    assert err.elements == (1, 3)
    (x, y), = err.sites[1]
    assert abs(x - 4.4) < 0.2 and abs(y - 2.3) < 0.2
    assert str(err).startswith("the heads of elements 1 and 3 overlap at (4.39, 2.28)")


def test_every_head_of_the_gallery_tangle_is_whole_and_clear_of_the_others():
    comp = build_composition(_doc("docs/gallery/04-tangle-of-serpents.json"))
    hidden = _heads_hidden(comp)
    assert max(hidden.values()) < 1e-4, hidden
    heads = [_head(s) for s in comp.strands]
    for i in range(len(heads)):
        for j in range(i + 1, len(heads)):
            assert heads[i].distance(heads[j]) > comp.genotype.style.gap / 2


def test_a_tail_that_ends_inside_another_form_is_tucked_under_it():
    # B comes down across A and its tail's point stops 0.05 past A's centre line, inside
    # A's body: no crossing, the tail under A.
    a = snake({"type": "polyline", "points": [[0, 0], [9, 0]], "smoothing": 0.0}, scale=1.0)
    b = snake({"type": "polyline", "points": [[4, -0.05], [4, 9]], "smoothing": 0.0},
              scale=1.0)
    comp = build_composition({"elements": [a, b]})
    assert len(comp.knot.intersections) == 0
    st = comp.genotype.style
    pieces = strand_pieces(comp, outline_width=st.outline_width, gap=st.gap)
    edges = {(e.over, e.under, e.reason) for e in paint_order(comp, pieces).edges}
    assert ((0, 0), (1, 0), "tail") in edges


def test_a_head_come_round_onto_its_own_body_lies_over_it():
    # Round a square, the snout ending on the tail: it crosses nothing, and the head (a
    # piece of its own beside the body's one) lies over the tail, not sliced by it.
    guide = {"type": "spline", "points": [[0, 0], [3, 0], [3, 3], [0, 3], [0.6, 0.1]]}
    comp = build_composition({"elements": [snake(guide)]})
    st = comp.genotype.style
    pieces = strand_pieces(comp, outline_width=st.outline_width, gap=st.gap)
    assert [p.state for p in pieces[0]] == ["free", "free"]
    (edge,) = paint_order(comp, pieces).edges
    assert (edge.over, edge.under, edge.reason) == ((0, 1), (0, 0), "head")
    assert _heads_hidden(comp)[0] < 1e-4


def test_a_form_lying_on_itself_within_one_piece_is_refused():
    # The serpent of lattice walk 12 begins beside its own body and crosses nothing:
    # its tail lies on the body with no crossing to say which is over.
    with pytest.raises(OverlapConflict, match=r"elements\[0\]: the form lies on itself") \
            as info:
        build_composition({"elements": [snake(lattice(12))]})
    assert info.value.elements == (0,)
    assert np.all(np.isfinite(info.value.sites[0]))
