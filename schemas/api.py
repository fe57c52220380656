"""The API payloads: one generic family of resource documents, specialised per kind.

Every stored kind (designs today; guide curves, sleeves, forms, compositions
later) has the same five shapes, after the full-stack-fastapi-template habit:

* ``<Kind>Create`` — the body of ``POST`` and ``PUT``: ``{name, tags, genotype}``;
* ``<Kind>Patch`` — the body of ``PATCH``, a JSON merge patch (RFC 7396) of it;
* ``<Kind>Public`` — the stored document: the above plus ``id``, ``kind``,
  ``created_at``, ``updated_at`` and ``version``;
* ``<Kind>sPublic`` — a page ``{data, count, next}``;
* ``<Kind>Render`` — the body of ``POST /v1/render``: ``{kind, genotype}``.

A new kind subclasses the generic bases with its genotype model; nothing else
is copied. Limits live on the fields, so bad input is a 422 naming the field.
"""

from __future__ import annotations

from datetime import datetime
from typing import Annotated, Any, Generic, Literal, TypeVar
from uuid import UUID

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, StringConstraints

from schemas.composition import Alternation, CompositionGenotype
from schemas.design import DesignGenotype
from schemas.form import FormGenotype
from schemas.guide import GuideCurveGenotype
from schemas.jobs import Lineage
from schemas.page import Page
from schemas.sleeve import SleeveGenotype

__all__ = [
    "MAX_NAME_LENGTH",
    "MAX_PAGE_SIZE",
    "MAX_TAGS",
    "MAX_TAG_LENGTH",
    "CompositionCreate",
    "CompositionInfo",
    "CompositionPatch",
    "CompositionPublic",
    "CompositionRender",
    "CompositionsPublic",
    "DesignCreate",
    "DesignInfo",
    "DesignPatch",
    "DesignPublic",
    "DesignRender",
    "DesignsPublic",
    "ElementInfo",
    "FieldProblem",
    "FormCreate",
    "FormPatch",
    "FormPublic",
    "FormRender",
    "FormsPublic",
    "GuideCurveCreate",
    "GuideCurveInfo",
    "GuideCurvePatch",
    "GuideCurvePublic",
    "GuideCurveRender",
    "GuideCurvesPublic",
    "Health",
    "Name",
    "Problem",
    "ResourceCreate",
    "ResourcePage",
    "ResourcePatch",
    "ResourcePublic",
    "SleeveCreate",
    "SleevePatch",
    "SleevePublic",
    "SleeveRender",
    "SleevesPublic",
    "Tag",
]

MAX_NAME_LENGTH = 200
MAX_TAG_LENGTH = 64
MAX_TAGS = 32
MAX_PAGE_SIZE = 100

G = TypeVar("G", bound=BaseModel)
P = TypeVar("P", bound=BaseModel)

# No control characters (NUL cannot be stored by PostgreSQL, the rest have no place in a label).
_PRINTABLE = r"^[^\x00-\x1f\x7f]*$"

Name = Annotated[
    str,
    StringConstraints(min_length=1, max_length=MAX_NAME_LENGTH, pattern=_PRINTABLE),
    Field(description=f"a label, 1 to {MAX_NAME_LENGTH} characters",
          examples=["Lindisfarne panel"]),
]
Tag = Annotated[
    str,
    StringConstraints(min_length=1, max_length=MAX_TAG_LENGTH, pattern=_PRINTABLE),
    Field(description=f"1 to {MAX_TAG_LENGTH} characters", examples=["panel"]),
]
Tags = Annotated[
    list[Tag],
    AfterValidator(lambda tags: sorted(set(tags))),
    Field(
        max_length=MAX_TAGS,
        description=f"at most {MAX_TAGS} tags; a set: duplicates are dropped, stored sorted",
    ),
]


#: An (x, y) point as a two-number array. Written as a list, not a tuple, so its JSON
#: schema is ``items`` with a length, which every OpenAPI 3.1 tool reads (a tuple's
#: ``prefixItems`` at the top of a response property broke schemathesis's check).
CanvasPoint = Annotated[list[float], Field(min_length=2, max_length=2)]

class ResourceCreate(BaseModel, Generic[G]):
    """A genotype with its label and tags, as sent by a client."""

    model_config = ConfigDict(extra="forbid")

    name: Name
    tags: Tags = Field(default_factory=list)
    genotype: G


