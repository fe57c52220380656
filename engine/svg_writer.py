"""Writing SVG text: numbers, path data, tags and the document around them.

Every document the engine writes goes through here: knotwork designs and guide
curves (:mod:`engine.render.svg`), compositions (:mod:`engine.composition.render`)
and the line art of forms and sleeves (:mod:`engine.elements.render`). Each
family writes in its own :class:`Dialect` — :data:`KNOTWORK`, :data:`COMPOSITION`,
:data:`LINE_ART` — which fixes how its numbers, points and path data look. The
dialects differ because the families were written apart, and stay apart because
the documents are canonical phenotypes compared byte for byte (goldens, content
hashes, ETags): moving a family to another dialect changes every document of it,
and is a decision, not a refactoring.

Every coordinate is written to :data:`DECIMALS` decimals (1e-4 cell), either
:func:`fixed` (``1.2500``) or :func:`trimmed` (``1.25``), never as ``-0``.
Engine y points up, a document's y down: :func:`document_polyline` and
:func:`flip_y` turn engine points into document points. The same input gives the
same bytes.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

__all__ = [
    "COMPOSITION",
    "DECIMALS",
    "KNOTWORK",
    "LINE_ART",
    "NAMESPACE",
    "XML_DECLARATION",
    "Dialect",
    "PathSyntax",
    "document",
    "document_polyline",
    "document_polylines",
    "empty_tag",
    "end_tag",
    "fixed",
    "fixed_pairs",
    "fixed_polylines",
    "flip_y",
    "start_tag",
    "to_document",
    "trimmed",
    "trimmed_pairs",
    "trimmed_polylines",
]

#: Decimals of every number written.
DECIMALS = 4
NAMESPACE = "http://www.w3.org/2000/svg"
XML_DECLARATION = '<?xml version="1.0" encoding="UTF-8"?>'

#: Where each polyline of a concatenation starts, and the end: (n + 1,) ints.
Offsets = Sequence[int] | np.ndarray

_FLIP = np.array([1.0, -1.0])
# What an attribute value may not hold as it is (quoteattr's set, always in double quotes).
_ESCAPES = {"&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;",
            "\n": "&#10;", "\r": "&#13;", "\t": "&#9;"}
_ATTRIBUTE_ESCAPES = str.maketrans(_ESCAPES)
_TO_ESCAPE = frozenset(_ESCAPES)


# ---- numbers ---------------------------------------------------------------------------


def fixed(v: float) -> str:
    """``v`` with exactly :data:`DECIMALS` decimals, never ``-0.0000``: ``1.2500``, ``0.0000``."""
    return f"{round(float(v), DECIMALS) + 0.0:.{DECIMALS}f}"


def trimmed(v: float) -> str:
    """``v`` to :data:`DECIMALS` decimals without trailing zeros: ``1.25``, ``480``, ``0``."""
    return fixed(v).rstrip("0").rstrip(".")


# ---- points ----------------------------------------------------------------------------


def flip_y(xy: np.ndarray) -> np.ndarray:
    """Engine points (y up) as document points (y down), unrounded."""
    out: np.ndarray = np.asarray(xy, dtype=np.float64) * _FLIP
    return out


def to_document(xy: np.ndarray) -> np.ndarray:
    """Engine points as document points rounded to :data:`DECIMALS`: the numbers
    :func:`fixed_pairs` writes (``+ 0.0``: no ``-0``)."""
    out: np.ndarray = np.round(np.asarray(xy, dtype=np.float64) * _FLIP, DECIMALS) + 0.0
    return out


def document_polyline(xy: np.ndarray) -> np.ndarray:
    """:func:`to_document`, less the points that repeat the one before once rounded (a
    zero-length segment written is a pen-down dot, and bytes for nothing)."""
    out = to_document(xy)
    if len(out) > 1:
        out = out[np.concatenate([[True], np.any(out[1:] != out[:-1], axis=1)])]
    return out


def document_polylines(xy: np.ndarray, lengths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`document_polyline` of many polylines at once, concatenated in ``xy`` with
    ``lengths``: the same points, each polyline's repeats dropped on its own.

    Returns:
        The document polylines concatenated and their (n + 1,) offsets.
    """
    flipped = to_document(xy)
    first = np.zeros(len(flipped), dtype=bool)
    first[np.cumsum(lengths)[:-1][lengths[1:] > 0]] = True
    first[:1] = True
    moved = np.ones(len(flipped), dtype=bool)
    moved[1:] = np.any(flipped[1:] != flipped[:-1], axis=1)
    keep = moved | first
    owner = np.repeat(np.arange(len(lengths)), lengths)[keep]
    offsets = np.concatenate([[0], np.cumsum(np.bincount(owner, minlength=len(lengths)))])
    return flipped[keep], offsets.astype(np.int64)


