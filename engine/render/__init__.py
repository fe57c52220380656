"""Render: cords → bands → pieces → SVG (canonical) → PNG (DESIGN.md §3 step 5)."""

from .inflate import Band, Edge, inflate
from .pieces import (
    PIECE_OVERLAP,
    CordInput,
    Piece,
    Span,
    occlusion_cuts,
    split_pieces,
    symmetric_cuts,
)
from .png import MAX_PNG_WIDTH, render_png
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
    "Span",
    "inflate",
    "occlusion_cuts",
    "render_png",
    "render_svg",
    "split_pieces",
    "symmetric_cuts",
]
