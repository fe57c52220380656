"""Line art of design elements as SVG (docs/DESIGN.md §3 step 5, for forms and sleeves).

* :func:`posed_form_svg_paths` — the SVG elements of a posed form: a paper
  fill inside its exterior outline (:func:`engine.elements.pose.outline_loops`),
  the interior lines, then the exterior lines drawn heavier.
* :func:`render_form_svg` — a standalone document: a form posed on its own
  symmetry as drawn (an imported drawing: :func:`drawn_curve`), else on a gentle
  S-curve (or a straight or given guide curve).
* :func:`render_sleeved_cord` — the sleeves of knotwork cords, as line art.
* :func:`form_to_svg` — a form's genotype as a designer's SVG (the skeleton as
  ``<path id="symmetry">``, the lines as paths of class ``exterior`` /
  ``interior``), which :func:`engine.elements.svg_import.form_from_svg` reads back.

Engine y points up; the writer negates y. Written in
:data:`engine.svg_writer.LINE_ART` (numbers to fixed decimals, trailing zeros
dropped), so the same input gives the same bytes.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

import engine.defaults as D
from engine.curves.sampled import SampledCurve
from engine.errors import GeometryError
from engine.svg_writer import LINE_ART, document, empty_tag, end_tag, start_tag

from .form import Form
from .pose import PosedForm, outline_loops, pose

if TYPE_CHECKING:
    from .sleeve import Sleeve

__all__ = [
    "ElementStyle",
    "drawn_curve",
    "form_to_svg",
    "posed_form_svg_paths",
    "render_form_svg",
    "render_sleeve_svg",
    "render_sleeved_cord",
    "s_curve",
    "straight_curve",
]

@dataclass(frozen=True)
class ElementStyle:
    """Drawing parameters of line art, in cell units."""

    exterior_width: float = 0.055
    interior_width: float = 0.028
    ink: str = D.INK
    fill: str = "#f1e4c4"
    background: str = "#faf6ec"
    margin: float = 0.4
    px_per_cell: float = 64.0


#: The length (cell units) up to which a form's preview is drawn with the default
#: style as it is: the built-in serpent's. Longer forms (an import measured in the
#: drawing's own units, say 85) get strokes, margin and pixels scaled with them, so the
#: preview is neither hairlines nor edge to edge.
PREVIEW_LENGTH = 8.0


def _style_for_length(length: float) -> ElementStyle:
    k = max(1.0, length / PREVIEW_LENGTH)
    base = ElementStyle()
    return replace(base, exterior_width=base.exterior_width * k,
                   interior_width=base.interior_width * k, margin=base.margin * k,
                   px_per_cell=base.px_per_cell / k)


def _id(name: str | None) -> str | None:
    """A line's ``id``: its name, if it has one (an unnamed line gets none)."""
    return name or None


def _is_pupil(name: str | None) -> bool:
    return bool(name) and str(name).startswith("pupil")


def posed_form_svg_paths(posed: PosedForm, style: ElementStyle | None = None) -> list[str]:
    """SVG elements drawing ``posed``: fill, interior lines, exterior lines.

    Closed interior lines named ``pupil…`` are filled with ink (an eye's pupil).
    """
    style = style or ElementStyle()
    out = []
    loops = outline_loops(posed.lines)
    if loops:
        d = " ".join(LINE_ART.d(xy, True) for xy, _ in loops)
        out.append(empty_tag("path", {"class": "fill", "d": d, "fill": style.fill,
                                      "fill-rule": "nonzero", "stroke": "none"}))
    stroked = {"fill": "none", "stroke": style.ink, "stroke-linecap": "round",
               "stroke-linejoin": "round"}
    for ln in posed.lines:
        if ln.exterior:
            continue
        if ln.closed and _is_pupil(ln.name):
            out.append(empty_tag("path", {"class": "interior", "id": _id(ln.name),
                                          "d": LINE_ART.d(ln.xy, True), "fill": style.ink,
                                          "stroke": "none"}))
            continue
        out.append(empty_tag("path", {"class": "interior", "id": _id(ln.name),
                                      "d": LINE_ART.d(ln.xy, ln.closed), **stroked,
                                      "stroke-width": LINE_ART.number(style.interior_width)}))
    for ln in posed.lines:
        if not ln.exterior:
            continue
        out.append(empty_tag("path", {"class": "exterior", "id": _id(ln.name),
                                      "d": LINE_ART.d(ln.xy, ln.closed), **stroked,
                                      "stroke-width": LINE_ART.number(style.exterior_width)}))
    return out