def fixed_pairs(xy: np.ndarray) -> list[str]:
    """``"x y"`` of every row of ``xy`` with :data:`DECIMALS` fixed decimals (``%`` over all)."""
    if not len(xy):
        return []
    fmt = f"%.{DECIMALS}f %.{DECIMALS}f\x00"
    return ((fmt * len(xy)) % tuple(np.asarray(xy).ravel().tolist())).split("\x00")[:-1]


def trimmed_pairs(xy: np.ndarray) -> list[str]:
    """``"x y"`` of every row of ``xy``, each number :func:`trimmed`."""
    if not len(xy):
        return []
    fmt = f"%.{DECIMALS}f\x00"
    nums = ((fmt * xy.size) % tuple(np.asarray(xy).ravel().tolist())).split("\x00")[:-1]
    short = [_zero(n.rstrip("0").rstrip(".")) for n in nums]
    return [f"{x} {y}" for x, y in zip(short[::2], short[1::2], strict=True)]


def _zero(n: str) -> str:
    return "0" if n == "-0" else n


# ---- path data -------------------------------------------------------------------------


@dataclass(frozen=True)
class PathSyntax:
    """How a polyline's path data is spelt.

    Attributes:
        move: the moveto before the first point (``"M "`` or ``"M"``).
        line: the lineto before a point (``" L "`` or ``" L"``).
        every: a lineto before every point after the first; else one, the rest
            implicit (SVG repeats the last command), the shortest text.
    """

    move: str
    line: str
    every: bool

    def polyline(self, pairs: Sequence[str], closed: bool = False) -> str:
        """The path data through the formatted points ``pairs``; ``closed`` adds ``Z``."""
        if self.every or len(pairs) < 2:
            d = self.move + self.line.join(pairs)
        else:
            d = self.move + pairs[0] + self.line + " ".join(pairs[1:])
        return d + " Z" if closed else d


def trimmed_polylines(xy: np.ndarray, offsets: Offsets, syntax: PathSyntax,
                      closed: bool) -> list[str]:
    """The path data of polylines ``xy[offsets[i]:offsets[i + 1]]``, numbers :func:`trimmed`."""
    return _spelt(trimmed_pairs(xy), offsets, syntax, closed)


def _spelt(pairs: list[str], offsets: Offsets, syntax: PathSyntax,
           closed: bool) -> list[str]:
    return [syntax.polyline(pairs[a:b], closed) for a, b in itertools.pairwise(offsets)]


