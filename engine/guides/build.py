"""``build_guide``: any guide-curve genotype → one :class:`SampledCurve`."""

from __future__ import annotations

import math
from collections.abc import Callable
from uuid import UUID

import numpy as np

from engine.curves.sampled import SampledCurve
from engine.errors import GeometryError
from engine.guides.curvature import plane_from_curvature, space_from_curvature
from engine.guides.lattice import lattice_curve
from engine.guides.mirror import mirror_curve
from engine.guides.polyline import smooth_polyline
from engine.guides.resample import DEFAULT_SPACING
from engine.guides.spiral import golden_spiral, triskele
from engine.guides.spline import bspline_curve, catmull_rom_curve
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

__all__ = ["DesignResolver", "build_guide"]

#: Looks up a stored design by id (the service supplies one for ``design_id``).
DesignResolver = Callable[[UUID], DesignGenotype]


def build_guide(
    genotype: GuideCurveGenotype | object,
    *,
    spacing: float = DEFAULT_SPACING,
    resolve: DesignResolver | None = None,
) -> SampledCurve:
    """The guide curve of a validated genotype, sampled by arc length at ≤ ``spacing``.

    Args:
        genotype: a :class:`schemas.guide.GuideCurveGenotype` or one of its members.
        spacing: largest arc-length spacing (mirror curves keep the assembly's own).
        resolve: resolves ``design_id`` of a mirror guide.

    Raises:
        GeometryError: when the curve cannot be built (see each builder).
    """
    g = genotype.root if isinstance(genotype, GuideCurveGenotype) else genotype
    if isinstance(g, CurvatureGuide):
        heading = math.radians(g.heading)
        if g.torsion is not None:
            return space_from_curvature(g.kappa, g.torsion, g.length, start=g.start,
                                        heading=heading, closed=g.closed, spacing=spacing)
        return plane_from_curvature(g.kappa, g.length, start=g.start, heading=heading,
                                    closed=g.closed, spacing=spacing)
    if isinstance(g, SplineGuide):
        pts = np.array([tuple(p) for p in g.points], dtype=np.float64)
        if g.method == "catmull-rom":
            return catmull_rom_curve(pts, closed=g.closed, spacing=spacing)
        return bspline_curve(pts, g.degree, closed=g.closed, spacing=spacing)
    if isinstance(g, PolylineGuide):
        pts = np.array([tuple(p) for p in g.points], dtype=np.float64)
        return smooth_polyline(pts, g.smoothing, closed=g.closed, spacing=spacing)
    if isinstance(g, MirrorGuide):
        design = g.design
        if design is None:
            if resolve is None:
                raise GeometryError("design_id: a referenced design must be resolved first")
            assert g.design_id is not None  # MirrorGuide holds exactly one of the two
            design = resolve(g.design_id)
        return mirror_curve(design, g.cord)
    if isinstance(g, LatticeGuide):
        return lattice_curve(g.width, g.height, g.steps, g.seed, random_moves=g.random_moves,
                             closed=g.closed, start=g.start, spacing=spacing)
    if isinstance(g, SpiralGuide):
        fn = golden_spiral if g.form == "golden" else triskele
        return fn(g.turns, g.scale, center=g.center, rotation=math.radians(g.rotation),
                  spacing=spacing)
    raise GeometryError(f"unknown guide curve genotype {type(g).__name__}")
