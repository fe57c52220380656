"""The coarse painter (engine/render/coarse.py) against the polygon renderer, at the
few pixels per cell where it is used: the same crossings on top, the same picture
within antialiasing; and used exactly where it applies."""

from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image, ImageFilter

from engine.knotwork import _bounds, _render_style, _scene, build, render_design_png
from engine.render import scene_png
from engine.render.coarse import MAX_PX_PER_CELL, applies, coarse_png, px_per_cell
from schemas.design import DesignGenotype

#: Largest RMS difference (of 255) between the two pictures blurred by a pixel:
#: what the eye sees at this scale. The two differ by 2–7; the polygon picture
#: shifted by one pixel differs from itself by 17–22.
BLURRED_RMS = 8.0
#: Largest difference (of 255) of any pixel of the two pictures blurred by a pixel.
LOCAL = 40.0


def _design(n: int, **style) -> DesignGenotype:
    breaks = [{"at": [x, y]} for x in range(1, 2 * n) for y in range(1, 2 * n)
              if (x + y) % 2 and (7 * x + 3 * y) % 11 == 0]
    return DesignGenotype.model_validate(
        {"grid": {"width": n, "height": n, "breaks": breaks}, "style": style})


def _pixels(png: bytes, blur: float = 0.0) -> np.ndarray:
    image = Image.open(io.BytesIO(png)).convert("RGB")
    if blur:
        image = image.filter(ImageFilter.GaussianBlur(blur))
    return np.asarray(image).astype(np.float64)


@pytest.mark.parametrize("px_per_cell", [8, MAX_PX_PER_CELL])
@pytest.mark.parametrize("style", [{}, {"cord_width": 0.3, "outline_width": 0.0},
                                   {"gap": 0.02, "outline_width": 0.06},
                                   {"cord_width": 0.2, "gap": 0.1}])
def test_the_coarse_picture_is_the_polygon_picture_at_its_scale(style, px_per_cell) -> None:
    design = _design(24, **style)
    size = int(25 * px_per_cell)  # 25 cells with the margin
    knot = build(design)
    assert applies(_render_style(design), _bounds(design), size)
    coarse = render_design_png(design, size, knot)
    polygons = scene_png(_scene(design, knot), size)
    a, b = _pixels(coarse, 1.0), _pixels(polygons, 1.0)
    assert a.shape == b.shape
    assert np.sqrt(np.mean((a - b) ** 2)) < BLURRED_RMS
    shifted = np.roll(b, 1, axis=1)
    assert np.sqrt(np.mean((shifted - b) ** 2)) > 2 * BLURRED_RMS  # the measure can fail


@pytest.mark.parametrize("share", [0.1, 0.3])
def test_nowhere_does_the_coarse_picture_differ_more_than_antialiasing(share: float) -> None:
    # Random breaks (seeded): tight loops beside crossings, where the straight halo
    # is the coarsest approximation. Blurred by a pixel, no pixel differs by more
    # than LOCAL (measured: up to 23).
    rng = np.random.default_rng(5)
    n = 16
    sites = [(x, y) for x in range(1, 2 * n) for y in range(1, 2 * n) if (x + y) % 2]
    chosen = rng.choice(len(sites), int(share * len(sites)), replace=False)
    design = DesignGenotype.model_validate({"grid": {"width": n, "height": n, "breaks": [
        {"at": list(sites[i])} for i in chosen.tolist()]}})
    knot = build(design)
    size = int(17 * MAX_PX_PER_CELL)
    a = _pixels(render_design_png(design, size, knot), 1.0)
    b = _pixels(scene_png(_scene(design, knot), size), 1.0)
    assert np.abs(a - b).max() < LOCAL


def test_every_crossing_shows_its_over_cord() -> None:
    # At 8 px per cell the centre pixel of a crossing is the over-band's fill.
    design = _design(12)
    style, bounds, size = _render_style(design), _bounds(design), 104
    knot = build(design)
    cords = knot.render_inputs()
    pixels = _pixels(coarse_png(cords, style, bounds, size))
    scale = size / (bounds[2] + 2 * style.margin)
    checked = 0
    for i, cord in enumerate(cords):
        colour = np.array([int(style.colour_of(i)[k:k + 2], 16) for k in (1, 3, 5)])
        for s in cord.crossing_s[cord.above]:
            x, y = cord.curve.point_at(np.array([s]))[0]
            px = int((x + style.margin) * scale)
            py = int((bounds[3] - y + style.margin) * scale)
            assert np.abs(pixels[py, px] - colour).max() < 40, (i, x, y)
            checked += 1
    assert checked == knot.trace.crossing_count


@pytest.mark.parametrize("style", [{"corner": "pointed"}, {"depth": {}},
                                   {"artifacts": {"seed": 3}}])
def test_styles_that_vary_the_band_keep_the_polygons(style) -> None:
    design = _design(24, **style)
    assert not applies(_render_style(design), _bounds(design), 200)
    assert render_design_png(design, 200) == scene_png(_scene(design, None), 200)


def test_more_pixels_per_cell_keep_the_polygons() -> None:
    design = _design(6)
    size = 120  # 7 cells: 17 pixels per cell
    assert px_per_cell(_bounds(design), 0.5, size) > MAX_PX_PER_CELL
    assert render_design_png(design, size) == scene_png(_scene(design, None), size)


def test_the_coarse_picture_is_deterministic() -> None:
    design = _design(30)
    assert render_design_png(design, 240) == render_design_png(design, 240)
