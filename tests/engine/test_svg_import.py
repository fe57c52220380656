"""Design elements from a designer's SVG: round trips, projection onto a skeleton,
path data, hostile documents refused without touching the network, and every limit
that bounds the work a document can ask for."""

from __future__ import annotations

import json
import pickle
import re
import socket
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, event, example, given, settings
from hypothesis import strategies as st

from engine.adapters.from_schemas import form_from_dict
from engine.elements import (
    SvgImportError,
    builtin_form,
    form_from_svg,
    form_to_svg,
    svg_limits,
)
from engine.elements.form import form_to_dict
from engine.elements.lines import ElementError
from engine.elements.svg_path import parse_path
from engine.errors import CelticError
from schemas.form import MAX_FORM_LENGTH, FormGenotype
from schemas.sleeve import MAX_LINES
from tests.engine.line_art_support import (
    angle_deg,
    apex_angle_deg,
    distance_to_polyline,
    max_turn_deg,
    mirror_error,
    preview_lines,
)
from tests.strategies import examples, polylines_with_corners, svg_documents, svg_path_data


def compare_forms(a, b, tol):
    assert len(a.lines) == len(b.lines)
    for la, lb in zip(a.lines, b.lines, strict=True):
        assert (la.exterior, la.closed, la.name) == (lb.exterior, lb.closed, lb.name)
        if la.closed:
            pa, pb = la.points(0.005), lb.points(0.005)
            dist = np.min(np.linalg.norm(pa[:, None] - pb[None], axis=2), axis=1)
            assert dist.max() < tol
        else:
            assert la.s_range == pytest.approx(lb.s_range, abs=tol)
            s = np.linspace(*la.s_range, 200)[1:-1]
            assert np.nanmax(np.abs(la(s) - lb(s))) < tol


@pytest.mark.parametrize("name", ["serpent", "bird"])
def test_svg_round_trip(name, no_network):
    form = builtin_form(name)
    doc = form_from_svg(form_to_svg(form), name=name)
    back = form_from_dict(doc)
    assert back.length == pytest.approx(form.length, rel=1e-4)
    compare_forms(form, back, 4e-3)


def test_svg_import_projects_onto_a_curved_skeleton(no_network):
    # A quarter circle skeleton of radius 10 (SVG y down), a line 0.5 inside it.
    svg = """<svg xmlns="http://www.w3.org/2000/svg">
      <g transform="translate(20 5)">
        <path id="symmetry" d="M 10 0 A 10 10 0 0 1 0 10"/>
        <path class="exterior" id="outer" d="M 9.5 0 A 9.5 9.5 0 0 1 0 9.5"/>
        <polyline class="interior" points="10.2,0 10.2,0.2"/>
        <circle class="interior" id="eye" cx="7.07" cy="7.07" r="0.1"/>
      </g>
    </svg>"""
    doc = form_from_svg(svg)
    assert doc["symmetry"]["length"] == pytest.approx(np.pi * 5, rel=1e-3)
    outer = next(ln for ln in doc["lines"] if ln.get("name") == "outer")
    # y flipped: the path turns clockwise in engine coordinates, so "inside" is right
    assert np.allclose(outer["d"], -0.5, atol=5e-3)
    assert outer["exterior"] is True
    eye = next(ln for ln in doc["lines"] if ln.get("name") == "eye")
    assert eye["closed"] and np.mean(eye["s"]) == pytest.approx(np.pi * 2.5, abs=0.02)


def test_parse_path_commands():
    (pts, closed, _), = parse_path("m 1 1 h 2 v 2 H 1 z")
    assert closed and np.allclose(pts, [[1, 1], [3, 1], [3, 3], [1, 3]])
    (pts, _, _), = parse_path("M0,0 C 0,1 1,1 1,0 S 2,-1 2,0 Q 3,1 4,0 T 6,0")
    assert np.allclose(pts[-1], [6, 0])
    assert np.allclose(pts[24], [1, 0])
    (pts, _, _), = parse_path("M 0 0 A 1 1 0 0 1 2 0")
    assert np.allclose(np.hypot(pts[:, 0] - 1, pts[:, 1]), 1.0)
    assert pts[:, 1].min() < -0.99  # sweep 1 in y-down: through (1, −1)
    two = parse_path("M0 0 L1 0 M 0 1 1 1")
    assert len(two) == 2 and np.allclose(two[1][0], [[0, 1], [1, 1]])
    with pytest.raises(SvgImportError):
        parse_path("M 0 0 L 1")
    with pytest.raises(SvgImportError):
        parse_path("M 0 0 X 1 1")