def _curve_from_kappa(kappa: np.ndarray, length: float, theta0: float = 0.0) -> SampledCurve:
    n = kappa.shape[0]
    s = np.linspace(0.0, length, n)
    ds = s[1] - s[0]
    theta = theta0 + np.concatenate([[0.0], np.cumsum(0.5 * (kappa[1:] + kappa[:-1]) * ds)])
    t = np.column_stack([np.cos(theta), np.sin(theta)])
    # Integrate position with the trapezoid rule on the tangent.
    xy = np.vstack([[0.0, 0.0], np.cumsum(0.5 * (t[1:] + t[:-1]) * ds, axis=0)])
    return SampledCurve(s=s, xy=xy, tangent=t, kappa=kappa, closed=False, length=float(length))


def straight_curve(length: float, spacing: float = 0.01) -> SampledCurve:
    """A straight open guide curve along +x from the origin."""
    n = max(2, int(np.ceil(length / spacing)) + 1)
    return _curve_from_kappa(np.zeros(n), length)


def s_curve(length: float, bend: float = 0.9, spacing: float = 0.01) -> SampledCurve:
    """A gentle S-curve: κ(s) = k·sin(2πs/L), turning ``bend`` radians each way.

    The heading is chosen so the curve runs, on the whole, along +x.
    """
    n = max(3, int(np.ceil(length / spacing)) + 1)
    s = np.linspace(0.0, length, n)
    k = bend * np.pi / length  # ∫ over a half period = bend
    kappa = k * np.sin(2.0 * np.pi * s / length)
    return _curve_from_kappa(kappa, length, theta0=-bend / 2.0)


def drawn_curve(form: Form, scale: float = 1.0) -> SampledCurve:
    """The form's symmetry as it was drawn (``form.drawn``), ``scale`` times its size: the
    interpolating cubic spline through its points (a straight line through two), so a
    flattened curve comes back as the curve and a straight spine stays straight.

    Raises:
        GeometryError: if the form has no drawn symmetry.
    """
    from engine.guides.resample import resample_points  # only an imported form needs it

    if form.drawn is None:
        raise GeometryError(f"form {form.name!r} has no drawn symmetry")
    return resample_points(form.drawn * scale, closed=False)


def _document(body: Sequence[str], points: np.ndarray, style: ElementStyle) -> str:
    """The document around ``body``: the points' bounding box plus the margin."""
    lo = points.min(axis=0) - style.margin
    hi = points.max(axis=0) + style.margin
    w, h = hi - lo
    view = (lo[0], -hi[1], w, h)
    return document([*LINE_ART.root(view, style.px_per_cell),
                     LINE_ART.background(view, style.background, css_class=None),
                     *body, end_tag("svg")])


def render_form_svg(
    form: Form,
    curve: SampledCurve | str | None = None,
    *,
    style: ElementStyle | None = None,
    scale: float = 1.0,
    stretch: float = 1.0,
) -> str:
    """A standalone SVG of ``form`` posed on a guide curve.

    Args:
        curve: a guide curve, ``"straight"``, ``"s"`` for a gentle S-curve, or ``None``
            for the form's default: its symmetry as drawn (an imported drawing comes
            back as drawn) or, when it has none, the S-curve. Generated curves are
            ``stretch`` times the form's length (× scale); the drawn one is the drawing
            ``scale × stretch`` times its size, and the form covers all of it.
    """
    style = style or _style_for_length(form.length * scale)
    length = form.length * scale * stretch
    if curve is None and form.drawn is not None:
        curve = drawn_curve(form, scale * stretch)
        length = curve.length
    elif curve is None:
        curve = s_curve(length)
    elif isinstance(curve, str):
        curve = straight_curve(length) if curve == "straight" else s_curve(length)
    posed = pose(form, curve, 0.0, min(curve.length, length) if not curve.closed else None,
                 scale=scale)
    pts = np.vstack([ln.xy for ln in posed.lines])
    body = [start_tag("g", {"class": "form", "id": form.name}),
            *posed_form_svg_paths(posed, style), end_tag("g")]
    return _document(body, pts, style)


