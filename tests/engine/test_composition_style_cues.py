"""The composition style's own artifacts and depth fields reach the drawing."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from pydantic import ValidationError

from engine.composition import render_composition_svg
from schemas.composition import CompositionGenotype

DOC = json.loads((Path(__file__).parents[2] / "docs" / "gallery"
                  / "03-serpent-on-a-mirror-curve.json").read_text())["genotype"]


def _with(**style) -> dict:
    return DOC | {"style": dict(DOC.get("style", {})) | style}


@pytest.mark.slow
def test_cues_in_the_style_change_the_drawing_deterministically():
    plain = render_composition_svg(DOC)
    hand = render_composition_svg(_with(artifacts={"seed": 3}, depth={}))
    assert hand != plain
    assert render_composition_svg(_with(artifacts={"seed": 3}, depth={})) == hand
    assert render_composition_svg(_with(artifacts={"seed": 4}, depth={})) != hand


def test_cue_limits_are_validated():
    with pytest.raises(ValidationError, match="amplitude"):
        CompositionGenotype.model_validate(_with(artifacts={"amplitude": 5}))