@pytest.fixture
def no_network(monkeypatch):
    calls = []

    def refuse(self, *args, **kwargs):
        calls.append(args)
        raise AssertionError(f"network access attempted: {args}")

    monkeypatch.setattr(socket.socket, "connect", refuse)
    monkeypatch.setattr(socket.socket, "connect_ex", refuse)
    monkeypatch.setattr(socket, "create_connection", lambda *a, **k: refuse(None, *a))
    yield calls
    assert not calls


SKELETON = '<path id="symmetry" d="M0 0 L10 0"/>'
HOSTILE = {
    "billion laughs": (
        '<?xml version="1.0"?><!DOCTYPE lolz [<!ENTITY lol "lol">'
        '<!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">'
        '<!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">]>'
        '<svg xmlns="http://www.w3.org/2000/svg">' + SKELETON + '<text>&lol3;</text></svg>',
        "DTD",
    ),
    "external entity": (
        '<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY xxe SYSTEM "file:///etc/passwd">]>'
        '<svg xmlns="http://www.w3.org/2000/svg">' + SKELETON + '<desc>&xxe;</desc></svg>',
        "DTD",
    ),
    "external DTD": (
        '<?xml version="1.0"?><!DOCTYPE svg SYSTEM "http://127.0.0.1:9/evil.dtd">'
        '<svg xmlns="http://www.w3.org/2000/svg">' + SKELETON + "</svg>",
        "DTD",
    ),
    "script": (
        '<svg xmlns="http://www.w3.org/2000/svg">' + SKELETON
        + "<script>alert(1)</script></svg>",
        "script",
    ),
    "xlink href": (
        '<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink">'
        + SKELETON + '<path class="interior" d="M0 1 L1 1" xlink:href="http://127.0.0.1:9/x"/>'
        "</svg>",
        "href",
    ),
    "image": (
        '<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink">'
        + SKELETON + '<image xlink:href="#local"/></svg>',
        "image",
    ),
    "use": (
        '<svg xmlns="http://www.w3.org/2000/svg">' + SKELETON
        + '<use href="other.svg#a"/></svg>',
        "href",
    ),
    "foreignObject": (
        '<svg xmlns="http://www.w3.org/2000/svg">' + SKELETON
        + "<foreignObject><div/></foreignObject></svg>",
        "foreignObject",
    ),
    "event attribute": (
        '<svg xmlns="http://www.w3.org/2000/svg" onload="alert(1)">' + SKELETON + "</svg>",
        "onload",
    ),
    "css url": (
        '<svg xmlns="http://www.w3.org/2000/svg">' + SKELETON
        + '<path class="interior" d="M0 1 L1 1" style="fill:url(http://127.0.0.1:9/p)"/></svg>',
        "url",
    ),
    "style import": (
        '<svg xmlns="http://www.w3.org/2000/svg"><style>@import "http://127.0.0.1:9/a.css";'
        "</style>" + SKELETON + "</svg>",
        "import",
    ),
    "not xml": ("<svg", "well-formed"),
    "no skeleton": (
        '<svg xmlns="http://www.w3.org/2000/svg"><path class="interior" d="M0 0 L1 1"/></svg>',
        "symmetry",
    ),
    "line off the skeleton": (
        '<svg xmlns="http://www.w3.org/2000/svg">' + SKELETON
        + '<path class="exterior" d="M-3 1 L4 1"/></svg>',
        "beyond",
    ),
}


@pytest.mark.parametrize("case", sorted(HOSTILE))
def test_hostile_svg_is_refused(case, no_network):
    text, needle = HOSTILE[case]
    with pytest.raises(SvgImportError, match=needle):
        form_from_svg(text)


def test_oversize_svg_is_refused_before_parsing(no_network):
    big = '<svg xmlns="http://www.w3.org/2000/svg">' + SKELETON + " " * 2000 + "</svg>"
    with pytest.raises(SvgImportError, match="limit of 1000"):
        form_from_svg(big, max_bytes=1000)
    with pytest.raises(SvgImportError, match="bytes"):
        form_from_svg("x" * 1_000_001)
    assert issubclass(SvgImportError, CelticError)


