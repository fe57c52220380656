"""The guide-curve genotype (kind ``guide-curves``): one document per curve.

A discriminated union on ``"type"``: ``curvature``, ``spline``, ``polyline``,
``mirror``, ``lattice`` and ``spiral``. Every member forbids unknown fields,
accepts only finite numbers within the limits below, and carries the cord
``width`` its guide curve is drawn with. Lengths are in cell units, angles in
degrees (anticlockwise, y up).
"""

from __future__ import annotations

from typing import Annotated, Literal
from uuid import UUID

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    RootModel,
    ValidationInfo,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

from schemas.design import DesignGenotype
from schemas.grid import MAX_GRID_SIZE

__all__ = [
    "MAX_COORDINATE",
    "MAX_CURVATURE",
    "MAX_GUIDE_LENGTH",
    "MAX_LATTICE_VISITS",
    "MAX_SAMPLES",
    "CurvatureGuide",
    "GuideCurveGenotype",
    "LatticeGuide",
    "MirrorGuide",
    "PolylineGuide",
    "SpiralGuide",
    "SplineGuide",
]

#: Most samples or points in one list.
MAX_SAMPLES = 4096
#: Largest width or height of a lattice walk's grid.
MAX_LATTICE_SIZE = 200
#: A lattice walk's steps per cell of its grid, on average.
MAX_LATTICE_VISITS = 16
#: Largest |coordinate|, cell units.
MAX_COORDINATE = 10_000.0
#: Largest |curvature| or |torsion|, 1 / cell unit.
MAX_CURVATURE = 1_000.0
#: Longest curve grown from curvature, cell units.
MAX_GUIDE_LENGTH = 2_000.0

Coord = Annotated[float, Field(ge=-MAX_COORDINATE, le=MAX_COORDINATE, allow_inf_nan=False)]
Curv = Annotated[float, Field(ge=-MAX_CURVATURE, le=MAX_CURVATURE, allow_inf_nan=False)]
Angle = Annotated[float, Field(ge=-3600.0, le=3600.0, allow_inf_nan=False)]
Point2 = tuple[Coord, Coord]
Point = tuple[Coord, Coord] | tuple[Coord, Coord, Coord]
Width = Annotated[float, Field(gt=0.0, le=10.0, allow_inf_nan=False,
                               description="cord width drawn along the curve, cell units")]


