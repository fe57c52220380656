"""The automatic eye (tests/engine/visual_quality.py, and visual_sleeves.py for the
sleeves) on the reported defects and on random layouts: each picture is enclosed by
its outlines, keeps its rim, width and gaps, and neither folds nor leaves slivers;
its sleeves draw continuous lines and evenly spaced, equal marks inside the fill."""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import box

from engine.elements.render import straight_curve
from schemas.design import DesignGenotype
from schemas.style import GAP_WEIGHT, MAX_PASSING_SUM
from tests.engine.visual_quality import picture_defects
from tests.engine.visual_sleeves import Frame, run_defects, size_defects, sleeve_defects
from tests.strategies import examples, internal_sites

DEFECTS = Path(__file__).resolve().parents[1] / "defects"


def _defect(name: str) -> DesignGenotype:
    doc = json.loads((DEFECTS / f"{name}.json").read_text())
    return DesignGenotype.model_validate(doc.get("genotype", doc))


@pytest.mark.parametrize("name", [
    # Depth cues: outlines missing along one side of many pieces, notches, wedges.
    "08-depth-6x6",
    # Pointed returns ~30 % wider than the band, their inner line flat.
    "03-pointed-4x4",
    "04-pointed-8x6",
])
def test_reported_defects_are_gone(name: str) -> None:
    assert picture_defects(_defect(name)) == []


def test_the_depth_defect_is_refused_and_closed_within_the_rules() -> None:
    # 15-depth-default-rounded-4x6: outlines were open along one side of most pieces.
    # Its style (cord 0.38, gap 0.1) is past the schema's rule for cords passing beside
    # a break — where the eye still saw four cuts touch their neighbour — and is now
    # refused, naming the rule; within the rule the same knot passes the eye.
    doc = json.loads((DEFECTS / "15-depth-default-rounded-4x6.json").read_text())
    with pytest.raises(ValueError, match=r"cord_width \+ outline_width \+ 1.1·gap"):
        DesignGenotype.model_validate(doc)
    doc["style"]["gap"] = 0.06
    assert picture_defects(DesignGenotype.model_validate(doc)) == []


@pytest.mark.parametrize("name", ["18-rounded-8x6-same-breaks", "04-pointed-8x6"])
def test_a_cord_between_parallel_walls_runs_straight(name: str) -> None:
    # Before curve sweetening the cord in the half-cell corridors either side of the
    # central wall snaked between apexes 0.04 off the corridor's middle (|κ| up to 2).
    assert picture_defects(_defect(name)) == []


@pytest.mark.parametrize("cord_width", [0.24, 0.3, 0.36])
def test_a_frame_of_breaks_inside_the_border_runs_straight_round_the_panel(
        cord_width: float) -> None:
    # A line of breaks half a cell inside the border on all four sides: one cord
    # runs round the panel in that corridor, straight along every side, turning
    # the corners from the middle of one side's corridor into the next.
    n = 5
    sides = range(2, 2 * n - 1, 2)
    breaks = [{"at": [x, y], "mirror": "h"} for x in sides for y in (1, 2 * n - 1)]
    breaks += [{"at": [x, y], "mirror": "v"} for y in sides for x in (1, 2 * n - 1)]
    design = DesignGenotype.model_validate(
        {"grid": {"width": n, "height": n, "breaks": breaks}, "style": {"cord_width": cord_width}})
    assert picture_defects(design) == []


def test_a_cord_along_a_wall_keeps_its_width() -> None:
    # A 1-cell strip between a wall and the border: the cord twists from one to the
    # other. The eye once read the tight loop at the wall's end as 40 % too wide
    # (it paired the two sides by their share of the run, not by place).
    design = DesignGenotype.model_validate(
        {"grid": {"width": 5, "height": 2, "breaks": [{"at": [3, 2]}, {"at": [1, 2]}]}})
    assert picture_defects(design) == []