def test_inkscape_style_metadata_is_accepted(no_network):
    svg = (
        '<svg xmlns="http://www.w3.org/2000/svg" '
        'xmlns:sodipodi="http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd" '
        'xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape">'
        '<sodipodi:namedview inkscape:zoom="1"/><title>snake</title>'
        '<g inkscape:label="Layer 1" transform="scale(2)">' + SKELETON
        + '<path class="exterior" d="M0 -0.5 L10 -0.5"/>'
        '<line class="interior" x1="1" y1="0.2" x2="9" y2="0.2"/></g></svg>'
    )
    doc = form_from_svg(svg)
    assert doc["symmetry"]["length"] == pytest.approx(20.0)
    ext = [ln for ln in doc["lines"] if ln["exterior"]]
    assert np.allclose(ext[0]["d"], 1.0)  # SVG y −1 (after scale) is left of the skeleton


# --- limits: every way a document could make the importer work without bound ----------

def _nested(levels: int, inner: str = SKELETON, tail: str = "") -> str:
    """``levels`` levels of elements: the root <svg>, then groups, then ``inner``."""
    groups = levels - 2  # the root is level 1, ``inner`` the last level
    return ('<svg xmlns="http://www.w3.org/2000/svg">' + "<g>" * groups + inner
            + "</g>" * groups + tail + "</svg>")


LINE = '<path class="exterior" d="M1 1 L9 1"/>'
SVG = '<svg xmlns="http://www.w3.org/2000/svg">'


