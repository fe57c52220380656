"""Hand-drawn cues (noise, jitter, depth cue) on composition bands and forms, and on interlaces."""

from __future__ import annotations

import numpy as np
import pytest

from engine.bands import interlace, interlace_svg
from engine.composition import build_composition, render_composition_svg, strand_pieces
from engine.composition.hand import hand_drawn
from engine.elements import builtin_form
from engine.elements.form import form_to_dict
from engine.guide_curves import build_guide
from engine.render.noise import CLIP
from engine.render.style import ArtifactStyle, DepthStyle, RenderStyle
from schemas.guide import GuideCurveGenotype

SERPENT = form_to_dict(builtin_form("serpent"))
GUIDE = {"type": "spline", "points": [[0.0, 0.2], [1.5, 1.0], [2.0, 2.0], [2.5, 2.6], [4.0, 2.9]]}
DOC = {"elements": [
    {"type": "design", "design": {"grid": {"width": 2, "height": 3}}, "offset": [1, 0]},
    {"type": "form", "form": SERPENT, "guide": GUIDE, "scale": 0.4},
    {"type": "guide", "guide": {"type": "polyline", "points": [[-0.5, 1.5], [4.5, 1.4]],
                                "smoothing": 0.0}, "width": 0.3},
]}
ART = ArtifactStyle(amplitude=0.03, jitter=0.02, seed=7)


def test_off_is_byte_identical_and_the_same_object():
    comp = build_composition(DOC)
    assert hand_drawn(comp, outline_width=0.04, gap=0.08) is comp
    assert render_composition_svg(DOC) == render_composition_svg(DOC, artifacts=None, depth=None)
    lines = {**DOC, "style": {"output": "lines"}}
    assert render_composition_svg(lines) == render_composition_svg(lines, artifacts=None)


@pytest.mark.parametrize("output", ["filled", "lines"])
def test_same_seed_same_bytes_other_seed_other_bytes(output):
    doc = {**DOC, "style": {"output": output}}
    one = render_composition_svg(doc, artifacts=ART)
    assert one == render_composition_svg(doc, artifacts=ART)
    assert one != render_composition_svg(doc, artifacts=ArtifactStyle(amplitude=0.03,
                                                                      jitter=0.02, seed=8))
    assert one != render_composition_svg(doc)


def test_lines_move_by_a_bounded_amount():
    comp = build_composition(DOC)
    moved = hand_drawn(comp, outline_width=0.04, gap=0.08, artifacts=ART)
    bound = CLIP * (ART.amplitude / 2 + ART.jitter) * 1.1
    plain = strand_pieces(comp, outline_width=0.04, gap=0.08)
    hand = strand_pieces(moved, outline_width=0.04, gap=0.08)
    largest = {"band": 0.0, "form": 0.0}
    for si, (rp, rh) in enumerate(zip(plain, hand, strict=True)):
        for pp, ph in zip(rp, rh, strict=True):
            for lp, lh in zip(pp.lines, ph.lines, strict=True):
                if lp.xy.shape != lh.xy.shape:
                    continue
                d = float(np.linalg.norm(lp.xy - lh.xy, axis=1).max())
                kind = comp.strands[si].kind
                largest[kind] = max(largest[kind], d)
    assert 0.002 < largest["band"] <= bound, largest
    assert 0.002 < largest["form"] <= bound, largest


def test_depth_cue_swells_a_form_over_and_narrows_it_under():
    comp = build_composition(DOC)
    fi = next(i for i, s in enumerate(comp.strands) if s.kind == "form")
    depth = DepthStyle(reach=0.3, above_scale=1.3, below_scale=0.7, line_weight=0.0)
    moved = hand_drawn(comp, outline_width=0.04, gap=0.08, depth=depth)
    cs, st = comp.crossing_s(fi), comp.states(fi)
    posed0, posed1 = comp.strands[fi].posed, moved.strands[fi].posed
    checked = set()
    for ln0, ln1 in zip(posed0.lines, posed1.lines, strict=True):
        if not ln0.exterior or np.abs(ln0.d).max() < 0.05:
            continue
        curve = moved.strands[fi].curve
        for c, above in zip(cs.tolist(), st.tolist(), strict=True):
            k = int(np.argmin(np.abs(ln0.sigma - c)))
            if abs(ln0.sigma[k] - c) > 0.02 or abs(ln0.d[k]) < 0.02:
                continue
            r = np.linalg.norm(ln1.xy[k] - curve.point_at(ln1.sigma[k])) / abs(ln0.d[k])
            assert r == pytest.approx(1.3 if above else 0.7, rel=0.03)
            checked.add(above)
    assert checked == {True, False}


def test_interlace_renders_take_the_artifacts_too():
    guide = GuideCurveGenotype.model_validate(
        {"type": "spiral", "form": "triskele", "scale": 3.0})
    knot = interlace([build_guide(guide)])
    plain = interlace_svg(knot, RenderStyle(cord_width=0.3))
    hand = RenderStyle(cord_width=0.3, artifacts=ART, depth=DepthStyle())
    one = interlace_svg(knot, hand)
    assert one != plain and one == interlace_svg(knot, hand)
    other = RenderStyle(cord_width=0.3, artifacts=ArtifactStyle(seed=8), depth=DepthStyle())
    assert interlace_svg(knot, other) != one
