"""How a knot is drawn: widths, gaps, colours (docs/DESIGN.md §3 step 5).

All lengths are in cell units (one unit = one grid cell), so a style means the
same picture at any output size.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from engine.errors import CelticError

__all__ = [
    "INSULAR_PALETTE",
    "SLEEVE_TURNS",
    "ArtifactStyle",
    "DepthStyle",
    "RenderStyle",
    "SleeveStyle",
]

#: Pigments of the insular gospel books (Lindisfarne, Kells), as flat colours.
INSULAR_PALETTE: tuple[str, ...] = (
    "#3d8a6c",  # verdigris green
    "#e2b03c",  # orpiment yellow
    "#c5502e",  # red lead (minium)
    "#2f5b9a",  # lapis blue
    "#7d4b78",  # folium purple
)

_HEX = re.compile(r"^#[0-9a-fA-F]{6}$")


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

    amplitude: float = 0.02
    rate: float = 3.0
    loop_length: float = 4.0
    jitter: float = 0.01
    seed: int = 0

    def __post_init__(self) -> None:
        if not self.amplitude >= 0 or not self.jitter >= 0:
            raise CelticError("artifact amplitude and jitter must be >= 0")
        if not self.rate >= 0:
            raise CelticError(f"artifact rate must be >= 0, got {self.rate}")
        if not self.loop_length > 0:
            raise CelticError(f"artifact loop_length must be > 0, got {self.loop_length}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise CelticError(f"artifact seed must be an int >= 0, got {self.seed!r}")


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

    reach: float = 0.6
    above_scale: float = 1.1
    below_scale: float = 0.85
    line_weight: float = 0.3

    def __post_init__(self) -> None:
        if not self.reach > 0:
            raise CelticError(f"depth reach must be > 0, got {self.reach}")
        if not (self.above_scale > 0 and self.below_scale > 0):
            raise CelticError("depth scales must be > 0")
        if not self.line_weight >= 0:
            raise CelticError(f"depth line_weight must be >= 0, got {self.line_weight}")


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

    straight: str = "plain-cord"
    left: str = "chevron-left"
    right: str = "chevron-right"
    interior_width: float = 0.025

    def __post_init__(self) -> None:
        if not self.interior_width > 0:
            raise CelticError(f"sleeve interior_width must be > 0, got {self.interior_width}")
        for turn in SLEEVE_TURNS:
            name = getattr(self, turn)
            if not isinstance(name, str) or not name:
                raise CelticError(f"the sleeve for {turn!r} turns must be a name, got {name!r}")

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

    Raises:
        CelticError: on a non-positive width, a negative gap or margin, an
            unknown corner style or a colour that is not ``#rrggbb``.
    """

    cord_width: float = 0.36
    outline_width: float = 0.04
    gap: float = 0.08
    corner: str = "rounded"
    palette: tuple[str, ...] = INSULAR_PALETTE
    outline: str = "#1d1a16"
    background: str = "#f4ecd8"
    margin: float = 0.5
    artifacts: ArtifactStyle | None = None
    depth: DepthStyle | None = None
    sleeves: SleeveStyle | None = None

    def __post_init__(self) -> None:
        if not self.cord_width > 0:
            raise CelticError(f"cord_width must be > 0, got {self.cord_width}")
        if not self.outline_width >= 0:
            raise CelticError(f"outline_width must be >= 0, got {self.outline_width}")
        if not self.gap >= 0:
            raise CelticError(f"gap must be >= 0, got {self.gap}")
        if not self.margin >= 0:
            raise CelticError(f"margin must be >= 0, got {self.margin}")
        if self.corner not in ("rounded", "pointed"):
            raise CelticError(f"corner must be 'rounded' or 'pointed', got {self.corner!r}")
        if self.artifacts is not None and not isinstance(self.artifacts, ArtifactStyle):
            raise CelticError("artifacts must be an ArtifactStyle or None")
        if self.depth is not None and not isinstance(self.depth, DepthStyle):
            raise CelticError("depth must be a DepthStyle or None")
        if self.sleeves is not None and not isinstance(self.sleeves, SleeveStyle):
            raise CelticError("sleeves must be a SleeveStyle or None")
        if not self.palette:
            raise CelticError("palette must hold at least one colour")
        for colour in (*self.palette, self.outline, self.background):
            if not isinstance(colour, str) or not _HEX.match(colour):
                raise CelticError(f"colours must be '#rrggbb', got {colour!r}")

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
