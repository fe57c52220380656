"""Import a designer's line art from SVG as a form genotype (seed §3, Figure 6).

The drawing: a path with ``id="symmetry"`` is the skeleton; every other
geometry element (``path``, ``line``, ``polyline``, ``polygon``, and
``circle``/``ellipse`` for eyes) with class ``exterior`` or ``interior`` is a
line. Each point of a line is projected onto the skeleton — arc length along
it and signed distance, left of the skeleton's direction positive — which
turns the drawing into distance functions d(s) (:mod:`.svg_project`). A closed
drawn line (``Z``, a polygon, a circle) stays a closed line; an open one is
split where its arc length turns back, so each piece is a function of s.

The drawing comes back as drawn: a line's *corners* — joints where the drawn
tangent turns by more than :data:`.svg_path.CORNER_ANGLE`, such as the apex of a
V — are found on the drawing's own commands and kept as the line's ``corners``,
where its interpolation breaks (:mod:`.lines`), while curves stay smooth; the
skeleton's own shape is kept as the symmetry's ``points`` (from its start, y
up), on which the form's preview poses it (a straight spine previews straight).

The parser is defusedxml's ``iterparse`` (:mod:`.svg_parse`): DTDs, entity
declarations and external entities are refused before anything expands. Only
geometry, grouping and descriptive elements are accepted; ``<script>``,
``<image>``, ``<use>``, ``<foreignObject>``, event attributes (``on…``), and
any ``href``, ``url(…)`` or ``@import`` that points outside the document are
refused with :class:`SvgImportError` naming the problem. Nothing is ever
fetched. SVG y points down; the importer flips it (engine y up). ``transform``
attributes (matrix, translate, scale, rotate, skewX, skewY) are applied.

Limits (:mod:`.svg_limits`), each checked before the work it bounds, so no
document makes the importer work without bound. A refusal is an
:class:`SvgImportError` whose message names the limit and whose ``limit``
attribute holds its value:

* ``max_bytes`` (argument, default 1,000,000) — the document's size, before parsing;
* ``MAX_DEPTH`` (64) — nesting depth, the root ``<svg>`` at level 1, detected
  while parsing (no deep tree is ever built, no recursion follows it);
* ``MAX_ELEMENTS`` (5000) — elements in all, counted as each one starts;
* ``MAX_ATTRIBUTE_CHARS`` (10,000) — an attribute's value, path data aside;
  ``MAX_PATH_DATA_CHARS`` (400,000) — ``d`` or ``points``;
* ``MAX_PATH_COMMANDS`` (100,000) — path commands in the whole drawing,
  implicit repeats counted one each;
* ``MAX_ELEMENT_POINTS`` (20,000) — points one element makes (a curve or arc
  is flattened to 24); ``MAX_POINTS`` (200,000) — points of the whole drawing;
* ``MAX_COORDINATE`` (1e9) — magnitude of every number in geometry and
  transforms (``1e308``, ``inf`` and ``nan`` are refused; arc radii below 1e-9
  are a straight line, as radius 0 is);
* ``MAX_TRANSFORMS`` (32) — operations in one ``transform``; an operation with
  determinant 0 (``scale(0)``) and nested transforms that overflow or
  underflow to determinant 0 are refused;
* ``MAX_PROJECTION_PAIRS`` (50,000,000) — line points × skeleton segments,
  the projection's work;
* ``MAX_LINES`` (256) and ``MAX_FORM_LENGTH`` (1000) of the form schema, checked
  as lines are made and before any is projected.
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np

from engine.adapters.from_schemas import form_from_dict
from engine.errors import CelticError
from schemas.form import MAX_FORM_LENGTH, MAX_SYMMETRY_POINTS, SYMMETRY_LENGTH_TOLERANCE
from schemas.sleeve import MAX_LINES

from .svg_limits import (
    MAX_ELEMENT_POINTS,
    Budget,
    SvgImportError,
)
from .svg_parse import geometry_elements
from .svg_path import CORNER_ANGLE, Subpath, bounded, parse_path, polyline_corners
from .svg_project import monotone_pieces, project, resample_closed, resample_open

__all__ = ["CORNER_ANGLE", "END_TOLERANCE", "SvgImportError", "form_from_svg"]

_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9 _.\-]{0,59}")


# ---------------------------------------------------------------- element geometry

#: How far (a share of the symmetry's length) a line may reach beyond either end of
#: the symmetry and be clipped to its span rather than refused.
END_TOLERANCE = 0.05


def _floats(el: Any, name: str, *attrs: str) -> list[float]:
    out = []
    for n in attrs:
        try:
            out.append(float(el.attrib.get(n, "0")))
        except ValueError:
            raise SvgImportError(f"<{name}>: attribute {n} is not a number") from None
    return bounded(out, f"<{name}>")


def _element_geometry(el: Any, name: str, budget: Budget) -> list[Subpath]:
    """The element's polylines in its own coordinates, spending ``budget``."""
    if name == "path":
        return parse_path(el.attrib.get("d", ""), budget=budget)
    if name == "line":
        x1, y1, x2, y2 = _floats(el, name, "x1", "y1", "x2", "y2")
        budget.spend_points(2)
        return [Subpath(np.array([[x1, y1], [x2, y2]]), False, np.zeros(2))]
    if name in ("polyline", "polygon"):
        nums = [x for x in re.split(r"[\s,]+", el.attrib.get("points", "").strip()) if x]
        if len(nums) // 2 > MAX_ELEMENT_POINTS:  # counted before anything is converted
            raise SvgImportError(
                f"<{name}>: {len(nums) // 2} points; the limit is {MAX_ELEMENT_POINTS} "
                "points per element", limit=MAX_ELEMENT_POINTS)
        try:
            v = bounded([float(x) for x in nums], f"<{name}> points")
        except ValueError:
            raise SvgImportError(f"<{name}>: points is not a list of numbers") from None
        if len(v) % 2 or len(v) < 4:
            raise SvgImportError(f"<{name}>: points needs an even count of at least 4 numbers")
        budget.spend_points(len(v) // 2)
        pts = np.array(v).reshape(-1, 2)
        return [Subpath(pts, name == "polygon", polyline_corners(pts, name == "polygon"))]
    if name in ("circle", "ellipse"):
        if name == "circle":
            cx, cy, r = _floats(el, name, "cx", "cy", "r")
            rx = ry = r
        else:
            cx, cy, rx, ry = _floats(el, name, "cx", "cy", "rx", "ry")
        t = np.linspace(0.0, 2 * np.pi, 32, endpoint=False)
        budget.spend_points(t.shape[0])
        return [Subpath(np.column_stack([cx + rx * np.cos(t), cy + ry * np.sin(t)]), True,
                        np.zeros(t.shape[0]))]
    return []


def _placed_geometry(el: Any, name: str, m: np.ndarray, budget: Budget) -> list[Subpath]:
    """The element's polylines in engine coordinates (transformed, y up)."""
    out = []
    for pts, closed, turns in _element_geometry(el, name, budget):
        h = np.column_stack([pts, np.ones(len(pts))]) @ m.T
        xy = h[:, :2].copy()
        xy[:, 1] = -xy[:, 1]  # SVG y down → engine y up
        if not np.isfinite(xy).all():  # bounded numbers, but many large transforms
            raise SvgImportError(f"<{name}>: the transformed points are not finite")
        out.append(Subpath(xy, closed, turns))
    return out


def _drawn_symmetry(skel: np.ndarray, steps: np.ndarray, length: float) -> dict[str, Any]:
    """The symmetry of the genotype: its length and the skeleton as drawn, from its
    start (so bounded by its length). A skeleton of more than ``MAX_SYMMETRY_POINTS``
    points (a densely flattened curve) keeps that many, evenly spread along it; if they
    no longer draw it as long (a dense zigzag), the shape is left out and the preview
    poses the form on its default curve."""
    pts = skel[np.concatenate([[True], steps > 1e-12])] - skel[0]
    if pts.shape[0] > MAX_SYMMETRY_POINTS:
        arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
        pick = np.searchsorted(arc, np.linspace(0.0, arc[-1], MAX_SYMMETRY_POINTS))
        pts = pts[np.unique(pick)]
        drawn = float(np.hypot(*np.diff(pts, axis=0).T).sum())
        if abs(drawn - length) > 0.5 * SYMMETRY_LENGTH_TOLERANCE * length:
            return {"length": length}
    return {"length": length, "points": pts.tolist()}


def form_from_svg(
    text: str | bytes,
    max_bytes: int = 1_000_000,
    *,
    name: str = "imported",
    stretch: tuple[float, float] | None = None,
) -> dict[str, Any]:
    """A form genotype (dict) from designer's line art in SVG.

    Args:
        text: the SVG document.
        max_bytes: larger input is refused before parsing.
        name: the form's name.
        stretch: ``(start, end)`` arc lengths of a stretch segment (the rest rigid);
            default: the whole symmetry one stretch segment.

    Raises:
        SvgImportError: oversize, not XML, DTD/entities, external references,
            scripts, forbidden elements, no skeleton, lines off the skeleton, or
            any limit of the module docstring broken (``limit`` names its value).
    """
    raw = text.encode("utf-8") if isinstance(text, str) else bytes(text)
    if len(raw) > max_bytes:
        raise SvgImportError(f"the SVG is {len(raw)} bytes, more than the limit of {max_bytes}",
                             limit=max_bytes)
    found = geometry_elements(raw)
    budget = Budget()
    skeletons = [f for f in found if f[0].attrib.get("id") == "symmetry"]
    if not skeletons:
        raise SvgImportError('no skeleton: the drawing needs a path with id="symmetry"')
    if len(skeletons) > 1:
        raise SvgImportError('more than one element has id="symmetry"')
    parts = _placed_geometry(*skeletons[0], budget)
    if len(parts) != 1 or parts[0].closed:
        raise SvgImportError('the symmetry must be a single open path')
    skel = parts[0].points
    steps = np.hypot(*np.diff(skel, axis=0).T)
    length = float(steps.sum())
    if not length > 0:
        raise SvgImportError("the symmetry has zero length")
    if length > MAX_FORM_LENGTH:  # the schema's limit, before any line is projected
        raise SvgImportError(
            f"the symmetry is {length:g} long; the limit is {MAX_FORM_LENGTH:g}",
            limit=MAX_FORM_LENGTH)
    skeleton_segments = int(np.count_nonzero(steps > 1e-12))  # the ones _project keeps
    if skeleton_segments == 0:
        raise SvgImportError("the symmetry has zero length")
    # A drawn outline naturally overshoots the symmetry's ends a little (a curved
    # symmetry in particular): up to END_TOLERANCE of its length is clipped to the span.
    tol = END_TOLERANCE * length
    lines: list[dict[str, Any]] = []

    def add(entry: dict[str, Any]) -> None:
        if len(lines) >= MAX_LINES:  # the schema's limit, before more lines are projected
            raise SvgImportError(
                f"the drawing makes more than {MAX_LINES} lines; the limit is {MAX_LINES}",
                limit=MAX_LINES)
        lines.append(entry)

    for el, nm, m in found:
        if el is skeletons[0][0]:
            continue
        classes = set(el.attrib.get("class", "").split())
        kinds = classes & {"exterior", "interior"}
        if not kinds:
            continue
        if len(kinds) == 2:
            raise SvgImportError(f"<{nm}>: a line is either exterior or interior, not both")
        exterior = "exterior" in kinds
        label = el.attrib.get("id")
        if label is not None and not _NAME.fullmatch(label):
            label = None  # not a valid line name: keep the line, drop the name
        for xy, closed, turn in _placed_geometry(el, nm, m, budget):
            budget.spend_pairs(xy.shape[0], skeleton_segments)
            s, d = project(skel, xy)
            if s.min() < -tol or s.max() > length + tol:
                raise SvgImportError(
                    f"<{nm}{' id=' + repr(label) if label else ''}>: the line reaches beyond "
                    f"the ends of the symmetry by more than {END_TOLERANCE:.0%} of its length"
                )
            s = np.clip(s, 0.0, length)
            if closed:
                if np.allclose(xy[0], xy[-1]):  # the closing turn is counted at the first
                    s, d, turn = s[:-1], d[:-1], turn[:-1]
                if s.shape[0] < 3:
                    continue
                ss, dd, cc = resample_closed(s, d, turn)
                entry = {"s": ss, "d": dd, "exterior": exterior, "closed": True}
                add(entry | ({"name": label} if label else {}) | ({"corners": cc} if cc else {}))
                continue
            pieces = monotone_pieces(s, d, turn)
            for j, (ps, pd, pt) in enumerate(pieces):
                ss, dd, cc = resample_open(ps, pd, pt)
                entry = {"s": ss, "d": dd, "exterior": exterior}
                if label:
                    entry["name"] = label if len(pieces) == 1 else f"{label}-{j}"
                add(entry | ({"corners": cc} if cc else {}))
    if not lines:
        raise SvgImportError('no lines: draw them with class="exterior" or class="interior"')
    if stretch is None:
        segments = [{"start": 0.0, "end": length, "kind": "stretch", "name": "body"}]
    else:
        a, b = (min(max(float(v), 0.0), length) for v in stretch)
        segments = [g for g in (
            {"start": 0.0, "end": a, "kind": "rigid"},
            {"start": a, "end": b, "kind": "stretch"},
            {"start": b, "end": length, "kind": "rigid"},
        ) if g["end"] > g["start"]]
    doc = {"name": name, "symmetry": _drawn_symmetry(skel, steps, length), "lines": lines,
           "segments": segments, "pivots": []}
    try:
        form_from_dict(doc)  # validate (sizes, ranges) and build every line
    except CelticError as exc:  # ElementError, or GeometryError (e.g. a degenerate loop)
        raise SvgImportError(f"the imported form is not valid: {exc}") from None
    return doc
