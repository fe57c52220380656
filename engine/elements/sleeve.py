"""Sleeves: the shape of a cord as line art along one symmetry (seed §3, Figure 7).

A sleeve's lines live in sleeve coordinates: ``s ∈ [0, 1]`` along its single
symmetry and ``d`` across it in units of the cord width. :func:`fit_sleeve`
maps a sleeve onto the portion ``[s0, s1]`` of a guide curve:
``c(σ) + d·w·N(σ)`` with ``σ = s0 + s·(s1 − s0)``.

:func:`segment_turns` names the turn a knotwork cord takes on each of its cell
segments, which chooses its sleeve; :mod:`engine.elements.sleeve_layout` lays
the sleeves along the whole cord.

**Marks.** A sleeve's interior lines that do not run through the portion —
a chevron's arms — are grouped into *marks* (lines whose arc-length ranges
overlap) and drawn as rigid glyphs, the way an artist draws a V on a cord:
each point ``(s, d)`` of a mark is placed in the cord's frame at the mark's
centre ``s_c``, ``c(σ_c) + (s − s_c)·ℓ·T(σ_c) + d·w·N(σ_c)``, ℓ the portion's
length ``s1 − s0`` or a fixed mark length (:func:`fit_sleeve`), so a
straight arm stays straight and a symmetric V stays symmetric on the tightest
turn, where following the curve would fan its outer arm out and crush its
inner one. Each fitted line of a mark carries the mark's number (unique along
a cord) so a renderer can keep or drop a mark whole.
"""

from __future__ import annotations

import itertools
from collections.abc import Collection
from dataclasses import dataclass
from typing import Any

import numpy as np

import engine.defaults as D
from engine.curves.sampled import SampledCurve
from engine.errors import GeometryError

from .frame import curve_frame
from .lines import Line, overlap_groups

__all__ = [
    "DEFAULT_SLEEVE_MAPPING",
    "FittedLine",
    "Sleeve",
    "fit_sleeve",
    "segment_turns",
]

#: Which sleeve a cell segment gets from its turn (seed §3: cord, left or right chevron).
DEFAULT_SLEEVE_MAPPING: dict[str, str] = {
    "straight": D.SLEEVE_STRAIGHT,
    "left": D.SLEEVE_LEFT,
    "right": D.SLEEVE_RIGHT,
}
_ENDS = 1e-9  # a line covering [0, 1] to within this runs through the segment


@dataclass(frozen=True, eq=False)
class Sleeve:
    """A sleeve: its name and lines (s ∈ [0, 1], d in cord widths); made from a sleeve
    genotype by :func:`engine.adapters.from_schemas.sleeve`."""

    name: str
    lines: tuple[Line, ...]
    description: str = ""


@dataclass(frozen=True, eq=False)
class FittedLine:
    """A sleeve line placed on a curve: points ``xy`` (m, 2), flags, and ``sigma`` (m,).

    ``ends`` is ``(d(0), d(1))`` for a line that runs through its whole
    segment (s from 0 to 1), else ``None``. A line of a mark (module
    docstring) has the mark's number ``mark`` and ``centre``, the σ of the
    mark's centre; ``sigma`` of its points is then ``σ_c + (s − s_c)·ℓ``, ℓ
    the mark length (:func:`fit_sleeve`).
    """

    xy: np.ndarray
    sigma: np.ndarray
    exterior: bool
    closed: bool
    name: str | None = None
    ends: tuple[float, float] | None = None
    mark: int | None = None
    centre: float | None = None