def test_a_run_with_two_opposite_pointed_corners_keeps_its_width() -> None:
    # Found by the random layouts: a run bounces off two 'v' breaks, turning one way
    # then the other, so each side holds one corner's outer point. The eye held the
    # side with the smaller farthest point to the width and read 0.279 for 0.24; the
    # band's width at a place is the smaller of the two sides' distances there.
    design = DesignGenotype.model_validate({
        "grid": {"width": 3, "height": 4, "breaks": [
            {"at": [1, 2]}, {"at": [5, 6], "mirror": "v"}, {"at": [1, 4]},
            {"at": [3, 4], "mirror": "v"}, {"at": [1, 6]}]},
        "style": {"cord_width": 0.24, "outline_width": 0.0, "gap": 0.04,
                  "corner": "pointed"}})
    assert picture_defects(design) == []


@pytest.mark.xfail(strict=True, reason="known: with hand-drawn noise two runs of one cord "
                   "overlap by 0.00009 cell²; not yet fixed")
def test_hand_drawn_noise_keeps_runs_of_one_cord_apart() -> None:
    # Found by a seeded search of the random layouts with artifacts.
    design = DesignGenotype.model_validate({
        "grid": {"width": 5, "height": 4, "breaks": [
            {"at": [1, 2]}, {"at": [1, 4]}, {"at": [1, 6]}, {"at": [2, 1]}, {"at": [3, 2]},
            {"at": [8, 3]}, {"at": [6, 3]}, {"at": [2, 3]}, {"at": [5, 2], "mirror": "v"},
            {"at": [6, 7]}]},
        "style": {"cord_width": 0.24, "outline_width": 0.02, "gap": 0.04,
                  "artifacts": {"seed": 2589}}})
    assert picture_defects(design) == []


def test_the_width_eye_sees_a_band_widened_on_one_side() -> None:
    # The same eye fails a fill whose one side bulges out by a fifth of its width.
    from dataclasses import replace

    from engine.knotwork import _render_style, build
    from engine.render import run_polygons
    from tests.engine.visual_quality import _width_defects

    design = DesignGenotype.model_validate({"grid": {"width": 3, "height": 2}})
    cords = build(design).render_inputs()
    style = _render_style(design)
    per_cord = run_polygons(cords, style)
    width = style.cord_width - style.outline_width
    assert _width_defects(per_cord, cords, width) == []
    fills = [n for n, p in enumerate(per_cord[0]) if p.layer == "band" and p.state != "loop"]
    poly = per_cord[0][fills[0]]
    left, right = poly.parts[0], poly.parts[2]
    away = left - right[::-1][np.linspace(0, len(right) - 1, len(left)).astype(int)]
    away /= np.linalg.norm(away, axis=1)[:, None]
    k = len(left)
    bump = np.sin(np.clip((np.arange(k) - k / 3) / (k / 3), 0.0, 1.0) * np.pi)[:, None]
    bulged = replace(poly, parts=(left + 0.2 * width * bump * away, *poly.parts[1:]))
    per_cord[0][fills[0]] = bulged
    assert any("wide" in d for d in _width_defects(per_cord, cords, width))


def test_pointed_tips_beside_a_break_keep_the_gap() -> None:
    # A break a cell from the border: a cord bounces off each, back to back, and two
    # tips each a tip length further in overlapped (0.011 cell²). Such bounces stay
    # rounded, as those facing a perpendicular break do.
    design = DesignGenotype.model_validate({
        "grid": {"width": 2, "height": 3, "breaks": [{"at": [2, 3]}]},
        "style": {"outline_width": 0.02, "corner": "pointed"}})
    assert [d for d in picture_defects(design) if d.startswith("gap")] == []