def _sleeve_line_path(ln: Any, style: ElementStyle) -> str:
    """A fitted sleeve line stroked: an exterior one (an edge) heavier than an interior one."""
    w = style.exterior_width if ln.exterior else style.interior_width
    cls = "exterior" if ln.exterior else "interior"
    return empty_tag("path", {"class": cls, "d": LINE_ART.d(ln.xy, ln.closed), "fill": "none",
                              "stroke": style.ink, "stroke-linecap": "round",
                              "stroke-linejoin": "round", "stroke-width": LINE_ART.number(w)})


def render_sleeve_svg(
    sleeve: Sleeve,
    *,
    length: float = 3.0,
    width: float = 0.6,
    style: ElementStyle | None = None,
) -> str:
    """A standalone SVG of ``sleeve`` fitted along a gentle S-curve ``length`` long."""
    from .sleeve import fit_sleeve

    style = style or ElementStyle()
    curve = s_curve(length)
    lines = fit_sleeve(sleeve, curve, 0.0, curve.length, width)
    body = [
        start_tag("g", {"class": "sleeve"}),
        empty_tag("path", {"class": "fill", "d": LINE_ART.d(curve.xy), "fill": "none",
                           "stroke": style.fill, "stroke-width": LINE_ART.number(width),
                           "stroke-linecap": "butt"}),
        *(_sleeve_line_path(ln, style) for ln in lines),
        end_tag("g"),
    ]
    return _document(body, np.vstack([ln.xy for ln in lines]), style)


def render_sleeved_cord(
    cord_curves: Sequence[Any],
    cords: Sequence[Any] | None = None,
    mapping: Mapping[str, str] | None = None,
    width: float = D.CORD_WIDTH,
    *,
    style: ElementStyle | None = None,
    sleeves: Mapping[str, Sleeve] | None = None,
) -> str:
    """Knotwork cords drawn with their sleeves as line art (no crossings cut).

    Each cord's band is filled with paper, then its interior lines and its edges
    are stroked. Crossings are not cut here (compositions solve and cut them).
    """
    from .sleeve_layout import sleeve_lines

    style = style or ElementStyle()
    body: list[str] = []
    allpts = []
    for i, cc in enumerate(cord_curves):
        cord = None if cords is None else cords[i]
        lines = sleeve_lines(cc, cord, mapping, width, sleeves=sleeves)
        body.append(start_tag("g", {"class": "cord", "id": f"cord-{i}"}))
        # The paper band: the centre line stroked at the cord width (a self-crossing
        # cord has no even-odd region between its edges).
        curve = cc.curve
        body.append(empty_tag("path", {"class": "fill", "d": LINE_ART.d(curve.xy, curve.closed),
                                       "fill": "none", "stroke": style.fill,
                                       "stroke-width": LINE_ART.number(width),
                                       "stroke-linejoin": "round"}))
        for ln in lines:
            body.append(_sleeve_line_path(ln, style))
            allpts.append(ln.xy)
        body.append(end_tag("g"))
    return _document(body, np.vstack(allpts), style)


def form_to_svg(form: Form, spacing: float = 0.01) -> str:
    """The form's genotype as designer's line art: straight skeleton, lines as paths.

    The skeleton is ``<path id="symmetry">`` from (0, 0) to (L, 0); each line's
    points ``(s, d)`` are drawn at ``(x, y) = (s, d)`` (y up, so SVG y = −d).
    """
    pts = [np.array([[0.0, 0.0], [form.length, 0.0]])]
    body = [empty_tag("path", {"id": "symmetry", "d": LINE_ART.d(pts[0]), "fill": "none",
                               "stroke": "#c2452d", "stroke-width": "0.01"})]
    for i, ln in enumerate(form.lines):
        xy = ln.points(spacing)
        pts.append(xy)
        cls = "exterior" if ln.exterior else "interior"
        name = ln.name or f"line-{i}"
        body.append(empty_tag("path", {"class": cls, "id": name, "d": LINE_ART.d(xy, ln.closed),
                                       "fill": "none", "stroke": "#1d1a16",
                                       "stroke-width": "0.02"}))
    style = ElementStyle()
    return _document(body, np.vstack(pts), style)
