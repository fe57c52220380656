"""Hypothesis strategies shared by the test suite: grids and break layouts, tangles
(abstract crossing sequences and curves in the plane), SVG documents and polylines
with corners for the importer; and :func:`examples`, the example count of a test
whose examples are expensive."""

from __future__ import annotations

import itertools

import numpy as np
from hypothesis import reject, settings
from hypothesis import strategies as st

from engine.curves.sampled import SampledCurve
from engine.errors import GeometryError
from engine.grid import Grid


def examples(share: float) -> int:
    """``max_examples`` for a test whose examples are expensive: ``share`` of the loaded
    profile's count (tests/conftest.py: 100 by default, 1000 when thorough), at least 5,
    so ``HYPOTHESIS_PROFILE=thorough`` searches these tests ten times as long too."""
    return max(5, round(settings.default.max_examples * share))


def internal_sites(p: int, q: int) -> list[tuple[int, int]]:
    """Every internal site of a p × q grid, in (X, Y) order."""
    return [(x, y) for x in range(1, 2 * p) for y in range(1, 2 * q) if (x + y) % 2 == 1]


@st.composite
def grids(draw, max_size: int = 8, min_size: int = 1, mirror_kinds: bool = True) -> Grid:
    """A random grid with a random subset of internal sites broken.

    With ``mirror_kinds`` some breaks get an explicit (possibly non-default)
    mirror kind; otherwise every break lies along its edge.
    """
    p = draw(st.integers(min_size, max_size))
    q = draw(st.integers(min_size, max_size))
    sites = internal_sites(p, q)
    chosen = []
    if sites:
        chosen = draw(st.lists(st.sampled_from(sites), unique=True, max_size=len(sites)))
    breaks = []
    for x, y in chosen:
        if mirror_kinds and draw(st.booleans()):
            breaks.append((x, y, draw(st.sampled_from("hv"))))
        else:
            breaks.append((x, y))
    return Grid.with_breaks(p, q, breaks)


# --- tangles: crossing sequences, abstract or drawn -------------------------------------


@st.composite
def crossing_sequences(draw, max_intersections: int = 9,
                       max_curves: int = 4) -> tuple[list[list[int]], list[bool]]:
    """Curves as sequences of intersection ids (each id met twice over all of them) and
    whether each is closed: any combinatorics, most of it not drawable in the plane."""
    m = draw(st.integers(1, max_intersections))
    passes = draw(st.permutations([i for i in range(m) for _ in (0, 1)]))
    n = draw(st.integers(1, max_curves))
    cuts = sorted(draw(st.lists(st.integers(0, 2 * m), min_size=n - 1, max_size=n - 1)))
    bounds = [0, *cuts, 2 * m]
    curves = [list(passes[a:b]) for a, b in itertools.pairwise(bounds)]
    closed = draw(st.lists(st.booleans(), min_size=n, max_size=n))
    return curves, closed


@st.composite
def plane_curves(draw, max_curves: int = 3, max_points: int = 6,
                 closed: bool | None = None) -> list[SampledCurve]:
    """A few smooth curves in the plane through random points in a 4 × 4 box, open or
    closed (``closed`` None: either, at random). Every three points in a row turn (a
    spline through points in a line doubles back on itself: no drawing)."""
    from engine.guides import resample_points

    coordinate = st.floats(0.0, 4.0, allow_nan=False).map(lambda v: round(v, 3))
    out = []
    for _ in range(draw(st.integers(1, max_curves))):
        shut = draw(st.booleans()) if closed is None else closed
        k = draw(st.integers(3 if shut else 2, max_points))
        points = draw(st.lists(st.tuples(coordinate, coordinate), min_size=k, max_size=k,
                               unique=True))
        xy = np.array(points, dtype=np.float64)
        ring = np.vstack([xy, xy[:2]]) if shut else xy
        step = np.diff(ring, axis=0)
        turn = step[:-1, 0] * step[1:, 1] - step[:-1, 1] * step[1:, 0]
        if np.linalg.norm(step, axis=1).min() < 0.2 or (turn.size and np.abs(turn).min() < 0.05):
            reject()
        try:
            out.append(resample_points(np.array(points, dtype=np.float64), closed=shut))
        except GeometryError:  # points too close to make a curve
            reject()
    return out


# --- SVG documents for the importer: small, nested, often broken ------------------------

