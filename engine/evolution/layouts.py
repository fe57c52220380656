"""The genome layout of each kind (see :mod:`.genome`): a ``*_layout(init, template)``
function per kind, named by its entry in :mod:`engine.kinds`.

* **designs** — one choice gene per internal site of the grid: 0 no break,
  1 a break along the site's edge (the usual one), 2 a break across it; then
  the style numbers the spec leaves free (cord width, gap; corner style and the
  over/under phase as choices). Repair keeps ``2·cord_width + outline + gap``
  within a cell (the style's own rule) by narrowing the gap, then the cord.
* **guide curves** — the shaping numbers of the curve: curvature and torsion
  samples and the length; spline and polyline points; spiral turns, scale and
  rotation; a lattice walk's seed and share of random moves.
* **sleeves** — the interior lines' distances d(s) (inside the cord, |d| ≤ ½);
  the exterior lines are the cord's edges and stay.
* **forms** — every line's distances, within half the form's widest reach of
  where the template has them.
* **compositions** — the pose: element offsets, a form's start, end and scale.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Sequence
from typing import Any

from engine.kinds import UnknownKind, kind_named
from schemas.evolution import Init
from schemas.guide import MAX_CURVATURE, MAX_GUIDE_LENGTH
from schemas.style import GAP_WEIGHT, MAX_CORNER_SUM, MAX_PASSING_SUM, Style

from .genome import Gene, GenomeError, Layout, Path, get_path

__all__ = ["composition_layout", "design_layout", "form_layout", "guide_layout",
           "internal_sites", "layout_for", "normalizer", "sleeve_layout"]


def normalizer(kind: str) -> Callable[[dict[str, Any]], dict[str, Any]]:
    """The kind's canonical form of a document: validated, defaults filled in, None dropped."""
    schema = kind_named(kind).schema

    def normalize(doc: dict[str, Any]) -> dict[str, Any]:
        return schema.model_validate(doc).model_dump(mode="json", exclude_none=True)

    return normalize

#: Style genes a designs job evolves unless ``init.style`` fixes them: (low, high, step).
#: The steps keep the number of distinct styles small, so the standard segments fitted
#: for one style (cached) serve many individuals; 0.02 cells is below what the eye
#: tells apart at thumbnail size. Cords stop at 0.38, and the repair keeps every style
#: within the schema's two rules (schemas.style).
STYLE_RANGES = {"cord_width": (0.2, 0.38, 0.02), "gap": (0.04, 0.14, 0.02)}


def _style_fits(w: float, o: float, g: float) -> bool:
    """Whether a style's widths satisfy :class:`schemas.style.Style`'s two rules."""
    return (2 * w + o + g <= MAX_CORNER_SUM + 1e-9
            and w + o + GAP_WEIGHT * g <= MAX_PASSING_SUM + 1e-9)


def internal_sites(width: int, height: int) -> list[tuple[int, int]]:
    """Every site where a break may go, in row-major order of doubled coordinates."""
    return [(x, y) for y in range(1, 2 * height) for x in range(1, 2 * width)
            if (x + y) % 2 == 1]


def _along(site: tuple[int, int]) -> str:
    return "h" if site[1] % 2 == 0 else "v"


def _across(site: tuple[int, int]) -> str:
    return "v" if site[1] % 2 == 0 else "h"


