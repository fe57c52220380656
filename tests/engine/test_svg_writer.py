"""The one SVG writer: numbers, path data in every dialect, tags, documents."""

from __future__ import annotations

import itertools
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from engine.svg_writer import (
    COMPOSITION,
    DECIMALS,
    KNOTWORK,
    LINE_ART,
    PathSyntax,
    document,
    document_polyline,
    document_polylines,
    empty_tag,
    end_tag,
    fixed,
    fixed_pairs,
    fixed_polylines,
    start_tag,
    to_document,
    trimmed,
)

SVG_NS = "{http://www.w3.org/2000/svg}"
SYNTAXES = [KNOTWORK.path, COMPOSITION.path, LINE_ART.path]
numbers = st.floats(min_value=-1e7, max_value=1e7, allow_nan=False, allow_infinity=False)


# ---- numbers ----------------------------------------------------------------------------


@given(numbers)
def test_fixed_is_printf_to_four_decimals_without_negative_zero(v):
    out = fixed(v)
    assert out == ("0.0000" if f"{v:.4f}" == "-0.0000" else f"{v:.4f}")
    assert re.fullmatch(r"-?\d+\.\d{4}", out) and out != "-0.0000"


@given(numbers)
def test_trimmed_is_fixed_without_trailing_zeros(v):
    out = trimmed(v)
    assert float(out) == float(fixed(v))
    assert not out.endswith(".") and ("." not in out or not out.endswith("0"))
    assert out != "-0"


@pytest.mark.parametrize(("v", "fixed_text", "trimmed_text"), [
    (480.0, "480.0000", "480"), (312.5, "312.5000", "312.5"), (-0.00004, "0.0000", "0"),
    (-1.23456, "-1.2346", "-1.2346"), (0.1, "0.1000", "0.1"), (-10.0, "-10.0000", "-10"),
])
def test_the_two_number_formats(v, fixed_text, trimmed_text):
    assert (fixed(v), trimmed(v)) == (fixed_text, trimmed_text)


# ---- points and path data ---------------------------------------------------------------


def _reference(xy, offsets, syntax, closed):
    """Each polyline spelt one number at a time with printf: what the writers wrote before."""
    out = []
    for a, b in itertools.pairwise(offsets):
        pairs = [f"{x:.{DECIMALS}f} {y:.{DECIMALS}f}" for x, y in np.asarray(xy[a:b]).tolist()]
        out.append(syntax.polyline(pairs, closed))
    return out


@st.composite
def polylines(draw, min_points=0):
    """Rounded document points in several polylines (each at least one point), some
    coordinates exact zeros and large whole numbers, as scenes have."""
    lengths = draw(st.lists(st.integers(1, 60), min_size=1, max_size=30))
    n = sum(lengths)
    if n < min_points:
        lengths.append(min_points - n)
        n = min_points
    scale = draw(st.sampled_from([1e-3, 1.0, 40.0, 2000.0, 1e6]))
    xy = draw(arrays(np.float64, (n, 2), elements=st.floats(-1.0, 1.0)))
    xy = to_document(xy * scale)
    xy[draw(arrays(bool, (n, 2)))] = 0.0
    return xy, np.concatenate([[0], np.cumsum(lengths)])


@given(polylines(min_points=300), st.sampled_from(SYNTAXES), st.booleans())
def test_many_polylines_spelt_at_once_are_each_spelt_alone(data, syntax, closed):
    xy, offsets = data
    assert fixed_polylines(xy, offsets, syntax, closed) == _reference(xy, offsets, syntax, closed)


@given(polylines(), st.sampled_from(SYNTAXES), st.booleans())
def test_few_points_spelt_the_same(data, syntax, closed):
    xy, offsets = data
    assert fixed_polylines(xy, offsets, syntax, closed) == _reference(xy, offsets, syntax, closed)


def test_numbers_the_array_spelling_cannot_hold_are_still_written():
    xy = np.full((400, 2), 1.5)
    xy[7] = [np.inf, -3e12]
    xy[8] = [np.nan, 0.0]
    syntax = COMPOSITION.path
    offsets = [0, 5, 400]
    assert fixed_polylines(xy, offsets, syntax, True) == _reference(xy, offsets, syntax, True)


def test_the_three_path_spellings():
    pairs = ["0 0", "1 0", "1 1"]
    assert KNOTWORK.path.polyline(pairs, True) == "M 0 0 L 1 0 1 1 Z"
    assert COMPOSITION.path.polyline(pairs) == "M 0 0 L 1 0 L 1 1"
    assert LINE_ART.path.polyline(pairs) == "M0 0 L1 0 L1 1"
    for syntax in SYNTAXES:
        assert syntax.polyline(["2 3"]) == syntax.move + "2 3"


