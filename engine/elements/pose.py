"""Posing a form on a guide curve (seed §3–§5: "forms posed on guide curves").

The form's symmetry, arc length ``s ∈ [0, L]``, is mapped onto the portion
``[s0, s1]`` of a guide curve by a piecewise-linear, increasing σ(s): rigid
segments keep their length (σ' = 1, times ``scale``), stretch segments share
the rest of the portion in proportion to their length. Each line point
``(s, d)`` is placed at ``c(σ(s)) + scale·d·N(σ(s))``.

Arc lengths along the symmetry and distances from it are therefore preserved
exactly in rigid segments; their shape is undistorted (all mutual distances
kept) only where the guide curve is straight, since on a bend the normals fan
out or converge.

A stretch segment's *ornament row* (:func:`engine.elements.form.ornament_rows`:
a serpent's scales) is not stretched but repeated, as an artist would draw it:
the first and last motifs keep their distances from the segment's ends (so
the rhythm runs on into the rigid parts beside it; shrunk only when the
segment is compressed) and the span between them gets as many motifs as fit
at the row's period (× ``scale``), ``round(span / period) + 1`` of them
spread evenly, so their spacing stays within half a period's share of the
nominal one and a longer body carries more of them. Each motif is
rigid — its points keep their arc-length offsets from the motif's centre and
their distances, times ``scale`` — and takes its shape (the distances d) from
the nominal motifs at the same place of the stretched body, interpolated
between the two nearest, so a row that tapers with the body still does
(beyond the nominal first or last motif: that motif's shape). A body whose
width changes is best segmented so that its taper is rigid and only its
even part stretches, as the built-in serpent is.
Motif lines are named after the nominal line they copy, ``".k"`` added for
the k-th motif of the posed row.

**Tight turns.** Where the guide's radius of curvature is smaller than the
form's half-width, the line points on the inside of the turn would lie past
its centre of curvature and the lines fold over themselves. The distances are
then narrowed there, easing in and out (:mod:`engine.elements.narrowing`); a
form that would lose more than half its width is refused instead
(:class:`engine.errors.FormFoldError`). On gentle guides nothing changes.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from engine.curves.sampled import SampledCurve
from engine.errors import GeometryError

from .form import Form, OrnamentRow, ornament_rows
from .frame import curve_frame
from .lines import Line
from .narrowing import narrowing

__all__ = ["PosedForm", "PosedLine", "outline_loops", "pose", "row_centres"]


@dataclass(frozen=True, eq=False)
class PosedLine:
    """A line of a posed form: points ``xy`` (m, 2) and where they came from.

    ``s`` (m,) arc length along the form's symmetry, ``sigma`` (m,) along the
    guide curve, ``d`` (m,) distance from the curve in cells (scaled).
    """

    xy: np.ndarray
    s: np.ndarray
    sigma: np.ndarray
    d: np.ndarray
    exterior: bool
    closed: bool
    name: str | None = None


@dataclass(frozen=True, eq=False)
class PosedForm:
    """A form bound to ``curve`` over ``[s0, s1]``; σ(s) maps ``knots_s`` to ``knots_sigma``."""

    form: Form
    curve: SampledCurve
    s0: float
    s1: float
    scale: float
    knots_s: np.ndarray
    knots_sigma: np.ndarray
    lines: tuple[PosedLine, ...]

    def sigma(self, s: np.ndarray | float) -> np.ndarray:
        """σ(s): arc length along the guide curve of the symmetry's arc length ``s``."""
        return np.interp(np.asarray(s, dtype=np.float64), self.knots_s, self.knots_sigma)


def outline_loops(lines: Iterable[PosedLine], tol: float = 1e-6
                  ) -> list[tuple[np.ndarray, np.ndarray]]:
    """The exterior lines chained into closed outlines: ``(xy, σ)`` of each loop.

    Closed exterior lines are loops as they are; open ones are joined end to end
    (either way round) where their end points meet within ``tol`` (relative to
    the largest coordinate), each point keeping its σ; a chain that comes back
    to its start is a loop. Chains that stay open are left out.
    """
    lines = list(lines)
    loops = [(ln.xy, ln.sigma) for ln in lines if ln.exterior and ln.closed]
    pool = [(ln.xy, ln.sigma) for ln in lines if ln.exterior and not ln.closed]
    scale = max([1.0] + [float(np.abs(p).max()) for p, _ in pool])
    tol = tol * scale
    while pool:
        chain: tuple[np.ndarray, np.ndarray] | None = pool.pop(0)
        while chain is not None:
            cx, cs = chain
            if len(cx) > 2 and np.linalg.norm(cx[-1] - cx[0]) <= tol:
                loops.append((cx[:-1], cs[:-1]))
                break
            chain = _extended(cx, cs, pool, tol)
    return loops


