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
from collections.abc import Iterator
from dataclasses import dataclass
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
from .svg_parse import Placed, geometry_elements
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


@dataclass(frozen=True, eq=False)
class _Skeleton:
    """The drawn symmetry, placed: its points, the length of each step between them,
    its length, and how many of its segments the projection keeps (non-zero steps)."""

    points: np.ndarray
    steps: np.ndarray
    length: float
    segments: int


def _skeleton(found: list[Placed], budget: Budget) -> tuple[Any, _Skeleton]:
    """The element with ``id="symmetry"`` and its skeleton: a single open path, of
    positive length within the schema's limit."""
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
    return skeletons[0][0], _Skeleton(skel, steps, length, skeleton_segments)


def _is_exterior(el: Any, name: str) -> bool | None:
    """Whether the element draws an exterior line (True) or an interior one (False);
    None if it draws no line."""
    kinds = set(el.attrib.get("class", "").split()) & {"exterior", "interior"}
    if not kinds:
        return None
    if len(kinds) == 2:
        raise SvgImportError(f"<{name}>: a line is either exterior or interior, not both")
    return "exterior" in kinds


def _label(el: Any) -> str | None:
    """The element's ``id`` as its line's name, if it is a valid one (else the line is
    kept without a name)."""
    label = el.attrib.get("id")
    return label if label is not None and _NAME.fullmatch(label) else None


def _line_entries(sub: Subpath, skeleton: _Skeleton, name: str, label: str | None,
                  exterior: bool, budget: Budget) -> Iterator[dict[str, Any]]:
    """The genotype lines one drawn polyline makes: projected onto the skeleton, then one
    closed line, or an open one per piece where its arc length runs one way."""
    xy, closed, turn = sub
    budget.spend_pairs(xy.shape[0], skeleton.segments)
    s, d = project(skeleton.points, xy)
    # A drawn outline naturally overshoots the symmetry's ends a little (a curved
    # symmetry in particular): up to END_TOLERANCE of its length is clipped to the span.
    length = skeleton.length
    tol = END_TOLERANCE * length
    if s.min() < -tol or s.max() > length + tol:
        raise SvgImportError(
            f"<{name}{' id=' + repr(label) if label else ''}>: the line reaches beyond "
            f"the ends of the symmetry by more than {END_TOLERANCE:.0%} of its length"
        )
    s = np.clip(s, 0.0, length)
    if closed:
        yield from _closed_entry(xy, s, d, turn, exterior, label)
    else:
        yield from _open_entries(s, d, turn, exterior, label)


def _closed_entry(xy: np.ndarray, s: np.ndarray, d: np.ndarray, turn: np.ndarray,
                  exterior: bool, label: str | None) -> Iterator[dict[str, Any]]:
    """The closed line (none from fewer than three points)."""
    if np.allclose(xy[0], xy[-1]):  # the closing turn is counted at the first
        s, d, turn = s[:-1], d[:-1], turn[:-1]
    if s.shape[0] < 3:
        return
    ss, dd, cc = resample_closed(s, d, turn)
    entry = {"s": ss, "d": dd, "exterior": exterior, "closed": True}
    yield entry | ({"name": label} if label else {}) | ({"corners": cc} if cc else {})


def _open_entries(s: np.ndarray, d: np.ndarray, turn: np.ndarray, exterior: bool,
                  label: str | None) -> Iterator[dict[str, Any]]:
    """The open line's pieces, each a function of s (named ``label-j`` if several)."""
    pieces = monotone_pieces(s, d, turn)
    for j, (ps, pd, pt) in enumerate(pieces):
        ss, dd, cc = resample_open(ps, pd, pt)
        entry = {"s": ss, "d": dd, "exterior": exterior}
        if label:
            entry["name"] = label if len(pieces) == 1 else f"{label}-{j}"
        yield entry | ({"corners": cc} if cc else {})


def _add_line(lines: list[dict[str, Any]], entry: dict[str, Any]) -> None:
    if len(lines) >= MAX_LINES:  # the schema's limit, before more lines are projected
        raise SvgImportError(
            f"the drawing makes more than {MAX_LINES} lines; the limit is {MAX_LINES}",
            limit=MAX_LINES)
    lines.append(entry)


def _segments(length: float, stretch: tuple[float, float] | None) -> list[dict[str, Any]]:
    """The form's segmentation: one stretch segment, or a stretch between two rigid
    ones (the empty ones left out)."""
    if stretch is None:
        return [{"start": 0.0, "end": length, "kind": "stretch", "name": "body"}]
    a, b = (min(max(float(v), 0.0), length) for v in stretch)
    parts: list[dict[str, Any]] = [
        {"start": 0.0, "end": a, "kind": "rigid"},
        {"start": a, "end": b, "kind": "stretch"},
        {"start": b, "end": length, "kind": "rigid"},
    ]
    return [g for g in parts if g["end"] > g["start"]]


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
    symmetry, skeleton = _skeleton(found, budget)
    lines: list[dict[str, Any]] = []
    for el, nm, m in found:
        exterior = None if el is symmetry else _is_exterior(el, nm)
        if exterior is None:
            continue
        label = _label(el)
        for sub in _placed_geometry(el, nm, m, budget):
            for entry in _line_entries(sub, skeleton, nm, label, exterior, budget):
                _add_line(lines, entry)
    if not lines:
        raise SvgImportError('no lines: draw them with class="exterior" or class="interior"')
    length = skeleton.length
    doc = {"name": name, "symmetry": _drawn_symmetry(skeleton.points, skeleton.steps, length),
           "lines": lines, "segments": _segments(length, stretch), "pivots": []}
    try:
        form_from_dict(doc)  # validate (sizes, ranges) and build every line
    except CelticError as exc:  # ElementError, or GeometryError (e.g. a degenerate loop)
        raise SvgImportError(f"the imported form is not valid: {exc}") from None
    return doc
