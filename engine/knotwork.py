"""Knotwork designs end to end: genotype → trace → crossings → cords → picture.

This is the engine's facade for grid designs (seed §4 steps 1, 2, 4 and 5): the
service and the command line call these functions and nothing deeper. It takes the
validated document and turns it into engine values through
:mod:`engine.adapters.from_schemas`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from types import SimpleNamespace
from typing import TYPE_CHECKING, Any

import numpy as np

from engine.adapters import from_schemas
from engine.crossings import CrossingSolution
from engine.grid_crossings import solve_grid
from engine.pd import pd_array
from engine.tracer import Trace, trace
from schemas.design import DesignGenotype

# The smooth curves (scipy.optimize) and the renderer (cairo) are imported where they
# are used: `celtic info` traces and solves, and starts in a fraction of the time.
if TYPE_CHECKING:
    from engine.curves import CordCurve
    from engine.render import CordInput, RenderStyle, Scene

__all__ = ["Knotwork", "build", "design_info", "render_design_png", "render_design_svg"]


@dataclass(frozen=True, eq=False)
class Knotwork:
    """A design traced and solved; geometry is computed on first use."""

    design: DesignGenotype
    trace: Trace
    solution: CrossingSolution

    @cached_property
    def style(self) -> RenderStyle:
        """The design's style as the renderer takes it (converted once)."""
        return _render_style(self.design)

    @cached_property
    def curves(self) -> list[CordCurve]:
        """The smooth guide curve of every cord."""
        return self.curves_at(0.02)

    def curves_at(self, spacing: float) -> list[CordCurve]:
        """The guide curves sampled at most ``spacing`` apart (not cached)."""
        from engine.curves import cord_curves

        st = self.design.style
        return cord_curves(
            self.trace,
            cord_width=st.cord_width,
            outline_width=st.outline_width,
            gap=st.gap,
            corner=st.corner,
            spacing=spacing,
        )

    def render_inputs(self, curves: list[CordCurve] | None = None) -> list[CordInput]:
        """Per cord: its curve (``curves``, default :attr:`curves`), the arc lengths
        of its crossings and their states, and the plan of its sleeves (laid over
        its visible runs by the renderer)."""
        from engine.elements.sleeve_layout import sleeve_plan
        from engine.render import CordInput

        st = self.design.style
        sleeves = self.style.sleeves
        out = []
        for cord, curve in zip(self.trace.cords, curves or self.curves, strict=True):
            at = np.flatnonzero(cord.crossing)
            plan = None
            if sleeves is not None:
                plan = sleeve_plan(*_half_segments(curve, cord), sleeves.mapping, st.cord_width,
                                   period=SLEEVE_PERIOD, joints=curve.tips.s)
            out.append(
                CordInput(
                    curve=curve.curve,
                    crossing_s=curve.site_s[at],
                    above=self.solution.curve_states(cord.index).copy(),
                    tips=curve.tips,
                    sleeve_plan=plan,
                )
            )
        return out

    def info(self, *, with_pd: bool = True) -> dict[str, Any]:
        """The summary printed by ``celtic info --json`` and served by the API; ``pd``
        is an (n, 4) array (see :func:`engine.pd.pd_array`)."""
        cords = self.trace.cords
        return {
            "width": self.trace.grid.width,
            "height": self.trace.grid.height,
            "breaks": len(self.trace.grid.breaks),
            "cords": len(cords),
            "open": sum(1 for c in cords if not c.closed),
            "crossings": self.trace.crossing_count,
            "free_loops": len(self.trace.free_loops),
            "lengths": [c.length for c in cords],
            "flip": self.design.flip,
            # (n, 4) int32: a 1000 × 1000 grid has 2 million crossings, so the code
            # stays an array to the point of serialisation (orjson writes it as is).
            "pd": pd_array(self.trace, self.solution) if with_pd else np.zeros((0, 4), np.int32),
        }


