"""Knotwork designs end to end: genotype → trace → crossings → cords → picture.

This is the engine's facade for grid designs (seed §4 steps 1, 2, 4 and 5): the
service and the command line call these functions and nothing deeper.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from engine.crossings import CrossingSolution
from engine.curves import CordCurve, cord_curves
from engine.grid import Grid
from engine.grid_crossings import solve_grid
from engine.pd import pd_code
from engine.render import (
    ArtifactStyle,
    CordInput,
    DepthStyle,
    RenderStyle,
    render_png,
    render_svg,
)
from engine.tracer import Trace, trace
from schemas.design import DesignGenotype
from schemas.grid import GridGenotype

__all__ = ["Knotwork", "build", "grid_from_genotype", "render_design_png", "render_design_svg"]


def grid_from_genotype(genotype: GridGenotype) -> Grid:
    """The engine grid of a validated grid genotype."""
    return Grid(genotype.width, genotype.height, {tuple(b.at): b.kind for b in genotype.breaks})


@dataclass(frozen=True, eq=False)
class Knotwork:
    """A design traced and solved; geometry is computed on first use."""

    design: DesignGenotype
    trace: Trace
    solution: CrossingSolution

    @cached_property
    def curves(self) -> list[CordCurve]:
        """The smooth guide curve of every cord."""
        st = self.design.style
        return cord_curves(
            self.trace,
            cord_width=st.cord_width,
            outline_width=st.outline_width,
            gap=st.gap,
            corner=st.corner,
        )

    def render_inputs(self) -> list[CordInput]:
        """Per cord: its curve, the arc lengths of its crossings and their states."""
        out = []
        for cord, curve in zip(self.trace.cords, self.curves, strict=True):
            at = np.flatnonzero(cord.crossing)
            out.append(
                CordInput(
                    curve=curve.curve,
                    crossing_s=curve.site_s[at],
                    above=self.solution.curve_states(cord.index).copy(),
                    tips=curve.tips,
                )
            )
        return out

    def info(self, *, with_pd: bool = True) -> dict[str, Any]:
        """The summary printed by ``celtic info --json`` and served by the API."""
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
            "pd": [list(x) for x in pd_code(self.trace, self.solution)] if with_pd else [],
        }


def build(design: DesignGenotype) -> Knotwork:
    """Trace the design's grid and solve its crossings."""
    traced = trace(grid_from_genotype(design.grid))
    return Knotwork(design=design, trace=traced, solution=solve_grid(traced, flip=design.flip))


def _render_style(design: DesignGenotype) -> RenderStyle:
    st = design.style
    art, depth = st.artifacts, st.depth
    return RenderStyle(
        cord_width=st.cord_width,
        outline_width=st.outline_width,
        gap=st.gap,
        corner=st.corner,
        palette=tuple(st.palette),
        outline=st.outline,
        background=st.background,
        margin=st.margin,
        artifacts=None
        if art is None
        else ArtifactStyle(
            amplitude=art.amplitude,
            rate=art.rate,
            loop_length=art.loop_length,
            jitter=art.jitter,
            seed=art.seed,
        ),
        depth=None
        if depth is None
        else DepthStyle(
            reach=depth.reach,
            above_scale=depth.above_scale,
            below_scale=depth.below_scale,
            line_weight=depth.line_weight,
        ),
    )


def render_design_svg(design: DesignGenotype, knot: Knotwork | None = None) -> str:
    """The canonical phenotype: an SVG document in cell units."""
    knot = knot or build(design)
    bounds = (0.0, 0.0, float(design.grid.width), float(design.grid.height))
    return render_svg(knot.render_inputs(), _render_style(design), bounds)


def render_design_png(design: DesignGenotype, size: int, knot: Knotwork | None = None) -> bytes:
    """The phenotype as a PNG ``size`` pixels wide."""
    return render_png(render_design_svg(design, knot), size)
