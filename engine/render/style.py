"""How a knot is drawn: widths, gaps, colours (docs/DESIGN.md §3 step 5).

All lengths are in cell units (one unit = one grid cell), so a style means the
same picture at any output size.

These are the engine's drawing parameters, plain values: a document's style is
checked once, by its schema (:class:`schemas.style.Style`), and turned into these
by :mod:`engine.adapters.from_schemas`; the defaults are the documents' own
(:mod:`engine.defaults`), so an engine call that leaves a value out draws what a
document that leaves it out does.
"""

from __future__ import annotations

from dataclasses import dataclass

import engine.defaults as D

__all__ = [
    "SLEEVE_TURNS",
    "ArtifactStyle",
    "DepthStyle",
    "RenderStyle",
    "SleeveStyle",
]


@dataclass(frozen=True)
class ArtifactStyle:
    """Hand-drawn vector noise (docs/DESIGN.md §4, "Hand-drawn noise"; :mod:`engine.render.noise`).

    Attributes:
        amplitude: typical width variation W_s, cell units (the standard
            deviation at the middle of a walk of mean length).
        rate: arrivals of new variation per cell of arc length (λ of the
            exponential intervals).
        loop_length: length of the short noise function looped along each cord,
            cells (shortened on a closed cord to divide its length).
        jitter: typical perpendicular displacement of the whole band (the line
            position), cell units, by the same process.
        seed: seed of the noise; cord i draws from ``default_rng([seed, i])``.
    """

    amplitude: float = D.AMPLITUDE
    rate: float = D.RATE
    loop_length: float = D.LOOP_LENGTH
    jitter: float = D.JITTER
    seed: int = D.NOISE_SEED


@dataclass(frozen=True)
class DepthStyle:
    """Depth cue d(s) near crossings (docs/DESIGN.md §4, "Depth cue"; :mod:`engine.render.depth`).

    Attributes:
        reach: arc length before (and after) a crossing over which the cue eases
            in (and out), cells.
        above_scale: width multiplier at a crossing where the cord is above.
        below_scale: width multiplier at a crossing where the cord is below.
        line_weight: relative thickening of the outline on the above strand at
            a crossing (0: none, 1: twice as thick), eased like the width.
    """

    reach: float = D.REACH
    above_scale: float = D.ABOVE_SCALE
    below_scale: float = D.BELOW_SCALE
    line_weight: float = D.LINE_WEIGHT


#: The turns a cell segment of a cord can take, each mapped to a sleeve.
SLEEVE_TURNS: tuple[str, ...] = ("straight", "left", "right")


@dataclass(frozen=True)
class SleeveStyle:
    """Sleeves along the cords (issue 4; :mod:`engine.render.sleeves`).

    Attributes:
        straight, left, right: the sleeve (by name) a cell segment gets from the
            turn the cord takes there.
        interior_width: stroke width of the sleeves' interior lines, cells (the
            exterior lines are the band's own outlines).
    """

    straight: str = D.SLEEVE_STRAIGHT
    left: str = D.SLEEVE_LEFT
    right: str = D.SLEEVE_RIGHT
    interior_width: float = D.INTERIOR_WIDTH

    @property
    def mapping(self) -> dict[str, str]:
        """turn → sleeve name, as :func:`engine.elements.sleeve.sleeve_lines` takes it."""
        return {turn: getattr(self, turn) for turn in SLEEVE_TURNS}


@dataclass(frozen=True)
class RenderStyle:
    """Drawing parameters of a knot.

    Attributes:
        cord_width: band width w in cell units (edge to edge, centre of the outlines).
        outline_width: width of the dark rim along each edge, centred on the
            edge, cell units.
        gap: clear gap between an under-cord's cut end and the outer side of the
            over-cord's outline, cell units.
        corner: ``"rounded"`` or ``"pointed"``; used by the curve builder, the
            renderer only sees the resulting kinks (``SampledCurve.kinks``).
        palette: fill colours ``#rrggbb``; cord i is filled with
            ``palette[i % len(palette)]``.
        outline: colour of the edges.
        background: colour of the canvas (vellum).
        margin: empty border around the design bounds, cell units.
        artifacts: hand-drawn noise of widths and line position; None (the
            default) draws exact bands.
        depth: depth cue near crossings; None (the default) draws constant widths.
        sleeves: how the cords' sleeve lines (``CordInput.sleeve_lines``) are
            stroked; None (the default) draws none.

    The values are not checked here: :class:`schemas.style.Style` holds the rules
    (ranges, ``#rrggbb`` colours, the corner styles, the two cross-field rules).
    """

    cord_width: float = D.CORD_WIDTH
    outline_width: float = D.OUTLINE_WIDTH
    gap: float = D.GAP
    corner: str = D.CORNER
    palette: tuple[str, ...] = D.PALETTE
    outline: str = D.INK
    background: str = D.BACKGROUND
    margin: float = D.MARGIN
    artifacts: ArtifactStyle | None = None
    depth: DepthStyle | None = None
    sleeves: SleeveStyle | None = None

    @property
    def cut_half_length(self) -> float:
        """Half the arc length removed from an under-cord at a crossing.

        The over-cord's outline reaches (w + outline_width)/2 from its centre line;
        strands cross at right angles, so cutting the under-cord at that distance
        plus ``gap`` leaves a clear gap of exactly ``gap``.
        """
        return (self.cord_width + self.outline_width) / 2 + self.gap

    @property
    def hand_drawn(self) -> bool:
        """Whether widths or line positions vary along the cords (artifacts or depth)."""
        return self.artifacts is not None or self.depth is not None

    def colour_of(self, cord_index: int) -> str:
        """Fill colour of cord ``cord_index``."""
        return self.palette[cord_index % len(self.palette)]
