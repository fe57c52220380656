"""Import a designer's line art from SVG as a form genotype (seed §3, Figure 6).

The drawing: a path with ``id="symmetry"`` is the skeleton; every other
geometry element (``path``, ``line``, ``polyline``, ``polygon``, and
``circle``/``ellipse`` for eyes) with class ``exterior`` or ``interior`` is a
line. Each point of a line is projected onto the skeleton — arc length along
it and signed distance, left of the skeleton's direction positive — which
turns the drawing into distance functions d(s). A closed drawn line (``Z``,
a polygon, a circle) stays a closed line; an open one is split where its arc
length turns back, so each piece is a function of s.

The parser is defusedxml's ElementTree: DTDs, entity declarations and external
entities are refused before anything expands. Only geometry, grouping and
descriptive elements are accepted; ``<script>``, ``<image>``, ``<use>``,
``<foreignObject>``, event attributes (``on…``), and any ``href``, ``url(…)``
or ``@import`` that points outside the document are refused with
:class:`SvgImportError` naming the problem. Nothing is ever fetched. SVG y
points down; the importer flips it (engine y up). ``transform`` attributes
(matrix, translate, scale, rotate, skewX, skewY) are applied.
"""

from __future__ import annotations

import math
import re
from typing import Any

import numpy as np
from defusedxml import DefusedXmlException
from defusedxml import ElementTree as DET

from .form import form_from_dict
from .lines import ElementError
from .svg_path import MAX_POINTS, SvgImportError, parse_path, parse_transform

__all__ = ["SvgImportError", "form_from_svg"]

SVG_NS = "http://www.w3.org/2000/svg"
MAX_ELEMENTS = 5000
#: Samples kept per imported line.
LINE_SAMPLES = 96

_GEOMETRY = {"path", "line", "polyline", "polygon", "circle", "ellipse"}
_HARMLESS = {"svg", "g", "title", "desc", "metadata", "defs", "style", "rect",
             "linearGradient", "radialGradient", "stop"}
_FORBIDDEN = {
    "script": "scripts are not allowed",
    "image": "<image> would reference external content",
    "use": "<use> references other content; convert it to paths",
    "foreignObject": "<foreignObject> embeds non-SVG content",
    "iframe": "<iframe> embeds external content",
    "a": "<a> links are not allowed",
    "animate": "animation elements are not allowed",
    "set": "animation elements are not allowed",
    "animateTransform": "animation elements are not allowed",
    "animateMotion": "animation elements are not allowed",
    "feImage": "<feImage> would reference external content",
    "font-face-uri": "external fonts are not allowed",
}
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9 _.\-]{0,59}")
_URL = re.compile(r"url\s*\(\s*['\"]?\s*([^)'\"\s]*)", re.IGNORECASE)


def _local(tag: str) -> tuple[str | None, str]:
    if tag.startswith("{"):
        ns, _, name = tag[1:].partition("}")
        return ns, name
    return None, tag


def _check_references(value: str, where: str) -> None:
    for m in _URL.finditer(value):
        if not m.group(1).startswith("#"):
            raise SvgImportError(f"{where}: external reference url({m.group(1)}) is not allowed")
    if "@import" in value.lower():
        raise SvgImportError(f"{where}: @import is not allowed")


def _check_element(el: Any) -> None:
    ns, name = _local(el.tag)
    where = f"<{name}>"
    for key, value in el.attrib.items():
        _, attr = _local(key)
        if attr.lower().startswith("on"):
            raise SvgImportError(f"{where}: event attribute {attr!r} is not allowed")
        if attr == "href" and not str(value).strip().startswith("#"):
            raise SvgImportError(f"{where}: external reference href={value!r} is not allowed")
        _check_references(str(value), where)
    if name == "style" and el.text:
        _check_references(el.text, where)
    if ns not in (None, SVG_NS):
        return  # editor metadata (Inkscape, RDF): checked above, otherwise ignored
    if name in _FORBIDDEN:
        raise SvgImportError(f"{where}: {_FORBIDDEN[name]}")
    if name not in _GEOMETRY and name not in _HARMLESS:
        raise SvgImportError(f"{where}: unsupported element (only geometry is accepted)")


# ---------------------------------------------------------------- element geometry

def _floats(el: Any, *names: str) -> list[float]:
    out = []
    for n in names:
        try:
            v = float(el.attrib.get(n, "0"))
        except ValueError:
            raise SvgImportError(f"<{_local(el.tag)[1]}>: attribute {n} is not a number") from None
        if not math.isfinite(v):
            raise SvgImportError(f"<{_local(el.tag)[1]}>: attribute {n} is not finite")
        out.append(v)
    return out


