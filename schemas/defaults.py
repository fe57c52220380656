"""The defaults of every drawing, in one place.

The schema models publish them (``schemas.style``, ``schemas.composition``: the
``default`` of each field in the JSON schema) and the engine's own styles
(``engine.render.style``, the sleeve mapping of ``engine.elements.sleeve``) default
to them, so a document that leaves a value out and an engine call that does are
drawn alike. Plain values only: the engine imports this module without pydantic.
Lengths are in cell units.
"""

from __future__ import annotations

from typing import Final

__all__ = [
    "ABOVE_SCALE",
    "AMPLITUDE",
    "BACKGROUND",
    "BELOW_SCALE",
    "CORD_WIDTH",
    "CORNER",
    "GAP",
    "INK",
    "INTERIOR_WIDTH",
    "JITTER",
    "LINE_WEIGHT",
    "LOOP_LENGTH",
    "MARGIN",
    "NOISE_SEED",
    "OUTLINE_WIDTH",
    "PALETTE",
    "RATE",
    "REACH",
    "SLEEVE_LEFT",
    "SLEEVE_RIGHT",
    "SLEEVE_STRAIGHT",
]

# ---- bands -------------------------------------------------------------------------
#: Cord (band) width, edge to edge.
CORD_WIDTH: Final = 0.36
#: The dark rim along each edge of a band.
OUTLINE_WIDTH: Final = 0.04
#: Clear gap between an under-cord's cut end and the over-cord's outline.
GAP: Final = 0.08
#: Corners at mirrors: ``"rounded"`` or ``"pointed"``.
CORNER: Final = "rounded"
#: Empty border around the drawing.
MARGIN: Final = 0.5

# ---- colours -----------------------------------------------------------------------
#: An insular manuscript palette: verdigris, orpiment, red lead, lapis, folium, kermes.
PALETTE: Final = ("#2f7d62", "#d9a521", "#c2452d", "#2c4f8a", "#6b3f7a", "#8f2d3b")
#: The outlines (a design's ``outline``, a composition's ``ink``).
INK: Final = "#1d1a16"
#: The canvas (vellum).
BACKGROUND: Final = "#f4ecd8"

# ---- hand-drawn noise --------------------------------------------------------------
#: Typical width variation.
AMPLITUDE: Final = 0.02
#: Arrivals of new variation per cell of arc length.
RATE: Final = 3.0
#: Length of the short noise function looped along each cord.
LOOP_LENGTH: Final = 4.0
#: Typical displacement of the line.
JITTER: Final = 0.01
#: Seed of the noise.
NOISE_SEED: Final = 0

# ---- depth cue ---------------------------------------------------------------------
#: Arc length before (and after) a crossing over which the cue eases in (and out).
REACH: Final = 0.6
#: Width multiplier where a cord goes over.
ABOVE_SCALE: Final = 1.1
#: Width multiplier where a cord goes under.
BELOW_SCALE: Final = 0.85
#: Relative thickening of the outline on the above strand.
LINE_WEIGHT: Final = 0.3

# ---- sleeves -----------------------------------------------------------------------
#: The sleeve a cell segment gets from its turn: straight, left, right.
SLEEVE_STRAIGHT: Final = "plain-cord"
SLEEVE_LEFT: Final = "chevron-left"
SLEEVE_RIGHT: Final = "chevron-right"
#: Stroke width of sleeves' interior lines (and of a composition's form interiors).
INTERIOR_WIDTH: Final = 0.025
