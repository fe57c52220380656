"""Plotter line art read back by vpype, an independent reader of plotter SVG.

Compositions in ``output: "lines"`` are meant for pen plotters. vpype (the
plotter toolchain's Swiss Army knife) parses each document with its own SVG
stack (svgelements) and must find exactly what we wrote: one polyline per
``<path>``, the same points in its pixel space (``PX_PER_CELL`` per cell, y
down), the pen length of our own geometry, everything on the page, and
nothing but strokes.
"""

from __future__ import annotations

import io
import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from engine.composition import build_composition, cut_lines, render_composition_svg
from engine.composition import strand_pieces as pieces_of
from engine.composition.render import PX_PER_CELL, plotter_strokes

vpype = pytest.importorskip("vpype")

ROOT = Path(__file__).resolve().parents[2]
SVG_NS = "{http://www.w3.org/2000/svg}"


def _gallery(name: str) -> dict:
    doc = json.loads((ROOT / "docs" / "gallery" / f"{name}.json").read_text())
    assert doc["kind"] == "compositions"
    return {**doc["genotype"], "style": {**doc["genotype"].get("style", {}), "output": "lines"}}


def _design(name: str) -> dict:
    design = json.loads((ROOT / "examples" / f"{name}.json").read_text())
    return {"elements": [{"type": "design", "design": design}], "style": {"output": "lines"}}


#: The committed compositions and the example knotwork designs as compositions.
CASES = {
    "serpent-on-a-mirror-curve": lambda: _gallery("03-serpent-on-a-mirror-curve"),
    "tangle-of-serpents": lambda: _gallery("04-tangle-of-serpents"),
    "knot-6x4": lambda: _design("knot-6x4"),
    "pointed-4x4": lambda: _design("pointed-4x4"),
    "border-2x20": lambda: _design("border-2x20"),
}


@pytest.fixture(scope="module", params=sorted(CASES))
def drawn(request):
    doc = CASES[request.param]()
    svg = render_composition_svg(doc)
    read = vpype.read_multilayer_svg(io.StringIO(svg), quantization=0.01, crop=False)
    return request.param, doc, svg, read


def _our_paths(svg: str) -> list[np.ndarray]:
    """The points of every ``<path>`` as we wrote them, in cells (y up), Z closing."""
    out = []
    for d in re.findall(r'<path [^>]*\bd="([^"]*)"', svg):
        assert d.count("M") == 1  # one subpath each
        xy = np.array([float(v) for v in re.findall(r"-?\d+\.\d+", d)]).reshape(-1, 2)
        if d.rstrip().endswith("Z") and not np.array_equal(xy[0], xy[-1]):
            xy = np.vstack([xy, xy[:1]])  # Z draws back to the start (if it is not there)
        out.append(xy)
    return out


def _their_lines(read) -> list[np.ndarray]:
    return [np.column_stack([ln.real, ln.imag]) for lc in read.layers.values() for ln in lc]


def test_vpype_reads_one_polyline_per_path_at_our_points(drawn) -> None:
    name, _, svg, read = drawn
    ours, theirs = _our_paths(svg), _their_lines(read)
    assert len(ours) > 0 and len(theirs) == len(ours), name
    view = np.array([float(v) for v in re.search(r'viewBox="([^"]*)"', svg).group(1).split()])
    # viewBox → page as SVG defines it (xMidYMid meet): shift by the box's corner,
    # scale uniformly to fit the width and height written (PX_PER_CELL per cell, to
    # their four decimals), centre. y is already flipped in the file (SVG y down).
    page = np.array(read.page_size)
    px = float(np.min(page / view[2:]))
    assert px == pytest.approx(PX_PER_CELL, rel=1e-4)
    centre = (page - view[2:] * px) / 2
    for mine, line in zip(ours, theirs, strict=True):
        expected = (mine - view[:2]) * px + centre
        assert line.shape == expected.shape
        assert np.abs(line - expected).max() < 1e-6 * PX_PER_CELL


def test_pen_length_is_our_geometry(drawn) -> None:
    name, doc, _, read = drawn
    comp = build_composition(doc)
    st = comp.genotype.style
    pieces = pieces_of(comp, outline_width=st.outline_width, gap=st.gap)
    strokes = plotter_strokes(comp, pieces)
    ours = sum(float(np.hypot(*np.diff(arr, axis=0).T).sum()) for _, _, arr in strokes)
    cut = sum(geom.length for strand in cut_lines(
        comp, pieces, outline_width=st.outline_width, gap=st.gap) for _, _, geom in strand)
    # Dropping pen-down dots (in 03: eleven, each under 0.025 cells) removes only a
    # hair of the visible lines. Where nothing is dropped (pointed-4x4) the two are the
    # same segments summed in another order (shapely's lengths, numpy's hypot), equal
    # only to the last bits: 52.57622822542312 vs ...313 on some installs.
    assert -1e-9 * cut <= cut - ours < 2e-3 * cut
    theirs = sum(lc.length() for lc in read.layers.values()) / PX_PER_CELL
    # What we write is simplified to 2.5e-4 cells and rounded to 1e-4: it may only
    # shorten a curve by a hair.
    assert ours > 1.0
    assert theirs == pytest.approx(ours, rel=5e-4), name


def test_everything_is_on_the_page(drawn) -> None:
    name, _, _, read = drawn
    w, h = read.page_size
    x0, y0, x1, y1 = read.bounds()
    assert 0.0 <= x0 < x1 <= w and 0.0 <= y0 < y1 <= h, name
    # The composition style's margin (0.5 cells) is left all round: from the lines'
    # centres, plus half an outline where the box is a band's outer outline.
    margin, rim = 0.5 * PX_PER_CELL, 0.02 * PX_PER_CELL
    gaps = np.array([x0, y0, w - x1, h - y1])
    assert np.all(gaps >= margin - 0.01) and np.all(gaps <= margin + rim + 0.01), gaps


def test_strokes_only(drawn) -> None:
    name, _, svg, read = drawn
    root = ET.fromstring(svg)
    tags = {el.tag.removeprefix(SVG_NS) for el in root.iter()}
    assert tags <= {"svg", "g", "path"}, name
    for el in root.iter():
        assert el.get("fill") in (None, "none")
        assert "clip" not in "".join(el.attrib)
    group = root.find(f"{SVG_NS}g")
    assert group is not None and group.get("fill") == "none" and group.get("stroke")
    for lc in read.layers.values():
        assert lc.property("svg_fill") == "none"
        assert lc.property("vp_color") is not None


def test_no_pen_down_dots() -> None:
    shortest = []
    for name in ("serpent-on-a-mirror-curve", "tangle-of-serpents"):
        read = vpype.read_multilayer_svg(io.StringIO(render_composition_svg(CASES[name]())),
                                         quantization=0.01, crop=False)
        shortest.append(min(np.abs(np.diff(ln)).sum() for lc in read.layers.values()
                            for ln in lc) / PX_PER_CELL)
    # Shorter than a stroke is wide, a line is a dot. The engine keeps strokes of at
    # least 0.025 cells measured on its own geometry; what vpype reads back was
    # simplified (2.5e-4) and rounded (1e-4) on the way, so the shortest kept stroke
    # (0.02502 here) may read a few 1e-4 shorter: that much, and no more, is allowed.
    assert min(shortest) >= 0.025 - 5e-4