class ResourcePatch(BaseModel):
    """A JSON merge patch (RFC 7396) of ``{name, tags, genotype}``.

    Members left out are kept; ``null`` removes one (so a ``null`` name is refused
    and ``null`` tags clear them); ``genotype`` is merged member by member into the
    stored genotype and the result is validated again as a whole.
    """

    model_config = ConfigDict(extra="forbid")

    name: Name | None = None
    tags: Tags | None = None
    genotype: dict[str, Any] | None = Field(
        default=None, description="merged into the stored genotype (RFC 7396)"
    )


class ResourcePublic(ResourceCreate[G], Generic[G]):
    """A stored document; ``version`` is its ETag (``"<version>"``)."""

    model_config = ConfigDict(extra="forbid")

    id: UUID
    kind: str
    created_at: datetime
    updated_at: datetime
    version: int = Field(ge=1, description="starts at 1, +1 on every update; the ETag")
    builtin: bool = Field(
        default=False, description="shipped with the service: read-only, copy it to change it"
    )
    job_id: UUID | None = Field(default=None, description="the evolution job that bred it")
    generation: int | None = Field(default=None, ge=0, description="its generation in that job")
    fitness: float | None = Field(default=None, description="0..1, higher is better")
    lineage: Lineage | None = Field(default=None, description="parents, operator, scores")


class ResourcePage(Page[P], Generic[P]):
    """One page of a listing of documents, newest first."""


class FieldProblem(BaseModel):
    """One invalid field: where it is, what is wrong, and the limit it broke."""

    model_config = ConfigDict(populate_by_name=True, serialize_by_alias=True)

    field: str = Field(
        examples=["/genotype/grid/width", "size"],
        description="a JSON pointer (RFC 6901) into the request body, \"\" for the whole "
        "body; with `in`, the name of a query parameter, header or path parameter",
    )
    where: Literal["query", "header", "path", "settings"] | None = Field(
        default=None, alias="in",
        description="absent for the body; `settings` names a limit of the server",
    )
    message: str
    limit: int | float | str | None = None
    element: int | None = Field(
        default=None, ge=0, description="a composition's conflict: the element's index")
    sites: list[tuple[float, float]] | None = Field(
        default=None, description="a composition's conflict: the (x, y) of the element's "
        "crossings that cannot alternate; an overlap nothing can draw (a head on a head, "
        "a form on itself): where it is")
    arc_length: list[tuple[float, float]] | None = Field(
        default=None, description="a form too wide for its guide: the arc lengths of the "
        "guide (from its start) where it turns tighter than the form is wide")
    radius: float | None = Field(
        default=None, ge=0.0, description="a form too wide for its guide: the guide's "
        "radius of curvature at the tightest place (also the `limit`)")
    half_width: float | None = Field(
        default=None, ge=0.0, description="a form too wide for its guide: the form's "
        "half-width there, which must not exceed the radius")


class Problem(BaseModel):
    """An RFC 9457 problem-details document (``application/problem+json``)."""

    type: str = Field(description="a URI reference naming the kind of problem")
    title: str
    status: int = Field(ge=400, le=599)
    detail: str
    instance: str | None = None
    errors: list[FieldProblem] | None = None


class Health(BaseModel):
    """``GET /healthz``."""

    status: Literal["ok"]
    database: Literal["ok"]


# ---- designs -----------------------------------------------------------------------


class DesignCreate(ResourceCreate[DesignGenotype]):
    """A knotwork design to store (grid up to 200 × 200, unknown fields refused)."""


class DesignPatch(ResourcePatch):
    """A JSON merge patch of a stored design."""


class DesignPublic(ResourcePublic[DesignGenotype]):
    """A stored knotwork design."""


class DesignsPublic(ResourcePage[DesignPublic]):
    """A page of stored designs."""


class DesignRender(BaseModel):
    """A design to render without storing it."""

    model_config = ConfigDict(extra="forbid")

    kind: Literal["designs"]
    genotype: DesignGenotype


class DesignInfo(BaseModel):
    """The knot of a design, as ``celtic info --json`` prints it."""

    width: int
    height: int
    breaks: int
    cords: int
    open: int = Field(description="cords that do not close")
    crossings: int
    free_loops: int
    lengths: list[int] = Field(description="length of every cord in lattice steps")
    flip: bool
    pd: list[list[int]] = Field(description="PD code: one 4-tuple per crossing")


# ---- sleeves and forms -------------------------------------------------------------


class SleeveCreate(ResourceCreate[SleeveGenotype]):
    """A sleeve to store: line art along one symmetry (s across [0, 1], d in cord widths)."""


