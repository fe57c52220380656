"""Celtic Canvas's engine: pure computation on numpy arrays, no HTTP, no database.

The public API, what the service and the command line call, is named here; the
modules below it are the engine's own. Everything takes a *validated* document
(``schemas``), or its engine values (:mod:`engine.adapters.from_schemas` makes
them), and raises :class:`CelticError` (a ``ValueError``) for what cannot be built.

**Kinds.** Every kind of document, declared once, with what the engine does with
it — ``check``, ``info``, ``render_svg``, ``render_png``, fitness ``costs`` and the
genome ``layout``:

>>> from engine import KINDS, kind_named
>>> sorted(KINDS)
['composition', 'design', 'form', 'guide', 'sleeve']
>>> guide = kind_named("guide")
>>> spiral = guide.schema.model_validate({"type": "spiral", "form": "golden", "turns": 1})
>>> guide.info(spiral)["closed"]
False

**Designs.** A knotwork design traced and solved, then drawn:

>>> from engine import build, render_design_svg
>>> from schemas.design import DesignGenotype
>>> design = DesignGenotype.model_validate({"grid": {"width": 3, "height": 2}})
>>> knot = build(design)
>>> knot.info(with_pd=False)["cords"], knot.info(with_pd=False)["crossings"]
(1, 7)
>>> render_design_svg(design).startswith('<?xml version="1.0"')
True

**Compositions.** Designs, guide curves and posed forms on one canvas, every
crossing solved together:

>>> from engine import build_composition
>>> comp = build_composition({"elements": [
...     {"type": "design", "design": {"grid": {"width": 2, "height": 2}}}]})
>>> comp.info()["strands"], comp.info()["non_alternating"]
(2, 0)

**Evolution.** A job's genome layout, its evaluation (JSON in, JSON out: what a
worker runs) and the generation loop (:mod:`engine.evolution.loop`):

>>> from engine import layout_for
>>> from schemas.evolution import Init
>>> len(layout_for("design", Init(grid={"width": 3, "height": 2}), None))
11

**Import.** A designer's SVG line art as a form genotype: :func:`form_from_svg`.

Names are imported on first use, so ``import engine`` costs nothing (the server
imports the errors without the curve fitter or the renderer).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from engine.composition import (
        Composition,
        build_composition,
        render_composition_png,
        render_composition_svg,
    )
    from engine.elements.svg_import import SvgImportError, form_from_svg
    from engine.errors import (
        CelticError,
        CompositionConflict,
        CrossingConflict,
        FormFoldError,
        GeometryError,
        GridError,
        OverlapConflict,
    )
    from engine.evolution.evaluate import evaluate_batch
    from engine.evolution.genome import GenomeError, Layout
    from engine.evolution.layouts import layout_for
    from engine.evolution.maps import make_map
    from engine.kinds import KINDS, Kind, UnknownKind, kind_named
    from engine.knotwork import (
        Knotwork,
        build,
        design_info,
        render_design_png,
        render_design_svg,
    )

#: Each public name, by the module it lives in.
_WHERE = {
    "engine.kinds": ("KINDS", "Kind", "UnknownKind", "kind_named"),
    "engine.knotwork": ("Knotwork", "build", "design_info", "render_design_png",
                        "render_design_svg"),
    "engine.composition": ("Composition", "build_composition", "render_composition_png",
                           "render_composition_svg"),
    "engine.elements.svg_import": ("SvgImportError", "form_from_svg"),
    "engine.evolution.evaluate": ("evaluate_batch",),
    "engine.evolution.genome": ("GenomeError", "Layout"),
    "engine.evolution.layouts": ("layout_for",),
    "engine.evolution.maps": ("make_map",),
    "engine.errors": ("CelticError", "CompositionConflict", "CrossingConflict",
                      "FormFoldError", "GeometryError", "GridError", "OverlapConflict"),
}
_MODULE_OF = {name: module for module, names in _WHERE.items() for name in names}

__all__ = [  # _WHERE's names (tests/engine/test_api.py holds them equal)
    "KINDS",
    "CelticError",
    "Composition",
    "CompositionConflict",
    "CrossingConflict",
    "FormFoldError",
    "GenomeError",
    "GeometryError",
    "GridError",
    "Kind",
    "Knotwork",
    "Layout",
    "OverlapConflict",
    "SvgImportError",
    "UnknownKind",
    "build",
    "build_composition",
    "design_info",
    "evaluate_batch",
    "form_from_svg",
    "kind_named",
    "layout_for",
    "make_map",
    "render_composition_png",
    "render_composition_svg",
    "render_design_png",
    "render_design_svg",
]


def __getattr__(name: str) -> Any:
    module = _MODULE_OF.get(name)
    if module is None:
        raise AttributeError(f"module 'engine' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value  # the next look-up is a plain attribute
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
