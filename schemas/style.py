"""How a knotwork design is drawn: cord, gaps, outline, corners, colours."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, JsonValue, ValidationInfo, model_validator

from schemas import defaults as D

__all__ = ["GAP_WEIGHT", "MAX_CORNER_SUM", "MAX_PASSING_SUM", "STORED", "STYLE_RULES",
           "Artifacts",
           "Colour", "Depth", "SleeveName", "Sleeves", "Style"]

#: A colour as ``#rrggbb``; nothing else reaches the SVG.
Colour = Annotated[str, Field(pattern=r"^#[0-9a-fA-F]{6}$", examples=["#2f6f4f"])]


class Artifacts(BaseModel):
    """Hand-drawn noise (docs/DESIGN.md §4): variation of the cord width arriving at
    exponentially distributed arc-length intervals, Brownian-bridge walks between
    arrivals, looped noise functions; plus a small jitter of the line position."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    amplitude: float = Field(
        default=D.AMPLITUDE, ge=0.0, le=0.1, description="typical width variation, cells"
    )
    rate: float = Field(default=D.RATE, ge=0.0, le=20.0, description="arrivals per cell")
    loop_length: float = Field(
        default=D.LOOP_LENGTH, ge=0.5, le=20.0,
        description="length of the looped noise function, cells"
    )
    jitter: float = Field(
        default=D.JITTER, ge=0.0, le=0.05, description="typical displacement of the line, cells"
    )
    seed: int = Field(default=D.NOISE_SEED, ge=0, le=2**63 - 1, description="seed of the noise")


class Depth(BaseModel):
    """Depth cue (docs/DESIGN.md §4): the width eased to ``above_scale`` where a cord goes
    over and ``below_scale`` where it goes under, from ``reach`` before each crossing;
    the outline up to ``1 + line_weight`` times thicker on the above strand."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    reach: float = Field(default=D.REACH, gt=0.0, le=1.0, description="cells before a crossing")
    above_scale: float = Field(default=D.ABOVE_SCALE, ge=0.5, le=1.5)
    below_scale: float = Field(default=D.BELOW_SCALE, ge=0.5, le=1.5)
    line_weight: float = Field(default=D.LINE_WEIGHT, ge=0.0, le=1.0)


#: The built-in sleeves (``engine/elements/data``), by name.
SleeveName = Literal["plain-cord", "chevron-left", "chevron-right", "double-line"]


class Sleeves(BaseModel):
    """Sleeves along the cords (issue 4): each cell segment of a cord gets the sleeve
    named for the turn the cord takes there; the sleeves' interior lines are stroked
    ``interior_width`` wide in the outline colour (their exterior lines are the edges)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    straight: SleeveName = D.SLEEVE_STRAIGHT
    left: SleeveName = D.SLEEVE_LEFT
    right: SleeveName = D.SLEEVE_RIGHT
    interior_width: float = Field(default=D.INTERIOR_WIDTH, ge=0.012, le=0.06,
                                  description="stroke width of the interior lines, cells")


#: 2·cord_width + outline_width + gap at most this: a cord turning round a grid corner
#: keeps (w + outline + gap)/2 from both mirror lines; its radius there, 1/2 minus
#: that, must stay at least w/2 or the inner edge folds (so 2w + outline + gap ≤ 1,
#: with a little room for the easing into the corner).
MAX_CORNER_SUM = 0.92
#: cord_width + outline_width + GAP_WEIGHT·gap at most MAX_PASSING_SUM: cords that
#: bend past each other beside a break (an S-bend) keep the gap between their
#: outlines. Measured, not derived: tests/engine/visual_quality.py on random layouts
#: finds overlapping outlines just past this line (w 0.42 with gap 0.04, w 0.40 with
#: 0.06, w 0.38 with 0.08, all with outline 0.04) and none within it
#: (tests/engine/test_style_rules.py keeps the measurement).
GAP_WEIGHT = 1.1
MAX_PASSING_SUM = 0.5

#: Validation context for a document read back from the store: the style's
#: cross-field rules, which may have tightened since it was stored, are not applied.
STORED = {"stored": True}

#: The cross-field rules, as the JSON schema publishes them (``x-constraints``).
STYLE_RULES: list[JsonValue] = [
    {"rule": f"2*cord_width + outline_width + gap <= {MAX_CORNER_SUM}",
     "why": "a cord turning round a grid corner keeps its inner edge from folding"},
    {"rule": f"cord_width + outline_width + {GAP_WEIGHT}*gap <= {MAX_PASSING_SUM}",
     "why": "cords bending past each other beside a break keep the gap between them"},
]


class Style(BaseModel):
    """Drawing parameters, in cell units unless stated.

    The cord is ``cord_width`` wide with an ``outline_width`` edge line; where it
    passes under another cord it stops ``gap`` short of the other's outline, and
    at breaks and the border it keeps the same gap from the cord on the other
    side. Corners at mirrors are ``rounded`` or ``pointed`` (Bain's sharp tips).
    """

    model_config = ConfigDict(extra="forbid", frozen=True,
                              json_schema_extra={"x-constraints": STYLE_RULES})

    cord_width: float = Field(default=D.CORD_WIDTH, ge=0.05, le=0.45)
    outline_width: float = Field(default=D.OUTLINE_WIDTH, ge=0.0, le=0.1)
    gap: float = Field(default=D.GAP, ge=0.0, le=0.2)
    corner: Literal["rounded", "pointed"] = D.CORNER
    palette: list[Colour] = Field(default_factory=lambda: list(D.PALETTE), min_length=1,
                                  max_length=16)
    outline: Colour = D.INK
    background: Colour = D.BACKGROUND
    margin: float = Field(default=D.MARGIN, ge=0.0, le=5.0, description="cells around the grid")
    artifacts: Artifacts | None = Field(default=None, description="hand-drawn noise; off if absent")
    depth: Depth | None = Field(default=None, description="depth cue at crossings; off if absent")
    sleeves: Sleeves | None = Field(
        default=None, description="sleeves per cell segment; off if absent"
    )

    @model_validator(mode="after")
    def _bands_fit_the_grid(self, info: ValidationInfo) -> Style:
        # Both rules are published in the JSON schema (x-constraints below) so that
        # clients can check a style before sending it. A document read back from the
        # store (context STORED) is not held to them: it may predate one.
        if info.context is not None and info.context.get("stored"):
            return self
        corner = 2 * self.cord_width + self.outline_width + self.gap
        if corner > MAX_CORNER_SUM + 1e-9:
            raise ValueError(
                f"cord_width {self.cord_width}, outline_width {self.outline_width} and gap "
                f"{self.gap} are too wide for the cells: 2·cord_width + outline_width + gap "
                f"= {corner:.3f} must be at most {MAX_CORNER_SUM}"
            )
        passing = self.cord_width + self.outline_width + GAP_WEIGHT * self.gap
        if passing > MAX_PASSING_SUM + 1e-9:
            raise ValueError(
                f"cord_width {self.cord_width}, outline_width {self.outline_width} and gap "
                f"{self.gap} leave no gap between cords passing beside a break: "
                f"cord_width + outline_width + {GAP_WEIGHT}·gap = {passing:.3f} must be at "
                f"most {MAX_PASSING_SUM}"
            )
        return self