class _Guide(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    width: Width = 0.3


class CurvatureGuide(_Guide):
    """Signed curvature samples at equal arc-length spacing over ``length``.

    With ``torsion`` the curve is a space curve (Frenet–Serret); κ must then be
    positive and z is kept as depth.
    """

    type: Literal["curvature"]
    kappa: list[Curv] = Field(min_length=1, max_length=MAX_SAMPLES)
    length: float = Field(ge=0.05, le=MAX_GUIDE_LENGTH, allow_inf_nan=False,
                          description="arc length, cell units (at least 0.05)")
    start: Point2 = (0.0, 0.0)
    heading: Angle = Field(default=0.0, description="initial heading, degrees")
    torsion: list[Curv] | None = Field(default=None, min_length=1, max_length=MAX_SAMPLES)
    closed: bool = False

    @model_validator(mode="after")
    def _space_curve_needs_positive_curvature(self) -> CurvatureGuide:
        if self.torsion is not None and min(self.kappa) <= 0.0:
            raise ValueError("kappa: with torsion (a space curve) every kappa must be > 0")
        return self


class SplineGuide(_Guide):
    """Control points (x, y) or (x, y, z = depth) of a B-spline or a Catmull–Rom spline."""

    type: Literal["spline"]
    points: list[Point] = Field(min_length=2, max_length=MAX_SAMPLES)
    degree: int = Field(default=3, ge=1, le=5)
    closed: bool = False
    method: Literal["bspline", "catmull-rom"] = "bspline"

    @field_validator("points")
    @classmethod
    def _one_dimension(cls, points: list[tuple[float, ...]]) -> list[tuple[float, ...]]:
        if len({len(p) for p in points}) > 1:
            raise ValueError("points must all be (x, y) or all be (x, y, z)")
        return points

    @model_validator(mode="after")
    def _enough_points(self) -> SplineGuide:
        need = self.degree + 1 if self.method == "bspline" else (3 if self.closed else 2)
        if len(self.points) < need:
            raise ValueError(f"points: {self.method} of degree {self.degree} needs at least "
                             f"{need} points, got {len(self.points)}")
        return self


class PolylineGuide(_Guide):
    """Freehand points, smoothed (0 interpolates; 1 may miss by about a point spacing)."""

    type: Literal["polyline"]
    points: list[Point2] = Field(min_length=2, max_length=MAX_SAMPLES)
    smoothing: float = Field(default=0.25, ge=0.0, le=1.0, allow_inf_nan=False)
    closed: bool = False

    @model_validator(mode="after")
    def _enough_points(self) -> PolylineGuide:
        if self.closed and len(self.points) < 3:
            raise ValueError("points: a closed polyline needs at least 3 points")
        return self


class MirrorGuide(_Guide):
    """One cord of a knotwork design, inline (``design``) or stored (``design_id``)."""

    type: Literal["mirror"]
    design: DesignGenotype | None = None
    design_id: UUID | None = None
    cord: int = Field(default=0, ge=0, le=4 * MAX_GRID_SIZE**2)

    @model_validator(mode="after")
    def _exactly_one_source(self) -> MirrorGuide:
        if (self.design is None) == (self.design_id is None):
            raise ValueError("design: give exactly one of design and design_id")
        return self


class LatticeGuide(_Guide):
    """A seeded lattice-gas walk on a ``width`` × ``height`` grid, smoothed.

    The particle walks from cell centre to cell centre; ``start`` is the first
    cell ``(i, j)``, ``0 ≤ i < width``, ``0 ≤ j < height``; default the middle cell.
    """

    type: Literal["lattice"]
    width: int = Field(ge=2, le=MAX_LATTICE_SIZE, description="columns of cells")
    height: int = Field(ge=2, le=MAX_LATTICE_SIZE, description="rows of cells")
    steps: int = Field(
        ge=1, le=MAX_SAMPLES,
        description=f"at most {MAX_LATTICE_VISITS} × width × height: the walk's self-crossings "
        "grow with the square of the visits per cell",
    )
    seed: int = Field(default=0, ge=0, le=2**63 - 1)
    random_moves: float = Field(default=0.2, ge=0.0, le=1.0, allow_inf_nan=False)
    closed: bool = False
    start: tuple[int, int] | None = None
    cord_width: Width = 0.3

    @field_validator("steps")
    @classmethod
    def _steps_fit_the_cells(cls, steps: int, info: ValidationInfo) -> int:
        # A walk crosses itself about 20 × steps² / cells times (measured: 2 × 2 cells,
        # 100 steps, 50 841 crossings; 800 steps, 3.2 million and 1.2 GB), so its steps
        # are bounded by its cells before anything is built.
        width, height = info.data.get("width"), info.data.get("height")
        if width is None or height is None:
            return steps
        limit = MAX_LATTICE_VISITS * width * height
        if steps > limit:
            raise PydanticCustomError(
                "less_than_equal",
                "at most {le} steps ({visits} visits per cell of the {width} × {height} "
                "cells): the walk's self-crossings grow with the square of the visits",
                {"le": limit, "visits": MAX_LATTICE_VISITS, "width": width, "height": height})
        return steps

    @model_validator(mode="after")
    def _start_inside(self) -> LatticeGuide:
        if self.start is not None:
            x, y = self.start
            if not (0 <= x < self.width and 0 <= y < self.height):
                raise ValueError(f"start: {self.start} lies outside the cells 0..{self.width - 1}"
                                 f" × 0..{self.height - 1}")
        return self


class SpiralGuide(_Guide):
    """The golden spiral, or the triple spiral (triskele) of the Book of Kells f. 34r."""

    type: Literal["spiral"]
    form: Literal["golden", "triskele"] = "golden"
    turns: float = Field(default=1.25, gt=0.0, le=8.0, allow_inf_nan=False)
    scale: float = Field(default=9.0, ge=0.5, le=200.0, allow_inf_nan=False)
    center: Point2 = (0.0, 0.0)
    rotation: Angle = Field(default=0.0, description="degrees")


_Member = Annotated[
    CurvatureGuide | SplineGuide | PolylineGuide | MirrorGuide | LatticeGuide | SpiralGuide,
    Field(discriminator="type"),
]


class GuideCurveGenotype(RootModel[_Member]):
    """A guide-curve document: one of the members, chosen by ``"type"``."""

    model_config = ConfigDict(frozen=True)
