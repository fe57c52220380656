"""Forms: zoomorphs and plants as line art along a skeleton (seed §3, Figure 5).

:class:`Form` is the engine side of :class:`schemas.form.FormGenotype` (made from
one by :func:`engine.adapters.from_schemas.form`): anatomy
(:class:`engine.elements.lines.Line`\\ s), the symmetry's length (and, for an
imported drawing, its shape as drawn: ``drawn``), segmentation
(rigid / stretch intervals covering ``[0, L]``) and pivots.

**Repeating rows.** A stretch segment may carry a *row* of ornaments — the
scales or chevrons of a serpent's body — that an artist repeats at a constant
spacing rather than stretches. :func:`ornament_rows` finds them in the anatomy
as it is (no extra genotype field): inside one stretch segment, the short
interior lines (each under a third of the segment) grouped into *motifs* by
overlapping arc-length ranges; when there are at least
:data:`MIN_ROW_MOTIFS` motifs, all with the same lines (same count, same
closed flags, same numbers of samples at the same arc-length offsets from the
motif's centre; the distances d may differ, as a row tapers), evenly spaced to
within :data:`ROW_SPACING_TOLERANCE`, they form a row with that spacing as
its period. :func:`engine.elements.pose.pose` repeats a row's motif along the
posed segment at the period instead of stretching it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .lines import ElementError, Line, line_to_dict, overlap_groups

__all__ = [
    "MIN_ROW_MOTIFS",
    "ROW_SPACING_TOLERANCE",
    "Form",
    "FormSegment",
    "Motif",
    "OrnamentRow",
    "Pivot",
    "form_to_dict",
    "ornament_rows",
]

#: Fewest motifs that make a row (two marks are a pair, not a rhythm).
MIN_ROW_MOTIFS = 3
#: Largest departure of a row's spacing from its mean, as a fraction of it.
ROW_SPACING_TOLERANCE = 0.05
#: A motif line is shorter than this fraction of its segment.
_SHORT = 1.0 / 3.0
_TOL = 1e-6


@dataclass(frozen=True)
class FormSegment:
    """``[start, end]`` of the symmetry, ``rigid`` or ``stretch``."""

    start: float
    end: float
    kind: str
    name: str | None = None

    @property
    def length(self) -> float:
        return self.end - self.start


@dataclass(frozen=True)
class Pivot:
    """Arc length and angle range (degrees) where a part may turn."""

    s: float
    min_angle: float
    max_angle: float
    name: str | None = None


@dataclass(frozen=True, eq=False)
class Form:
    """A form: ``length`` of its symmetry, ``lines``, ``segments``, ``pivots``;
    ``drawn`` (k, 2), the symmetry's polyline as drawn from its start, or None."""

    name: str
    length: float
    lines: tuple[Line, ...]
    segments: tuple[FormSegment, ...]
    pivots: tuple[Pivot, ...] = ()
    description: str = ""
    drawn: np.ndarray | None = None

    @property
    def rigid_length(self) -> float:
        return float(sum(g.length for g in self.segments if g.kind == "rigid"))

    @property
    def stretch_length(self) -> float:
        return float(sum(g.length for g in self.segments if g.kind == "stretch"))

    @property
    def bounds(self) -> np.ndarray:
        """(k + 1,) arc lengths of the segment boundaries, 0 … L."""
        return np.array([self.segments[0].start, *(g.end for g in self.segments)])

    @property
    def head(self) -> int | None:
        """Index of the head segment: the one named ``head``, else the last segment when
        it is rigid and not the only one (the built-ins run from tail to head); None for
        a form without one (a single stretch, a plant)."""
        for k, g in enumerate(self.segments):
            if (g.name or "").lower() == "head":
                return k
        last = len(self.segments) - 1
        return last if last > 0 and self.segments[last].kind == "rigid" else None

    def segment(self, name: str) -> FormSegment:
        """The segment called ``name``."""
        for g in self.segments:
            if g.name == name:
                return g
        raise ElementError(f"form {self.name!r} has no segment named {name!r}")


def form_to_dict(form: Form, decimals: int = 5) -> dict[str, Any]:
    """The JSON genotype of ``form``."""
    def seg(g: FormSegment) -> dict[str, Any]:
        out = {"start": g.start, "end": g.end, "kind": g.kind}
        return out | ({"name": g.name} if g.name else {})

    def piv(p: Pivot) -> dict[str, Any]:
        out = {"s": p.s, "min_angle": p.min_angle, "max_angle": p.max_angle}
        return out | ({"name": p.name} if p.name else {})

    symmetry: dict[str, Any] = {"length": form.length}
    if form.drawn is not None:  # unrounded: its length must stay the symmetry's
        symmetry["points"] = form.drawn.tolist()
    return {
        "name": form.name,
        "description": form.description,
        "symmetry": symmetry,
        "lines": [line_to_dict(ln, decimals) for ln in form.lines],
        "segments": [seg(g) for g in form.segments],
        "pivots": [piv(p) for p in form.pivots],
    }


@dataclass(frozen=True)
class Motif:
    """One ornament of a row: ``lines`` (indices into ``Form.lines``) over ``[start, end]``."""

    lines: tuple[int, ...]
    start: float
    end: float

    @property
    def centre(self) -> float:
        return 0.5 * (self.start + self.end)


@dataclass(frozen=True)
class OrnamentRow:
    """A row of like motifs in stretch segment ``segment``, ``period`` apart on average."""

    segment: int
    motifs: tuple[Motif, ...]
    period: float

    @property
    def lines(self) -> tuple[int, ...]:
        """Every line index of the row, in form order."""
        return tuple(sorted(i for m in self.motifs for i in m.lines))


def _motifs(form: Form, seg: FormSegment) -> list[Motif]:
    tol = _TOL * max(1.0, form.length)
    cand = []
    for i, ln in enumerate(form.lines):
        a, b = ln.s_range
        if ln.exterior or a < seg.start - tol or b > seg.end + tol:
            continue
        if b - a < _SHORT * seg.length:
            cand.append((a, b, i))
    return [Motif(tuple(sorted(i for _, _, i in g)), min(a for a, _, _ in g),
                  max(b for _, b, _ in g)) for g in overlap_groups(cand, tol)]


def _alike(form: Form, motifs: list[Motif], tol: float) -> bool:
    """Same lines (count, closed, samples, arc-length offsets from the centre) in every motif."""
    first = motifs[0]
    for m in motifs[1:]:
        if len(m.lines) != len(first.lines):
            return False
        for i, j in zip(first.lines, m.lines, strict=True):
            u, v = form.lines[i], form.lines[j]
            if u.closed != v.closed or u.s.shape != v.s.shape or u.corners != v.corners:
                return False
            if not np.allclose(u.s - first.centre, v.s - m.centre, atol=tol):
                return False
    return True


def ornament_rows(form: Form) -> tuple[OrnamentRow, ...]:
    """The repeating rows of ``form``'s stretch segments (see the module docstring)."""
    rows = []
    for k, seg in enumerate(form.segments):
        if seg.kind != "stretch":
            continue
        motifs = _motifs(form, seg)
        if len(motifs) < MIN_ROW_MOTIFS:
            continue
        gaps = np.diff([m.centre for m in motifs])
        period = float(gaps.mean())
        if period <= 0.0 or np.abs(gaps - period).max() > ROW_SPACING_TOLERANCE * period:
            continue
        if not _alike(form, motifs, 1e-3 * period):
            continue
        rows.append(OrnamentRow(k, tuple(motifs), period))
    return tuple(rows)