#: Numbers a hostile document would try: overflow, underflow, the limit's edges.
_EXTREME_NUMBERS = ["0", "1e308", "-1e308", "1e400", "1e-300", "1e-200", "1e9", "1e10",
                    "1e-9", ".5", "-.5e-3", "3.", "+7"]
#: Anywhere, often extreme: most documents with these are refused.
_WILD_NUMBERS = st.one_of(
    st.integers(-12, 12).map(str),
    st.floats(-20, 20, allow_nan=False).map(lambda v: f"{v:.4g}"),
    st.sampled_from(_EXTREME_NUMBERS),
)
#: Near the skeleton (0, 0)–(10, 0) and inside its ends: most such lines import.
_TAME_NUMBERS = st.floats(1, 9, allow_nan=False).map(lambda v: f"{v:.3g}")
_SVG_COMMANDS = "MmLlHhVvCcSsQqTtAaZz"
_SVG_ARITY = {"M": 2, "L": 2, "H": 1, "V": 1, "C": 6, "S": 4, "Q": 4, "T": 2, "A": 7, "Z": 0}


@st.composite
def svg_path_data(draw, numbers: st.SearchStrategy[str] = _WILD_NUMBERS,
                  broken: bool = True) -> str:
    """Path data: commands with their numbers; when ``broken``, sometimes no moveto, a
    wrong count or a stray token."""
    start = not broken or draw(st.booleans())
    parts = ["M", *draw(st.lists(numbers, min_size=2, max_size=2))] if start else []
    commands = _SVG_COMMANDS if broken else "LCQAHVZ"  # absolute: tame lines stay near
    for cmd in draw(st.lists(st.sampled_from(commands), max_size=8)):
        arity = _SVG_ARITY[cmd.upper()]
        if broken and draw(st.integers(0, 9)) == 0:  # the wrong number of numbers
            arity = draw(st.integers(0, 8))
        parts.append(cmd)
        values = draw(st.lists(numbers, min_size=arity, max_size=arity))
        if cmd in "Aa" and len(values) == 7:  # radii, rotation, two flags, the end point
            values[2:5] = [values[2], str(draw(st.integers(0, 1))), str(draw(st.integers(0, 1)))]
        parts += values
    if broken and draw(st.integers(0, 19)) == 0:
        parts.insert(draw(st.integers(0, len(parts))), draw(st.sampled_from(["X", "#", "nan"])))
    sep = draw(st.sampled_from([" ", ",", " , "] + ([""] if broken else [])))
    return sep.join(parts)


_WILD_TRANSFORMS = st.one_of(
    st.tuples(st.sampled_from(["translate", "scale", "rotate", "skewX", "skewY", "matrix"]),
              st.lists(_WILD_NUMBERS, min_size=0, max_size=6))
    .map(lambda t: f"{t[0]}({' '.join(t[1])})"),
    st.sampled_from(["scale(0)", "matrix(1 2 2 4 0 0)", "scale(1e9)", "foo(1)", "scale(inf)"]),
)
#: Transforms that keep tame geometry near the skeleton (or undo each other).
_TAME_TRANSFORMS = st.sampled_from(["translate(0.1)", "scale(1)", "rotate(0)", "skewX(0)",
                                    "translate(0 0.2)", "rotate(180 5 0)",
                                    "translate(10) scale(-1 1)", "matrix(1 0 0 1 0 0.1)"])


def _svg_attrs(draw, name: str, wild: bool) -> dict[str, str]:
    numbers = _WILD_NUMBERS if wild else _TAME_NUMBERS
    attrs: dict[str, str] = {}
    kinds = ["exterior", "interior", "exterior interior", None] if wild else ["exterior",
                                                                              "interior"]
    kind = draw(st.sampled_from(kinds))
    if kind:
        attrs["class"] = kind
    labels = [None, None, "eye", "not a name!", "a" * 70] + (["symmetry"] if wild else [])
    label = draw(st.sampled_from(labels))
    if label:
        attrs["id"] = label
    if draw(st.integers(0, 3)) == 0:
        transforms = _WILD_TRANSFORMS if wild else _TAME_TRANSFORMS
        attrs["transform"] = " ".join(draw(st.lists(transforms, min_size=1, max_size=3)))
    if name == "path":
        attrs["d"] = draw(svg_path_data(numbers, broken=wild))
    elif name in ("polyline", "polygon"):
        count = st.integers(0, 12) if wild else st.integers(2, 6).map(lambda n: 2 * n)
        attrs["points"] = " ".join(draw(st.lists(numbers, min_size=(n := draw(count)),
                                                 max_size=n)))
    elif name == "line":
        for a in ("x1", "y1", "x2", "y2"):
            attrs[a] = draw(numbers)
    elif name in ("circle", "ellipse"):
        for a in ("cx", "cy", "r") if name == "circle" else ("cx", "cy", "rx", "ry"):
            attrs[a] = draw(st.one_of(numbers, st.just("x")) if wild else numbers)
        if not wild:  # an eye: small, well inside the skeleton's ends
            attrs.update({k: "0.3" for k in ("r", "rx", "ry") if k in attrs})
    return attrs


