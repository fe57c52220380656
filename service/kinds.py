"""The registry of stored kinds: each engine kind extended once with its HTTP side.

A :class:`Kind` is an engine kind (:mod:`engine.kinds`: schema, check, info,
pictures, costs, genome layout) plus what the service adds: its URL name (which is
also the ``kind`` of its stored documents and of a job spec), its API payload models,
its built-in documents and how its references to other stored documents are
resolved. The router factory in ``service.api.resources``, the store, the renderer and
the workers are generic over it; adding a kind is one entry in :mod:`engine.kinds`,
one here, and its models in ``schemas.api``.

The engine callables take a *validated* genotype model. They run off the event
loop (in a thread, or in a worker process of the render pool), so they are plain
module-level functions, imported by the engine on first use.
"""

from __future__ import annotations

import uuid
from collections.abc import Callable
from dataclasses import dataclass
from datetime import UTC, datetime
from typing import TYPE_CHECKING, Any

from pydantic import BaseModel

from engine import kinds as engine_kinds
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
from schemas.guide import GuideCurveGenotype, MirrorGuide

if TYPE_CHECKING:  # the store (SQLAlchemy) is the server's; workers never open it
    from service.storage.store import Document

__all__ = ["KINDS", "Kind", "get_kind"]

#: ``lookup(kind, id, field) -> genotype dict``: a stored document by URL kind and id,
#: ``field`` the JSON pointer of the reference (where a missing one is reported).
Lookup = Callable[[str, str, str], dict[str, Any]]


@dataclass(frozen=True)
class Kind:
    """One kind of stored genotype: an engine kind and its HTTP side.

    Attributes:
        engine: the engine's kind (:class:`engine.kinds.Kind`): schema, check, info,
            pictures, built-in genotypes; ``title``, ``schema``, ``check``, ``info``,
            ``render_svg``, ``render_png`` and ``builtins`` below are made from it.
        name: the URL segment and the ``kind`` of its documents (``"designs"``).
        create, patch, public, page, render_request, info_model: its API payloads.
        prepare: resolves references to other stored documents before the engine
            sees a genotype: ``prepare(genotype, lookup)`` with ``lookup(kind, id,
            field) -> genotype dict``, ``field`` the JSON pointer of the reference in
            the document (``/genotype/elements/0/design_id``); None when the kind has
            no references.
    """

    engine: engine_kinds.Kind
    name: str
    create: type[BaseModel]
    patch: type[BaseModel]
    public: type[BaseModel]
    page: type[BaseModel]
    render_request: type[BaseModel]
    info_model: type[BaseModel]
    prepare: Callable[[Any, Lookup], Any] | None = None

    @property
    def title(self) -> str:
        """Singular, for messages and OpenAPI tags (``"design"``)."""
        return self.engine.title

    @property
    def schema(self) -> type[BaseModel]:
        """The genotype model."""
        return self.engine.schema

    @property
    def check(self) -> Callable[[Any], object]:
        """Raises an engine error (``CelticError``) for a genotype that validates but
        cannot be built; run before a document is stored."""
        return self.engine.check

    @property
    def info(self) -> Callable[[Any], dict[str, Any]]:
        """The JSON summary served at ``…/{id}/info``."""
        return self.engine.info

    @property
    def render_svg(self) -> Callable[[Any], str]:
        """The phenotype as an SVG document."""
        return self.engine.render_svg

    @property
    def render_png(self) -> Callable[[Any, int], bytes]:
        """The phenotype as a PNG ``size`` pixels on its longer side."""
        return self.engine.render_png

    @property
    def builtins(self) -> Callable[[], list[Document]] | None:
        """The documents shipped with the service (the engine's built-in genotypes,
        read-only, listed on a fresh database), or None."""
        genotypes = self.engine.builtins
        if genotypes is None:
            return None
        return lambda: _builtin_documents(self.name, genotypes())


# ---- built-ins ----------------------------------------------------------------------

#: Namespace of the built-in documents' ids: uuid5(BUILTIN_NAMESPACE, "<kind>/<name>"),
#: the same on every installation.
BUILTIN_NAMESPACE = uuid.UUID("6f1c3a52-3c0e-4b55-9d8e-2f1d7c4e9a10")


def _builtin_documents(kind: str, genotypes: dict[str, dict[str, Any]]) -> list[Document]:
    """Built-in genotypes by name as the service's read-only documents of ``kind``."""
    from service.storage.store import Document

    now = datetime.now(UTC)
    return [Document(str(uuid.uuid5(BUILTIN_NAMESPACE, f"{kind}/{name}")), kind, name,
                     ["builtin"], genotype, now, now, 1, True)
            for name, genotype in sorted(genotypes.items())]


# ---- references ---------------------------------------------------------------------


def _guide_prepare(guide: GuideCurveGenotype, lookup: Lookup,
                   where: str = "/genotype/design_id") -> GuideCurveGenotype:
    """A mirror guide that names a stored design gets the design inline.

    ``where`` is the JSON pointer a missing design is reported at: the guide's own
    ``design_id``, or the reference that brought a stored guide in.
    """
    g = guide.root
    if not isinstance(g, MirrorGuide) or g.design_id is None:
        return guide
    design = lookup("designs", str(g.design_id), where)
    return GuideCurveGenotype.model_validate(
        {**g.model_dump(mode="json"), "design": design, "design_id": None}
    )


#: Per element type, its references: (field, id field, kind of the stored document).
_REFERENCES = {
    "design": [("design", "design_id", "designs")],
    "guide": [("guide", "guide_id", "guide-curves")],
    "form": [("form", "form_id", "forms"), ("guide", "guide_id", "guide-curves")],
}


def _composition_prepare(comp: CompositionGenotype, lookup: Lookup) -> CompositionGenotype:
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


# ---- the kinds ----------------------------------------------------------------------

DESIGNS = Kind(
    engine=engine_kinds.DESIGN, name="designs",
    create=DesignCreate, patch=DesignPatch, public=DesignPublic, page=DesignsPublic,
    render_request=DesignRender, info_model=DesignInfo,
)
GUIDES = Kind(
    engine=engine_kinds.GUIDE, name="guide-curves",
    create=GuideCurveCreate, patch=GuideCurvePatch, public=GuideCurvePublic,
    page=GuideCurvesPublic, render_request=GuideCurveRender, info_model=GuideCurveInfo,
    prepare=_guide_prepare,
)
SLEEVES = Kind(
    engine=engine_kinds.SLEEVE, name="sleeves",
    create=SleeveCreate, patch=SleevePatch, public=SleevePublic, page=SleevesPublic,
    render_request=SleeveRender, info_model=ElementInfo,
)
FORMS = Kind(
    engine=engine_kinds.FORM, name="forms",
    create=FormCreate, patch=FormPatch, public=FormPublic, page=FormsPublic,
    render_request=FormRender, info_model=ElementInfo,
)
COMPOSITIONS = Kind(
    engine=engine_kinds.COMPOSITION, name="compositions",
    create=CompositionCreate, patch=CompositionPatch, public=CompositionPublic,
    page=CompositionsPublic, render_request=CompositionRender, info_model=CompositionInfo,
    prepare=_composition_prepare,
)

#: Every kind the service stores, by name (the order of the API's routes and tags).
KINDS: dict[str, Kind] = {k.name: k for k in (DESIGNS, GUIDES, SLEEVES, FORMS, COMPOSITIONS)}


def get_kind(name: str) -> Kind:
    """The kind called ``name``; ``KeyError`` if there is none."""
    return KINDS[name]
