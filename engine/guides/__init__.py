"""Guide curves (seed §4 step 2; docs/DESIGN.md §3): every kind of genotype → one SampledCurve.

One module per concept: ``resample`` (arc-length resampling), ``curvature``
(plane curves from κ, space curves by Frenet–Serret), ``spline`` (B-spline,
centripetal Catmull–Rom), ``polyline`` (smoothed freehand points), ``lattice``
(lattice-gas walks with random moves), ``spiral`` (golden spiral, triskele),
``mirror`` (a cord of a knotwork design). A guide-curve genotype becomes its curve in
:func:`engine.guide_curves.build_guide`, the dispatcher over these builders.
"""

from engine.guides.curvature import (
    FrenetCurve,
    frenet_serret,
    plane_from_curvature,
    sample_function,
    space_from_curvature,
)
from engine.guides.lattice import LatticeWalk, lattice_curve, lattice_walk
from engine.guides.mirror import mirror_curve
from engine.guides.polyline import smooth_polyline
from engine.guides.resample import (
    DEFAULT_SPACING,
    ParametricCurve,
    dedupe,
    resample_parametric,
    resample_points,
)
from engine.guides.spiral import GOLDEN_B, PHI, golden_spiral, triskele
from engine.guides.spline import (
    bspline_curve,
    catmull_rom_curve,
    catmull_rom_spline,
    uniform_bspline,
)

__all__ = [
    "DEFAULT_SPACING",
    "GOLDEN_B",
    "PHI",
    "FrenetCurve",
    "LatticeWalk",
    "ParametricCurve",
    "bspline_curve",
    "catmull_rom_curve",
    "catmull_rom_spline",
    "dedupe",
    "frenet_serret",
    "golden_spiral",
    "lattice_curve",
    "lattice_walk",
    "mirror_curve",
    "plane_from_curvature",
    "resample_parametric",
    "resample_points",
    "sample_function",
    "smooth_polyline",
    "space_from_curvature",
    "triskele",
    "uniform_bspline",
]
