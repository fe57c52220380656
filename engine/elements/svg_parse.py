"""Reading an SVG document within bounds: what may be in it, and where its geometry is.

:func:`geometry_elements` streams the document through defusedxml's
``iterparse`` (start and end events, 16 KiB at a time) and checks each element
as it starts, so a refusal comes before the rest of the document is parsed:
100,000 nested groups stop at level ``MAX_DEPTH + 1`` without a deep tree ever
being built, and element ``MAX_ELEMENTS + 1`` is refused before it is read on.
Nesting is followed with an explicit stack of composed transforms, not by
recursion, so no document depth can reach Python's recursion limit.

DTDs, entity declarations and external entities are refused by the parser
before anything expands. Only geometry, grouping and descriptive elements are
accepted; scripts, images, ``<use>``, ``<foreignObject>``, event attributes
(``on…``), and any ``href``, ``url(…)`` or ``@import`` that points outside the
document are refused with :class:`SvgImportError` naming the problem.
"""

from __future__ import annotations

import io
import re
from typing import Any

import numpy as np
from defusedxml import DefusedXmlException
from defusedxml import ElementTree as DET

from .svg_limits import (
    MAX_ATTRIBUTE_CHARS,
    MAX_DEPTH,
    MAX_ELEMENTS,
    MAX_PATH_DATA_CHARS,
    SvgImportError,
)
from .svg_path import parse_transform

__all__ = ["GEOMETRY", "SVG_NS", "Placed", "geometry_elements", "local_name"]

SVG_NS = "http://www.w3.org/2000/svg"
#: Elements whose geometry the importer reads.
GEOMETRY = frozenset({"path", "line", "polyline", "polygon", "circle", "ellipse"})
_HARMLESS = frozenset({"svg", "g", "title", "desc", "metadata", "defs", "style", "rect",
                       "linearGradient", "radialGradient", "stop"})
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
#: Attributes that hold path data, allowed up to MAX_PATH_DATA_CHARS.
_PATH_DATA = frozenset({"d", "points"})
_URL = re.compile(r"url\s*\(\s*['\"]?\s*([^)'\"\s]*)", re.IGNORECASE)

#: A geometry element, its local name, and the transform from it to the root.
Placed = tuple[Any, str, np.ndarray]


def local_name(tag: str) -> tuple[str | None, str]:
    """``(namespace or None, local name)`` of an ElementTree tag."""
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


def _check_element(el: Any, ns: str | None, name: str) -> None:
    where = f"<{name}>"
    for key, value in el.attrib.items():
        _, attr = local_name(key)
        value = str(value)
        limit = MAX_PATH_DATA_CHARS if attr in _PATH_DATA else MAX_ATTRIBUTE_CHARS
        if len(value) > limit:  # before any pattern is matched against it
            raise SvgImportError(
                f"{where}: attribute {attr} is {len(value)} characters long; the limit is "
                f"{limit}", limit=limit)
        if attr.lower().startswith("on"):
            raise SvgImportError(f"{where}: event attribute {attr!r} is not allowed")
        if attr == "href" and not value.strip().startswith("#"):
            raise SvgImportError(f"{where}: external reference href={value[:80]!r} is not allowed")
        _check_references(value, where)
    if ns not in (None, SVG_NS):
        return  # editor metadata (Inkscape, RDF): checked above, otherwise ignored
    if name in _FORBIDDEN:
        raise SvgImportError(f"{where}: {_FORBIDDEN[name]}")
    if name not in GEOMETRY and name not in _HARMLESS:
        raise SvgImportError(f"{where}: unsupported element (only geometry is accepted)")


def _placed(parent: np.ndarray, el: Any, name: str) -> np.ndarray:
    """The element's transform to the root, refused when it overflows or flattens."""
    here = parent @ parse_transform(el.attrib.get("transform"))
    with np.errstate(over="ignore", under="ignore"):  # both are refused just below
        det = here[0, 0] * here[1, 1] - here[0, 1] * here[1, 0]
    if not (np.isfinite(here).all() and np.isfinite(det)):
        raise SvgImportError(f"<{name}>: the nested transforms overflow")
    if det == 0:  # each operation is regular, but the product underflowed
        raise SvgImportError(f"<{name}>: the nested transforms flatten the drawing "
                             "(determinant 0)")
    return here


def geometry_elements(raw: bytes) -> list[Placed]:
    """Every geometry element of the SVG document ``raw``, in document order.

    Raises:
        SvgImportError: not XML, a DTD or entities, a root other than ``<svg>``,
            forbidden content, or a document beyond ``MAX_DEPTH``, ``MAX_ELEMENTS``,
            ``MAX_ATTRIBUTE_CHARS`` / ``MAX_PATH_DATA_CHARS`` or a transform's limits.
    """
    found: list[Placed] = []
    # The composed transform of every open element: len(stack) is the depth.
    stack: list[np.ndarray] = []
    count = 0
    events = DET.iterparse(io.BytesIO(raw), events=("start", "end"), forbid_dtd=True,
                           forbid_entities=True, forbid_external=True)
    try:
        for event, el in events:
            ns, name = local_name(el.tag)
            if event == "end":
                stack.pop()
                if name == "style" and el.text:
                    _check_references(el.text, "<style>")
                continue
            count += 1
            if count > MAX_ELEMENTS:
                raise SvgImportError(
                    f"the SVG has more than {MAX_ELEMENTS} elements; the limit is "
                    f"{MAX_ELEMENTS}", limit=MAX_ELEMENTS)
            if len(stack) >= MAX_DEPTH:
                raise SvgImportError(
                    f"the SVG nests elements more than {MAX_DEPTH} levels deep; the limit "
                    f"is {MAX_DEPTH}", limit=MAX_DEPTH)
            if not stack and name != "svg":
                raise SvgImportError(f"the root element is <{name}>, not <svg>")
            _check_element(el, ns, name)
            here = _placed(stack[-1] if stack else np.eye(3), el, name)
            stack.append(here)
            if ns in (None, SVG_NS) and name in GEOMETRY:
                found.append((el, name, here))
    except DefusedXmlException as exc:
        raise SvgImportError(
            f"the SVG declares a DTD or entities, which are refused ({type(exc).__name__})"
        ) from None
    except DET.ParseError as exc:
        raise SvgImportError(f"the SVG is not well-formed XML: {exc}") from None
    return found
