"""The style's rule for cords passing beside a break is where the pictures break.

``cord_width + outline_width + 1.1·gap <= 0.5`` (schemas.style) was measured with the
automatic eye: just past it, cords bending past each other beside a break touch (the
eye's ``gap`` check); just within it, nothing. The same layout is drawn on both sides
of the line, past it by building the style without validation.
"""

from __future__ import annotations

import pytest

from schemas.design import DesignGenotype
from schemas.grid import GridGenotype
from schemas.style import GAP_WEIGHT, MAX_PASSING_SUM, Style
from tests.engine.visual_quality import picture_defects

#: An S-bend beside each of four breaks (found by the eye on random layouts).
GRID = GridGenotype(width=5, height=3, breaks=[
    {"at": [1, 4]}, {"at": [3, 2]}, {"at": [5, 4]}, {"at": [9, 2]}])

PAST = [(0.42, 0.04, 0.04), (0.40, 0.04, 0.06), (0.38, 0.04, 0.08), (0.32, 0.1, 0.08)]
WITHIN = [(0.41, 0.04, 0.04), (0.38, 0.04, 0.06), (0.36, 0.04, 0.08), (0.30, 0.1, 0.08)]


def _design(w: float, ow: float, gap: float) -> DesignGenotype:
    style = Style.model_construct(cord_width=w, outline_width=ow, gap=gap)
    return DesignGenotype.model_construct(grid=GRID, style=style)


@pytest.mark.parametrize(("w", "ow", "gap"), PAST)
def test_past_the_rule_cords_touch_and_the_schema_refuses(w: float, ow: float,
                                                          gap: float) -> None:
    assert w + ow + GAP_WEIGHT * gap > MAX_PASSING_SUM
    assert any(d.startswith("gap") for d in picture_defects(_design(w, ow, gap)))
    with pytest.raises(ValueError, match="beside a break"):
        Style(cord_width=w, outline_width=ow, gap=gap)


@pytest.mark.parametrize(("w", "ow", "gap"), WITHIN)
def test_within_the_rule_the_picture_is_clean(w: float, ow: float, gap: float) -> None:
    Style(cord_width=w, outline_width=ow, gap=gap)  # admitted
    assert [d for d in picture_defects(_design(w, ow, gap)) if not d.startswith("width")] == []


def test_the_rules_are_published_in_the_json_schema() -> None:
    rules = Style.model_json_schema()["x-constraints"]
    assert [r["rule"] for r in rules] == [
        "2*cord_width + outline_width + gap <= 0.92",
        f"cord_width + outline_width + {GAP_WEIGHT}*gap <= {MAX_PASSING_SUM}",
    ]
