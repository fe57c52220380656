"""The registry of stored kinds: what the generic resource code needs of each.

A :class:`Kind` bundles a genotype schema, its API payload models and the
engine calls that turn a genotype into a phenotype. The router factory in
``service.resources``, the store and the renderer are generic over it; adding
a kind (guide curves, sleeves, forms, compositions) is one entry here plus its
models in ``schemas.api``.

The engine callables take a *validated* genotype model. They run off the event
loop (in a thread, or in a worker process of the render pool), so they must be
plain module-level functions.
"""

from __future__ import annotations

import uuid
from collections.abc import Callable
from dataclasses import dataclass
from datetime import UTC, datetime
from typing import Any

from pydantic import BaseModel

from schemas.api import (
    CompositionCreate,
    CompositionInfo,
    CompositionPatch,
    CompositionPublic,
    CompositionRender,
    CompositionsPublic,
    DesignCreate,
    DesignInfo,
    DesignPatch,
    DesignPublic,
    DesignRender,
    DesignsPublic,
    ElementInfo,
    FormCreate,
    FormPatch,
    FormPublic,
    FormRender,
    FormsPublic,
    GuideCurveCreate,
    GuideCurveInfo,
    GuideCurvePatch,
    GuideCurvePublic,
    GuideCurveRender,
    GuideCurvesPublic,
    SleeveCreate,
    SleevePatch,
    SleevePublic,
    SleeveRender,
    SleevesPublic,
)
from schemas.composition import CompositionGenotype
from schemas.design import DesignGenotype
from schemas.form import FormGenotype
from schemas.guide import GuideCurveGenotype
from schemas.sleeve import SleeveGenotype

__all__ = ["KINDS", "Kind", "get_kind"]


@dataclass(frozen=True)
class Kind:
    """One kind of stored genotype.

    Attributes:
        name: the URL segment and the ``kind`` of its documents (``"designs"``).
        title: singular, for messages and OpenAPI tags (``"design"``).
        schema: the genotype model.
        create, patch, public, page, render_request, info_model: its API payloads.
        check: raises an engine error (``CelticError``) for a genotype that
            validates but cannot be built; run before a document is stored.
        info: the JSON summary served at ``…/{id}/info``.
        render_svg: the phenotype as an SVG document.
        render_png: the phenotype as a PNG ``size`` pixels on its longer side.
        builtins: the documents shipped with the service (read-only, listed on a
            fresh database), or None.
        prepare: resolves references to other stored documents before the engine
            sees a genotype: ``prepare(genotype, lookup)`` with ``lookup(kind, id,
            field) -> genotype dict``, ``field`` the JSON pointer of the reference in
            the document (``/genotype/elements/0/design_id``); None when the kind has
            no references.
    """

    name: str
    title: str
    schema: type[BaseModel]
    create: type[BaseModel]
    patch: type[BaseModel]
    public: type[BaseModel]
    page: type[BaseModel]
    render_request: type[BaseModel]
    info_model: type[BaseModel]
    check: Callable[[Any], None]
    info: Callable[[Any], dict[str, Any]]
    render_svg: Callable[[Any], str]
    render_png: Callable[[Any, int], bytes]
    builtins: Callable[[], list[Any]] | None = None
    prepare: Callable[[Any, Callable[[str, str, str], dict[str, Any]]], Any] | None = None


# ---- designs -----------------------------------------------------------------------


def _design_check(design: DesignGenotype) -> None:
    from engine.knotwork import build

    build(design)


def _design_info(design: DesignGenotype) -> dict[str, Any]:
    from engine.knotwork import design_info

    return design_info(design)


def _design_svg(design: DesignGenotype) -> str:
    from engine.knotwork import render_design_svg

    return render_design_svg(design)


def _design_png(design: DesignGenotype, size: int) -> bytes:
    from engine.knotwork import render_design_png

    return render_design_png(design, size)


DESIGNS = Kind(
    name="designs",
    title="design",
    schema=DesignGenotype,
    create=DesignCreate,
    patch=DesignPatch,
    public=DesignPublic,
    page=DesignsPublic,
    render_request=DesignRender,
    info_model=DesignInfo,
    check=_design_check,
    info=_design_info,
    render_svg=_design_svg,
    render_png=_design_png,
)

# ---- sleeves and forms --------------------------------------------------------------

#: Namespace of the built-in documents' ids: uuid5(BUILTIN_NAMESPACE, "<kind>/<name>"),
#: the same on every installation.
BUILTIN_NAMESPACE = uuid.UUID("6f1c3a52-3c0e-4b55-9d8e-2f1d7c4e9a10")


def _builtins(kind: str, genotypes: str) -> Callable[[], list[Any]]:
    def load() -> list[Any]:
        from engine.elements import builtins
        from service.store import Document

        now = datetime.now(UTC)
        out = []
        for name, genotype in sorted(getattr(builtins, genotypes)().items()):
            id_ = str(uuid.uuid5(BUILTIN_NAMESPACE, f"{kind}/{name}"))
            out.append(Document(id_, kind, name, ["builtin"], genotype, now, now, 1, True))
        return out

    return load


def _sleeve_check(sleeve: SleeveGenotype) -> None:
    from engine.line_art import check_sleeve

    check_sleeve(sleeve)


def _sleeve_info(sleeve: SleeveGenotype) -> dict[str, Any]:
    from engine.line_art import sleeve_info

    return sleeve_info(sleeve)


def _sleeve_svg(sleeve: SleeveGenotype) -> str:
    from engine.line_art import sleeve_svg

    return sleeve_svg(sleeve)


def _sleeve_png(sleeve: SleeveGenotype, size: int) -> bytes:
    from engine.line_art import sleeve_png

    return sleeve_png(sleeve, size)


