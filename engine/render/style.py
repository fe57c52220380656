"""How a knot is drawn: widths, gaps, colours (DESIGN.md §3 step 5).

All lengths are in cell units (one unit = one grid cell), so a style means the
same picture at any output size.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from engine.errors import CelticError

__all__ = ["INSULAR_PALETTE", "RenderStyle"]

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

    def colour_of(self, cord_index: int) -> str:
        """Fill colour of cord ``cord_index``."""
        return self.palette[cord_index % len(self.palette)]