def _element_geometry(el: Any, name: str) -> list[tuple[np.ndarray, bool]]:
    if name == "path":
        return parse_path(el.attrib.get("d", ""))
    if name == "line":
        x1, y1, x2, y2 = _floats(el, "x1", "y1", "x2", "y2")
        return [(np.array([[x1, y1], [x2, y2]]), False)]
    if name in ("polyline", "polygon"):
        nums = re.split(r"[\s,]+", el.attrib.get("points", "").strip())
        try:
            v = [float(x) for x in nums if x]
        except ValueError:
            raise SvgImportError(f"<{name}>: points is not a list of numbers") from None
        if len(v) % 2 or len(v) < 4:
            raise SvgImportError(f"<{name}>: points needs an even count of at least 4 numbers")
        if len(v) // 2 > MAX_POINTS:
            raise SvgImportError(f"<{name}>: more than {MAX_POINTS} points")
        return [(np.array(v).reshape(-1, 2), name == "polygon")]
    if name in ("circle", "ellipse"):
        if name == "circle":
            cx, cy, r = _floats(el, "cx", "cy", "r")
            rx = ry = r
        else:
            cx, cy, rx, ry = _floats(el, "cx", "cy", "rx", "ry")
        t = np.linspace(0.0, 2 * np.pi, 32, endpoint=False)
        return [(np.column_stack([cx + rx * np.cos(t), cy + ry * np.sin(t)]), True)]
    return []


def _walk(el: Any, m: np.ndarray, out: list[tuple[Any, str, np.ndarray]], count: list[int]) -> None:
    count[0] += 1
    if count[0] > MAX_ELEMENTS:
        raise SvgImportError(f"the drawing has more than {MAX_ELEMENTS} elements")
    _check_element(el)
    ns, name = _local(el.tag)
    here = m @ parse_transform(el.attrib.get("transform"))
    if ns in (None, SVG_NS) and name in _GEOMETRY:
        out.append((el, name, here))
    for child in el:
        _walk(child, here, out, count)


# ---------------------------------------------------------------- projection