def _form_check(form: FormGenotype) -> None:
    from engine.line_art import check_form

    check_form(form)


def _form_info(form: FormGenotype) -> dict[str, Any]:
    from engine.line_art import form_info

    return form_info(form)


def _form_svg(form: FormGenotype) -> str:
    from engine.line_art import form_svg

    return form_svg(form)


def _form_png(form: FormGenotype, size: int) -> bytes:
    from engine.line_art import form_png

    return form_png(form, size)


SLEEVES = Kind(
    name="sleeves",
    title="sleeve",
    schema=SleeveGenotype,
    create=SleeveCreate,
    patch=SleevePatch,
    public=SleevePublic,
    page=SleevesPublic,
    render_request=SleeveRender,
    info_model=ElementInfo,
    check=_sleeve_check,
    info=_sleeve_info,
    render_svg=_sleeve_svg,
    render_png=_sleeve_png,
    builtins=_builtins("sleeves", "builtin_sleeves"),
)

FORMS = Kind(
    name="forms",
    title="form",
    schema=FormGenotype,
    create=FormCreate,
    patch=FormPatch,
    public=FormPublic,
    page=FormsPublic,
    render_request=FormRender,
    info_model=ElementInfo,
    check=_form_check,
    info=_form_info,
    render_svg=_form_svg,
    render_png=_form_png,
    builtins=_builtins("forms", "builtin_forms"),
)

# ---- guide curves -------------------------------------------------------------------


def _guide_check(guide: GuideCurveGenotype) -> None:
    from engine.guide_curves import guide_curve

    guide_curve(guide)


def _guide_info(guide: GuideCurveGenotype) -> dict[str, Any]:
    from engine.guide_curves import guide_info

    return guide_info(guide)


def _guide_svg(guide: GuideCurveGenotype) -> str:
    from engine.guide_curves import guide_svg

    return guide_svg(guide)


def _guide_png(guide: GuideCurveGenotype, size: int) -> bytes:
    from engine.guide_curves import guide_png

    return guide_png(guide, size)


def _guide_prepare(
    guide: GuideCurveGenotype, lookup: Callable[[str, str, str], dict[str, Any]],
    where: str = "/genotype/design_id",
) -> GuideCurveGenotype:
    """A mirror guide that names a stored design gets the design inline.

    ``where`` is the JSON pointer a missing design is reported at: the guide's own
    ``design_id``, or the reference that brought a stored guide in.
    """
    g = guide.root
    if getattr(g, "type", None) != "mirror" or g.design_id is None:
        return guide
    design = lookup("designs", str(g.design_id), where)
    return GuideCurveGenotype.model_validate(
        {**g.model_dump(mode="json"), "design": design, "design_id": None}
    )


GUIDES = Kind(
    name="guide-curves",
    title="guide curve",
    schema=GuideCurveGenotype,
    create=GuideCurveCreate,
    patch=GuideCurvePatch,
    public=GuideCurvePublic,
    page=GuideCurvesPublic,
    render_request=GuideCurveRender,
    info_model=GuideCurveInfo,
    check=_guide_check,
    info=_guide_info,
    render_svg=_guide_svg,
    render_png=_guide_png,
    prepare=_guide_prepare,
)

# ---- compositions -------------------------------------------------------------------

#: Per element type, its references: (field, id field, kind of the stored document).
_REFERENCES = {
    "design": [("design", "design_id", "designs")],
    "guide": [("guide", "guide_id", "guide-curves")],
    "form": [("form", "form_id", "forms"), ("guide", "guide_id", "guide-curves")],
}


def _composition_prepare(
    comp: CompositionGenotype, lookup: Callable[[str, str, str], dict[str, Any]]
) -> CompositionGenotype:
    """Every element that names a stored document gets it inline (guides resolved too)."""
    doc = comp.model_dump(mode="json")
    changed = False
    for i, element in enumerate(doc["elements"]):
        for field, id_field, kind in _REFERENCES.get(element.get("type"), []):
            if element.get(id_field) is None:
                continue
            where = f"/genotype/elements/{i}/{id_field}"
            stored = lookup(kind, str(element[id_field]), where)
            if kind == "guide-curves":  # a stored mirror guide may name a design itself
                stored = _guide_prepare(GuideCurveGenotype.model_validate(stored),
                                        lookup, where).model_dump(mode="json")
            element[field], element[id_field] = stored, None
            changed = True
    return CompositionGenotype.model_validate(doc) if changed else comp


def _composition_check(comp: CompositionGenotype) -> None:
    from engine.composition import build_composition

    build_composition(comp)


def _composition_info(comp: CompositionGenotype) -> dict[str, Any]:
    from engine.composition import composition_info

    return composition_info(comp)


def _composition_svg(comp: CompositionGenotype) -> str:
    from engine.composition import render_composition_svg

    return render_composition_svg(comp)


def _composition_png(comp: CompositionGenotype, size: int) -> bytes:
    from engine.composition import render_composition_png

    return render_composition_png(comp, size)


COMPOSITIONS = Kind(
    name="compositions",
    title="composition",
    schema=CompositionGenotype,
    create=CompositionCreate,
    patch=CompositionPatch,
    public=CompositionPublic,
    page=CompositionsPublic,
    render_request=CompositionRender,
    info_model=CompositionInfo,
    check=_composition_check,
    info=_composition_info,
    render_svg=_composition_svg,
    render_png=_composition_png,
    prepare=_composition_prepare,
)

#: Every kind the service stores, by name.
KINDS: dict[str, Kind] = {k.name: k for k in (DESIGNS, GUIDES, SLEEVES, FORMS, COMPOSITIONS)}


def get_kind(name: str) -> Kind:
    """The kind called ``name``; ``KeyError`` if there is none."""
    return KINDS[name]