def _svg_element(name: str, attrs: dict[str, str], children: list[str]) -> str:
    from xml.sax.saxutils import quoteattr

    text = "".join(f" {k}={quoteattr(v)}" for k, v in attrs.items())
    return f"<{name}{text}>{''.join(children)}</{name}>" if children else f"<{name}{text}/>"


@st.composite
def _svg_leaf(draw, wild: bool) -> str:
    names = ["path", "path", "path", "line", "polyline", "polygon", "circle", "ellipse"]
    if wild:
        names += ["desc", "rect", "script", "text"]
    name = draw(st.sampled_from(names))
    return _svg_element(name, _svg_attrs(draw, name, wild), [])


@st.composite
def _svg_group(draw, children: st.SearchStrategy[list[str]], wild: bool) -> str:
    attrs = {}
    if draw(st.booleans()):
        attrs["transform"] = draw(_WILD_TRANSFORMS if wild else _TAME_TRANSFORMS)
    return _svg_element("g", attrs, draw(children))


@st.composite
def svg_documents(draw) -> str:
    """A small SVG document for the importer: nested groups of geometry, usually with a
    skeleton, sometimes wrapped deeper than the importer's depth limit. Half are *wild*
    (any numbers, extremes, broken path data, forbidden elements: mostly refused), half
    *tame* (lines near the skeleton: mostly imported)."""
    wild = draw(st.booleans())
    body = draw(st.lists(st.recursive(_svg_leaf(wild), lambda kids: _svg_group(
        st.lists(kids, max_size=4), wild), max_leaves=12), min_size=0 if wild else 1,
        max_size=5))
    if not wild or draw(st.integers(0, 3)):
        skeletons = ["M0 0 L10 0", "M0 0 C3 1 7 1 10 0", "M0 0 L5 0 L10 0.5",
                     "M0 0 A50 50 0 0 1 10 0"]
        if wild:
            skeletons += ["M0 0", "M0 0 L10 0 z", "M0 0 L0 0", "M0 0 L5 0 M6 0 L10 0"]
        body.insert(draw(st.integers(0, len(body))),
                    _svg_element("path", {"id": "symmetry", "d": draw(st.sampled_from(skeletons))},
                                 []))
    inner = "".join(body)
    wrap = draw(st.sampled_from([0, 0, 0, 1, 3, 62, 70]))  # around the depth limit of 64
    return ('<svg xmlns="http://www.w3.org/2000/svg">' + "<g>" * wrap + inner + "</g>" * wrap
            + "</svg>")


@st.composite
def polylines_with_corners(draw):
    """A polyline (SVG units) running left to right over the skeleton M0 0 L100 0, its
    headings within ±75°, each vertex turning by 20° or more (beyond CORNER_ANGLE)."""
    k = draw(st.integers(2, 6))
    heading = draw(st.floats(-75.0, 75.0))
    headings = [heading]
    for _ in range(k):
        room = [(lo, hi) for lo, hi in ((heading + 20.0, 75.0), (-75.0, heading - 20.0))
                if hi >= lo]
        lo, hi = draw(st.sampled_from(room))
        heading = draw(st.floats(lo, hi))
        headings.append(heading)
    steps = [draw(st.floats(2.0, 12.0)) for _ in headings]
    rad = np.radians(headings)
    xy = np.cumsum(np.vstack([[0.0, 0.0], np.column_stack([np.cos(rad), np.sin(rad)])
                              * np.array(steps)[:, None]]), axis=0)
    fit = min(1.0, 90.0 / np.ptp(xy[:, 0]), 30.0 / max(np.abs(xy[:, 1]).max(), 1e-9))
    return xy * fit + [draw(st.floats(2.0, 5.0)), draw(st.floats(-5.0, 5.0))]