def fit_sleeve(
    sleeve: Sleeve,
    curve: SampledCurve,
    s0: float,
    s1: float,
    width: float,
    *,
    spacing: float = 0.01,
    mark_length: float | None = None,
    only: Collection[int] | None = None,
) -> list[FittedLine]:
    """The lines of ``sleeve`` fitted over ``[s0, s1]`` of ``curve``, ``width`` wide.

    ``spacing`` is the largest step between points, in cells along the curve.
    ``mark_length`` is how many cells along the curve one unit of ``s`` spans in
    the marks (the rigid glyphs); by default the portion's length ``s1 − s0``, so
    a mark stretches with its portion. A fixed length draws every mark the same
    size whatever portion it sits on. ``only``: the indices of the lines to fit
    (default all).
    """
    if not s1 > s0:
        raise GeometryError(f"a sleeve needs a portion with s1 > s0, got [{s0}, {s1}]")
    if not width > 0.0:
        raise GeometryError(f"the cord width must be positive, got {width}")
    span = s1 - s0
    scale = span if mark_length is None else float(mark_length)
    if not scale > 0.0:
        raise GeometryError(f"the mark length must be positive, got {mark_length}")
    marks = _marks(sleeve)
    centres = {m: (c, s0 + c * span) for m, c in set(marks.values())}
    out = []
    for i, line in enumerate(sleeve.lines):
        if only is not None and i not in only:
            continue
        # Sample in cell units: s scaled by the span, d by the width.
        step = spacing / max(span, width)
        pts = line.points(step)
        sigma = s0 + pts[:, 0] * span
        d = (pts[:, 1] * width)[:, None]
        if i in marks:
            m = marks[i][0]
            c, at = centres[m]
            sigma = at + (pts[:, 0] - c) * scale
            p, t, n = curve_frame(curve, np.array([at]))
            xy = p + (sigma - at)[:, None] * t + d * n
            out.append(FittedLine(xy, sigma, line.exterior, line.closed, line.name, None,
                                  m, float(at)))
            continue
        p, _, n = curve_frame(curve, sigma)
        through = not line.closed and line.s[0] <= _ENDS and line.s[-1] >= 1.0 - _ENDS
        ends = (float(line.d[0]), float(line.d[-1])) if through else None
        out.append(FittedLine(p + d * n, sigma, line.exterior, line.closed, line.name, ends))
    return out


def _marks(sleeve: Sleeve) -> dict[int, tuple[int, float]]:
    """Line index → (mark number, the mark's centre s) for the interior lines not
    running through; a mark is a run of such lines with overlapping s ranges."""
    short = []
    for i, line in enumerate(sleeve.lines):
        through = not line.closed and line.s[0] <= _ENDS and line.s[-1] >= 1.0 - _ENDS
        if not (line.exterior or through):
            a, b = line.s_range
            short.append((a, b, i))
    out: dict[int, tuple[int, float]] = {}
    for m, g in enumerate(overlap_groups(short, _ENDS)):
        centre = 0.5 * (min(a for a, _, _ in g) + max(b for _, b, _ in g))
        out.update({i: (m, centre) for _, _, i in g})
    return out


def segment_turns(cord_curve: Any, cord: Any = None, threshold_deg: float = 10.0) -> list[str]:
    """``"straight"``, ``"left"`` or ``"right"`` for every cell segment of a cord.

    With the traced ``cord`` the turn of segment k (site k to site k + 1) is the
    sign of ``turns[k] + turns[k + 1]``: half of each bounce is taken on either
    side of its apex. Without it, the sign of the segment's total turning ∫κ ds
    (beyond ``threshold_deg``).
    """
    bounds = np.asarray(cord_curve.segment_bounds, dtype=np.float64)
    n = bounds.shape[0] - 1
    names = {1: "left", -1: "right", 0: "straight"}
    if cord is not None:
        turns = np.asarray(cord.turns, dtype=np.int64)
        if turns.shape[0] != n:
            raise GeometryError(f"the cord has {turns.shape[0]} steps but the curve {n} segments")
        nxt = np.roll(turns, -1)
        if not cord.closed:
            nxt[-1] = 0
        return [names[int(v)] for v in np.sign(turns + nxt)]
    curve = cord_curve.curve
    s = curve.s
    k = curve.kappa
    out = []
    for a, b in itertools.pairwise(bounds):
        inside = (s >= a) & (s <= b)
        total = float(np.trapezoid(k[inside], s[inside])) if inside.sum() > 1 else 0.0
        if abs(total) < np.radians(threshold_deg):
            out.append("straight")
        else:
            out.append("left" if total > 0 else "right")
    return out
