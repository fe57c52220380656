"""Sleeve genotypes and the distance-function line they share with forms (seed §3).

A *line* of line art is a distance function d(s) sampled at arc-length
positions ``s`` along a symmetry (skeleton): ``{"s": [...], "d": [...],
"exterior": bool}``. An open line (a stroke) has strictly increasing ``s`` and
covers ``[s[0], s[-1]]``; a ``closed`` line (an eye, a nostril) is a loop of
``(s, d)`` points in order, ``s`` need not be monotone. Exterior lines are the
outermost outline of an element, the ones that occlude what passes below.
``corners`` lists the samples where the line turns sharply (the apex of a V):
the line is smooth between them and keeps its angle there.

A sleeve has a single symmetry of unit length: ``s ∈ [0, 1]`` along it and
``d`` across it in units of the cord width (``±½`` are the cord's edges).
"""

from __future__ import annotations

import math
from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field, model_validator

__all__ = [
    "MAX_LINES",
    "MAX_LINE_POINTS",
    "DistanceLine",
    "ElementName",
    "SleeveGenotype",
]

#: Most lines in one sleeve or form.
MAX_LINES = 256
#: Most samples in one line.
MAX_LINE_POINTS = 2048

ElementName = Annotated[
    str, Field(min_length=1, max_length=64, pattern=r"^[A-Za-z0-9][A-Za-z0-9 _.\-]*$")
]


class DistanceLine(BaseModel):
    """One line as a distance function d(s) along a symmetry (see the module docstring)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    s: list[float] = Field(min_length=2, max_length=MAX_LINE_POINTS,
                           description="arc-length positions along the symmetry")
    d: list[float] = Field(min_length=2, max_length=MAX_LINE_POINTS,
                           description="signed distance from the symmetry, left positive")
    exterior: bool = Field(default=False, description="part of the outermost outline")
    closed: bool = Field(default=False, description="a loop (s need not be monotone)")
    name: ElementName | None = None
    corners: list[int] = Field(
        default_factory=list, max_length=MAX_LINE_POINTS,
        description="indices of the samples where the line has a corner (a kink), in "
        "increasing order: interior samples of an open line, any of a closed one")

    @model_validator(mode="after")
    def _well_formed(self) -> DistanceLine:
        if len(self.s) != len(self.d):
            raise ValueError(f"s has {len(self.s)} samples but d has {len(self.d)}")
        if not all(math.isfinite(v) for v in (*self.s, *self.d)):
            raise ValueError("s and d must be finite numbers")
        if self.closed:
            if len(self.s) < 3:
                raise ValueError("a closed line needs at least 3 points")
        elif any(b <= a for a, b in zip(self.s, self.s[1:], strict=False)):
            raise ValueError("s must be strictly increasing along an open line")
        n = len(self.s)
        lo, hi = (0, n - 1) if self.closed else (1, n - 2)
        if any(b <= a for a, b in zip(self.corners, self.corners[1:], strict=False)):
            raise ValueError("corners must be strictly increasing sample indices")
        if self.corners and not (lo <= self.corners[0] and self.corners[-1] <= hi):
            what = "a closed line's samples" if self.closed else "the interior samples"
            raise ValueError(f"corners must be indices of {what}: {lo} … {hi}")
        return self


class SleeveGenotype(BaseModel):
    """``{"name": ..., "lines": [...]}``: line art along one symmetry, s ∈ [0, 1].

    ``d`` is in units of the cord width and at most 2 in size.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: ElementName
    description: str = Field(default="", max_length=500)
    lines: list[DistanceLine] = Field(min_length=1, max_length=MAX_LINES)

    @model_validator(mode="after")
    def _inside_the_sleeve(self) -> SleeveGenotype:
        for i, line in enumerate(self.lines):
            if min(line.s) < -1e-9 or max(line.s) > 1 + 1e-9:
                raise ValueError(f"lines[{i}]: s must lie in [0, 1] (sleeve coordinates)")
            if max(abs(v) for v in line.d) > 2.0:
                raise ValueError(f"lines[{i}]: |d| must be at most 2 cord widths")
        return self