class SleevePatch(ResourcePatch):
    """A JSON merge patch of a stored sleeve."""


class SleevePublic(ResourcePublic[SleeveGenotype]):
    """A stored sleeve."""


class SleevesPublic(ResourcePage[SleevePublic]):
    """A page of stored sleeves."""


class SleeveRender(BaseModel):
    """A sleeve to render without storing it (drawn along a gentle S-curve)."""

    model_config = ConfigDict(extra="forbid")
    kind: Literal["sleeves"]
    genotype: SleeveGenotype


class FormCreate(ResourceCreate[FormGenotype]):
    """A form to store: anatomy, symmetry, segmentation and pivots."""


class FormPatch(ResourcePatch):
    """A JSON merge patch of a stored form."""


class FormPublic(ResourcePublic[FormGenotype]):
    """A stored form."""


class FormsPublic(ResourcePage[FormPublic]):
    """A page of stored forms."""


class FormRender(BaseModel):
    """A form to render without storing it (posed on a gentle S-curve)."""

    model_config = ConfigDict(extra="forbid")
    kind: Literal["forms"]
    genotype: FormGenotype


class ElementInfo(BaseModel):
    """A sleeve's or form's line art in numbers."""

    name: str
    length: float = Field(description="length of the symmetry (1 for a sleeve: s ∈ [0, 1])")
    lines: int
    exterior: int = Field(description="lines of the outermost outline")
    interior: int
    rigid_length: float = Field(description="arc length in rigid segments (forms)")
    stretch_length: float = Field(description="arc length in stretchable segments (forms)")
    pivots: int


# ---- guide curves -------------------------------------------------------------------


class GuideCurveCreate(ResourceCreate[GuideCurveGenotype]):
    """A guide curve to store: curvature, spline, polyline, mirror, lattice or spiral."""


class GuideCurvePatch(ResourcePatch):
    """A JSON merge patch of a stored guide curve."""


class GuideCurvePublic(ResourcePublic[GuideCurveGenotype]):
    """A stored guide curve."""


class GuideCurvesPublic(ResourcePage[GuideCurvePublic]):
    """A page of stored guide curves."""


class GuideCurveRender(BaseModel):
    """A guide curve to render without storing it (drawn as a band, crossings solved)."""

    model_config = ConfigDict(extra="forbid")
    kind: Literal["guide-curves"]
    genotype: GuideCurveGenotype


class GuideCurveInfo(BaseModel):
    """A guide curve in numbers."""

    type: str
    closed: bool
    length: float = Field(description="arc length, cell units")
    samples: int
    crossings: int = Field(description="self-crossings, solved to alternate")
    min_radius: float | None = Field(description="smallest radius of curvature (null: straight)")
    depth: bool = Field(description="a space curve with depth")
    width: float


# ---- compositions -------------------------------------------------------------------


class CompositionCreate(ResourceCreate[CompositionGenotype]):
    """A composition to store: designs, guide curves and posed forms on one canvas."""


class CompositionPatch(ResourcePatch):
    """A JSON merge patch of a stored composition."""


class CompositionPublic(ResourcePublic[CompositionGenotype]):
    """A stored composition."""


class CompositionsPublic(ResourcePage[CompositionPublic]):
    """A page of stored compositions."""


class CompositionRender(BaseModel):
    """A composition to render without storing it."""

    model_config = ConfigDict(extra="forbid")
    kind: Literal["compositions"]
    genotype: CompositionGenotype


class CompositionInfo(BaseModel):
    """A composition's strands and crossings."""

    elements: int
    strands: int
    crossings: int = Field(description="crossings between and within all strands, solved together")
    open: int = Field(description="open strands (posed forms, open guide curves)")
    flip: bool
    strands_per_element: list[int]
    alternation: Alternation = Field(description="the composition's alternation mode")
    non_alternating: int = Field(
        description="non-alternating crossings: passes whose over/under state repeats the "
                    "one before them along their strand (a closed strand's first pass "
                    "follows its last); 0 when every strand alternates. With alternation "
                    "'fewest-non-alternating' a tangle has as few as the solver can find")
    non_alternating_sites: list[CanvasPoint] = Field(
        description="where they are, canvas coordinates (y up, as the elements' offsets): "
                    "one [x, y] per non-alternating pass, sorted — a crossing where both "
                    "strands repeat their state appears twice")
    non_alternating_minimal: bool = Field(
        description="no states have fewer non-alternating crossings (proven; false when "
                    "the search stopped at its limit, or depth set crossings against "
                    "alternation)")