def design_layout(init: Init, template: dict[str, Any] | None = None) -> Layout:
    """The layout of designs on the spec's grid (or the template's)."""
    if template is None:
        grid = dict(init.grid or {})
        if "width" not in grid or "height" not in grid:
            raise GenomeError("init.grid needs width and height")
        style = dict(init.style or {})
        template = {"grid": {"width": int(grid["width"]), "height": int(grid["height"]),
                             "breaks": list(grid.get("breaks", []))},
                    "style": Style(**style).model_dump(mode="json", exclude_none=True),
                    "flip": False}
    template = normalizer("design")(template)
    w, h = template["grid"]["width"], template["grid"]["height"]
    sites = internal_sites(w, h)
    fixed = set((init.style or {}).keys())
    genes: list[Gene] = [Gene(("site", x, y), 0, 2, choice=True) for x, y in sites]
    for name, (lo, hi, step) in STYLE_RANGES.items():
        if name not in fixed:
            genes.append(Gene(("style", name), lo, hi, step=step))
    if "corner" not in fixed:
        genes.append(Gene(("style", "corner"), 0, 1, choice=True))
    genes.append(Gene(("flip",), 0, 1, choice=True))
    n_sites = len(sites)

    def from_doc(layout: Layout, doc: dict[str, Any]) -> list[float]:
        kinds = {tuple(b["at"]): b.get("mirror") or _along(tuple(b["at"]))
                 for b in doc["grid"].get("breaks", [])}
        out: list[float] = []
        for site in sites:
            k = kinds.get(site)
            out.append(0.0 if k is None else 1.0 if k == _along(site) else 2.0)
        for g in layout.genes[n_sites:]:
            if g.path == ("style", "corner"):
                out.append(1.0 if doc["style"].get("corner") == "pointed" else 0.0)
            elif g.path == ("flip",):
                out.append(1.0 if doc.get("flip") else 0.0)
            else:
                out.append(float(doc["style"].get(g.path[1], Style().__dict__[str(g.path[1])])))
        return out

    def to_doc(layout: Layout, genome: Sequence[float]) -> dict[str, Any]:
        doc = copy.deepcopy(layout.template)
        breaks: list[dict[str, Any]] = []
        for site, v in zip(sites, genome[:n_sites], strict=True):
            if v == 1:
                breaks.append({"at": list(site)})
            elif v == 2:
                breaks.append({"at": list(site), "mirror": _across(site)})
        doc["grid"]["breaks"] = breaks
        for g, v in zip(layout.genes[n_sites:], genome[n_sites:], strict=True):
            if g.path == ("style", "corner"):
                doc["style"]["corner"] = "pointed" if v == 1 else "rounded"
            elif g.path == ("flip",):
                doc["flip"] = bool(v == 1)
            else:
                doc["style"][g.path[1]] = round(float(v), 6)
        return doc

    def repair(doc: dict[str, Any]) -> None:
        st = doc["style"]
        defaults = Style()
        w_ = st.get("cord_width", defaults.cord_width)
        o_ = st.get("outline_width", defaults.outline_width)
        g_ = st.get("gap", defaults.gap)
        # Narrow the gap, then the cord, a step at a time (repaired styles stay on the
        # grid of steps) until the style's rules hold (schemas.style).
        for name in ("gap", "cord_width"):
            lo, _hi, step = STYLE_RANGES[name]
            while name not in fixed and not _style_fits(w_, o_, g_):
                value = g_ if name == "gap" else w_
                if value - step < lo - 1e-9:
                    break
                if name == "gap":
                    g_ = round(g_ - step, 9)
                else:
                    w_ = round(w_ - step, 9)
        st["cord_width"], st["gap"] = round(w_, 6), round(g_, 6)

    return Layout(template=template, genes=tuple(genes), kind="design", to_doc=to_doc,
                  from_doc=from_doc, repair=repair, normalize=normalizer("design"),
                  signature=lambda d: (d["grid"]["width"], d["grid"]["height"]))


def _numbers(doc: Any, path: Path, low: float, high: float, *, spread: float | None = None,
             keep_sign: bool = False) -> list[Gene]:
    """A real gene for each number of the list at ``path``, within [low, high] —
    or within ``spread`` of its template value (still inside [low, high])."""
    out = []
    values = get_path(doc, path)
    for i, v in enumerate(values):
        lo, hi = low, high
        if spread is not None:
            lo, hi = max(low, v - spread), min(high, v + spread)
        if keep_sign and v > 0:
            lo = max(lo, 1e-3)
        if hi > lo:
            out.append(Gene((*path, i), lo, hi))
    return out


def _guide_genes(doc: dict[str, Any], init: Init) -> list[Gene]:
    t = doc.get("type")
    genes: list[Gene] = []
    if t == "curvature":
        reach = max(2.0, 1.5 * max(abs(k) for k in doc["kappa"]))
        reach = min(reach, MAX_CURVATURE)
        space = doc.get("torsion") is not None
        genes += _numbers(doc, ("kappa",), 1e-3 if space else -reach, reach)
        if space:
            genes += _numbers(doc, ("torsion",), -reach, reach)
        length = float(doc["length"])
        genes.append(Gene(("length",), max(0.05, 0.5 * length),
                          min(MAX_GUIDE_LENGTH, 1.5 * length)))
    elif t in ("spline", "polyline"):
        span = max(1.0, max(abs(c) for p in doc["points"] for c in p))
        for i, p in enumerate(doc["points"]):
            for j in range(len(p)):
                lo, hi = (0.0, 1.0) if j == 2 else (-2 * span, 2 * span)
                if init.frame is not None and j < 2:
                    lo, hi = 0.0, float(init.frame[j])
                genes.append(Gene(("points", i, j), lo, hi))
    elif t == "spiral":
        genes += [Gene(("turns",), 0.25, 4.0), Gene(("rotation",), -180.0, 180.0)]
        scale = float(doc.get("scale", 9.0))
        genes.append(Gene(("scale",), max(0.5, 0.5 * scale), min(200.0, 1.5 * scale)))
    elif t == "lattice":
        genes += [Gene(("seed",), 0, 2**31 - 1, choice=True),
                  Gene(("random_moves",), 0.0, 1.0)]
    return genes


