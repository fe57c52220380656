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

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from pydantic import BaseModel

from schemas.api import (
    DesignCreate,
    DesignInfo,
    DesignPatch,
    DesignPublic,
    DesignRender,
    DesignsPublic,
)
from schemas.design import DesignGenotype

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
        render_png: the phenotype as a PNG ``size`` pixels wide.
        builtins: the documents shipped with the service (read-only, listed on a
            fresh database), or None.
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


# ---- designs -----------------------------------------------------------------------


def _design_check(design: DesignGenotype) -> None:
    from engine.knotwork import build

    build(design)


def _design_info(design: DesignGenotype) -> dict[str, Any]:
    from engine.knotwork import build

    return build(design).info(with_pd=True)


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

#: Every kind the service stores, by name.
KINDS: dict[str, Kind] = {k.name: k for k in (DESIGNS,)}


def get_kind(name: str) -> Kind:
    """The kind called ``name``; ``KeyError`` if there is none."""
    return KINDS[name]
