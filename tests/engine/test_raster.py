"""The PNG painted straight from a scene agrees with cairosvg's rasterisation of the
SVG written from the same scene; ``size`` is the picture's longer side."""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from PIL import Image

from engine.errors import CelticError
from engine.knotwork import _scene, render_design_png, render_design_svg
from engine.render import MAX_PNG_SIDE, pixel_size, render_png, scene_png
from schemas.design import DesignGenotype

ROOT = Path(__file__).resolve().parents[2]

DESIGNS = {
    "panel-12x12": json.loads((ROOT / "examples" / "panel-12x12.json").read_text()),
    # annuli (even-odd fill): a closed cord that is never below
    "plait-1x1": {"grid": {"width": 1, "height": 1}},
    "pointed-4x4": {"grid": {"width": 4, "height": 4, "breaks": [
        {"at": [4, 3]}, {"at": [4, 5]}, {"at": [3, 4]}, {"at": [5, 4]}]},
        "style": {"corner": "pointed", "palette": ["#2c4f8a", "#d9a521"]}},
    # strokes: the sleeve's interior lines, round caps and joins
    "border-2x20-sleeves": json.loads(
        (ROOT / "tests" / "defects" / "06-border-2x20-chevrons.json").read_text()),
    "depth-4x6": {"grid": {"width": 4, "height": 6}, "style": {"depth": {}}},
    "hand-drawn-5x3": {"grid": {"width": 5, "height": 3},
                       "style": {"artifacts": {"seed": 3}}},
}


def _pixels(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGBA"), dtype=np.int16)


@pytest.mark.parametrize("name", sorted(DESIGNS))
@pytest.mark.parametrize("size", [97, 256])
def test_the_direct_png_is_the_rasterised_svg(name: str, size: int) -> None:
    # The scene painted (the panel at 97 px, 7.5 px per cell, is a case where the
    # service strokes the coarse picture instead: tests/engine/test_coarse.py).
    design = DesignGenotype.model_validate(DESIGNS[name])
    direct = _pixels(scene_png(_scene(design, None), size))
    via_svg = _pixels(render_png(render_design_svg(design), size))
    assert direct.shape == via_svg.shape
    difference = np.abs(direct - via_svg)
    # Both are cairo filling the same rounded polygons: at most antialiasing noise.
    assert difference.max() <= 8 and difference.mean() <= 0.05, (difference.max(),
                                                                difference.mean())


def test_size_is_the_longer_side() -> None:
    # Once: size=1000 on the 2 × 20 border made a 1000 × 7000 PNG, past the limit.
    border = DesignGenotype.model_validate({"grid": {"width": 2, "height": 20}})
    for png in (render_design_png(border, 1000), render_png(render_design_svg(border), 1000)):
        width, height = Image.open(io.BytesIO(png)).size
        assert height == 1000 and width == round(1000 * 3 / 21)
    wide = DesignGenotype.model_validate({"grid": {"width": 20, "height": 2}})
    assert Image.open(io.BytesIO(render_design_png(wide, 640))).size == (640, round(640 * 3 / 21))


@given(st.floats(1e-3, 1e3), st.floats(1e-3, 1e3), st.integers(1, MAX_PNG_SIDE))
def test_pixel_size_keeps_the_aspect_within_the_limit(w: float, h: float, size: int) -> None:
    pw, ph = pixel_size(w, h, size)
    assert max(pw, ph) == size and 1 <= min(pw, ph) <= size
    # The shorter side is the aspect rounded, or the one pixel every picture has.
    short = size * min(w, h) / max(w, h)
    assert abs(min(pw, ph) - short) <= 0.5 or min(pw, ph) == 1


@pytest.mark.parametrize("size", [0, MAX_PNG_SIDE + 1, 2.5, True, "64"])
def test_a_size_out_of_range_is_refused_with_the_limit(size: object) -> None:
    design = DesignGenotype.model_validate({"grid": {"width": 2, "height": 2}})
    with pytest.raises(CelticError, match=str(MAX_PNG_SIDE)):
        render_design_png(design, size)  # type: ignore[arg-type]
