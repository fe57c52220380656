"""Render: cords → bands → runs → scene → SVG (canonical) and PNG (docs/DESIGN.md §3 step 5)."""

from .cut_ends import cut_boundary
from .depth import crossing_bumps, depth_cue, line_weight, smootherstep
from .inflate import Band, Edge, inflate
from .noise import NoiseFunction, arrivals, brownian_bridge, cord_noise, noise_function
from .occlusion import occlusion_cuts, over_strands
from .pieces import (
    PIECE_OVERLAP,
    CordInput,
    Piece,
    Span,
    split_pieces,
    symmetric_cuts,
)
from .png import MAX_PNG_SIDE, MAX_PNG_WIDTH, pixel_size, render_png
from .raster import scene_png
from .runs import (
    Profile,
    Run,
    RunPolygon,
    fill_inset,
    local_clearances,
    profiles,
    run_polygons,
    visible_runs,
)
from .scene import Scene, design_scene
from .sleeves import laid_lines, place_lines, sleeve_strokes
from .style import (
    SLEEVE_TURNS,
    ArtifactStyle,
    DepthStyle,
    RenderStyle,
    SleeveStyle,
)
from .svg import render_svg, scene_svg

__all__ = [
    "MAX_PNG_SIDE",
    "MAX_PNG_WIDTH",
    "PIECE_OVERLAP",
    "SLEEVE_TURNS",
    "ArtifactStyle",
    "Band",
    "CordInput",
    "DepthStyle",
    "Edge",
    "NoiseFunction",
    "Piece",
    "Profile",
    "RenderStyle",
    "Run",
    "RunPolygon",
    "Scene",
    "SleeveStyle",
    "Span",
    "arrivals",
    "brownian_bridge",
    "cord_noise",
    "crossing_bumps",
    "cut_boundary",
    "depth_cue",
    "design_scene",
    "fill_inset",
    "inflate",
    "laid_lines",
    "line_weight",
    "local_clearances",
    "noise_function",
    "occlusion_cuts",
    "over_strands",
    "pixel_size",
    "place_lines",
    "profiles",
    "render_png",
    "render_svg",
    "run_polygons",
    "scene_png",
    "scene_svg",
    "sleeve_strokes",
    "smootherstep",
    "split_pieces",
    "symmetric_cuts",
    "visible_runs",
]
