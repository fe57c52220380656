"""A composition's ``alternation``: strict refuses a tangle, fewest-non-alternating draws it
with the fewest crossings where a strand's over/under repeats, and changes nothing else."""

from __future__ import annotations

import json
import re
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from engine.composition import build_composition, render_composition_png, render_composition_svg
from engine.errors import CompositionConflict
from tests.engine.composition_support import PLAIN_DESIGN, SERPENT, TANGLE, self_tangle

DEFECTS = Path(__file__).resolve().parents[1] / "defects"
RELAXED = {"alternation": "fewest-non-alternating"}


def plait_with_serpent(**options: str) -> dict:
    """Defect 24 with the built-in serpent inline (the report names it by its stored id)."""
    doc = json.loads((DEFECTS / "24-comp-plait-with-serpent-on-spiral.json").read_text())
    genotype = doc["genotype"]
    form = dict(genotype["elements"][1])
    del form["form_id"]
    genotype["elements"][1] = {**form, "form": SERPENT}
    return {**genotype, **options}


def _fills(svg: str) -> Counter:
    """(strand, state) → how many filled pieces the SVG draws."""
    found = re.findall(r'class="(?:band|form) fill (above|below)" data-element="\d+" '
                       r'data-strand="(\d+)"', svg)
    return Counter((int(strand), state) for state, strand in found)


def test_defect_24_is_refused_strictly_and_drawn_when_asked() -> None:
    with pytest.raises(CompositionConflict):
        build_composition(plait_with_serpent())
    comp = build_composition(plait_with_serpent(**RELAXED))
    info = comp.info()
    # The plait's four cords each meet an odd number of crossings (the serpent's tail
    # ends inside them): one repeat each is unavoidable, and four are enough.
    odd = [i for i, s in enumerate(comp.strands)
           if s.curve.closed and comp.states(i).size % 2 == 1]
    assert len(odd) == 4
    assert info["non_alternating"] == 4 and info["non_alternating_minimal"] is True
    assert info["alternation"] == "fewest-non-alternating"
    knot = comp.knot
    repeats = knot.solution.pass_curve[knot.non_alternating()]
    assert sorted(repeats.tolist()) == odd
    # Still a knot: the two passes of every crossing differ.
    sol = knot.solution
    for x in range(len(knot.intersections)):
        assert sol.above[sol.pass_intersection == x].sum() == 1


def test_the_drawing_follows_every_pass_state_where_alternation_breaks() -> None:
    genotype = plait_with_serpent(**RELAXED)
    comp = build_composition(genotype)
    drawn = _fills(render_composition_svg(genotype))
    # One filled piece per pass, in the pass's state — two overs in a row draw as two
    # above pieces, not as an under the alternation would have put there.
    for i in range(len(comp.strands)):
        st = comp.states(i)
        assert drawn[(i, "above")] == int(st.sum()), i
        assert drawn[(i, "below")] == int((~st).sum()), i
    png = render_composition_png(genotype, 200)
    assert png.startswith(b"\x89PNG")


#: An open line right across the plain knot: it crosses each cord an even number of times.
ACROSS = {"type": "guide",
          "guide": {"type": "polyline", "points": [[-1, 1.13], [3, 0.87]], "smoothing": 0.0}}


@pytest.mark.parametrize("genotype", [TANGLE, {"elements": [PLAIN_DESIGN, ACROSS]}],
                         ids=["snakes", "knot-and-line"])
def test_compositions_that_alternate_keep_todays_states(genotype) -> None:
    strict = build_composition(genotype)
    relaxed = build_composition({**genotype, **RELAXED})
    assert np.array_equal(strict.knot.solution.above, relaxed.knot.solution.above)
    assert relaxed.info()["non_alternating"] == 0 and relaxed.knot.minimal


def test_compositions_that_alternate_are_drawn_byte_for_byte_as_before() -> None:
    genotype = {"elements": [PLAIN_DESIGN, ACROSS]}
    assert render_composition_svg(genotype) == render_composition_svg({**genotype, **RELAXED})


def test_a_tangle_ending_inside_a_design_breaks_it_where_it_must() -> None:
    # The tangle (X Y X Y along it: one repeat on its own) crosses the plain knot and
    # ends inside it, so both of the knot's cords meet an odd number of crossings: one
    # repeat each, three in all (brute force over the 2^12 assignments agrees).
    genotype = {"elements": [PLAIN_DESIGN, self_tangle((1, 1))], **RELAXED}
    comp = build_composition(genotype)
    assert comp.info()["non_alternating"] == 3 and comp.knot.minimal
    strands = comp.knot.solution.pass_curve[comp.knot.non_alternating()]
    assert sorted(comp.strands[i].element for i in strands) == [0, 0, 1]
    # Same document, same states, same bytes.
    again = build_composition(genotype)
    assert np.array_equal(comp.knot.solution.above, again.knot.solution.above)
    assert render_composition_svg(genotype) == render_composition_svg(genotype)