#: Length (cells) of one sleeve unit along a knotwork cord: half a step between
#: crossings (a step is a cell's diagonal, sqrt(2)/2), the half segment next to a
#: crossing. Each visible portion of one sleeve holds a whole number of units, so
#: its chevrons are evenly spaced and all this long
#: (:mod:`engine.elements.sleeve_layout`).
SLEEVE_PERIOD = float(np.sqrt(2.0) / 4.0)


def _half_segments(curve: CordCurve, cord: Any) -> tuple[SimpleNamespace, SimpleNamespace]:
    """The cord's cell segments halved, each half given the turn of its own site.

    Segment k (site k to site k + 1) is split at its middle: the half next to
    site k gets ``turns[k]`` and the half next to site k + 1 gets
    ``turns[k + 1]``, so a chevron sits on each of the two halves round the apex of
    a turn, pointing along the cord (seed Figure 7; the left and right sleeves
    point opposite ways), and the halves next to a crossing (no turn) carry the
    plain cord — a chevron centred on the whole segment would fall into the gap
    cut at the crossing. Returned as the ``(cord_curve, cord)`` pair
    :func:`engine.elements.sleeve_layout.sleeve_plan` reads: with the turns
    interleaved with zeros, its rule ``sign(turns[k] + turns[k + 1])`` picks
    exactly these.
    """
    bounds = np.asarray(curve.segment_bounds, dtype=np.float64)
    mids = (bounds[:-1] + bounds[1:]) / 2
    halved = np.empty(2 * mids.size + 1)
    halved[0:-1:2], halved[1::2], halved[-1] = bounds[:-1], mids, bounds[-1]
    turns = np.zeros(2 * mids.size, dtype=np.int64)
    turns[0::2] = np.asarray(cord.turns, dtype=np.int64)
    return (
        SimpleNamespace(curve=curve.curve, segment_bounds=halved),
        SimpleNamespace(turns=turns, closed=bool(cord.closed)),
    )


def build(design: DesignGenotype) -> Knotwork:
    """Trace the design's grid and solve its crossings."""
    traced = trace(from_schemas.grid(design.grid))
    return Knotwork(design=design, trace=traced, solution=solve_grid(traced, flip=design.flip))


def design_info(design: DesignGenotype) -> dict[str, Any]:
    """:meth:`Knotwork.info` as JSON (the PD code as lists): the ``/info`` summary."""
    info = build(design).info(with_pd=True)
    return {**info, "pd": info["pd"].tolist()}  # the service's grid limit keeps it small


def _render_style(design: DesignGenotype) -> RenderStyle:
    return from_schemas.render_style(design.style)


def render_design_svg(design: DesignGenotype, knot: Knotwork | None = None) -> str:
    """The canonical phenotype: an SVG document in cell units."""
    from engine.render import scene_svg

    return scene_svg(_scene(design, knot))


def render_design_png(design: DesignGenotype, size: int, knot: Knotwork | None = None) -> bytes:
    """The phenotype as a PNG ``size`` pixels on its longer side, painted from the
    same scene as the SVG (no SVG text is written or parsed) — or, for a plain
    design at a few pixels per cell, stroked from its centre lines
    (:mod:`engine.render.coarse`)."""
    from engine.render import scene_png
    from engine.render.coarse import applies, coarse_png, sample_spacing

    knot = knot or build(design)
    style, bounds = knot.style, _bounds(design)
    if applies(style, bounds, size):
        spacing = sample_spacing(bounds, style.margin, size)
        return coarse_png(knot.render_inputs(knot.curves_at(spacing)), style, bounds, size)
    return scene_png(_scene(design, knot), size)


def _bounds(design: DesignGenotype) -> tuple[float, float, float, float]:
    return (0.0, 0.0, float(design.grid.width), float(design.grid.height))


def _scene(design: DesignGenotype, knot: Knotwork | None) -> Scene:
    from engine.render import design_scene

    knot = knot or build(design)
    return design_scene(knot.render_inputs(), knot.style, _bounds(design))