def _extended(cx: np.ndarray, cs: np.ndarray, pool: list[tuple[np.ndarray, np.ndarray]],
              tol: float) -> tuple[np.ndarray, np.ndarray] | None:
    """The chain ``(cx, cs)`` extended by the first line of ``pool`` one of whose ends
    meets its end (that line taken from ``pool``); None if none does."""
    for i, (px, ps) in enumerate(pool):
        if np.linalg.norm(px[0] - cx[-1]) <= tol:
            grown = np.vstack([cx, px[1:]]), np.append(cs, ps[1:])
        elif np.linalg.norm(px[-1] - cx[-1]) <= tol:
            grown = np.vstack([cx, px[::-1][1:]]), np.append(cs, ps[::-1][1:])
        else:
            continue
        pool.pop(i)
        return grown
    return None


def pose(
    form: Form,
    curve: SampledCurve,
    s0: float = 0.0,
    s1: float | None = None,
    *,
    scale: float = 1.0,
    spacing: float = 0.01,
) -> PosedForm:
    """Pose ``form`` on the portion ``[s0, s1]`` of ``curve`` (default: to its end).

    Args:
        form: the form (a genotype becomes one through
            :func:`engine.adapters.from_schemas.form`).
        curve: the guide curve; a closed curve's arc length wraps, so ``s1`` may
            exceed its length (at most one lap).
        s0, s1: the portion of the curve the symmetry covers.
        scale: form units to cells (multiplies rigid lengths and distances).
        spacing: sampling of the lines in form units.

    Where the curve turns tighter than the form is wide, the form narrows there
    (:mod:`.narrowing`), so no line folds over itself.

    Raises:
        GeometryError: if the portion is empty or out of range, or shorter than
            the rigid segments need (with no stretch segment: than the form).
        FormFoldError: where the curve turns so tightly that the form would have
            to narrow below half its width (the arc lengths, radius and half-width).
    """
    if not (scale > 0.0 and np.isfinite(scale)):
        raise GeometryError(f"scale must be positive, got {scale}")
    s0, s1, tol = _portion(curve, s0, s1)
    factor = _stretch_factor(form, s0, s1, scale, tol)
    seg_len = np.array([
        scale * g.length * (factor if g.kind == "stretch" else 1.0) for g in form.segments
    ])
    knots_s = form.bounds
    knots_sigma = s0 + np.concatenate([[0.0], np.cumsum(seg_len)])
    placed = _placed_lines(form, knots_s, knots_sigma, scale, spacing, spacing / max(1.0, factor))
    narrow = narrowing(curve, [(q.sigma, q.d) for q in placed], s0, s1, form.name)
    lines = []
    for q in placed:
        d = q.d if narrow is None else q.d * narrow(q.sigma)
        p, _, n = curve_frame(curve, q.sigma)
        lines.append(PosedLine(p + d[:, None] * n, q.s, q.sigma, d, q.exterior, q.closed,
                               q.name))
    return PosedForm(form, curve, s0, s1, scale, knots_s, knots_sigma, tuple(lines))


def _portion(curve: SampledCurve, s0: float, s1: float | None) -> tuple[float, float, float]:
    """``(s0, s1, tol)``: the portion of the curve to pose on (``s1`` by default the
    curve's end, or a lap on a closed curve), checked to be non-empty and on the curve;
    ``tol`` the arc-length tolerance of the checks."""
    if s1 is None:
        s1 = s0 + curve.length if curve.closed else curve.length
    s0, s1 = float(s0), float(s1)
    tol = 1e-9 * max(1.0, curve.length)
    if not s1 > s0:
        raise GeometryError(f"the curve portion [{s0}, {s1}] is empty: s1 must exceed s0")
    if curve.closed:
        if s1 - s0 > curve.length + tol:
            raise GeometryError(
                f"the portion [{s0}, {s1}] is longer than the closed curve ({curve.length:.6g})"
            )
    elif s0 < -tol or s1 > curve.length + tol:
        raise GeometryError(
            f"the portion [{s0}, {s1}] lies outside the open curve [0, {curve.length:.6g}]"
        )
    return s0, s1, tol


