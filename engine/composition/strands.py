"""The strands of a composition: every curve its elements contribute, and whose it is.

A design contributes its cords (bands), a guide its curve (a band), a posed
form the portion of its guide curve its symmetry covers (the form's lines
are posed on that portion, so their σ is arc length along the strand).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from engine.adapters import from_schemas
from engine.curves.sampled import SampledCurve
from engine.elements.frame import curve_frame
from engine.elements.narrowing import fold_error
from engine.elements.pose import PosedForm, pose
from engine.errors import CelticError, FormFoldError, GeometryError
from engine.guide_curves import build_guide
from engine.knotwork import build as build_design
from schemas.composition import (
    CompositionGenotype,
    CompositionStyle,
    DesignElement,
    FormElement,
    GuideElement,
)

__all__ = ["Strand", "curve_portion", "gather_strands", "translated"]


@dataclass(frozen=True, eq=False)
class Strand:
    """One curve of a composition.

    Attributes:
        element: index of the element in ``CompositionGenotype.elements``.
        part: index of the curve within its element (a design's cord number; 0 otherwise).
        kind: ``"band"`` (a cord or a guide) or ``"form"`` (a posed form).
        curve: the centre line (a form's: its guide portion, open).
        width: the band width (bands only; 0 for forms).
        posed: the posed form (forms only).
        colour: fill colour of the strand in the filled output.
        widths, outlines: a band's width and outline width per sample of
            ``curve`` when drawn by hand (:mod:`.hand`); None: ``width`` and the
            style's outline width throughout.
        hand_drawn: whether the strand was moved by :mod:`.hand`.
    """

    element: int
    part: int
    kind: str
    curve: SampledCurve
    width: float
    posed: PosedForm | None
    colour: str
    widths: np.ndarray | None = None
    outlines: np.ndarray | None = None
    hand_drawn: bool = False


def translated(curve: SampledCurve, offset: Sequence[float]) -> SampledCurve:
    """``curve`` moved by ``offset``."""
    dx, dy = float(offset[0]), float(offset[1])
    if dx == 0.0 and dy == 0.0:
        return curve
    return replace(curve, xy=curve.xy + np.array([dx, dy]))


def curve_portion(curve: SampledCurve, s0: float, s1: float) -> SampledCurve:
    """The portion ``[s0, s1]`` of ``curve`` as an open curve, arc length from 0.

    A closed curve's arc length wraps (``s1 - s0`` at most its length). The
    portion is resampled at the curve's own spacing; a space curve keeps its depth.

    Raises:
        GeometryError: if the portion is empty or leaves an open curve.
    """
    tol = 1e-9 * max(1.0, curve.length)
    if not s1 > s0:
        raise GeometryError(f"the curve portion [{s0}, {s1}] is empty")
    if curve.closed:
        if s1 - s0 > curve.length + tol:
            raise GeometryError(f"the portion [{s0:.6g}, {s1:.6g}] is longer than the closed "
                                f"curve ({curve.length:.6g})")
    elif s0 < -tol or s1 > curve.length + tol:
        raise GeometryError(f"the portion [{s0:.6g}, {s1:.6g}] lies outside the open curve "
                            f"[0, {curve.length:.6g}]")
    else:
        s0, s1 = max(s0, 0.0), min(s1, curve.length)
    spacing = float(np.median(np.diff(curve.s))) if len(curve) > 1 else 0.01
    n = max(2, int(np.ceil((s1 - s0) / max(spacing, 1e-6))) + 1)
    sig = np.linspace(s0, s1, n)
    xy, tan, _ = curve_frame(curve, sig)
    grid, kap = curve.s, curve.kappa
    if curve.closed:
        grid, kap = np.append(grid, grid[0] + curve.length), np.append(kap, kap[0])
        sk = np.mod(sig - curve.s[0], curve.length) + curve.s[0]
    else:
        sk = sig
    depth = None
    if curve.depth is not None:
        z = np.append(curve.depth, curve.depth[0]) if curve.closed else curve.depth
        depth = np.interp(sk, grid, z)
    return SampledCurve(s=sig - s0, xy=xy, tangent=tan, kappa=np.interp(sk, grid, kap),
                        closed=False, length=float(s1 - s0), depth=depth)


def _where(i: int, exc: CelticError) -> CelticError:
    """``exc`` again, its message prefixed with the element it comes from."""
    try:
        return type(exc)(f"elements[{i}]: {exc}")
    except TypeError:
        return CelticError(f"elements[{i}]: {exc}")


def _unresolved(i: int, field: str) -> CelticError:
    return CelticError(f"elements[{i}].{field}: a referenced document must be resolved into "
                       "an inline one before the composition is built")


def gather_strands(genotype: CompositionGenotype) -> list[Strand]:
    """Every strand of every element, in element order (a design's cords in cord order).

    Raises:
        CelticError: naming the element, when a reference is unresolved or an
            element cannot be built (a portion off its curve, a form too long).
    """
    style: CompositionStyle = genotype.style
    palette = style.palette
    out: list[Strand] = []
    for i, el in enumerate(genotype.elements):
        try:
            out.extend(_element_strands(i, el, style, palette))
        except CelticError as exc:
            if str(exc).startswith(f"elements[{i}]"):
                raise
            raise _where(i, exc) from exc
    return out


def _element_strands(i: int, el: object, style: CompositionStyle,
                     palette: Sequence[str]) -> list[Strand]:
    if isinstance(el, DesignElement):
        if el.design is None:
            raise _unresolved(i, "design_id")
        knot = build_design(el.design)
        width = style.cord_width or el.design.style.cord_width
        return [Strand(i, k, "band", translated(cc.curve, el.offset), width, None,
                       palette[(i + k) % len(palette)])
                for k, cc in enumerate(knot.curves)]
    if isinstance(el, GuideElement):
        if el.guide is None:
            raise _unresolved(i, "guide_id")
        curve = translated(build_guide(el.guide), el.offset)
        width = style.cord_width or el.width or el.guide.root.width
        return [Strand(i, 0, "band", curve, width, None, palette[i % len(palette)])]
    if isinstance(el, FormElement):
        if el.form is None:
            raise _unresolved(i, "form_id")
        if el.guide is None:
            raise _unresolved(i, "guide_id")
        guide = translated(build_guide(el.guide), el.offset)
        end = el.end
        if end is None:
            end = el.start + guide.length if guide.closed else guide.length
        portion = curve_portion(guide, el.start, end)
        try:
            posed = pose(from_schemas.form(el.form), portion, 0.0, portion.length, scale=el.scale)
        except FormFoldError as exc:
            # Restated on the element's guide: the arc lengths a designer sets start/end by.
            spans = [(el.start + a, el.start + b) for a, b in exc.spans]
            if guide.closed:
                spans = [(a % guide.length, b % guide.length) for a, b in spans]
            raise fold_error(el.form.name, spans, exc.radius, exc.half_width, exc.fraction,
                             f"of its guide (length {guide.length:.4g})", element=i) from None
        colour = style.paper if style.form_fill == "paper" else palette[i % len(palette)]
        return [Strand(i, 0, "form", portion, 0.0, posed, colour)]
    raise CelticError(f"elements[{i}]: unknown element {type(el).__name__}")