def _breaks(draw, p: int, q: int) -> list[tuple[int, int]]:
    """A few breaks of a p × q grid, no two a cell apart on one mirror line (the
    sleeved layouts keep to single breaks; walls are :func:`plain_designs`' part)."""
    sites = internal_sites(p, q)
    if not sites:  # a single row or column of one cell has none
        return []
    chosen = draw(st.lists(st.sampled_from(sites), unique=True, max_size=max(1, len(sites) // 4)))
    # No two breaks one cell apart on one mirror line (a wall).
    return [s for s in chosen if not any(
        (s[0] == t[0] and abs(s[1] - t[1]) == 2) or (s[1] == t[1] and abs(s[0] - t[0]) == 2)
        for t in chosen if t != s)]


@st.composite
def plain_designs(draw) -> DesignGenotype:
    """Random grids with breaks of either mirror kind — walls, corners and corridors
    among them — in plain styles across the schema's widths."""
    p, q = draw(st.integers(2, 5)), draw(st.integers(2, 5))
    sites = internal_sites(p, q)
    chosen = draw(st.lists(st.sampled_from(sites), unique=True, max_size=max(1, len(sites) // 3)))
    mirrors = draw(st.lists(st.sampled_from([None, "h", "v"]), min_size=len(chosen),
                            max_size=len(chosen)))
    style = {
        "corner": draw(st.sampled_from(["rounded", "pointed"])),
        "cord_width": draw(st.sampled_from([0.24, 0.3, 0.36])),
        "outline_width": draw(st.sampled_from([0.0, 0.02, 0.04, 0.06])),
        "gap": draw(st.sampled_from([0.04, 0.08])),
    }
    # Only the styles the schema admits.
    assume(style["cord_width"] + style["outline_width"] + GAP_WEIGHT * style["gap"]
           <= MAX_PASSING_SUM)
    breaks = [{"at": list(s), **({"mirror": m} if m else {})}
              for s, m in zip(chosen, mirrors, strict=True)]
    return DesignGenotype.model_validate(
        {"grid": {"width": p, "height": q, "breaks": breaks}, "style": style})


@settings(max_examples=examples(0.3),
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(plain_designs())
def test_random_plain_layouts_look_right(design: DesignGenotype) -> None:
    assert picture_defects(design) == [], design.model_dump(mode="json", exclude_defaults=True)


@st.composite
def cued_designs(draw) -> DesignGenotype:
    """The random layouts of :func:`plain_designs` with depth cues, hand-drawn
    artifacts, or both (the eye does not hold varying widths to the style's)."""
    design = draw(plain_designs())
    style = design.style.model_dump(mode="json")
    cues = draw(st.sampled_from(["depth", "artifacts", "both"]))
    if cues in ("depth", "both"):
        style["depth"] = {"reach": draw(st.sampled_from([0.4, 0.6]))}
    if cues in ("artifacts", "both"):
        style["artifacts"] = {"seed": draw(st.integers(0, 2**16))}
    return DesignGenotype.model_validate(
        {"grid": design.grid.model_dump(mode="json"), "style": style})


@pytest.mark.slow(seconds=15)
@settings(max_examples=examples(0.2),
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(cued_designs())
def test_random_layouts_with_depth_cues_and_artifacts_look_right(design: DesignGenotype) -> None:
    assert picture_defects(design) == [], design.model_dump(mode="json", exclude_defaults=True)


# ---- sleeves (issue 10, item 4) ----------------------------------------------------------

SLEEVE_NAMES = ["plain-cord", "double-line", "chevron-left", "chevron-right"]
#: Every sleeve kind in every role at least once, and the usual mappings.
MAPPINGS = [
    {"straight": "plain-cord", "left": "chevron-left", "right": "chevron-right"},
    {"straight": "double-line", "left": "chevron-left", "right": "chevron-right"},
    {"straight": "double-line", "left": "double-line", "right": "double-line"},
    {"straight": "chevron-left", "left": "double-line", "right": "plain-cord"},
    {"straight": "chevron-right", "left": "plain-cord", "right": "double-line"},
]
GRIDS = [
    {"width": 2, "height": 3},  # no breaks
    {"width": 4, "height": 3, "breaks": [{"at": [4, 3]}, {"at": [1, 2]}]},
]


@pytest.mark.parametrize("corner", ["rounded", "pointed"])
def test_sleeves_on_the_border_are_continuous_even_and_inside(corner: str) -> None:
    # 06-border-2x20-chevrons: the double line showed four short dashes per straight
    # piece instead of two lines, stray dots sat on the loops and the chevrons were of
    # two sizes, unevenly spaced (and some of their arms lay on the outline).
    doc = json.loads((DEFECTS / "06-border-2x20-chevrons.json").read_text())
    doc["style"]["corner"] = corner
    assert sleeve_defects(DesignGenotype.model_validate(doc)) == []


@pytest.mark.parametrize("corner", ["rounded", "pointed"])
@pytest.mark.parametrize("grid", GRIDS, ids=["plain", "breaks"])
@pytest.mark.parametrize("mapping", MAPPINGS, ids=lambda m: "-".join(m.values()))
def test_every_sleeve_kind_looks_right(mapping: dict, grid: dict, corner: str) -> None:
    design = DesignGenotype.model_validate(
        {"grid": grid, "style": {"corner": corner, "sleeves": mapping}})
    assert sleeve_defects(design) == []


def test_hand_drawn_sleeves_stay_inside_their_fill() -> None:
    # The hand-drawn edges wander: near a cut end a line kept its clearance from the
    # over-cord yet touched the edge beside it.
    design = DesignGenotype.model_validate({"grid": GRIDS[1], "style": {
        "sleeves": MAPPINGS[2], "artifacts": {"seed": 3}, "depth": {}}})
    assert sleeve_defects(design) == []


def test_the_sleeve_eye_sees_what_it_should() -> None:
    # A straight piece 1.6 long with its fill 0.32 wide, and what was reported on it.
    curve = straight_curve(2.0)
    run = SimpleNamespace(inner=SimpleNamespace(left=(0.2, 1.8), right=(0.2, 1.8)), loop=False)
    frame = Frame(curve, run, np.zeros(0))
    fill = box(0.2, -0.16, 1.8, 0.16)
    w, cap, offsets = 0.36, 0.0125, np.array([0.3 * 0.36])

    def seen(strokes):
        defects, arms = run_defects("run", [np.array(s, float) for s in strokes], fill, frame,
                                    w, cap, offsets, True)
        return sorted({d.split(":")[0] for d in defects}), arms

    a, b, y = 0.2 + cap, 1.8 - cap, 0.108
    assert seen([[(a, y), (b, y)], [(a, -y), (b, -y)]]) == ([], [])
    dashes = [[(x, s * y), (x + 0.07, s * y)] for x in (a, b - 0.07) for s in (1, -1)]
    assert seen(dashes)[0] == ["dash", "through"]
    assert seen([[(a, y), (0.9, y)], [(0.95, y), (b, y)]])[0] == ["broken", "through"]
    assert seen([[(a, 0.2), (b, 0.2)]])[0] == ["inside", "offset", "through"]

    def v(x: float, size: float = 0.078):
        return [[(x - size, 0.115), (x + size, 0.0)], [(x - size, -0.115), (x + size, 0.0)]]

    assert seen(v(0.5) + v(0.83) + v(1.16))[0] == []
    assert seen(v(0.5) + v(0.75) + v(1.16))[0] == ["spacing"]
    arms = seen(v(0.5) + v(0.83, 0.06))[1]
    assert size_defects([("run", a) for a in arms])


@st.composite
def sleeved_designs(draw) -> DesignGenotype:
    """Small random grids with a few breaks (no walls), either corner style, any sleeve
    in each role, now and then hand-drawn."""
    p, q = draw(st.integers(1, 4)), draw(st.integers(1, 3))
    chosen = _breaks(draw, p, q)
    style = {
        "corner": draw(st.sampled_from(["rounded", "pointed"])),
        "cord_width": draw(st.sampled_from([0.3, 0.36])),
        "sleeves": {turn: draw(st.sampled_from(SLEEVE_NAMES))
                    for turn in ("straight", "left", "right")},
    }
    if draw(st.integers(0, 3)) == 0:
        style["artifacts"] = {"seed": draw(st.integers(0, 99))}
    return DesignGenotype.model_validate(
        {"grid": {"width": p, "height": q, "breaks": [{"at": list(s)} for s in chosen]},
         "style": style})


@settings(max_examples=examples(0.1),
          suppress_health_check=[HealthCheck.too_slow])
@given(sleeved_designs())
def test_random_sleeved_layouts_look_right(design: DesignGenotype) -> None:
    assert sleeve_defects(design) == [], design.model_dump(mode="json", exclude_defaults=True)