def fixed_polylines(xy: np.ndarray, offsets: Offsets, syntax: PathSyntax,
                    closed: bool) -> list[str]:
    """The path data of polylines ``xy[offsets[i]:offsets[i + 1]]``, numbers :func:`fixed`.

    For points rounded to :data:`DECIMALS` already (:func:`to_document`): the text of
    ``syntax.polyline(fixed_pairs(…))`` of each. Many points (a scene's) are spelt all
    at once as an array of characters, a third of the time ``%`` takes; a few, or
    numbers past what that spelling holds exactly, go through ``%``.
    """
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    n = len(xy)
    bounds = np.asarray(offsets, dtype=np.int64)
    if n < _MANY or not (np.isfinite(xy).all() and (np.abs(xy) < _EXACT).all()) or np.any(
            bounds[1:] == bounds[:-1]):
        return _spelt(fixed_pairs(xy), offsets, syntax, closed)
    starts, ends = bounds[:-1], bounds[1:]
    first = np.zeros(n, dtype=bool)
    first[starts] = True
    lined = ~first
    if not syntax.every:
        lined = np.zeros(n, dtype=bool)
        lined[(starts + 1)[ends - starts > 1]] = True
    numbers, keep_numbers = _fixed_columns(xy.ravel())
    w = numbers.shape[1]
    numbers, keep_numbers = numbers.reshape(n, 2 * w), keep_numbers.reshape(n, 2 * w)
    pre, keep_pre = _columns(n, ((first, syntax.move), (lined, syntax.line),
                                 (~(first | lined), " ")))
    last = np.zeros(n, dtype=bool)
    last[ends - 1] = True
    post, keep_post = _columns(n, ((last, (" Z" if closed else "") + "\x00"),))
    chars = np.hstack([pre, numbers[:, :w], np.full((n, 1), ord(" "), np.uint8),
                       numbers[:, w:], post])
    keep = np.hstack([keep_pre, keep_numbers[:, :w], np.ones((n, 1), bool),
                      keep_numbers[:, w:], keep_post])
    text: bytes = chars[keep].tobytes()
    return text.decode("ascii").split("\x00")[:-1]


#: From this many points on, spelling them as an array pays for its fixed cost (measured:
#: below it, ``%`` is as fast or faster; at 3000 points the array takes 40 % of the time).
_MANY = 300
#: Below this size a number rounded to DECIMALS is an exact integer of 1e-4 units (2⁵³ of
#: them, with room): the array spelling holds it.
_EXACT = 1e11
_DIGITS = np.frombuffer(b"0123456789", dtype=np.uint8)


