"""Design elements from a designer's SVG: round trips, projection onto a skeleton,
path data, and hostile documents refused without touching the network."""

from __future__ import annotations

import socket

import numpy as np
import pytest

from engine.elements import (
    SvgImportError,
    builtin_form,
    form_from_dict,
    form_from_svg,
    form_to_svg,
)
from engine.elements.svg_path import parse_path
from engine.errors import CelticError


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
    (pts, closed), = parse_path("m 1 1 h 2 v 2 H 1 z")
    assert closed and np.allclose(pts, [[1, 1], [3, 1], [3, 3], [1, 3]])
    (pts, _), = parse_path("M0,0 C 0,1 1,1 1,0 S 2,-1 2,0 Q 3,1 4,0 T 6,0")
    assert np.allclose(pts[-1], [6, 0])
    assert np.allclose(pts[24], [1, 0])
    (pts, _), = parse_path("M 0 0 A 1 1 0 0 1 2 0")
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
