"""The drawing defaults the engine falls back on: the documents' own.

Every default width, colour and sleeve of the engine's styles and builders is
read from here, and here from :mod:`schemas.defaults` — the one place they are
written — so ``RenderStyle()``, ``cord_curves(trace)`` and a document that leaves
its style out all mean the same drawing. (The one module of the engine's
drawing and curve code that reads the schema floor; it holds plain values.)
"""

from __future__ import annotations

from schemas.defaults import (
    ABOVE_SCALE,
    AMPLITUDE,
    BACKGROUND,
    BELOW_SCALE,
    CORD_WIDTH,
    CORNER,
    GAP,
    INK,
    INTERIOR_WIDTH,
    JITTER,
    LINE_WEIGHT,
    LOOP_LENGTH,
    MARGIN,
    NOISE_SEED,
    OUTLINE_WIDTH,
    PALETTE,
    RATE,
    REACH,
    SLEEVE_LEFT,
    SLEEVE_RIGHT,
    SLEEVE_STRAIGHT,
)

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
