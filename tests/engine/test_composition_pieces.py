"""Pieces of composition strands: a form drawn whole, cut only where something lies over it;
no seams where two pieces of one strand abut."""

from __future__ import annotations

import functools
import itertools

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon

from engine.composition import build_composition, strand_pieces
from engine.composition.order import paint_order
from engine.composition.pieces import (
    PIECE_OVERLAP,
    half_width,
    strand_halo,
)
from engine.composition.ring_clip import clip_ring
from engine.elements.pose import outline_loops
from tests.engine.composition_support import TANGLE, snake

MIRROR = {"type": "mirror", "design": {"grid": {"width": 3, "height": 4}}, "cord": 0}


#: A serpent round a whole closed guide, its head just past a crossing it passes under
#: (docs/gallery/03), the same on part of that guide, serpents on open lattice guides.
DOCS = {
    "closed-whole": {"elements": [snake(MIRROR, scale=0.6, start=2.12)]},
    "closed-part": {"elements": [snake(MIRROR, scale=0.6, start=2.12, end=24.0)]},
    "closed-start-0": {"elements": [snake(MIRROR, scale=0.6, start=0.0)]},
    "open-lattice": TANGLE,
    "band-and-snake": {"elements": [
        {"type": "design", "design": {"grid": {"width": 3, "height": 3}}},
        snake({"type": "polyline", "points": [[-1, 1.3], [7, 1.6]], "smoothing": 0.0},
              scale=0.5)]},
}


@functools.cache
def _pieces(name: str):
    """The composition ``DOCS[name]`` and its strands' pieces, built once per name: three
    tests read the same five (about a second each), none changes them."""
    comp = build_composition(DOCS[name])
    st = comp.genotype.style
    return comp, strand_pieces(comp, outline_width=st.outline_width, gap=st.gap,
                               overlap=PIECE_OVERLAP)


def _full_outline(strand, step: float = 0.3) -> Polygon:
    """The posed form's whole outline, independent of the pieces: its exterior loop cut
    into short σ windows (each a simple polygon, where the body crossing itself would
    make the whole loop self-overlap) at their own offsets, joined."""
    length = strand.curve.length
    cuts = np.concatenate([[0.0], np.arange(0.137, length, step), [length]])
    parts = [shapely.make_valid(Polygon(ring))
             for xy, sg in outline_loops(strand.posed.lines)
             for a, b in itertools.pairwise(cuts)
             if len(ring := clip_ring(xy, sg, a - 1e-9, b + 1e-9)) >= 3]
    return shapely.union_all(parts)


def _forms(comp):
    return [si for si, s in enumerate(comp.strands) if s.kind == "form"]


@pytest.mark.parametrize("name", sorted(DOCS))
def test_a_forms_pieces_cover_its_whole_outline(name):
    comp, pieces = _pieces(name)
    for si in _forms(comp):
        full = _full_outline(comp.strands[si])
        drawn = shapely.union_all([p.fill for p in pieces[si]])
        assert full.area > 0.5
        assert full.difference(drawn).area < 1e-5 * full.area, (name, si)
        assert drawn.difference(full).area < 1e-5 * full.area, (name, si)
        # Head and tail both drawn: the outline reaches the strand's two ends.
        loops = outline_loops(comp.strands[si].posed.lines)
        ring_sig = np.concatenate([s for _, s in loops])
        assert ring_sig.min() == pytest.approx(0.0, abs=1e-9)
        assert ring_sig.max() == pytest.approx(comp.strands[si].curve.length, abs=1e-9)


def _painted(comp, pieces, si: int):
    """What is left of strand ``si``'s fills after painting everything in the paint order."""
    order = paint_order(comp, pieces)
    covers = {e.over for e in order.edges}
    region = Polygon()
    for pid in order.order:
        p = pieces[pid[0]][pid[1]]
        if p.state == "above" or pid in covers:
            region = region.difference(p.halo)
        if pid[0] == si:
            region = region.union(p.fill)
        else:
            region = region.difference(p.outline)
    return region, order


