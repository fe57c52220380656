"""Documents → engine objects: the one place a schema model becomes an engine value.

The engine's drawing, curve and element code takes engine types only (``Grid``,
``RenderStyle``, ``Sleeve``, ``Form``, ``SampledCurve``); the facades
(:mod:`engine.knotwork`, :mod:`engine.guide_curves`, :mod:`engine.line_art`,
:mod:`engine.composition`) take the validated documents and turn them into those
here. Each function takes a *validated* model, except the ``*_from_dict`` ones,
which take a JSON document (a mapping), validate it by its schema and refuse it
with the first error as ``"/json/pointer: message"``.

The engine modules each conversion needs are imported where it runs: importing
this module costs the schemas and :mod:`engine.grid`, not the curve fitter or the
element package (``celtic info`` starts in a fraction of a second).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from pydantic import ValidationError

from engine.errors import CelticError
from engine.grid import Grid
from schemas.composition import CompositionGenotype
from schemas.errors import error_line
from schemas.form import FormGenotype
from schemas.grid import GridGenotype
from schemas.guide import GuideCurveGenotype
from schemas.sleeve import SleeveGenotype
from schemas.style import Artifacts, Depth, Sleeves, Style

if TYPE_CHECKING:
    from engine.elements.form import Form
    from engine.elements.sleeve import Sleeve
    from engine.render.style import ArtifactStyle, DepthStyle, RenderStyle, SleeveStyle

__all__ = [
    "artifact_style",
    "composition_from_dict",
    "depth_style",
    "form",
    "form_from_dict",
    "grid",
    "guide_width",
    "render_style",
    "sleeve",
    "sleeve_from_dict",
    "sleeve_style",
    "validation_message",
]

def validation_message(exc: ValidationError, document: str, data: Any = None) -> str:
    """The first error of a schema validation as ``"/json/pointer: message"``; an error
    of the whole document is named ``document``. With the validated ``data`` the
    pointer leaves the tags of tagged unions out."""
    return error_line(exc.errors(include_input=False)[0], document, data)


# ---- grids and styles --------------------------------------------------------------


def grid(genotype: GridGenotype) -> Grid:
    """The engine grid of a grid genotype: its size and its breaks' mirrors."""
    return Grid(genotype.width, genotype.height,
                {(b.at[0], b.at[1]): b.kind for b in genotype.breaks})


def artifact_style(artifacts: Artifacts | None) -> ArtifactStyle | None:
    """Hand-drawn noise as the renderer takes it (None: exact bands)."""
    from engine.render.style import ArtifactStyle

    # The schema's nested objects carry exactly the engine styles' fields.
    return None if artifacts is None else ArtifactStyle(**artifacts.model_dump())


def depth_style(depth: Depth | None) -> DepthStyle | None:
    """The depth cue as the renderer takes it (None: constant widths)."""
    from engine.render.style import DepthStyle

    return None if depth is None else DepthStyle(**depth.model_dump())


def sleeve_style(sleeves: Sleeves | None) -> SleeveStyle | None:
    """The cords' sleeves as the renderer takes them (None: no sleeve lines)."""
    from engine.render.style import SleeveStyle

    return None if sleeves is None else SleeveStyle(**sleeves.model_dump())


def render_style(style: Style) -> RenderStyle:
    """A design's style as the renderer's drawing parameters."""
    from engine.render.style import RenderStyle

    return RenderStyle(
        cord_width=style.cord_width,
        outline_width=style.outline_width,
        gap=style.gap,
        corner=style.corner,
        palette=tuple(style.palette),
        outline=style.outline,
        background=style.background,
        margin=style.margin,
        artifacts=artifact_style(style.artifacts),
        depth=depth_style(style.depth),
        sleeves=sleeve_style(style.sleeves),
    )


# ---- sleeves and forms -------------------------------------------------------------


def sleeve(genotype: SleeveGenotype) -> Sleeve:
    """The engine :class:`~engine.elements.sleeve.Sleeve` of a sleeve genotype."""
    from engine.elements.lines import line_from_dict
    from engine.elements.sleeve import Sleeve

    g = genotype.model_dump()
    return Sleeve(g["name"], tuple(line_from_dict(ln) for ln in g["lines"]),
                  g.get("description", ""))


def form(genotype: FormGenotype) -> Form:
    """The engine :class:`~engine.elements.form.Form` of a form genotype."""
    import numpy as np

    from engine.elements.form import Form, FormSegment, Pivot
    from engine.elements.lines import line_from_dict

    g = genotype.model_dump()
    return Form(
        name=g["name"],
        length=float(g["symmetry"]["length"]),
        lines=tuple(line_from_dict(ln) for ln in g["lines"]),
        segments=tuple(FormSegment(x["start"], x["end"], x["kind"], x.get("name"))
                       for x in g["segments"]),
        pivots=tuple(Pivot(p["s"], p["min_angle"], p["max_angle"], p.get("name"))
                     for p in g["pivots"]),
        description=g.get("description", ""),
        drawn=(None if g["symmetry"].get("points") is None
               else np.asarray(g["symmetry"]["points"], dtype=np.float64)),
    )


def sleeve_from_dict(doc: Mapping[str, Any]) -> Sleeve:
    """A :class:`~engine.elements.sleeve.Sleeve` from its JSON genotype.

    Raises:
        ElementError: naming the field and the rule broken.
    """
    from engine.elements.lines import ElementError

    try:
        genotype = SleeveGenotype.model_validate(doc)
    except ValidationError as exc:
        raise ElementError(validation_message(exc, "sleeve")) from None
    return sleeve(genotype)


def form_from_dict(doc: Mapping[str, Any]) -> Form:
    """A :class:`~engine.elements.form.Form` from its JSON genotype.

    Raises:
        ElementError: naming the field and the rule broken.
    """
    from engine.elements.lines import ElementError

    try:
        genotype = FormGenotype.model_validate(doc)
    except ValidationError as exc:
        raise ElementError(validation_message(exc, "form")) from None
    return form(genotype)


# ---- compositions ------------------------------------------------------------------


def composition_from_dict(doc: Mapping[str, Any]) -> CompositionGenotype:
    """A composition document, validated.

    Raises:
        CelticError: naming the field and the rule broken.
    """
    try:
        return CompositionGenotype.model_validate(doc)
    except ValidationError as exc:
        raise CelticError(validation_message(exc, "composition", doc)) from None


# ---- guide curves ------------------------------------------------------------------
# A guide's curve is built by the guide facade (engine.guide_curves.build_guide): a
# mirror guide needs its design traced, which is the design facade's work.


def guide_width(genotype: GuideCurveGenotype) -> float:
    """The width a guide is drawn with as a band: its ``width`` (a lattice walk's
    ``cord_width``, its ``width`` being the columns of its grid)."""
    g = genotype.root
    return float(getattr(g, "cord_width", None) or g.width)
