"""The composition genotype (kind ``compositions``): elements on one canvas.

``{"elements": [...], "style": {...}, "flip": false}``. Each element is one of

* ``{"type": "design", "design": {...} | "design_id": uuid, "offset": [x, y]}`` — a
  knotwork design, its cords drawn as bands;
* ``{"type": "guide", "guide": {...} | "guide_id": uuid, "offset": [x, y], "width": w}``
  — a guide curve drawn as a band (``width`` defaults to the guide's own);
* ``{"type": "form", "form": {...} | "form_id": uuid, "guide": {...} | "guide_id": uuid,
  "start": 0.0, "end": null, "scale": 1.0, "offset": [x, y]}`` — a form posed on the
  portion ``[start, end]`` of a guide curve (``end`` null: to the curve's end).

Every reference is given exactly once, inline or by id. The service resolves
ids into inline documents before the engine sees them. The crossings of all
elements are solved together; ``flip`` gives the mirror image of the states.
``alternation`` says what happens when they cannot alternate along every strand:
``"strict"`` (the default) refuses the composition with a 422 naming the
elements in conflict; ``"fewest-non-alternating"`` draws it anyway, breaking
alternation at the fewest crossings (``/info`` says how many and where).
"""

from __future__ import annotations

from typing import Annotated, Literal
from uuid import UUID

from pydantic import BaseModel, ConfigDict, Field, model_validator

from schemas import defaults as D
from schemas.design import DesignGenotype
from schemas.form import FormGenotype
from schemas.guide import MAX_COORDINATE, MAX_GUIDE_LENGTH, GuideCurveGenotype
from schemas.style import Artifacts, Colour, Depth

__all__ = [
    "MAX_ELEMENTS",
    "Alternation",
    "CompositionElement",
    "CompositionGenotype",
    "CompositionStyle",
    "DesignElement",
    "FormElement",
    "GuideElement",
]

#: Most elements on one canvas.
MAX_ELEMENTS = 64

#: What to do when the crossings cannot alternate along every strand (see the module
#: docstring): refuse, or draw with the fewest non-alternating crossings.
Alternation = Literal["strict", "fewest-non-alternating"]

Coord = Annotated[float, Field(ge=-MAX_COORDINATE, le=MAX_COORDINATE, allow_inf_nan=False)]
Offset = tuple[Coord, Coord]
ArcLength = Annotated[float, Field(ge=0.0, le=MAX_GUIDE_LENGTH, allow_inf_nan=False)]


def _exactly_one(inline: object, ref: object, name: str) -> None:
    if (inline is None) == (ref is None):
        raise ValueError(f"{name}: give exactly one of {name} and {name}_id")


#: Largest grid (in cells) a composition places: every crossing of every element
#: is solved together, so elements stay smaller than a standalone design may be.
MAX_COMPOSED_CELLS = 48 * 48


class DesignElement(BaseModel):
    """A knotwork design placed at ``offset`` (its grid's origin), cords drawn as bands."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    type: Literal["design"]
    design: DesignGenotype | None = None
    design_id: UUID | None = None
    offset: Offset = (0.0, 0.0)

    @model_validator(mode="after")
    def _one_design(self) -> DesignElement:
        _exactly_one(self.design, self.design_id, "design")
        if self.design is not None:
            g = self.design.grid
            if g.width * g.height > MAX_COMPOSED_CELLS:
                raise ValueError(
                    f"design: a {g.width} × {g.height} grid is too large to compose: "
                    f"at most {MAX_COMPOSED_CELLS} cells (e.g. 48 × 48) per design"
                )
        return self


class GuideElement(BaseModel):
    """A guide curve moved by ``offset``, drawn as a band ``width`` wide."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    type: Literal["guide"]
    guide: GuideCurveGenotype | None = None
    guide_id: UUID | None = None
    offset: Offset = (0.0, 0.0)
    width: float | None = Field(default=None, gt=0.0, le=10.0, allow_inf_nan=False,
                                description="band width, cells; default the guide's width")

    @model_validator(mode="after")
    def _one_guide(self) -> GuideElement:
        _exactly_one(self.guide, self.guide_id, "guide")
        return self


class FormElement(BaseModel):
    """A form posed on ``[start, end]`` of a guide curve (moved by ``offset``)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    type: Literal["form"]
    form: FormGenotype | None = None
    form_id: UUID | None = None
    guide: GuideCurveGenotype | None = None
    guide_id: UUID | None = None
    start: ArcLength = 0.0
    end: ArcLength | None = Field(default=None, description="null: to the guide's end")
    scale: float = Field(default=1.0, gt=0.0, le=100.0, allow_inf_nan=False)
    offset: Offset = (0.0, 0.0)

    @model_validator(mode="after")
    def _references(self) -> FormElement:
        _exactly_one(self.form, self.form_id, "form")
        _exactly_one(self.guide, self.guide_id, "guide")
        if self.end is not None and not self.end > self.start:
            raise ValueError(f"end: {self.end} must be greater than start {self.start}")
        return self


CompositionElement = Annotated[DesignElement | GuideElement | FormElement,
                               Field(discriminator="type")]


class CompositionStyle(BaseModel):
    """How a composition is drawn, in cell units.

    ``filled``: bands in the palette, forms filled with ``paper`` (or the palette,
    ``form_fill``), drawn in two passes (below, then above with a ``background``
    halo ``gap`` wide). ``lines``: pen-plotter line art in ``ink``, strokes only,
    the hidden lines cut.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    output: Literal["filled", "lines"] = "filled"
    background: Colour = D.BACKGROUND
    ink: Colour = D.INK
    paper: Colour = "#efe2c0"
    palette: list[Colour] = Field(default_factory=lambda: list(D.PALETTE), min_length=1,
                                  max_length=16)
    form_fill: Literal["paper", "palette"] = "paper"
    cord_width: float | None = Field(default=None, ge=0.05, le=2.0, allow_inf_nan=False,
                                     description="every band's width; default each element's")
    outline_width: float = Field(default=D.OUTLINE_WIDTH, ge=0.005, le=0.2, allow_inf_nan=False,
                                 description="band edges and form exterior lines")
    interior_width: float = Field(default=D.INTERIOR_WIDTH, ge=0.005, le=0.2, allow_inf_nan=False,
                                  description="form interior lines")
    gap: float = Field(default=D.GAP, ge=0.0, le=0.5, allow_inf_nan=False,
                       description="clear gap around an above element")
    margin: float = Field(default=D.MARGIN, ge=0.0, le=10.0, allow_inf_nan=False)
    artifacts: Artifacts | None = Field(
        default=None, description="hand-drawn noise on bands and forms; off if absent")
    depth: Depth | None = Field(default=None, description="depth cue at crossings; off if absent")


class CompositionGenotype(BaseModel):
    """``{"elements": [...], "style": {...}, "flip": false, "alternation": "strict"}``
    (see the module docstring)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    elements: list[CompositionElement] = Field(min_length=1, max_length=MAX_ELEMENTS)
    style: CompositionStyle = Field(default_factory=CompositionStyle)
    flip: bool = False
    alternation: Alternation = Field(
        default="strict",
        description=(
            "when the crossings have no solution that alternates along every strand (a "
            "tangle): 'strict' refuses the composition (422, naming the elements in "
            "conflict); 'fewest-non-alternating' draws it anyway with the fewest crossings "
            "where a strand's over/under fails to alternate, reported by /info "
            "(non_alternating, non_alternating_sites, non_alternating_minimal). "
            "Compositions that alternate are drawn the same either way."))

