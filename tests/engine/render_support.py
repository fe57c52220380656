"""Helpers of the render tests: the default style, crossing scenes, pixels, geometry checks."""

from __future__ import annotations

import io
from collections.abc import Iterable, Iterator
from typing import NamedTuple

import numpy as np

from engine.render import CordInput, RenderStyle
from tests.golden.scenes import crossing_lines_scene, figure_eight_scene, two_circles_scene

#: The palette the synthetic scenes' golden references (tests/golden/references:
#: two-circles, figure-eight) are drawn in — the engine's own default palette when they
#: were recorded, before the engine's defaults became the documents' (schemas.defaults).
GOLDEN_PALETTE = ("#3d8a6c", "#e2b03c", "#c5502e", "#2f5b9a", "#7d4b78")
STYLE = RenderStyle(palette=GOLDEN_PALETTE)
#: No crossings: a free loop's ``crossing_s`` and ``above``.
NONE = (np.array([]), np.array([], dtype=bool))


def pixels(png: bytes) -> np.ndarray:
    """The RGB pixels of a PNG, as signed integers (differences do not wrap)."""
    from PIL import Image

    with Image.open(io.BytesIO(png)) as im:
        return np.asarray(im.convert("RGB"), dtype=np.int16)


def segments_intersect(poly: np.ndarray) -> bool:
    """Whether any two non-adjacent segments of an open polyline cross."""
    a, b = poly[:-1], poly[1:]
    for i in range(len(a)):
        for j in range(i + 2, len(a)):
            d1, d2 = b[i] - a[i], b[j] - a[j]
            den = d1[0] * d2[1] - d1[1] * d2[0]
            if abs(den) < 1e-12:
                continue
            w = a[j] - a[i]
            t = (w[0] * d2[1] - w[1] * d2[0]) / den
            u = (w[0] * d1[1] - w[1] * d1[0]) / den
            if 1e-9 < t < 1 - 1e-9 and 1e-9 < u < 1 - 1e-9:
                return True
    return False


def tail(xy: np.ndarray, reach: float) -> np.ndarray:
    """The first ``reach`` of arc length of a polyline."""
    along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))])
    return xy[along <= reach]


def over_line(cords, j, s_over, reach=1.0, n=8001):
    """Cord ``j``'s centre line within ``reach`` of arc length ``s_over``, densely sampled."""
    return cords[j].curve.point_at(np.linspace(s_over - reach, s_over + reach, n))


def line_distance(line: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Distance of points to a densely sampled polyline (to its segments)."""
    a, d = line[:-1], np.diff(line, axis=0)
    f = np.clip(np.einsum("pij,ij->pi", pts[:, None] - a, d) / np.sum(d * d, axis=1), 0, 1)
    return np.min(np.linalg.norm(pts[:, None] - (a + f[..., None] * d), axis=-1), axis=1)


def pointed_design_cords(
    grid: dict | None = None,
) -> tuple[list[CordInput], RenderStyle]:
    """The cords of a pointed-corner grid design (default: the 2×3 plait)."""
    from engine.knotwork import _render_style, build
    from schemas.design import DesignGenotype

    design = DesignGenotype.model_validate(
        {"grid": grid or {"width": 2, "height": 3}, "style": {"corner": "pointed"}}
    )
    return build(design).render_inputs(), _render_style(design)


def pointed_4x4_scene():
    """Pointed 4×4 with a central break: crossings right beside tips, where the
    over-cord bends tighter than the clearance (a swallowtail in the gap boundary)."""
    breaks = [{"at": at} for at in ([4, 3], [4, 5], [3, 4], [5, 4])]
    cords, style = pointed_design_cords({"width": 4, "height": 4, "breaks": breaks})
    assert style == RenderStyle(corner="pointed", palette=style.palette)  # STYLE's widths
    return cords, (0, 0, 4, 4)


CROSSING_SCENES = {
    "straight": crossing_lines_scene,
    "two-circles": two_circles_scene,
    "figure-eight": figure_eight_scene,
    "pointed-2x3": lambda: (pointed_design_cords()[0], (0, 0, 2, 3)),
    "pointed-4x4": pointed_4x4_scene,
}


class CutEnd(NamedTuple):
    """One end of a run polygon where a cut ended the run."""

    #: The cord the polygon belongs to.
    cord: int
    #: ``(cord, arc length)`` of the strand over the cut; None where the run ends
    #: without one over it.
    over: tuple[int, float] | None
    #: The end's boundary, from the first edge's end to the second's.
    end: np.ndarray
    #: The polygon's two edges, each reversed if need be to start at this end.
    edges: tuple[np.ndarray, np.ndarray]
    #: ``"outline"`` or ``"band"`` (the fill).
    layer: str = "outline"


def cut_ends(per_cord: Iterable[Iterable]) -> Iterator[CutEnd]:
    """Both ends of every run polygon that is not a whole loop (``run_polygons`` output)."""
    for i, polygons in enumerate(per_cord):
        for poly in polygons:
            if poly.state == "loop":
                continue
            left, stop, right, start = poly.parts
            yield CutEnd(i, poly.over[0], stop, (left[::-1], right), poly.layer)
            yield CutEnd(i, poly.over[1], start, (right[::-1], left), poly.layer)
