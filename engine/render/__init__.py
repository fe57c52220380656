"""Render: cords → bands → runs → SVG (canonical) → PNG (DESIGN.md §3 step 5)."""

from .inflate import Band, Edge, inflate
from .pieces import (
    PIECE_OVERLAP,
    CordInput,
    Piece,
    Span,
    occlusion_cuts,
    over_strands,
    split_pieces,
    symmetric_cuts,
)
from .png import MAX_PNG_WIDTH, render_png
from .runs import Run, RunPolygon, cut_boundary, run_polygons, visible_runs
from .style import INSULAR_PALETTE, RenderStyle
from .svg import render_svg

__all__ = [
    "INSULAR_PALETTE",
    "MAX_PNG_WIDTH",
    "PIECE_OVERLAP",
    "Band",
    "CordInput",
    "Edge",
    "Piece",
    "RenderStyle",
    "Run",
    "RunPolygon",
    "Span",
    "cut_boundary",
    "inflate",
    "occlusion_cuts",
    "over_strands",
    "render_png",
    "render_svg",
    "run_polygons",
    "split_pieces",
    "symmetric_cuts",
    "visible_runs",
]
