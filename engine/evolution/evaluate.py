"""Evaluation: a genotype document → the costs of the requested fitness terms.

What runs in the workers. Input and output are JSON-able (the batch entry point
takes and returns JSON text), so nothing but strings crosses a process or
machine boundary. Each kind supplies its curves and its grid (or frame) — its
``*_costs`` function here, named by its entry in :mod:`engine.kinds` — and the
terms of :mod:`.terms` do the rest.

Composite terms: ``grid_fit`` = endpoint + clearance + fill; ``curvature`` =
see :func:`~.terms.curves.curvature_cost`. Population terms (``novelty``) and the
designer's ratings are added by the loop, which sees the whole population.

An individual that cannot be built (a guide that does not close, crossings that
conflict) gets :data:`FAILED_COST` on every term it cannot measure, and its
error is kept.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

import engine.defaults as D
from engine.curves.sampled import SampledCurve
from engine.errors import CelticError, CompositionConflict
from engine.guides.resample import resample_points
from engine.kinds import kind_named

from . import terms as T

__all__ = ["FAILED_COST", "POPULATION_TERMS", "Context", "composition_costs", "design_costs",
           "evaluate", "evaluate_batch", "form_costs", "guide_costs", "sleeve_costs"]

#: The cost of a term on an individual that cannot be built.
FAILED_COST = 99.0
#: Terms the loop computes over the whole population, not here.
POPULATION_TERMS = frozenset({"novelty", "designer"})
#: Conflicting crossings: solvable's cost (score 0.1).
UNSOLVABLE_COST = 9.0

Context = Mapping[str, Any]
#: The terms :func:`~.terms.curves.curvature_cost` measures together.
CURVATURE_TERMS = frozenset({"curvature", "bending_energy", "smoothness", "min_radius"})


def _band_terms(curves: Sequence[SampledCurve], width: float,
                frame: tuple[float, float, float, float], wanted: set[str],
                ctx: Context) -> dict[str, float]:
    """The terms designs and free curves measure alike: curvature, fill and coverage
    (the last two from one union of the bands)."""
    out: dict[str, float] = {}
    if wanted & CURVATURE_TERMS:
        out |= T.curvature_cost(curves, width)
    fill, cover = bool(wanted & {"grid_fit", "fill"}), "coverage" in wanted
    bands = T.grid_fit.band_union(curves, width) if fill or cover else None
    if fill:
        out["fill"] = T.fill_cost(curves, width, frame, ctx.get("fill_target", 0.7), bands=bands)
    if cover:
        out["coverage"] = 1.0 - T.coverage(curves, width, frame, bands=bands)
    return out


def design_costs(doc: dict[str, Any], wanted: set[str], ctx: Context) -> dict[str, float]:
    """The costs of a design: its cords' curves and bands on its grid."""
    from engine.knotwork import build
    from schemas.design import DesignGenotype

    design = DesignGenotype.model_validate(doc)
    knot = build(design)
    st, g = design.style, design.grid
    curves = [cc.curve for cc in knot.curves]
    frame = (0.0, 0.0, float(g.width), float(g.height))
    breaks = [(b.at[0], b.at[1], b.kind) for b in g.breaks]
    out = _band_terms(curves, st.cord_width, frame, wanted, ctx)
    if wanted & {"grid_fit", "endpoint"}:
        pos, ang = T.site_errors(knot.curves, knot.trace.cords)
        out["endpoint"] = T.endpoint_cost(pos, ang, st.cord_width)
    if wanted & {"grid_fit", "clearance"}:
        segs = T.grid_fit.mirror_segments(g.width, g.height, breaks)
        reach = 0.5 * (st.cord_width + st.outline_width + st.gap)
        # The standard segments put the apex exactly at `reach`: allow rounding.
        out["clearance"] = T.clearance_cost(curves, segs, reach * (1 - 1e-6))
    if "grid_fit" in wanted:
        out["grid_fit"] = out["endpoint"] + out["clearance"] + out["fill"]
    if "single_cord" in wanted:
        out["single_cord"] = T.single_cord_cost(len(knot.trace.cords))
    if "symmetry" in wanted:
        out["symmetry"] = T.break_symmetry(g.width, g.height, breaks)
    if "solvable" in wanted:
        out["solvable"] = 0.0  # the checkerboard phase always alternates on a grid
    out["cords"] = float(len(knot.trace.cords))
    return out


def _frame(ctx: Context, curves: Sequence[SampledCurve]) -> tuple[float, float, float, float]:
    if ctx.get("frame") is not None:
        return tuple(float(v) for v in ctx["frame"])  # type: ignore[return-value]
    pts = np.vstack([c.xy for c in curves])
    lo, hi = pts.min(axis=0) - 0.5, pts.max(axis=0) + 0.5
    return (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))


def _inside_clearance(curves: Sequence[SampledCurve], frame, reach: float) -> float:
    """max(0, 1 − d/reach), d the smallest signed distance to the frame's sides
    (negative outside), so a curve leaving the frame costs more the further it goes."""
    pts = np.vstack([c.xy for c in curves])
    x0, y0, x1, y1 = frame
    d = np.minimum.reduce([pts[:, 0] - x0, x1 - pts[:, 0], pts[:, 1] - y0, y1 - pts[:, 1]])
    return max(0.0, 1.0 - float(d.min()) / reach)


