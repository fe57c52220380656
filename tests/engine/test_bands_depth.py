"""Space-curve depth decides crossings: the nearer strand (larger z) goes over."""

from __future__ import annotations

import numpy as np
import pytest

from engine.bands import interlace, interlace_svg
from engine.composition import build_composition
from engine.errors import CompositionConflict
from engine.guide_curves import build_guide
from engine.render import RenderStyle
from schemas.guide import GuideCurveGenotype


def spline(points) -> dict:
    return {"type": "spline", "points": points, "degree": 2}


def curve(points):
    return build_guide(GuideCurveGenotype.model_validate(spline(points)))


#: A runs along y = 0 at z = z_a; B along x = 2 at z = z_b.
def pair(z_a: float, z_b: float):
    a = curve([[0, 0, z_a], [2, 0, z_a], [4, 0, z_a]])
    b = curve([[2, -2, z_b], [2, 0, z_b], [2, 2, z_b]])
    return a, b


@pytest.mark.parametrize("z_a, z_b, a_over", [(0.0, 0.5, False), (0.5, 0.0, True),
                                              (0.2, 0.9, False), (0.9, 0.2, True)])
def test_higher_spline_guide_is_over(z_a, z_b, a_over):
    for flip in (False, True):
        knot = interlace(pair(z_a, z_b))
        assert len(knot.intersections) == 1
        assert bool(knot.solution.curve_states(0)[0]) is a_over
        assert bool(knot.solution.curve_states(1)[0]) is (not a_over)
        # flip shows the knot from behind: the depth-decided states invert too.
        knot2 = interlace(pair(z_a, z_b), flip=flip)
        assert bool(knot2.solution.curve_states(0)[0]) is (a_over != flip)


def test_within_tolerance_alternation_decides():
    knot = interlace(pair(0.0, 0.01))
    assert bool(knot.solution.curve_states(0)[0]) is True  # the default first-above
    assert knot.depth_overrides == 0


def test_depth_wins_where_it_breaks_alternation_and_the_rest_alternates():
    # A crosses B twice; both crossings put B nearer: alternation along A would
    # need A over at one of them, depth says under at both.
    a = curve([[0, 0, 0], [2, 0, 0], [4, 0, 0], [6, 0, 0]])
    b = curve([[1, -1, 1], [1.2, 2, 1], [3, 2, 1], [3.2, -1, 1]])
    # C (plane) crosses A beyond: decided by alternation alone.
    c = build_guide(GuideCurveGenotype.model_validate(
        {"type": "polyline", "points": [[5, -1], [5, 1]], "smoothing": 0.0}))
    knot = interlace([a, b, c])
    st_a = knot.solution.curve_states(0)
    assert st_a.size == 3
    assert not st_a[0] and not st_a[1]  # under B twice: depth
    assert st_a[2]  # then over the plane curve C, alternating after the second
    assert knot.depth_overrides == 1


def test_composition_guides_and_forms_keep_depth():
    a = {"type": "guide", "guide": spline([[0, 0, 0.0], [2, 0, 0.0], [4, 0, 0.0]])}
    b = {"type": "guide", "guide": spline([[2, -2, 1.0], [2, 0, 1.0], [2, 2, 1.0]])}
    comp = build_composition({"elements": [a, b]})
    assert not comp.states(0)[0] and comp.states(1)[0]
    flipped = build_composition({"elements": [a, b], "flip": True})
    assert flipped.states(0)[0]
    # A form posed on a space guide keeps the depth along its portion.
    from engine.elements import builtin_form
    from engine.elements.form import form_to_dict

    snake = {"type": "form", "form": form_to_dict(builtin_form("serpent")), "scale": 0.5,
             "guide": spline([[-1, 0, 0.0], [2, 0, 0.0], [5, 0, 0.0]])}
    comp = build_composition({"elements": [snake, b]})
    assert comp.strands[0].curve.depth is not None
    assert not comp.states(0)[0]


def test_depth_resolves_a_tangle_alternation_cannot():
    # The odd cycle of test_composition's impossible tangle: as plane curves it
    # has no alternating solution; as space curves depth decides every crossing.
    def line(points, z=None):
        if z is None:
            return {"type": "guide", "guide": {"type": "polyline", "smoothing": 0.0,
                                               "points": points}}
        return {"type": "guide", "guide": {"type": "spline", "degree": 1,
                                           "points": [[x, y, z] for x, y in points]}}

    pa, pb, pc = [[-2, 0], [2, 0]], [[-1, 1], [-1, -1], [1, -1], [1, 1]], [[0, -2], [0, -0.5]]
    with pytest.raises(CompositionConflict):
        build_composition({"elements": [line(pa), line(pb), line(pc)]})
    comp = build_composition({"elements": [line(pa, 0.0), line(pb, 0.5), line(pc, 1.0)]})
    assert not comp.states(0).any()  # A under B at both crossings
    assert list(comp.states(1)) == [True, False, True]  # B over A, under C, over A
    assert comp.states(2).all()


def test_interlace_svg_of_space_curves_is_deterministic():
    style = RenderStyle(cord_width=0.3)
    one = interlace_svg(interlace(pair(0.0, 1.0)), style)
    assert one == interlace_svg(interlace(pair(0.0, 1.0)), style)
    assert one != interlace_svg(interlace(pair(1.0, 0.0)), style)
    assert np.isfinite(len(one))


def test_relaxed_depth_still_decides_and_the_tangle_breaks_as_little_as_it_can():
    # A plane tangle (X Y X Y along it: no alternating solution) beside two space
    # curves crossing at depths apart: strictly a conflict; relaxed, depth decides
    # its crossing and the tangle repeats a state once.
    from engine.errors import CrossingConflict
    from tests.engine.composition_support import SELF_TANGLE

    tangle = build_guide(GuideCurveGenotype.model_validate(
        {"type": "polyline", "points": SELF_TANGLE, "smoothing": 0.0}))
    a, b = (curve([[x + 10, y, z] for x, y, z in c])
            for c in ([[0, 0, 0.0], [2, 0, 0.0], [4, 0, 0.0]],
                      [[2, -2, 1.0], [2, 0, 1.0], [2, 2, 1.0]]))
    with pytest.raises(CrossingConflict):
        interlace([tangle, a, b])
    knot = interlace([tangle, a, b], relaxed=True)
    assert not knot.solution.curve_states(1)[0] and knot.solution.curve_states(2)[0]
    repeats = knot.solution.pass_curve[knot.non_alternating()]
    assert repeats.tolist() == [0]
    # Depth took crossings out of the problem: the count is not claimed minimal.
    assert not knot.minimal