def _project(skel: np.ndarray, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Arc length along and signed distance from the polyline ``skel`` (left positive).

    Points beyond the ends are projected on the end segments' extensions.
    """
    a, b = skel[:-1], skel[1:]
    ab = b - a
    seg_len = np.hypot(ab[:, 0], ab[:, 1])
    keep = seg_len > 1e-12
    a, ab, seg_len = a[keep], ab[keep], seg_len[keep]
    cum = np.concatenate([[0.0], np.cumsum(seg_len)])
    chunk = max(1, 2_000_000 // max(1, a.shape[0]))
    if pts.shape[0] > chunk:
        parts = [_project(skel, pts[i:i + chunk]) for i in range(0, pts.shape[0], chunk)]
        return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])
    ap = pts[:, None, :] - a[None, :, :]
    t = np.einsum("pkj,kj->pk", ap, ab) / seg_len**2
    lo = np.zeros_like(t)
    hi = np.ones_like(t)
    lo[:, 0] = -np.inf
    hi[:, -1] = np.inf
    tc = np.clip(t, lo, hi)
    foot = a[None] + tc[..., None] * ab[None]
    dist = np.hypot(*(pts[:, None, :] - foot).transpose(2, 0, 1))
    k = np.argmin(dist, axis=1)
    r = np.arange(pts.shape[0])
    s = cum[k] + tc[r, k] * seg_len[k]
    cross = ab[k, 0] * ap[r, k, 1] - ab[k, 1] * ap[r, k, 0]
    return s, np.sign(cross) * dist[r, k]


def _monotone_pieces(s: np.ndarray, d: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    ds = np.diff(s)
    keep = np.concatenate([[True], np.abs(ds) > 1e-9])
    s, d = s[keep], d[keep]
    if s.shape[0] < 2:
        return []
    sign = np.sign(np.diff(s))
    pieces = []
    start = 0
    for i in range(1, sign.shape[0]):
        if sign[i] != sign[start]:
            pieces.append((s[start:i + 1], d[start:i + 1]))
            start = i
    pieces.append((s[start:], d[start:]))
    out = []
    for ps, pd in pieces:
        if ps[0] > ps[-1]:
            ps, pd = ps[::-1], pd[::-1]
        if ps.shape[0] >= 2:
            out.append((ps, pd))
    return out


def _resample_open(s: np.ndarray, d: np.ndarray) -> tuple[list[float], list[float]]:
    if s.shape[0] <= LINE_SAMPLES:
        return s.tolist(), d.tolist()
    chord = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(s), np.diff(d)))])
    t = np.linspace(0.0, chord[-1], LINE_SAMPLES)
    s2 = np.interp(t, chord, s)
    d2 = np.interp(t, chord, d)
    keep = np.concatenate([[True], np.diff(s2) > 1e-9])
    return s2[keep].tolist(), d2[keep].tolist()


def _resample_closed(s: np.ndarray, d: np.ndarray) -> tuple[list[float], list[float]]:
    loop = np.vstack([np.column_stack([s, d]), [[s[0], d[0]]]])
    chord = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(loop, axis=0).T))])
    n = min(LINE_SAMPLES, max(8, s.shape[0]))
    t = np.linspace(0.0, chord[-1], n, endpoint=False)
    return np.interp(t, chord, loop[:, 0]).tolist(), np.interp(t, chord, loop[:, 1]).tolist()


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
            scripts, forbidden elements, no skeleton, or lines off the skeleton.
    """
    raw = text.encode("utf-8") if isinstance(text, str) else bytes(text)
    if len(raw) > max_bytes:
        raise SvgImportError(f"the SVG is {len(raw)} bytes, more than the limit of {max_bytes}")
    try:
        root = DET.fromstring(raw, forbid_dtd=True, forbid_entities=True,
                              forbid_external=True)
    except DefusedXmlException as exc:
        raise SvgImportError(
            f"the SVG declares a DTD or entities, which are refused ({type(exc).__name__})"
        ) from None
    except DET.ParseError as exc:
        raise SvgImportError(f"the SVG is not well-formed XML: {exc}") from None
    if _local(root.tag)[1] != "svg":
        raise SvgImportError(f"the root element is <{_local(root.tag)[1]}>, not <svg>")
    found: list[tuple[Any, str, np.ndarray]] = []
    _walk(root, np.eye(3), found, [0])

    def placed(el: Any, nm: str, m: np.ndarray) -> list[tuple[np.ndarray, bool]]:
        out = []
        for pts, closed in _element_geometry(el, nm):
            h = np.column_stack([pts, np.ones(len(pts))]) @ m.T
            xy = h[:, :2].copy()
            xy[:, 1] = -xy[:, 1]  # SVG y down → engine y up
            out.append((xy, closed))
        return out

    skeletons = [f for f in found if f[0].attrib.get("id") == "symmetry"]
    if not skeletons:
        raise SvgImportError('no skeleton: the drawing needs a path with id="symmetry"')
    if len(skeletons) > 1:
        raise SvgImportError('more than one element has id="symmetry"')
    parts = placed(*skeletons[0])
    if len(parts) != 1 or parts[0][1]:
        raise SvgImportError('the symmetry must be a single open path')
    skel = parts[0][0]
    steps = np.hypot(*np.diff(skel, axis=0).T)
    length = float(steps.sum())
    if not length > 0:
        raise SvgImportError("the symmetry has zero length")
    tol = 1e-3 * length
    lines: list[dict[str, Any]] = []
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
        for xy, closed in placed(el, nm, m):
            s, d = _project(skel, xy)
            if s.min() < -tol or s.max() > length + tol:
                raise SvgImportError(
                    f"<{nm}{' id=' + repr(label) if label else ''}>: the line reaches beyond "
                    "the ends of the symmetry"
                )
            s = np.clip(s, 0.0, length)
            if closed:
                if np.allclose(xy[0], xy[-1]):
                    s, d = s[:-1], d[:-1]
                if s.shape[0] < 3:
                    continue
                ss, dd = _resample_closed(s, d)
                entry = {"s": ss, "d": dd, "exterior": exterior, "closed": True}
                lines.append(entry | ({"name": label} if label else {}))
                continue
            pieces = _monotone_pieces(s, d)
            for j, (ps, pd) in enumerate(pieces):
                ss, dd = _resample_open(ps, pd)
                entry = {"s": ss, "d": dd, "exterior": exterior}
                if label:
                    entry["name"] = label if len(pieces) == 1 else f"{label}-{j}"
                lines.append(entry)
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
    doc = {"name": name, "symmetry": {"length": length}, "lines": lines,
           "segments": segments, "pivots": []}
    try:
        form_from_dict(doc)  # validate (sizes, ranges)
    except ElementError as exc:
        raise SvgImportError(f"the imported form is not valid: {exc}") from None
    return doc
