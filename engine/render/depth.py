"""Depth cue d(s) and line weight near crossings (docs/DESIGN.md §4 "Depth cue"; seed §3).

The seed multiplies the width by d(s) near crossings, "starting a set arc
length distance before the crossing", with separate widths for the above and
below states, the easing in and out done by its curvature-dynamics system. A
curvature-dynamics easement is a transition whose value, slope and curvature
are continuous at both ends (a G2 join); the polynomial that does exactly
that is **smootherstep**, S(x) = 6x⁵ − 15x⁴ + 10x³ on [0, 1], with S, S′ and
S″ continuous and S′ = S″ = 0 at 0 and 1. So each crossing at arc length s_c
contributes the bump

    b(s) = 1 − S(|s − s_c| / reach),

1 at the crossing, 0 from ``reach`` away, C2 everywhere (S′(0) = S″(0) = 0,
so |·| leaves no corner). The bumps of the above crossings combine into
``A(s) = 1 − Π (1 − b_k)`` (in [0, 1], exactly 1 at each of them), those of
the below crossings into ``B(s)`` likewise, and

    d(s) = 1 + (above_scale − 1)·A(s) + (below_scale − 1)·B(s).

d is 1 farther than ``reach`` from every crossing, and exactly
``above_scale`` (``below_scale``) at a crossing whose nearest crossing of the
other state lies at least ``reach`` away — on a grid knot, consecutive
crossings of a cord are √2/2 ≈ 0.71 apart and alternate.

Line weight: the outline of the above strand thickens near its crossings,
``outline(s) = outline_width · (1 + line_weight · A(s))``.
"""

from __future__ import annotations

import numpy as np

from .style import DepthStyle

__all__ = ["crossing_bumps", "depth_cue", "depth_factors", "line_weight", "smootherstep"]


def smootherstep(x: np.ndarray | float) -> np.ndarray:
    """S(x) = 6x⁵ − 15x⁴ + 10x³, clamped to [0, 1] outside [0, 1] (C2)."""
    x = np.clip(np.asarray(x, dtype=np.float64), 0.0, 1.0)
    return x * x * x * (x * (6 * x - 15) + 10)


def crossing_bumps(
    s: np.ndarray, crossing_s: np.ndarray, reach: float, length: float, closed: bool
) -> np.ndarray:
    """Combined bump ``1 − Π_k (1 − b_k(s))`` of the crossings at ``crossing_s``.

    Args:
        s: (N,) arc lengths where it is evaluated.
        crossing_s: (m,) arc lengths of the crossings (may be empty).
        reach: the arc length over which each bump eases to 0.
        length, closed: the cord's length and whether it is closed (distances
            then wrap around).

    Returns:
        (N,) values in [0, 1].
    """
    s = np.asarray(s, dtype=np.float64)
    rest = np.ones(s.shape)
    for c in np.asarray(crossing_s, dtype=np.float64).ravel().tolist():
        d = np.abs(s - c)
        if closed:
            d = np.mod(d, length)
            d = np.minimum(d, length - d)
        rest *= smootherstep(d / reach)  # 1 − b_k
    return 1.0 - rest


def depth_factors(
    s: np.ndarray,
    crossing_s: np.ndarray,
    above: np.ndarray,
    length: float,
    closed: bool,
    depth: DepthStyle,
) -> tuple[np.ndarray, np.ndarray]:
    """``(depth_cue, line_weight)`` at arc lengths ``s`` of one cord, A(s) computed once."""
    above = np.asarray(above, dtype=bool)
    crossing_s = np.asarray(crossing_s, dtype=np.float64)
    a = crossing_bumps(s, crossing_s[above], depth.reach, length, closed)
    b = crossing_bumps(s, crossing_s[~above], depth.reach, length, closed)
    cue = 1.0 + (depth.above_scale - 1.0) * a + (depth.below_scale - 1.0) * b
    return cue, 1.0 + depth.line_weight * a


def depth_cue(
    s: np.ndarray,
    crossing_s: np.ndarray,
    above: np.ndarray,
    length: float,
    closed: bool,
    depth: DepthStyle,
) -> np.ndarray:
    """d(s) of the module docstring at arc lengths ``s`` of one cord."""
    return depth_factors(s, crossing_s, above, length, closed, depth)[0]


def line_weight(
    s: np.ndarray,
    crossing_s: np.ndarray,
    above: np.ndarray,
    length: float,
    closed: bool,
    depth: DepthStyle,
) -> np.ndarray:
    """The outline-width multiplier ``1 + line_weight · A(s)`` at arc lengths ``s``."""
    return depth_factors(s, crossing_s, above, length, closed, depth)[1]