def _free_curves(curves: Sequence[SampledCurve], width: float, wanted: set[str],
                 ctx: Context) -> dict[str, float]:
    """Terms of curves without a grid: fitted to the job's frame."""
    frame = _frame(ctx, curves)
    out = _band_terms(curves, width, frame, wanted, ctx)
    # Free curves have no sites to hit: the endpoint term is 0 by definition.
    out["endpoint"] = 0.0
    if wanted & {"grid_fit", "clearance"}:
        out["clearance"] = _inside_clearance(curves, frame, 0.5 * width + 0.04)
    if "grid_fit" in wanted:
        out["grid_fit"] = out["endpoint"] + out["clearance"] + out["fill"]
    if "symmetry" in wanted:
        out["symmetry"] = T.shape_symmetry(curves, width)
    if "single_cord" in wanted:
        out["single_cord"] = T.single_cord_cost(len(curves))
    out.setdefault("solvable", 0.0)
    return out


def guide_costs(doc: dict[str, Any], wanted: set[str], ctx: Context) -> dict[str, float]:
    """The costs of a guide curve, fitted to the job's frame."""
    from engine.guide_curves import build_guide
    from schemas.guide import GuideCurveGenotype

    g = GuideCurveGenotype.model_validate(doc)
    curve = build_guide(g)
    return _free_curves([curve], float(getattr(g.root, "width", 0.3)), wanted, ctx)


#: Drawing scale of a sleeve or form line for its curvature terms: one unit of s is
#: one cell along, one unit of d is one default cord width across.
LINE_WIDTH_SCALE = D.CORD_WIDTH


def _line_curves(doc: dict[str, Any], along: float) -> list[SampledCurve]:
    out = []
    for line in doc["lines"]:
        pts = np.column_stack([np.asarray(line["s"]) * along,
                               np.asarray(line["d"]) * LINE_WIDTH_SCALE])
        out.append(resample_points(pts, closed=bool(line.get("closed")), spacing=0.02))
    return out


def _lines(doc: dict[str, Any], wanted: set[str], ctx: Context, *, sleeve: bool
           ) -> dict[str, float]:
    if sleeve:
        from schemas.sleeve import SleeveGenotype

        SleeveGenotype.model_validate(doc)
        along = 1.0
    else:
        from schemas.form import FormGenotype

        along = float(FormGenotype.model_validate(doc).symmetry.length)
    curves = _line_curves(doc, along)
    out = T.curvature_cost(curves, 0.02) if wanted & CURVATURE_TERMS else {}
    seam = clear = 0.0
    if sleeve:
        # Sleeves repeat along a cord: a line from s = 0 to s = 1 must meet its next copy
        # (seamless joins, seed §3), and interior lines stay inside the cord's edges.
        for ln in doc["lines"]:
            if not ln.get("closed") and ln["s"][0] <= 1e-9 and ln["s"][-1] >= 1 - 1e-9:
                seam += abs(ln["d"][0] - ln["d"][-1])
            if not ln.get("exterior"):
                clear = max(clear, max(abs(v) for v in ln["d"]) - 0.45)
    out["endpoint"] = seam
    out["clearance"] = max(0.0, clear) / 0.05
    out["fill"] = 0.0
    out["grid_fit"] = out["endpoint"] + out["clearance"]
    if "symmetry" in wanted:
        out["symmetry"] = T.shape_symmetry(curves, LINE_WIDTH_SCALE)
    for t in ("single_cord", "solvable", "coverage"):
        out.setdefault(t, 0.0)
    return out


def sleeve_costs(doc: dict[str, Any], wanted: set[str], ctx: Context) -> dict[str, float]:
    """The costs of a sleeve's lines: smooth, seamless from one copy to the next, inside
    the cord."""
    return _lines(doc, wanted, ctx, sleeve=True)


def form_costs(doc: dict[str, Any], wanted: set[str], ctx: Context) -> dict[str, float]:
    """The costs of a form's lines along its symmetry."""
    return _lines(doc, wanted, ctx, sleeve=False)


def composition_costs(doc: dict[str, Any], wanted: set[str], ctx: Context) -> dict[str, float]:
    """The costs of a composition: every strand as a free curve; unsolvable crossings
    cost ``solvable`` and fail the rest."""
    from engine.composition import build_composition

    try:
        comp = build_composition(doc)
    except CompositionConflict:
        return {t: (UNSOLVABLE_COST if t == "solvable" else FAILED_COST) for t in wanted}
    curves = [s.curve for s in comp.strands]
    width = float(np.median([s.width for s in comp.strands if s.width > 0] or [0.3]))
    out = _free_curves(curves, width, wanted, ctx)
    out["solvable"] = 0.0
    return out


def evaluate(kind: str, doc: dict[str, Any], wanted: Sequence[str],
             ctx: Context | None = None) -> dict[str, Any]:
    """Costs of the ``wanted`` terms (population terms excepted) of one document of the
    kind called ``kind`` (the engine's name: :data:`engine.kinds.KINDS`).

    Returns ``{"costs": {term: cost}, "error": str | None}``; the costs may carry
    parts of the composites and facts (``cords``) besides the wanted terms.

    Raises:
        UnknownKind: for a kind the engine does not know (a job's fault, not an
            individual's).
    """
    want = set(wanted) - POPULATION_TERMS
    costs_of = kind_named(kind).costs
    try:
        costs = costs_of(doc, want, ctx or {})
        error = None
    except (CelticError, ValueError) as exc:  # pydantic's ValidationError is a ValueError
        costs = {t: FAILED_COST for t in want}
        error = str(exc).splitlines()[0][:300]
    for t in want:
        costs.setdefault(t, 0.0)
    return {"costs": {k: float(v) for k, v in sorted(costs.items())}, "error": error}


def evaluate_batch(payload: str) -> str:
    """The worker entry point: JSON ``{"kind", "terms", "context", "docs": [...]}`` →
    JSON list of :func:`evaluate` results, in order."""
    job = json.loads(payload)
    results = [evaluate(job["kind"], doc, job["terms"], job.get("context"))
               for doc in job["docs"]]
    return json.dumps(results, sort_keys=True)