def test_dialects_write_engine_points_y_down():
    xy = np.array([[0.0, 0.0], [1.23456, 2.0], [1.23456, 2.00001], [-0.00001, -1.5]])
    assert COMPOSITION.d(xy) == "M 0.0000 0.0000 L 1.2346 -2.0000 L 0.0000 1.5000"
    assert LINE_ART.d(xy, True) == "M0 0 L1.2346 -2 L1.2346 -2 L0 1.5 Z"


@given(polylines())
def test_many_polylines_to_document_at_once_as_each_alone(data):
    xy, offsets = data
    engine = xy * np.array([1.0, -1.0]) * 1.00001  # unrounded again, some repeats once rounded
    engine[1::3] = engine[::3][:len(engine[1::3])]
    points, out_offsets = document_polylines(engine, np.diff(offsets))
    for k, (a, b) in enumerate(itertools.pairwise(offsets)):
        alone = document_polyline(engine[a:b])
        assert np.array_equal(points[out_offsets[k]:out_offsets[k + 1]], alone)
        assert not np.any(np.all(alone[1:] == alone[:-1], axis=1))
        assert not np.any(np.signbit(alone) & (alone == 0))


def test_fixed_pairs_formats_every_row():
    assert fixed_pairs(np.array([[1.0, -2.5], [0.0, 3.25]])) == ["1.0000 -2.5000",
                                                                  "0.0000 3.2500"]
    assert fixed_pairs(np.zeros((0, 2))) == []


# ---- tags and documents -----------------------------------------------------------------


def test_tags_keep_attribute_order_leave_out_none_and_escape_text():
    tag = empty_tag("path", {"class": "interior", "id": 'a & "b" <c>', "fill": None,
                             "d": "M 0 0 L 1 1"})
    assert tag == '<path class="interior" id="a &amp; &quot;b&quot; &lt;c&gt;" d="M 0 0 L 1 1"/>'
    assert ET.fromstring(tag).get("id") == 'a & "b" <c>'
    assert start_tag("g", {"class": "cord", "id": "cord-0"}) == '<g class="cord" id="cord-0">'
    assert end_tag("g") == "</g>"


@pytest.mark.parametrize(("dialect", "expected"), [
    (KNOTWORK, ['<?xml version="1.0" encoding="UTF-8"?>',
                '<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="336" height="240"'
                ' viewBox="-0.5000 -4.5000 7.0000 5.0000">',
                '<rect class="background" x="-0.5000" y="-4.5000" width="7.0000"'
                ' height="5.0000" fill="#f4ecd8"/>']),
    (COMPOSITION, ['<?xml version="1.0" encoding="UTF-8"?>',
                   '<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="336.0000"'
                   ' height="240.0000" viewBox="-0.5000 -4.5000 7.0000 5.0000">',
                   '<rect class="background" x="-0.5000" y="-4.5000" width="7.0000"'
                   ' height="5.0000" fill="#f4ecd8"/>']),
    (LINE_ART, ['<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="336"'
                ' height="240" viewBox="-0.5 -4.5 7 5">',
                '<rect class="background" x="-0.5" y="-4.5" width="7" height="5"'
                ' fill="#f4ecd8"/>']),
])
def test_document_head_in_each_dialect(dialect, expected):
    view = (-0.5, -4.5, 7.0, 5.0)
    assert [*dialect.root(view, 48), dialect.background(view, "#f4ecd8")] == expected


def test_a_written_document_is_well_formed_svg():
    view = (0.0, -1.0, 2.0, 1.0)
    text = document([*KNOTWORK.root(view, 48), KNOTWORK.background(view, "#ffffff"),
                     start_tag("g", {"class": "cord"}),
                     empty_tag("path", {"d": KNOTWORK.d(np.array([[0, 0], [1, 1], [2, 0]]),
                                                        True)}),
                     end_tag("g"), end_tag("svg")])
    assert text.endswith("</svg>\n")
    root = ET.fromstring(text.split("\n", 1)[1])
    assert root.tag == SVG_NS + "svg"
    assert root.find(f"{SVG_NS}g/{SVG_NS}path").get("d") == (
        "M 0.0000 0.0000 L 1.0000 -1.0000 2.0000 0.0000 Z")


def test_path_syntax_is_data():
    assert PathSyntax("M ", " L ", every=True) == COMPOSITION.path
