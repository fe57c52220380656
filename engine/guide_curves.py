"""Guide curves end to end: genotype → curve → ``/info`` summary and picture.

The facade for the guide-curve kind, as :mod:`engine.knotwork` is for designs:
the curve is built by :func:`engine.adapters.from_schemas.build_guide`, and drawn
as one band interlacing with itself (:mod:`engine.bands`). The renderer and the
intersection finder are imported where they are used.
"""

from __future__ import annotations

from typing import Any

from engine.adapters.from_schemas import build_guide, guide_width
from engine.curves.sampled import SampledCurve
from schemas.guide import GuideCurveGenotype

__all__ = ["GUIDE_COLOUR", "guide_curve", "guide_info", "guide_png", "guide_svg"]

#: The colour of a guide's band: verdigris, as a guide has always been drawn (the
#: first colour of the engine's own palette before its defaults became the documents').
GUIDE_COLOUR = "#3d8a6c"


def guide_curve(guide: GuideCurveGenotype) -> SampledCurve:
    """The curve of a validated guide genotype; raises an engine error when it cannot be
    built. Only that: an open curve may cross itself in a way no alternating
    assignment fits (a tangle) and is still a guide to pose forms on — drawing it as a
    band (:func:`guide_svg`) then names the conflict."""
    return build_guide(guide)


def guide_info(guide: GuideCurveGenotype) -> dict[str, Any]:
    """The ``/info`` summary: type, closed, length, samples, self-crossings, smallest
    radius of curvature (None for a straight curve), depth, width."""
    import numpy as np

    from engine.intersect import find_intersections

    curve = guide_curve(guide)
    kappa = np.abs(curve.kappa)
    return {
        "type": guide.root.type, "closed": bool(curve.closed), "length": float(curve.length),
        "samples": len(curve), "crossings": int(find_intersections([curve]).ids.shape[0]),
        "min_radius": float(1 / kappa.max()) if kappa.max() > 0 else None,
        "depth": curve.depth is not None, "width": guide_width(guide),
    }


def guide_svg(guide: GuideCurveGenotype) -> str:
    """The guide as one band, its self-crossings alternating (an SVG document)."""
    from engine.bands import interlace, interlace_svg
    from engine.render import RenderStyle

    w = guide_width(guide)
    style = RenderStyle(cord_width=w, outline_width=min(0.04, w / 8), gap=min(0.08, w / 4),
                        palette=(GUIDE_COLOUR,))
    return interlace_svg(interlace([guide_curve(guide)]), style)


def guide_png(guide: GuideCurveGenotype, size: int) -> bytes:
    """:func:`guide_svg` as a PNG ``size`` pixels on its longer side."""
    from engine.render import render_png

    return render_png(guide_svg(guide), size)
