"""The automatic eye (tests/engine/visual_quality.py) on the reported defects and on
random layouts: each picture is enclosed by its outlines, keeps its rim, width and
gaps, and neither folds nor leaves slivers."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from schemas.design import DesignGenotype
from schemas.style import GAP_WEIGHT, MAX_PASSING_SUM
from tests.engine.visual_quality import picture_defects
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


def test_pointed_tips_beside_a_break_keep_the_gap() -> None:
    # A break a cell from the border: a cord bounces off each, back to back, and two
    # tips each a tip length further in overlapped (0.011 cell²). Such bounces stay
    # rounded, as those facing a perpendicular break do.
    design = DesignGenotype.model_validate({
        "grid": {"width": 2, "height": 3, "breaks": [{"at": [2, 3]}]},
        "style": {"outline_width": 0.02, "corner": "pointed"}})
    assert [d for d in picture_defects(design) if d.startswith("gap")] == []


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


@settings(max_examples=examples(0.3), deadline=None,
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
@settings(max_examples=examples(0.2), deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(cued_designs())
def test_random_layouts_with_depth_cues_and_artifacts_look_right(design: DesignGenotype) -> None:
    assert picture_defects(design) == [], design.model_dump(mode="json", exclude_defaults=True)
