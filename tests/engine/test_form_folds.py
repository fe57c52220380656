"""Forms on guides tighter than the body (issue 10, item 6): never drawn folded.

Defect 14-comp-bird-on-triskele-lines posed the bird round the whole triskele: in
the whorls' eyes (radius of curvature 0.14) its legs and body (half-width 0.61) lay
past the centre of curvature and its lines folded over themselves, while the
composition reported 0 crossings. Lattice-gas guides turn 135° within a tenth of a
cell, a little tighter than the serpent's body is wide. A form now narrows where the
guide is tight, and is refused where it would lose more than half its width.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from shapely.geometry import LineString

from engine.composition import build_composition
from engine.composition.clip import clip_polyline
from engine.elements import builtin_form, builtin_forms, pose
from engine.elements.narrowing import MIN_NARROWING, ROOM, ease_length
from engine.elements.render import straight_curve
from engine.errors import FormFoldError
from engine.guides.spiral import golden_spiral
from tests.engine.composition_support import lattice, snake

DEFECTS = Path(__file__).resolve().parents[1] / "defects"
#: The built-in forms' ids (uuid5 of "forms/<name>", service/kinds.py) in the defect files.
BUILTIN_IDS = {"0a4f7021-27b2-551c-ae2a-e1db54691554": "bird",
               "97315621-f628-54b5-ab90-eb81081d31e7": "serpent"}
#: Lattice walks whose serpents turned tighter than their body is wide (d·κ 1.07–1.3).
TIGHT_SEEDS = [3, 9, 10, 11, 16]


def _defect(name: str) -> dict:
    doc = json.loads((DEFECTS / f"{name}.json").read_text())["genotype"]
    for el in doc["elements"]:
        if "form_id" in el:
            el["form"] = builtin_forms()[BUILTIN_IDS[el.pop("form_id")]]
    return doc


def _fold_ratio(posed) -> float:
    """The largest d·κ of any line point: ≥ 1 where it lies past the centre of curvature."""
    c = posed.curve
    return max(float((ln.d * np.interp(ln.sigma, c.s, c.kappa)).max()) for ln in posed.lines)


def _folded_lines(posed, window: float = 1.0) -> list[tuple[str, float]]:
    """(line, σ) of every window of a posed line that crosses itself: where the line
    folds over itself (no line of a form crosses itself as drawn on a straight guide)."""
    out = []
    for ln in posed.lines:
        for a in np.arange(float(ln.sigma.min()), float(ln.sigma.max()), window / 2):
            for xy, _ in clip_polyline(ln.xy, ln.sigma, a, a + window, ln.closed):
                if len(xy) >= 4 and not LineString(xy).is_simple:
                    out.append((ln.name, round(float(a), 2)))
    return out


def test_the_bird_on_the_triskele_is_refused_naming_element_arc_length_and_radius():
    with pytest.raises(FormFoldError) as info:
        build_composition(_defect("14-comp-bird-on-triskele-lines"))
    err = info.value
    assert err.element == 0
    assert err.radius < err.half_width and err.limit == pytest.approx(err.radius, abs=1e-6)
    assert err.fraction < MIN_NARROWING
    # The eyes of the whorls, on the guide's own arc length (the triskele is 96 long).
    assert all(0 <= a <= b <= 96.1 for a, b in err.spans)
    assert any(a < 43.5 < b for a, b in err.spans)
    msg = str(err)
    assert msg.startswith("elements[0]: form 'bird' is wider than its guide turns")
    assert "radius of curvature 0.138 < half-width 0.607" in msg


def test_the_bird_small_enough_for_the_whorls_narrows_into_them_without_a_fold():
    doc = _defect("14-comp-bird-on-triskele-lines")
    doc["elements"][0]["scale"] = 0.2
    posed = build_composition(doc).strands[0].posed
    assert _fold_ratio(posed) <= ROOM + 1e-3
    assert _folded_lines(posed, window=8.0) == []  # the triskele never crosses itself


@pytest.mark.parametrize("seed", TIGHT_SEEDS)
def test_a_serpent_round_a_tight_lattice_turn_narrows_instead_of_folding(seed):
    strand = build_composition({"elements": [snake(lattice(seed))]}).strands[0]
    posed = strand.posed
    assert _fold_ratio(posed) <= ROOM + 1e-3
    assert _folded_lines(posed) == []
    # Narrowed only near the tight turn, never below the floor, smoothly.
    # The same pose on a straight guide of the same length: the distances as drawn.
    nominal = pose(builtin_form("serpent"), straight_curve(strand.curve.length), scale=0.55)
    ratio = []
    for ln, ref in zip(posed.lines, nominal.lines, strict=True):
        big = np.abs(ref.d) > 0.05
        ratio.append(np.column_stack([ln.sigma[big], ln.d[big] / ref.d[big]]))
    r = np.vstack(ratio)
    r = r[np.argsort(r[:, 0])]
    assert r[:, 1].min() >= MIN_NARROWING and r[:, 1].max() <= 1.0 + 1e-12
    narrowed = r[r[:, 1] < 1.0 - 1e-9, 0]
    assert 0 < np.ptp(narrowed) < 3 * ease_length(0.23)
    grid = np.linspace(r[0, 0], r[-1, 0], 2000)
    f = np.interp(grid, r[:, 0], r[:, 1])
    assert np.abs(np.diff(f) / np.diff(grid)).max() < 6.0  # eased, not a step


def test_a_form_on_a_gentle_guide_is_posed_exactly_as_drawn():
    serpent = builtin_form("serpent")
    posed = pose(serpent, straight_curve(12.0), scale=0.55)
    for ln in posed.lines:
        assert np.allclose(ln.xy[:, 1], ln.d)
    by_name = {ln.name: ln for ln in serpent.lines}
    back = next(ln for ln in posed.lines if ln.name == "outline-back")
    assert back.d.max() == pytest.approx(0.55 * by_name["outline-back"].d.max())


def test_a_pose_past_the_floor_is_refused_by_pose_itself():
    # The bird's forked tail (0.18 wide at scale 0.6) in the eye of a golden spiral
    # (radius 0.045): narrowed to fit it would keep a fifth of its width.
    curve = golden_spiral(2.0, 2.0)
    with pytest.raises(FormFoldError, match=r"at arc length 0–0.15 of the portion") as info:
        pose(builtin_form("bird"), curve, 0.0, curve.length, scale=0.6)
    assert info.value.element is None and info.value.fraction < MIN_NARROWING


def test_every_posed_outline_window_is_a_simple_polygon_in_the_tangle_gallery():
    doc = json.loads((Path(__file__).resolve().parents[2] / "docs" / "gallery"
                      / "04-tangle-of-serpents.json").read_text())["genotype"]
    comp = build_composition(doc)
    for strand in comp.strands:
        assert _fold_ratio(strand.posed) <= ROOM + 1e-3
        assert _folded_lines(strand.posed) == []