@pytest.mark.parametrize("name", ["closed-whole", "closed-part", "open-lattice"])
def test_a_form_is_hidden_only_where_a_piece_lies_over_it(name):
    """The painted form is its whole outline less the halos of pieces ordered over it."""
    comp, pieces = _pieces(name)
    for si in _forms(comp):
        full = _full_outline(comp.strands[si])
        painted, order = _painted(comp, pieces, si)
        over = [pieces[e.over[0]][e.over[1]].halo for e in order.edges if e.under[0] == si]
        hidden = full.difference(painted)
        unexplained = hidden.difference(shapely.union_all(over)) if over else hidden
        # No sliver of the strand's own neighbouring halo across its fill (a seam).
        assert unexplained.area < 1e-6, (name, si, unexplained.area)


def test_the_serpents_head_in_gallery_03_is_hidden_by_its_own_body():
    """The straight edge across the snout is the halo of the body the head passes under."""
    comp, pieces = _pieces("closed-whole")
    length = comp.strands[0].curve.length
    cs, states = comp.crossing_s(0), comp.states(0)
    assert length - cs[-1] < 0.2 and not states[-1]  # the last crossing: in the head, under
    full = _full_outline(comp.strands[0])
    head = full.intersection(pieces[0][-1].fill)
    painted, order = _painted(comp, pieces, 0)
    hidden = head.difference(painted)
    assert hidden.area > 0.01
    (over,) = [e.over for e in order.edges
               if e.under == (0, len(pieces[0]) - 1) and e.reason == "crossing"]
    assert hidden.difference(pieces[over[0]][over[1]].halo).area < 1e-6
    # The tail's point, which begins where the head ends, lies in the same zone: the
    # body over the head at the crossing is over the tail there too (a piece of the
    # crossing keeps its side; σ matching cannot tell head from tail on a whole loop).
    zone = {(e.over, e.under) for e in order.edges if e.reason == "zone"}
    assert (over, (0, 0)) in zone
    assert ((0, 0), (0, len(pieces[0]) - 1)) in zone  # and the tail over the snout


def _folds(strand, sigma: float, reach: float = 0.3) -> bool:
    """Whether the strand turns tighter than its half-width (plus the halo) near σ: its
    inner side folds over itself there, and no cut across it is clean."""
    curve = strand.curve
    near = np.abs(curve.s - sigma) < reach
    if strand.posed is None:
        half = half_width(strand)
    else:
        half = max(float(np.abs(ln.d[np.abs(ln.sigma - sigma) < reach]).max(initial=0.0))
                   for ln in strand.posed.lines)
    return bool(np.abs(curve.kappa[near]).max() * (half + 0.1) >= 1.0)


def _deep(region, delta):
    return region.buffer(-delta)


@pytest.mark.parametrize("name", sorted(DOCS))
def test_no_seams_where_two_pieces_of_a_strand_abut(name):
    """Whatever a piece's halo (or a band piece's ink rim) paints over its neighbour's
    fill, its own fill covers with room to spare, so no anti-aliased edge of a halo or
    rim lies inside the strand's fill."""
    comp, pieces = _pieces(name)
    delta = 2e-3  # about a pixel at 500 px per cell
    checked = 0
    for si, row in enumerate(pieces):
        for i in range(len(row)):
            neighbours = [i - 1, i + 1]
            if comp.strands[si].curve.closed:
                neighbours = [(i - 1) % len(row), (i + 1) % len(row)]
            for j in neighbours:
                if not 0 <= j < len(row) or j == i:
                    continue
                p, q = row[i], row[j]
                # Only where they abut (a strand may cross itself between the two).
                mid = p.b - PIECE_OVERLAP if j == (i + 1) % len(row) else p.a + PIECE_OVERLAP
                if comp.strands[si].curve.closed and j == 0 and i == len(row) - 1:
                    mid -= comp.strands[si].curve.length
                if _folds(comp.strands[si], mid):
                    continue
                slab = strand_halo(comp.strands[si], mid - 0.05, mid + 0.05,
                                   outline_width=0.04, gap=0.3)
                inside_q = _deep(q.fill, delta).intersection(slab)
                covered = p.fill.buffer(-delta / 2)
                layers = [p.halo] + ([p.outline] if comp.strands[si].kind == "band" else [])
                for layer in layers:
                    painted = layer.intersection(inside_q)
                    bare = painted.difference(covered)
                    assert bare.area < 1e-7, (name, si, i, j, bare.area)
                    checked += 1
    assert checked > 10
    folds = [_folds(comp.strands[si], p.b) for si, row in enumerate(pieces) for p in row]
    assert sum(folds) <= 0.1 * len(folds)
