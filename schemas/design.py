"""The knotwork design genotype: a grid with breaks and a style."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from schemas.grid import GridGenotype
from schemas.style import Style

__all__ = ["DesignGenotype"]


class DesignGenotype(BaseModel):
    """``{"grid": {...}, "style": {...}, "flip": false}``.

    ``flip`` gives the mirror image of the default over/under phase.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    grid: GridGenotype
    style: Style = Field(default_factory=Style)
    flip: bool = False
