"""Compositions (seed §3–§5): knotwork designs, guide curves and posed forms on one canvas.

* :mod:`.strands` — every element's curves (design cords, guides, form symmetries), and whose
* :mod:`.build` — all crossings solved together; conflicts named by element
* :mod:`.pieces` — strands split halfway between crossings; outlines, halos, lines per piece
* :mod:`.render` — filled (two passes, painter's order) or line art with hidden lines cut
"""

from .build import Composition, build_composition, composition_info
from .clip import clip_polyline, clip_ring
from .pieces import PieceGeometry, piece_intervals, strand_pieces
from .render import cut_lines, render_composition_png, render_composition_svg
from .strands import Strand, curve_portion, gather_strands

__all__ = [
    "Composition",
    "PieceGeometry",
    "Strand",
    "build_composition",
    "clip_polyline",
    "clip_ring",
    "composition_info",
    "curve_portion",
    "cut_lines",
    "gather_strands",
    "piece_intervals",
    "render_composition_png",
    "render_composition_svg",
    "strand_pieces",
]
