"""The registry of kinds: every kind of genotype the engine knows, declared once.

A :class:`Kind` is what the engine does with one kind of document: its schema, the
check before it is kept, its ``/info`` summary, its pictures, its fitness costs and
its genome layout. The evaluation (:mod:`engine.evolution.evaluate`), the genome
layouts (:mod:`engine.evolution.layouts`) and the service (``service.kinds``, which
extends each kind once with its HTTP side: URL, payloads, built-ins, references)
look kinds up here; adding a kind is one entry in :data:`KINDS` (and its entry in the
service).

Each capability names the function that does it (:class:`Deferred`), imported on its
first call: the registry costs the schemas to import, not the curve fitter, the
renderer or DEAP (the server and ``celtic info`` start in a fraction of a second).
``tests/engine/test_kinds.py`` resolves every one.

Names here are the engine's (``"guide"``); the URL names (``"guide-curves"``) are the
service's.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass, fields
from typing import Any

from pydantic import BaseModel

from engine.errors import CelticError
from schemas.composition import CompositionGenotype
from schemas.design import DesignGenotype
from schemas.form import FormGenotype
from schemas.guide import GuideCurveGenotype
from schemas.sleeve import SleeveGenotype

__all__ = ["CAPABILITIES", "KINDS", "Deferred", "Kind", "UnknownKind", "kind_named"]


@dataclass(frozen=True)
class Deferred:
    """The function ``name`` of ``module``, imported when it is first called."""

    module: str
    name: str

    def resolve(self) -> Callable[..., Any]:
        """The function itself (importing its module)."""
        fn: Callable[..., Any] = getattr(importlib.import_module(self.module), self.name)
        return fn

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        return self.resolve()(*args, **kwargs)


@dataclass(frozen=True)
class Kind:
    """One kind of genotype, as the engine knows it.

    Attributes:
        name: the engine's name of the kind (``"design"``), as evaluation payloads
            carry it.
        title: singular, for messages (``"guide curve"``).
        schema: the genotype model (``schemas``); every capability below takes a
            validated one, except ``costs`` and ``layout``, which take JSON documents.
        check: ``check(genotype)`` raises an engine error (``CelticError``) for a
            genotype that validates but cannot be built.
        info: ``info(genotype)`` → the JSON summary (``/info``).
        render_svg: ``render_svg(genotype)`` → the phenotype as an SVG document.
        render_png: ``render_png(genotype, size)`` → a PNG ``size`` pixels on its
            longer side.
        costs: ``costs(doc, wanted, context)`` → the costs of the wanted fitness terms
            of a JSON document (:func:`engine.evolution.evaluate.evaluate`).
        layout: ``layout(init, template)`` → the genome :class:`Layout
            <engine.evolution.genome.Layout>` of a job (:mod:`engine.evolution.layouts`).
        builtins: ``builtins()`` → the built-in genotypes by name (JSON), or None for a
            kind without any.
    """

    name: str
    title: str
    schema: type[BaseModel]
    check: Callable[[Any], object]
    info: Callable[[Any], dict[str, Any]]
    render_svg: Callable[[Any], str]
    render_png: Callable[[Any, int], bytes]
    costs: Callable[..., dict[str, float]]
    layout: Callable[..., Any]
    builtins: Callable[[], dict[str, dict[str, Any]]] | None = None


#: What every kind can do (the fields a :class:`Kind` must fill): ``builtins`` aside.
CAPABILITIES = tuple(f.name for f in fields(Kind) if f.name not in ("name", "title", "schema",
                                                                      "builtins"))


class UnknownKind(CelticError):
    """No kind of that name (the message lists those there are)."""


def _in(module: str) -> Callable[[str], Deferred]:
    return lambda name: Deferred(module, name)


# Where each kind's capabilities live: the facades, the evaluation and the layouts.
_knotwork = _in("engine.knotwork")
_guides = _in("engine.guide_curves")
_line_art = _in("engine.line_art")
_composition = _in("engine.composition")
_costs = _in("engine.evolution.evaluate")
_layouts = _in("engine.evolution.layouts")
_builtins = _in("engine.elements.builtins")

DESIGN = Kind(
    name="design", title="design", schema=DesignGenotype,
    check=_knotwork("build"), info=_knotwork("design_info"),
    render_svg=_knotwork("render_design_svg"), render_png=_knotwork("render_design_png"),
    costs=_costs("design_costs"), layout=_layouts("design_layout"),
)
GUIDE = Kind(
    name="guide", title="guide curve", schema=GuideCurveGenotype,
    check=_guides("guide_curve"), info=_guides("guide_info"),
    render_svg=_guides("guide_svg"), render_png=_guides("guide_png"),
    costs=_costs("guide_costs"), layout=_layouts("guide_layout"),
)
SLEEVE = Kind(
    name="sleeve", title="sleeve", schema=SleeveGenotype,
    check=_line_art("check_sleeve"), info=_line_art("sleeve_info"),
    render_svg=_line_art("sleeve_svg"), render_png=_line_art("sleeve_png"),
    costs=_costs("sleeve_costs"), layout=_layouts("sleeve_layout"),
    builtins=_builtins("builtin_sleeves"),
)
FORM = Kind(
    name="form", title="form", schema=FormGenotype,
    check=_line_art("check_form"), info=_line_art("form_info"),
    render_svg=_line_art("form_svg"), render_png=_line_art("form_png"),
    costs=_costs("form_costs"), layout=_layouts("form_layout"),
    builtins=_builtins("builtin_forms"),
)
COMPOSITION = Kind(
    name="composition", title="composition", schema=CompositionGenotype,
    check=_composition("build_composition"), info=_composition("composition_info"),
    render_svg=_composition("render_composition_svg"),
    render_png=_composition("render_composition_png"),
    costs=_costs("composition_costs"), layout=_layouts("composition_layout"),
)

#: Every kind, by the engine's name.
KINDS: dict[str, Kind] = {k.name: k for k in (DESIGN, GUIDE, SLEEVE, FORM, COMPOSITION)}


def kind_named(name: str) -> Kind:
    """The kind called ``name``.

    Raises:
        UnknownKind: when there is none.
    """
    try:
        return KINDS[name]
    except KeyError:
        raise UnknownKind(f"unknown kind {name!r}: one of {sorted(KINDS)}") from None
