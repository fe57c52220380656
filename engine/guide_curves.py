"""Guide curves end to end: genotype → curve → ``/info`` summary and picture.

The facade for the guide-curve kind, as :mod:`engine.knotwork` is for designs:
:func:`build_guide` dispatches a genotype to its builder in :mod:`engine.guides`
(a mirror guide's design traced by :func:`engine.knotwork.build`), and the curve is
drawn as one band interlacing with itself (:mod:`engine.bands`). The builders, the
renderer and the intersection finder are imported where they are used.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any
from uuid import UUID

from engine.adapters.from_schemas import guide_width
from engine.curves.sampled import SampledCurve
from engine.errors import GeometryError
from schemas.design import DesignGenotype
from schemas.guide import (
    CurvatureGuide,
    GuideCurveGenotype,
    LatticeGuide,
    MirrorGuide,
    PolylineGuide,
    SpiralGuide,
    SplineGuide,
)

__all__ = ["GUIDE_COLOUR", "DesignResolver", "GuideMember", "build_guide", "guide_curve",
           "guide_info", "guide_png", "guide_svg"]

#: One member of the guide-curve union (what ``GuideCurveGenotype.root`` holds).
GuideMember = (CurvatureGuide | SplineGuide | PolylineGuide | MirrorGuide | LatticeGuide
               | SpiralGuide)
#: Looks up a stored design by id (the service supplies one for ``design_id``).
DesignResolver = Callable[[UUID], DesignGenotype]

#: The colour of a guide's band: verdigris, as a guide has always been drawn (the
#: first colour of the engine's own palette before its defaults became the documents').
GUIDE_COLOUR = "#3d8a6c"


def build_guide(
    genotype: GuideCurveGenotype | GuideMember,
    *,
    spacing: float | None = None,
    resolve: DesignResolver | None = None,
) -> SampledCurve:
    """The guide curve of a validated genotype, sampled by arc length at ≤ ``spacing``.

    Args:
        genotype: a :class:`schemas.guide.GuideCurveGenotype` or one of its members.
        spacing: largest arc-length spacing (default
            :data:`engine.guides.resample.DEFAULT_SPACING`; mirror curves keep the
            assembly's own).
        resolve: resolves ``design_id`` of a mirror guide.

    Raises:
        GeometryError: when the curve cannot be built (see each builder).
    """
    from engine.guides.resample import DEFAULT_SPACING

    g = genotype.root if isinstance(genotype, GuideCurveGenotype) else genotype
    builder = _BUILDERS.get(type(g))
    if builder is None:
        raise GeometryError(f"unknown guide curve genotype {type(g).__name__}")
    return builder(g, DEFAULT_SPACING if spacing is None else spacing, resolve)


# One builder per member of the union: (member, spacing, resolve) → curve. Each imports
# its module of engine.guides where it runs.


def _curvature(g: CurvatureGuide, spacing: float, resolve: DesignResolver | None
               ) -> SampledCurve:
    from engine.guides.curvature import plane_from_curvature, space_from_curvature

    heading = math.radians(g.heading)
    if g.torsion is not None:
        return space_from_curvature(g.kappa, g.torsion, g.length, start=g.start,
                                    heading=heading, closed=g.closed, spacing=spacing)
    return plane_from_curvature(g.kappa, g.length, start=g.start, heading=heading,
                                closed=g.closed, spacing=spacing)


def _spline(g: SplineGuide, spacing: float, resolve: DesignResolver | None) -> SampledCurve:
    import numpy as np

    from engine.guides.spline import bspline_curve, catmull_rom_curve

    pts = np.array([tuple(p) for p in g.points], dtype=np.float64)
    if g.method == "catmull-rom":
        return catmull_rom_curve(pts, closed=g.closed, spacing=spacing)
    return bspline_curve(pts, g.degree, closed=g.closed, spacing=spacing)


def _polyline(g: PolylineGuide, spacing: float, resolve: DesignResolver | None
              ) -> SampledCurve:
    import numpy as np

    from engine.guides.polyline import smooth_polyline

    pts = np.array([tuple(p) for p in g.points], dtype=np.float64)
    return smooth_polyline(pts, g.smoothing, closed=g.closed, spacing=spacing)


def _mirror(g: MirrorGuide, spacing: float, resolve: DesignResolver | None) -> SampledCurve:
    from engine.guides.mirror import mirror_curve
    from engine.knotwork import build

    design = g.design
    if design is None:
        if resolve is None or g.design_id is None:
            raise GeometryError("design_id: a referenced design must be resolved first")
        design = resolve(g.design_id)
    return mirror_curve(build(design), g.cord)  # at the assembly's own spacing


def _lattice(g: LatticeGuide, spacing: float, resolve: DesignResolver | None) -> SampledCurve:
    from engine.guides.lattice import lattice_curve

    return lattice_curve(g.width, g.height, g.steps, g.seed, random_moves=g.random_moves,
                         closed=g.closed, start=g.start, spacing=spacing)


def _spiral(g: SpiralGuide, spacing: float, resolve: DesignResolver | None) -> SampledCurve:
    from engine.guides.spiral import golden_spiral, triskele

    fn = golden_spiral if g.form == "golden" else triskele
    return fn(g.turns, g.scale, center=g.center, rotation=math.radians(g.rotation),
              spacing=spacing)


_BUILDERS: dict[type, Callable[[Any, float, DesignResolver | None], SampledCurve]] = {
    CurvatureGuide: _curvature, SplineGuide: _spline, PolylineGuide: _polyline,
    MirrorGuide: _mirror, LatticeGuide: _lattice, SpiralGuide: _spiral,
}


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
