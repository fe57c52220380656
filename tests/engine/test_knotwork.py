"""Knotwork designs end to end: golden pictures of reference knots, determinism."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from engine.knotwork import build, render_design_png, render_design_svg
from schemas.design import DesignGenotype
from tests.golden.compare import assert_png_matches, assert_svg_matches

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
#: Reference knots: a plait (one cord, 7_4), a knot with breaks, pointed corners.
REFERENCES = ["plait-2x3", "knot-6x4", "pointed-4x4"]


def _design(name: str, **changes) -> DesignGenotype:
    doc = json.loads((EXAMPLES / f"{name}.json").read_text())
    doc.update(changes)
    return DesignGenotype.model_validate(doc)


@pytest.mark.golden
@pytest.mark.parametrize("name", REFERENCES)
def test_reference_knot_svg(name: str) -> None:
    assert_svg_matches(f"example-{name}", render_design_svg(_design(name)))


@pytest.mark.golden
@pytest.mark.parametrize("name", REFERENCES)
def test_reference_knot_png(name: str) -> None:
    assert_png_matches(f"example-{name}", render_design_png(_design(name), 320))


def test_same_design_same_bytes_in_pairs() -> None:
    design = _design("knot-6x4")
    assert render_design_svg(design) == render_design_svg(design)
    assert render_design_png(design, 200) == render_design_png(design, 200)
    # and a different design (the mirror-image phase) gives different bytes
    assert render_design_svg(_design("knot-6x4", flip=True)) != render_design_svg(design)


def test_info_matches_the_trace() -> None:
    info = build(_design("border-2x20")).info()
    assert info["cords"] == 1 and info["free_loops"] == 0 and info["open"] == 0
    assert sum(info["lengths"]) == 4 * 2 * 20
    assert info["crossings"] == 2 * 2 * 20 - 2 - 20 - info["breaks"]
    assert len(info["pd"]) == info["crossings"]