def _closed_zigzags(paths: int, curves: int) -> str:
    """Closed lines of ``curves`` cubic curves each (24 points a curve), on the skeleton."""
    d = "M1 1" + " C2 2 3 2 4 1 C5 0 6 0 2 1" * (curves // 2) + " z"
    return SVG + SKELETON + f'<path class="interior" d="{d}"/>' * paths + "</svg>"


LIMITS = {
    # case: (document, what the message names, the ``limit`` it carries)
    "4000 nested groups": (_nested(4001), "more than 64 levels deep", svg_limits.MAX_DEPTH),
    "65 levels": (_nested(svg_limits.MAX_DEPTH + 1), "levels deep", svg_limits.MAX_DEPTH),
    "elements": (SVG + SKELETON + "<desc/>" * svg_limits.MAX_ELEMENTS + "</svg>",
                 "more than 5000 elements", svg_limits.MAX_ELEMENTS),
    "attribute length": (SVG + SKELETON + f'<g class="{"x" * 10_001}"/></svg>',
                         "attribute class is 10001 characters", svg_limits.MAX_ATTRIBUTE_CHARS),
    "path data length": (SVG + SKELETON + f'<path d="M0 0{" 1 0" * 100_001}"/></svg>',
                         "attribute d is 400008 characters", svg_limits.MAX_PATH_DATA_CHARS),
    # "z" makes no point: only the command budget stops a page of them
    "commands in all": (SVG + SKELETON + f'<path class="interior" d="M1 1{" z" * 60_000}"/>' * 2
                        + "</svg>", "more than 100000 path commands",
                        svg_limits.MAX_PATH_COMMANDS),
    "points of a path": (SVG + SKELETON + f'<path class="interior" d="M1 1{" L2 1" * 20_000}"/>'
                         "</svg>", "more than 20000 points", svg_limits.MAX_ELEMENT_POINTS),
    "points of a polyline": (SVG + SKELETON + '<polyline class="interior" points="'
                             + " 1,1" * 20_001 + '"/></svg>', "20001 points",
                             svg_limits.MAX_ELEMENT_POINTS),
    "points in all": (_closed_zigzags(11, 790), "more than 200000 points", svg_limits.MAX_POINTS),
    "1e308 in path data": (SVG + SKELETON + '<path class="interior" d="M1 1 L1e308 1"/></svg>',
                           "beyond ±1e+09", svg_limits.MAX_COORDINATE),
    "1e400 in path data": (SVG + SKELETON + '<path class="interior" d="M1 1 L1e400 1"/></svg>',
                           "the number inf", svg_limits.MAX_COORDINATE),
    "huge arc radii": (SVG + SKELETON + '<path class="interior" d="M1 1 A1e300 1e300 0 0 1 '
                       '9 1"/></svg>', "beyond", svg_limits.MAX_COORDINATE),
    "huge circle": (SVG + SKELETON + '<circle class="interior" r="1e308"/></svg>', "beyond",
                    svg_limits.MAX_COORDINATE),
    "nan in a transform": (SVG + '<g transform="translate(nan 0)">' + SKELETON + "</g></svg>",
                           "the number nan", svg_limits.MAX_COORDINATE),
    "inf in a transform": (SVG + '<g transform="scale(inf)">' + SKELETON + "</g></svg>",
                           "the number inf", svg_limits.MAX_COORDINATE),
    "hundreds of transforms": (SVG + f'<g transform="{"translate(1) " * 500}">' + SKELETON
                               + "</g></svg>", "500 operations; the limit is 32",
                                svg_limits.MAX_TRANSFORMS),
    "scale(0)": (SVG + '<g transform="scale(0)">' + SKELETON + "</g></svg>",
                 "singular", None),
    "zero determinant": (SVG + '<g transform="matrix(1 2 2 4 0 0)">' + SKELETON + "</g></svg>",
                         "singular", None),
    "nested transforms overflow": (
        SVG + '<g transform="scale(1e9)">' * 40 + SKELETON + "</g>" * 40 + "</svg>",
        "overflow", None),
    "nested transforms underflow": (
        SVG + '<g transform="scale(1e-9)">' * 40 + SKELETON + "</g>" * 40 + "</svg>",
        "determinant 0", None),
    "projection pairs": (
        SVG + '<polyline id="symmetry" points="'
        + " ".join(f"{i * 1e-3:.3f},0" for i in range(20_000)) + '"/>'
        + '<polyline class="interior" points="'
        + " ".join(f"{i * 4e-3:.3f},1" for i in range(2_501)) + '"/></svg>',
        "more than 50000000 (point, skeleton segment) pairs", svg_limits.MAX_PROJECTION_PAIRS),
    "lines": (SVG + SKELETON + LINE * 257 + "</svg>", "more than 256 lines", MAX_LINES),
    "symmetry length": (SVG + '<path id="symmetry" d="M0 0 L2000 0"/>' + LINE + "</svg>",
                        "the symmetry is 2000 long; the limit is 1000", MAX_FORM_LENGTH),
}


@pytest.mark.parametrize("case", sorted(LIMITS))
def test_a_document_beyond_a_limit_is_refused_naming_it(case, no_network):
    text, needle, limit = LIMITS[case]
    with pytest.raises(SvgImportError, match=re.escape(needle)) as refused:
        form_from_svg(text)
    assert refused.value.limit == limit
    if limit is not None:
        assert f"the limit is {limit:g}" in str(refused.value) or str(limit) in str(refused.value)


def test_each_limit_is_checked_while_parsing_before_the_rest_is_read(no_network):
    # Well-formedness is only known at the end: refusing for the limit, not for the
    # broken tail, shows the limit stopped parsing first.
    broken = "<unclosed"
    deep = _nested(svg_limits.MAX_DEPTH + 1, tail=broken)
    with pytest.raises(SvgImportError, match="levels deep"):
        form_from_svg(deep)
    many = SVG + "<desc/>" * (svg_limits.MAX_ELEMENTS + 1) + broken
    with pytest.raises(SvgImportError, match="elements"):
        form_from_svg(many)


def test_100000_levels_never_build_a_deep_tree(no_network):
    # 700 KB of nested groups: the whole tree takes ~28 MB of Python objects (and
    # recursion once walked). Refused at level 65, the import stays within the few
    # MB of the document itself and the one 16 KiB chunk parsed.
    text = _nested(100_000).encode()
    tracemalloc.start()
    try:
        with pytest.raises(SvgImportError, match="levels deep") as refused:
            form_from_svg(text)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert refused.value.limit == svg_limits.MAX_DEPTH
    assert peak < 8 * 2**20, f"{peak / 2**20:.1f} MB"


def test_the_limits_themselves_are_accepted(no_network):
    at_depth = form_from_svg(_nested(svg_limits.MAX_DEPTH, SKELETON + LINE))
    assert at_depth["symmetry"]["length"] == pytest.approx(10.0)
    at_count = form_from_svg(SVG + SKELETON + LINE + "<desc/>" * (svg_limits.MAX_ELEMENTS - 3)
                             + "</svg>")
    assert len(at_count["lines"]) == 1
    polyline = " ".join(f"{1 + i * 8 / 19_999:.5f},1" for i in range(svg_limits.MAX_ELEMENT_POINTS))
    doc = form_from_svg(SVG + SKELETON + f'<polyline class="interior" points="{polyline}"/></svg>')
    assert np.allclose(doc["lines"][0]["d"], -1.0)
    ops = " ".join(["translate(0.5)", "translate(-0.5)"] * (svg_limits.MAX_TRANSFORMS // 2))
    doc = form_from_svg(SVG + f'<g transform="{ops}">' + SKELETON + LINE + "</g></svg>")
    assert doc["symmetry"]["length"] == pytest.approx(10.0)


@pytest.mark.parametrize("arc", ["A1e-200 1 0 0 1 9 1", "A1e-300 1e-300 0 0 1 9 1",
                                 "A1e9 1e9 0 0 1 9 1", "A1 1e-12 30 1 0 9 1"])
def test_degenerate_arcs_are_straight_lines(arc, no_network):
    # Radii whose squares underflow to 0 made nan points; SVG draws an arc with a zero
    # radius as a straight line, and so does the importer below 1e-9.
    doc = form_from_svg(SVG + SKELETON + f'<path class="interior" d="M1 1 {arc}"/></svg>')
    (line,) = doc["lines"]
    assert line["s"][0] == pytest.approx(1.0) and line["s"][-1] == pytest.approx(9.0)
    assert np.all(np.isfinite(line["d"]))


def test_a_number_after_closepath_is_refused_not_looped_on():
    # Numbers after "z" were read by a command of no arguments that never advanced:
    # an endless loop on "M0 0 L1 0 z 5".
    with pytest.raises(SvgImportError, match="after a closepath"):
        parse_path("M0 0 L1 0 z 5")


def test_the_limit_travels_with_the_error():
    assert CelticError("plain").limit is None
    refused = SvgImportError("the SVG nests elements too deep", limit=64)
    assert refused.limit == 64 and refused.args == ("the SVG nests elements too deep",)
    again = pickle.loads(pickle.dumps(refused))  # as from a worker process
    assert (type(again), again.limit, str(again)) == (SvgImportError, 64, str(refused))


@settings(suppress_health_check=[HealthCheck.too_slow])
@given(svg_documents())
def test_any_document_is_a_form_or_an_import_error(text):
    try:
        doc = form_from_svg(text)
    except (SvgImportError, ElementError) as exc:
        assert str(exc)
        if exc.limit is not None:
            assert f"{exc.limit:g}" in str(exc) or str(exc.limit) in str(exc), str(exc)
        event("refused (a limit)" if exc.limit is not None else "refused")
        return
    event("imported")  # --hypothesis-show-statistics: how often each outcome is reached
    form = FormGenotype.model_validate(doc)
    assert form.lines and form.symmetry.length > 0
    form_from_dict(doc)
    json.dumps(doc, allow_nan=False)  # storable: no inf or nan slipped through


@example("M 0 0 H 0 Z")  # once a "closed" subpath of two points
@given(svg_path_data())
def test_any_path_data_is_finite_polylines_or_an_import_error(d):
    # Before the bounds, "M0 0 Q1e308 1e308 1 1" gave inf and nan points and
    # "M0 0 z 5" never returned.
    try:
        subpaths = parse_path(d)
    except SvgImportError as exc:
        assert str(exc)
        return
    for pts, closed, turns in subpaths:
        assert pts.ndim == 2 and pts.shape[1] == 2 and pts.shape[0] >= (3 if closed else 2)
        assert np.isfinite(pts).all()
        assert turns.shape == pts.shape[:1] and np.all((turns >= 0) & (turns <= 180))


def test_lines_a_little_beyond_a_curved_symmetry_are_clipped_to_its_span():
    # Reported with 23-imported-fish.svg: an outline drawn the natural way, ending a
    # little past the ends of a curved symmetry, was refused ("the line reaches beyond
    # the ends of the symmetry").
    from engine.elements.svg_import import END_TOLERANCE

    svg = (b'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 40">'
           b'<path id="symmetry" d="M10 20 Q 50 10 90 20"/>'
           b'<path class="exterior" d="M8 20 C 30 0, 70 0, 92 20"/>'
           b'<path class="exterior" d="M8 20 C 30 40, 70 40, 92 20"/></svg>')
    doc = form_from_svg(svg, name="lens")
    length = doc["symmetry"]["length"]
    for line in doc["lines"]:
        assert min(line["s"]) >= 0.0 and max(line["s"]) <= length
        assert max(line["s"]) - min(line["s"]) > 0.95 * length  # clipped, not cut short
    # Beyond the tolerance it is still refused, naming it.
    far = svg.replace(b"M8 20 C 30 0, 70 0, 92 20", b"M-10 20 C 30 0, 70 0, 110 20")
    with pytest.raises(SvgImportError, match=f"{END_TOLERANCE:.0%}"):
        form_from_svg(far, name="lens")


def test_an_imported_forms_preview_scales_its_strokes_and_margin_with_it():
    # 23-imported-fish.svg, 85 drawing units long, previewed in hairlines (0.055 of a
    # unit) edge to edge; the built-in forms (8 cells and less) keep the default style.
    from engine.elements.render import PREVIEW_LENGTH, render_form_svg

    defects = Path(__file__).resolve().parents[1] / "defects"
    fish = form_from_svg((defects / "23-imported-fish.svg").read_bytes(), name="fish")
    k = fish["symmetry"]["length"] / PREVIEW_LENGTH
    widths = {float(w) for w in re.findall(r'class="exterior"[^>]*stroke-width="([0-9.]+)"',
                                           render_form_svg(form_from_dict(fish)))}
    assert widths and all(abs(w - 0.055 * k) < 1e-3 for w in widths)
    bird = render_form_svg(builtin_form("bird"))
    assert set(re.findall(r'class="exterior"[^>]*stroke-width="([0-9.]+)"', bird)) == {"0.055"}


# --- 23-imported-fish: the drawing comes back as drawn ----------------------------------

FISH = Path(__file__).resolve().parents[1] / "defects" / "23-imported-fish.svg"
#: The fish's drawing (SVG units, y down): the spine, the lens's two outlines, the V.
FISH_SPINE = np.array([[5.0, 20.0], [90.0, 20.0]])
FISH_OUTLINES = ([[5, 20], [30, 0], [70, 0], [90, 20]], [[5, 20], [30, 40], [70, 40], [90, 20]])
FISH_V = np.array([[60.0, 20.0], [70.0, 14.0], [80.0, 20.0]])


def _cubic(p: list[list[float]], n: int = 400) -> np.ndarray:
    b = np.asarray(p, dtype=float)
    t = np.linspace(0.0, 1.0, n)[:, None]
    return ((1 - t) ** 3 * b[0] + 3 * (1 - t) ** 2 * t * b[1] + 3 * (1 - t) * t**2 * b[2]
            + t**3 * b[3])


def _as_the_service_stores_it(doc: dict) -> FormGenotype:
    """An import as the service keeps it: the worker's genotype as JSON, stored, read back
    (service.rendering.tasks.import_svg, then the store), ready for the kind's render."""
    stored = json.dumps(FormGenotype.model_validate(doc).model_dump(mode="json"))
    return FormGenotype.model_validate_json(stored)


def _fish_preview() -> tuple[FormGenotype, dict[str, list[np.ndarray]]]:
    from engine.line_art import form_svg

    fish = _as_the_service_stores_it(form_from_svg(FISH.read_bytes(), name="fish"))
    return fish, preview_lines(form_svg(fish))  # what GET …/render.svg draws


def test_a_lens_on_a_straight_spine_is_previewed_symmetric_about_a_straight_line():
    # Reported: the lens came back as an S-shaped wave (previewed on the default S-curve).
    fish, lines = _fish_preview()
    upper, lower = lines["exterior"]
    tips = upper[0], upper[-1]
    length = fish.symmetry.length
    assert mirror_error(upper, lower, *tips) < 1e-3 * length
    assert mirror_error(lower, upper, *tips) < 1e-3 * length
    # ... and as drawn: the preview is the drawing, moved to start at the origin.
    for drawn, got in zip(FISH_OUTLINES, (upper, lower), strict=True):
        back = got + FISH_SPINE[0]
        assert distance_to_polyline(back, _cubic(drawn)).max() < 2e-3 * length
    # smooth curves stay smooth: taken 0.5 apart, a posed outline turns by under 2°
    assert max(max_turn_deg(x, 0.5) for x in (upper, lower)) < 2.0


def test_the_v_of_an_imported_drawing_keeps_its_angle():
    # Reported: the V-shaped interior line became an arc (PCHIP rounded its apex).
    _, lines = _fish_preview()
    (v,) = lines["interior"]
    drawn = angle_deg(FISH_V[0], FISH_V[1], FISH_V[2])  # 118.1°
    assert apex_angle_deg(v, reach=0.05) == pytest.approx(drawn, abs=0.5)
    assert apex_angle_deg(v, reach=0.5) == pytest.approx(drawn, abs=0.5)  # straight arms
    assert distance_to_polyline(v + FISH_SPINE[0], FISH_V).max() < 1e-6 * 85


def test_a_curved_symmetry_is_previewed_on_its_own_curve():
    # Lines 3 units either side of a quadratic spine (and a short one 1 unit in) come
    # back where they were drawn, not on an S-curve.
    t = np.linspace(0.0, 1.0, 200)[:, None]
    p0, p1, p2 = np.array([10.0, 20.0]), np.array([50.0, 0.0]), np.array([90.0, 30.0])
    q = (1 - t) ** 2 * p0 + 2 * (1 - t) * t * p1 + t**2 * p2
    dq = 2 * (1 - t) * (p1 - p0) + 2 * t * (p2 - p1)
    n = np.column_stack([-dq[:, 1], dq[:, 0]]) / np.linalg.norm(dq, axis=1)[:, None]
    drawn = [q + 3 * n, q - 3 * n, (q + n)[60:120]]

    def pts(xy):
        return " ".join(f"{x:.4f},{y:.4f}" for x, y in xy)

    svg = ('<svg xmlns="http://www.w3.org/2000/svg"><path id="symmetry" '
           'd="M10 20 Q50 0 90 30"/>'
           + "".join(f'<polyline class="{c}" points="{pts(xy)}"/>'
                     for c, xy in zip(("exterior", "exterior", "interior"), drawn, strict=True))
           + "</svg>")
    from engine.line_art import form_svg

    form = _as_the_service_stores_it(form_from_svg(svg))
    assert form.symmetry.points is not None and form.symmetry.points[0] == (0.0, 0.0)
    lines = preview_lines(form_svg(form))
    got = [*lines["exterior"], *lines["interior"]]
    length = form.symmetry.length
    for xy, line in zip(drawn, got, strict=True):
        assert distance_to_polyline(line + p0, xy).max() < 2e-3 * length


def _turn(u: np.ndarray, v: np.ndarray) -> float:
    return float(np.degrees(abs(np.arctan2(u[0] * v[1] - u[1] * v[0], u @ v))))


@settings(max_examples=examples(0.3))
@given(polylines_with_corners(), st.sampled_from(["polyline", "path"]))
def test_imported_polylines_keep_their_corners(xy, element):
    nums = " ".join(f"{x:.6f},{y:.6f}" for x, y in xy)
    line = (f'<polyline class="interior" points="{nums}"/>' if element == "polyline" else
            f'<path class="interior" d="M{nums.replace(" ", " L", )}"/>')
    svg = f'{SVG}<path id="symmetry" d="M0 0 L100 0"/>{line}</svg>'
    doc = json.loads(json.dumps(form_from_svg(svg)))  # stored as JSON
    (ln,) = form_from_dict(doc).lines
    assert list(ln.corners) == list(range(1, len(xy) - 1))
    src = np.column_stack([xy[:, 0], -xy[:, 1]])  # engine (s, d): y up
    for j in range(1, len(xy) - 1):
        h = 0.25 * min(src[j, 0] - src[j - 1, 0], src[j + 1, 0] - src[j, 0])
        at = np.array([src[j, 0] - h, src[j, 0], src[j, 0] + h])
        before, apex, after = np.column_stack([at, ln(at)])
        assert np.allclose(apex, src[j], atol=1e-5)
        want = _turn(src[j] - src[j - 1], src[j + 1] - src[j])
        assert _turn(apex - before, after - apex) == pytest.approx(want, abs=0.1)
    # and the posed, rendered line keeps them: every drawn vertex is on it, sharp
    from engine.elements.render import render_form_svg

    (drawn,) = preview_lines(render_form_svg(form_from_dict(doc)))["interior"]
    assert distance_to_polyline(drawn, src * [1, -1]).max() < 1e-3


def test_smooth_curves_have_no_corners_and_joints_that_turn_have_one():
    svg = (f'{SVG}<path id="symmetry" d="M0 0 L100 0"/>'
           '<path class="interior" d="M5 5 C 20 -10, 30 -10, 40 5 S 60 20, 70 5"/>'  # G1
           '<path class="interior" d="M5 -5 Q 20 -20, 40 -5 L 70 -20"/>'  # a turn at 40
           '<polygon class="interior" points="50,-1 52,-3 54,-1 52,1"/></svg>')  # a diamond
    smooth, turned, diamond = json.loads(json.dumps(form_from_svg(svg)))["lines"]
    assert "corners" not in smooth
    (c,) = turned["corners"]
    assert turned["s"][c] == pytest.approx(40.0)
    assert len(diamond["corners"]) == 4
    d = form_from_dict({"name": "x", "symmetry": {"length": 100}, "lines": [diamond],
                        "segments": [{"start": 0, "end": 100, "kind": "stretch"}]}).lines[0]
    loop = d.points(0.05)
    for vertex in ([50, 1], [52, 3], [54, 1], [52, -1]):  # engine y up
        k = int(np.argmin(np.linalg.norm(loop - vertex, axis=1)))
        assert np.allclose(loop[k], vertex, atol=1e-9)
        u, v = loop[k] - loop[k - 1], loop[(k + 1) % len(loop)] - loop[k]
        assert _turn(u, v) == pytest.approx(90.0, abs=0.5)  # a square's corners


def test_corners_and_the_drawn_symmetry_are_checked_and_stored():
    fish = form_from_svg(FISH.read_bytes(), name="fish")
    assert fish["symmetry"]["points"] == [[0.0, 0.0], [85.0, 0.0]]
    back = form_to_dict(form_from_dict(fish))
    assert back["symmetry"] == fish["symmetry"] and back["lines"][2]["corners"] == [1]
    bad = [
        ({"corners": [0]}, "/lines/2/corners", "interior samples"),
        ({"corners": [1, 1]}, "/lines/2/corners", "increasing"),
    ]
    for change, where, needle in bad:
        doc = json.loads(json.dumps(fish))
        doc["lines"][2] |= change
        with pytest.raises(ElementError, match=needle) as refused:
            form_from_dict(doc)
        assert where in str(refused.value).split(":")[0] or "/lines/2" in str(refused.value)
    doc = json.loads(json.dumps(fish))
    doc["symmetry"]["points"] = [[0, 0], [40, 0]]
    with pytest.raises(ElementError, match="40 long, not its length 85"):
        form_from_dict(doc)
    builtin = form_to_dict(builtin_form("serpent"))
    assert "points" not in builtin["symmetry"]  # the built-ins keep their S-curve preview
    assert all("corners" not in ln for ln in builtin["lines"])


def test_parse_path_finds_the_corners_on_the_commands_tangents():
    def corners(d):
        (sub,) = parse_path(d)
        return {int(i): round(float(sub.turns[i]), 3) for i in sub.corners}

    assert corners("m 1 1 h 2 v 2 H 1 z") == {0: 90, 1: 90, 2: 90, 3: 90}
    # C→S and Q→T join smoothly; S meets Q at 45° (point 48: two curves of 24 samples)
    assert corners("M0,0 C 0,1 1,1 1,0 S 2,-1 2,0 Q 3,1 4,0 T 6,0") == {48: 45}
    assert corners("M0 0 A 1 1 0 0 1 2 0 A 1 1 0 0 1 4 0") == {24: 180}  # a cusp
    assert corners("M0 0 A 1 1 0 0 1 2 0 A 1 1 0 0 0 4 0") == {}  # an S of two arcs
    assert corners("M0 0 L1 0 L1 0 L2 1") == {2: 45}  # a repeated point is stepped over
    assert corners("M0 0 L1 0 L1 1 L0 0 Z") == {0: 135, 1: 90, 2: 135}


def test_a_dense_skeleton_keeps_its_shape_at_fewer_points():
    from schemas.form import MAX_SYMMETRY_POINTS

    th = np.linspace(0.0, np.pi / 2, 5000)
    arc = " ".join(f"{20 * np.cos(t):.6f},{20 * np.sin(t):.6f}" for t in th)
    line = '<line class="interior" x1="19" y1="1" x2="19" y2="3"/>'
    doc = form_from_svg(f'{SVG}<polyline id="symmetry" points="{arc}"/>{line}</svg>')
    points = np.array(doc["symmetry"]["points"])
    assert len(points) == MAX_SYMMETRY_POINTS and np.allclose(points[0], 0.0)
    assert np.allclose(np.hypot(*(points - [-20.0, 0.0]).T), 20.0, atol=1e-6)  # the arc
    FormGenotype.model_validate(doc)  # as long as the symmetry
    # a dense zigzag thinned is shorter than itself: its shape is left out
    zigzag = " ".join(f"{i * 0.004:.3f},{0.05 * (i % 2):.3f}" for i in range(5000))
    doc = form_from_svg(f'{SVG}<polyline id="symmetry" points="{zigzag}"/>'
                        '<line class="interior" x1="1" y1="1" x2="9" y2="1"/></svg>')
    assert "points" not in doc["symmetry"]