def _stretch_factor(form: Form, s0: float, s1: float, scale: float, tol: float) -> float:
    """How much the stretch segments stretch to fill the portion ``[s0, s1]`` with the
    rigid ones at ``scale`` (0 for a form with none, which must fit in the portion)."""
    available = s1 - s0
    rigid = scale * form.rigid_length
    stretch = scale * form.stretch_length
    if stretch == 0.0:
        if available < rigid - tol:
            raise GeometryError(
                f"form {form.name!r} is rigid and {rigid:.6g} long, but the curve portion "
                f"[{s0:.6g}, {s1:.6g}] is only {available:.6g}"
            )
        return 0.0
    if available <= rigid + tol:
        raise GeometryError(
            f"the curve portion [{s0:.6g}, {s1:.6g}] is {available:.6g} long, shorter than "
            f"the rigid segments of form {form.name!r} ({rigid:.6g}): nothing is left to "
            "stretch"
        )
    return (available - rigid) / stretch


def _placed_lines(form: Form, knots_s: np.ndarray, knots_sigma: np.ndarray, scale: float,
                  spacing: float, step: float) -> list[_Placed]:
    """Every line of the form placed on the guide's arc length (σ(s) through the knots),
    sampled every ``step``; an ornament row's motifs repeated along it instead."""
    rows = {row.lines[0]: row for row in ornament_rows(form)}
    in_rows = {i for row in rows.values() for i in row.lines}
    placed: list[_Placed] = []
    for i, line in enumerate(form.lines):
        if i in rows:
            placed.extend(_posed_row(form, rows[i], knots_s, knots_sigma, scale, spacing))
        if i in in_rows:
            continue
        pts = line.points(step)
        sig = np.interp(pts[:, 0], knots_s, knots_sigma)
        placed.append(_Placed(pts[:, 0], sig, scale * pts[:, 1], line.exterior, line.closed,
                              line.name))
    return placed


@dataclass(frozen=True, eq=False)
class _Placed:
    """A line placed on the guide's arc length, before its points are: s, σ, d (scaled)."""

    s: np.ndarray
    sigma: np.ndarray
    d: np.ndarray
    exterior: bool
    closed: bool
    name: str | None


def row_centres(form: Form, row: OrnamentRow, knots_sigma: np.ndarray, scale: float,
                ) -> np.ndarray:
    """σ of the centre of every motif of ``row`` on ``form`` posed with knots σ(s).

    The first and last motifs keep their distances (× ``scale``) from the
    segment's ends, so the rhythm runs on into the rigid neighbours; only a
    compressed segment shrinks them (never below half a motif). The motifs in
    between spread evenly at about the row's period.
    """
    seg = form.segments[row.segment]
    g0, g1 = float(knots_sigma[row.segment]), float(knots_sigma[row.segment + 1])
    first, last = row.motifs[0], row.motifs[-1]
    shrink = min(1.0, (g1 - g0) / (scale * seg.length))
    a = scale * max((first.centre - seg.start) * shrink, first.centre - first.start)
    b = scale * max((seg.end - last.centre) * shrink, last.end - last.centre)
    span = (g1 - g0) - a - b
    intervals = int(np.floor(span / (scale * row.period) + 0.5)) if span > 0.0 else 0
    if intervals == 0:
        return np.array([(g0 + a + g1 - b) / 2.0])
    return g0 + a + span * np.arange(intervals + 1) / intervals


def _posed_row(form: Form, row: OrnamentRow, knots_s: np.ndarray, knots_sigma: np.ndarray,
               scale: float, spacing: float) -> list[_Placed]:
    """The row's motifs repeated at its period along the posed segment (module docstring)."""
    centres = np.array([m.centre for m in row.motifs])
    out = []
    for k, at in enumerate(row_centres(form, row, knots_sigma, scale).tolist()):
        # The nominal place of this motif on the stretched body, as an index into the row.
        t = float(np.interp(np.interp(at, knots_sigma, knots_s), centres,
                            np.arange(len(centres))))
        j = min(int(t), len(centres) - 2)
        f = t - j
        for a, b in zip(row.motifs[j].lines, row.motifs[j + 1].lines, strict=True):
            u, v = form.lines[a], form.lines[b]
            rel = (1.0 - f) * (u.s - centres[j]) + f * (v.s - centres[j + 1])
            motif = Line(rel, (1.0 - f) * u.d + f * v.d, u.exterior, u.closed,
                         corners=u.corners)  # alike motifs have the same corners
            pts = motif.points(spacing)
            sig = at + scale * pts[:, 0]
            s = np.interp(sig, knots_sigma, knots_s)
            name = f"{u.name}.{k}" if u.name else None
            out.append(_Placed(s, sig, scale * pts[:, 1], u.exterior, u.closed, name))
    return out
