"""Form genotypes: zoomorphs and plants as the seed defines them (§3, Figure 5).

``{"name", "symmetry": {"length": L}, "lines": [...], "segments": [...], "pivots": [...]}``:

* **anatomy** — ``lines``, distance functions d(s) along the symmetry
  (:class:`schemas.sleeve.DistanceLine`), in the form's own units (cells);
* **symmetry** — the skeleton, a straight line of length ``L`` in the
  genotype, bent onto a guide curve when the form is posed; an imported
  drawing keeps the shape its skeleton was drawn with (``points``), on which
  the form's preview poses it, so the drawing comes back as drawn;
* **segmentation** — ``segments`` covering ``[0, L]`` without gaps or overlaps,
  each ``rigid`` (a head, a tail: keeps its length) or ``stretch`` (a body);
* **pivots** — arc length and angle range where parts may turn (stored for later).

Arc length runs from the tail (s = 0) to the head (s = L) in the built-ins,
but nothing depends on that.
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from schemas.sleeve import MAX_LINE_POINTS, MAX_LINES, DistanceLine, ElementName

__all__ = [
    "MAX_FORM_LENGTH",
    "MAX_SYMMETRY_POINTS",
    "SYMMETRY_LENGTH_TOLERANCE",
    "FormGenotype",
    "FormSegment",
    "Pivot",
    "Symmetry",
]

#: Longest symmetry of a form, in cells.
MAX_FORM_LENGTH = 1000.0
#: Most points of a symmetry's drawn shape.
MAX_SYMMETRY_POINTS = MAX_LINE_POINTS
#: How far the drawn shape's length may differ from ``length``, as a share of it.
SYMMETRY_LENGTH_TOLERANCE = 1e-3
_TOL = 1e-6


class Symmetry(BaseModel):
    """The skeleton of a form: its arc length, and the shape it was drawn with (if any)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    length: float = Field(gt=0.0, le=MAX_FORM_LENGTH, description="arc length L of the symmetry")
    points: list[tuple[float, float]] | None = Field(
        default=None, min_length=2, max_length=MAX_SYMMETRY_POINTS,
        description="the symmetry as drawn (an imported form): a polyline (x, y), y up, "
        "from its start at s = 0 to its end at s = L, as long as L; the form's preview "
        "poses the form on it")

    @model_validator(mode="after")
    def _drawn_as_long(self) -> Symmetry:
        if self.points is None:
            return self
        if not all(math.isfinite(v) and abs(v) <= MAX_FORM_LENGTH
                   for p in self.points for v in p):
            raise ValueError(f"points must be finite numbers within ±{MAX_FORM_LENGTH:g}")
        drawn = sum(math.dist(a, b) for a, b in zip(self.points, self.points[1:], strict=False))
        if abs(drawn - self.length) > SYMMETRY_LENGTH_TOLERANCE * self.length:
            raise ValueError(
                f"points draw a symmetry {drawn:g} long, not its length {self.length:g} "
                f"(within {SYMMETRY_LENGTH_TOLERANCE:.1%})")
        return self


class FormSegment(BaseModel):
    """An arc-length interval of the symmetry that keeps its length or may stretch."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    start: float = Field(ge=0.0, le=MAX_FORM_LENGTH)
    end: float = Field(ge=0.0, le=MAX_FORM_LENGTH)
    kind: Literal["rigid", "stretch"]
    name: ElementName | None = None

    @model_validator(mode="after")
    def _ordered(self) -> FormSegment:
        if not self.end > self.start:
            raise ValueError(f"segment end {self.end} must be greater than its start {self.start}")
        return self


class Pivot(BaseModel):
    """Where a part may turn: arc length and angle range in degrees (for later)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    s: float = Field(ge=0.0, le=MAX_FORM_LENGTH)
    min_angle: float = Field(default=0.0, ge=-180.0, le=180.0)
    max_angle: float = Field(default=0.0, ge=-180.0, le=180.0)
    name: ElementName | None = None

    @model_validator(mode="after")
    def _ordered(self) -> Pivot:
        if self.min_angle > self.max_angle:
            raise ValueError(f"min_angle {self.min_angle} exceeds max_angle {self.max_angle}")
        return self


class FormGenotype(BaseModel):
    """A form: anatomy, symmetry, segmentation and pivots (see the module docstring)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: ElementName
    description: str = Field(default="", max_length=500)
    symmetry: Symmetry
    lines: list[DistanceLine] = Field(min_length=1, max_length=MAX_LINES)
    segments: list[FormSegment] = Field(min_length=1, max_length=64)
    pivots: list[Pivot] = Field(default_factory=list, max_length=64)

    @model_validator(mode="after")
    def _consistent(self) -> FormGenotype:
        length = self.symmetry.length
        tol = _TOL * max(1.0, length)
        at = 0.0
        for i, seg in enumerate(self.segments):
            if abs(seg.start - at) > tol:
                what = "a gap" if seg.start > at else "an overlap"
                raise ValueError(
                    f"segments[{i}] starts at {seg.start} but the previous one ends at {at}: "
                    f"{what}; segments must cover [0, {length}] in order"
                )
            at = seg.end
        if abs(at - length) > tol:
            raise ValueError(f"segments end at {at}, not at the symmetry's length {length}")
        for i, line in enumerate(self.lines):
            if min(line.s) < -tol or max(line.s) > length + tol:
                raise ValueError(f"lines[{i}]: s must lie in [0, {length}] (the symmetry)")
            if max(abs(v) for v in line.d) > length:
                raise ValueError(f"lines[{i}]: |d| must be at most the symmetry's length")
        for i, p in enumerate(self.pivots):
            if p.s > length + tol:
                raise ValueError(f"pivots[{i}]: s = {p.s} lies beyond the symmetry's length")
        return self