def _fixed_columns(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every value of ``v`` (rounded to :data:`DECIMALS`) as the characters ``%.4f``
    writes: (n, w) bytes — sign, whole digits, point, decimals — and which are written
    (the sign of a negative, the whole digits from the first non-zero or the units)."""
    scaled = np.rint(v * 10.0 ** DECIMALS).astype(np.int64)
    rest = np.abs(scaled)
    whole = rest // 10 ** DECIMALS
    digits = len(str(int(whole.max()))) if whole.size else 1
    width = digits + 2 + DECIMALS
    chars = np.empty((v.size, width), dtype=np.uint8)
    keep = np.ones((v.size, width), dtype=bool)
    chars[:, 0] = ord("-")
    keep[:, 0] = scaled < 0
    for col in range(width - 1, digits + 1, -1):
        rest, digit = np.divmod(rest, 10)
        chars[:, col] = _DIGITS[digit]
    chars[:, digits + 1] = ord(".")
    for j in range(digits):
        rest, digit = np.divmod(rest, 10)
        chars[:, digits - j] = _DIGITS[digit]
        if j:
            keep[:, digits - j] = whole >= 10 ** j
    return chars, keep


def _columns(n: int, texts: Sequence[tuple[np.ndarray, str]]) -> tuple[np.ndarray, np.ndarray]:
    """(n, w) bytes and which are written: row i spells the text whose mask holds i."""
    width = max(len(t) for _, t in texts)
    chars = np.zeros((n, width), dtype=np.uint8)
    keep = np.zeros((n, width), dtype=bool)
    for rows, text in texts:
        for col, c in enumerate(text.encode("ascii")):
            chars[rows, col] = c
            keep[rows, col] = True
    return chars, keep


# ---- dialects --------------------------------------------------------------------------


@dataclass(frozen=True)
class Dialect:
    """How one family of documents writes its numbers, points and path data.

    Attributes:
        number: coordinates, lengths and the ``viewBox``.
        size: the root's ``width`` and ``height`` (pixels).
        points: engine points (y up) → the document points written.
        polylines: ``(document points, offsets, syntax, closed)`` → each polyline's
            path data, numbers as ``number`` writes them.
        path: the spelling of path data.
        declaration: whether the document starts with :data:`XML_DECLARATION`.
    """

    number: Callable[[float], str]
    size: Callable[[float], str]
    points: Callable[[np.ndarray], np.ndarray]
    polylines: Callable[[np.ndarray, Offsets, PathSyntax, bool], list[str]]
    path: PathSyntax
    declaration: bool

    def paths(self, xy: np.ndarray, offsets: Offsets, closed: bool = False) -> list[str]:
        """The path data of polylines ``xy[offsets[i]:offsets[i + 1]]``, document points."""
        return self.polylines(xy, offsets, self.path, closed)

    def d(self, xy: np.ndarray, closed: bool = False) -> str:
        """The path data of the engine polyline ``xy`` (y up)."""
        pts = self.points(xy)
        return self.polylines(pts, [0, len(pts)], self.path, closed)[0]

    def root(self, view: Sequence[float], px_per_unit: float) -> list[str]:
        """The document's first lines: the declaration if any, and the ``<svg>`` start tag
        for ``view`` = ``(x, y, width, height)`` (document units, y down), drawn at
        ``px_per_unit`` pixels per unit."""
        svg = start_tag("svg", {
            "xmlns": NAMESPACE, "version": "1.1",
            "width": self.size(view[2] * px_per_unit),
            "height": self.size(view[3] * px_per_unit),
            "viewBox": " ".join(self.number(v) for v in view),
        })
        return [XML_DECLARATION, svg] if self.declaration else [svg]

    def background(self, view: Sequence[float], colour: str,
                   css_class: str | None = "background") -> str:
        """A ``<rect>`` filling ``view`` with ``colour``."""
        x, y, w, h = (self.number(v) for v in view)
        return empty_tag("rect", {"class": css_class, "x": x, "y": y, "width": w, "height": h,
                                  "fill": colour})


#: Knotwork designs and guide curves (:mod:`engine.render.svg`): fixed numbers, pixel
#: sizes trimmed, one lineto per polyline. Its points are rounded by the scene, which
#: the PNG paints too (:func:`engine.render.scene.design_scene`).
KNOTWORK = Dialect(number=fixed, size=trimmed, points=document_polyline,
                   polylines=fixed_polylines, path=PathSyntax("M ", " L ", every=False),
                   declaration=True)
#: Compositions (:mod:`engine.composition.render`), filled and plotter line art: fixed
#: numbers everywhere, a lineto before every point (what pen-plotter tools read back).
COMPOSITION = Dialect(number=fixed, size=fixed, points=document_polyline,
                      polylines=fixed_polylines, path=PathSyntax("M ", " L ", every=True),
                      declaration=True)
#: The line art of forms and sleeves (:mod:`engine.elements.render`), the designer's SVG
#: that the importer reads back: trimmed numbers, every point kept, no declaration.
LINE_ART = Dialect(number=trimmed, size=trimmed, points=flip_y, polylines=trimmed_polylines,
                   path=PathSyntax("M", " L", every=True), declaration=False)


# ---- tags and documents ----------------------------------------------------------------


def _escaped(value: str) -> str:
    # Looked for first: a value seldom holds any, and translating is the slower path.
    return value if _TO_ESCAPE.isdisjoint(value) else value.translate(_ATTRIBUTE_ESCAPES)


def _attributes(attrs: Mapping[str, str | None]) -> str:
    """`` name="value"`` of every attribute in order, escaped; a None value left out.

    Path data (``d``) is not looked through: it is spelt here, from numbers.
    """
    return "".join([f' {k}="{v if k == "d" else _escaped(v)}"'
                    for k, v in attrs.items() if v is not None])


def start_tag(tag: str, attrs: Mapping[str, str | None] | None = None) -> str:
    """``<tag name="value" …>``: attributes in the order given, values escaped."""
    return f"<{tag}{_attributes(attrs or {})}>"


def empty_tag(tag: str, attrs: Mapping[str, str | None]) -> str:
    """``<tag name="value" …/>``: attributes in the order given, values escaped."""
    return f"<{tag}{_attributes(attrs)}/>"


def end_tag(tag: str) -> str:
    """``</tag>``."""
    return f"</{tag}>"


def document(lines: Iterable[str]) -> str:
    """The document's lines as its text: one per line, newline-terminated."""
    return "\n".join(lines) + "\n"