def _line_genes(doc: dict[str, Any], *, interior_only: bool, bound: float | None) -> list[Gene]:
    genes: list[Gene] = []
    reach = max((abs(v) for ln in doc["lines"] for v in ln["d"]), default=1.0)
    for i, line in enumerate(doc["lines"]):
        if interior_only and line.get("exterior"):
            continue
        if bound is not None:
            genes += _numbers(doc, ("lines", i, "d"), -bound, bound)
        else:
            genes += _numbers(doc, ("lines", i, "d"), -2 * reach, 2 * reach,
                              spread=0.5 * reach)
    return genes


def _composition_genes(doc: dict[str, Any]) -> list[Gene]:
    genes: list[Gene] = []
    for i, el in enumerate(doc["elements"]):
        off = el.get("offset", [0.0, 0.0])
        el["offset"] = list(off)
        for j in range(2):
            genes.append(Gene(("elements", i, "offset", j), off[j] - 2.0, off[j] + 2.0))
        if el.get("type") == "form":
            scale = float(el.get("scale", 1.0))
            genes.append(Gene(("elements", i, "scale"), 0.5 * scale, 1.5 * scale))
            start = float(el.get("start", 0.0))
            el["start"] = start
            genes.append(Gene(("elements", i, "start"), max(0.0, start - 2.0), start + 2.0))
    return genes


def _repair_composition(doc: dict[str, Any]) -> None:
    for el in doc["elements"]:
        if el.get("type") == "form" and el.get("end") is not None:
            if el["end"] <= el["start"] + 0.5:
                el["start"] = max(0.0, el["end"] - 0.5)


def layout_for(kind: str, init: Init, template: dict[str, Any] | None) -> Layout:
    """The layout of a job of the kind called ``kind`` (the engine's name:
    :data:`engine.kinds.KINDS`): ``template`` is the first initial individual, or None."""
    try:
        layout_of = kind_named(kind).layout
    except UnknownKind as exc:
        raise GenomeError(f"kind {kind!r} cannot evolve") from exc
    return layout_of(init, template)


def _template_layout(kind: str, init: Init, template: dict[str, Any] | None,
                     genes_of: Callable[[dict[str, Any]], list[Gene]],
                     repair: Callable[[dict[str, Any]], None] | None = None) -> Layout:
    """The layout of the numbers ``genes_of`` finds in the template document (the first
    initial individual, else the spec's ``init.template``), in its canonical form."""
    doc = template if template is not None else init.template
    if doc is None:
        raise GenomeError("init.template: give a template document or initial ids")
    title = kind_named(kind).title
    try:
        doc = normalizer(kind)(doc)
    except ValueError as exc:  # a pydantic ValidationError
        raise GenomeError(f"init.template: not a valid {title} document: "
                          f"{str(exc).splitlines()[0]}") from exc
    genes = genes_of(doc)
    if not genes:
        raise GenomeError(f"nothing to evolve: this {title} document has no evolvable numbers")
    return Layout(template=doc, genes=tuple(genes), kind=kind, repair=repair, signature=_shape,
                  normalize=normalizer(kind))


def guide_layout(init: Init, template: dict[str, Any] | None) -> Layout:
    """A guide curve's shaping numbers (module docstring)."""
    return _template_layout("guide", init, template, lambda doc: _guide_genes(doc, init))


def sleeve_layout(init: Init, template: dict[str, Any] | None) -> Layout:
    """A sleeve's interior distances, inside the cord (|d| ≤ ½)."""
    return _template_layout("sleeve", init, template,
                            lambda doc: _line_genes(doc, interior_only=True, bound=0.5))


def form_layout(init: Init, template: dict[str, Any] | None) -> Layout:
    """Every distance of a form, near the template's."""
    return _template_layout("form", init, template,
                            lambda doc: _line_genes(doc, interior_only=False, bound=None))


def composition_layout(init: Init, template: dict[str, Any] | None) -> Layout:
    """A composition's pose: offsets, a form's start and scale."""
    return _template_layout("composition", init, template, _composition_genes,
                            _repair_composition)


def _shape(doc: Any) -> Any:
    """The structure of a document without its numbers (what a layout must share)."""
    if isinstance(doc, dict):
        return tuple(sorted((k, _shape(v)) for k, v in doc.items()
                            if not isinstance(v, int | float) or isinstance(v, bool)))
    if isinstance(doc, list):
        return (len(doc), tuple(_shape(v) for v in doc))
    return doc if isinstance(doc, str | bool) or doc is None else "#"
