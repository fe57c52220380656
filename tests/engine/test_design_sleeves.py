"""Sleeves on knotwork designs (issue 4): chevrons on turns, clipped to the runs."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from pydantic import ValidationError
from scipy.spatial import cKDTree

from engine.elements.frame import curve_frame
from engine.knotwork import _render_style, build, render_design_svg
from engine.render import over_strands, run_polygons, sleeve_strokes
from schemas.design import DesignGenotype
from schemas.style import Style

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
CHEVRONS = {"straight": "plain-cord", "left": "chevron-left", "right": "chevron-right"}


def _design(name: str, **style) -> DesignGenotype:
    doc = json.loads((EXAMPLES / f"{name}.json").read_text())
    doc.setdefault("style", {}).update(style)
    return DesignGenotype.model_validate(doc)


def _distance(pts: np.ndarray, line: np.ndarray) -> np.ndarray:
    """Distance of each point to the polyline ``line``, exactly (every segment): x and y
    apart and squared, so no (points, segments, 2) arrays (a third of the time)."""
    a, d = line[:-1], np.diff(line, axis=0)
    dx, dy = d[:, 0], d[:, 1]
    dd = dx * dx + dy * dy
    rx = pts[:, 0, None] - a[None, :, 0]
    ry = pts[:, 1, None] - a[None, :, 1]
    f = np.clip((rx * dx + ry * dy) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    rx -= f * dx
    ry -= f * dy
    return np.sqrt((rx * rx + ry * ry).min(axis=1))


def _strokes(design: DesignGenotype):
    knot = build(design)
    cords = knot.render_inputs()
    style = _render_style(design)
    per_cord = run_polygons(cords, style)
    runs = [list({id(p.run): p.run for p in polys}.values()) for polys in per_cord]
    return knot, cords, style, sleeve_strokes(cords, style, runs)


def test_sleeves_off_is_byte_identical() -> None:
    plain = render_design_svg(_design("knot-6x4"))
    assert render_design_svg(_design("knot-6x4", sleeves=None)) == plain
    assert 'class="sleeve"' not in plain
    assert _design("knot-6x4").style.sleeves is None


@pytest.mark.parametrize("name", ["knot-6x4", "border-2x20", "pointed-4x4"])
def test_interior_lines_stay_in_the_band_and_out_of_the_gaps(name: str) -> None:
    design = _design(name, sleeves={**CHEVRONS, "interior_width": 0.02})
    _, cords, style, strokes = _strokes(design)
    w, clearance = style.cord_width, style.cut_half_length
    overs = over_strands(cords, w)
    total = 0
    for i, cord in enumerate(cords):
        centre = np.vstack([cord.curve.xy, cord.curve.xy[:1]])
        pts = [p for run in strokes[i] for line in run for p in line]
        if not pts:
            continue
        pts = np.array(pts)
        total += len(pts)
        own = cord.curve.s[cKDTree(cord.curve.xy).query(pts)[1]]
        assert _distance(pts, centre).max() < w / 2
        for k, over in enumerate(overs[i]):
            if over is None:
                continue
            # The gap: within the clearance of the over-cord's centre line, near the
            # crossing (half the spacing of crossings either way).
            # Points of this pass of the cord (its own arc length near the crossing's).
            j, s_o = over
            ds = np.abs(own - cord.crossing_s[k])
            ds = np.minimum(ds, cord.curve.length - ds)
            near = pts[ds < 0.6]
            t = np.linspace(s_o - 0.35, s_o + 0.35, 281)
            if near.size:
                assert _distance(near, cords[j].curve.point_at(t)).min() >= clearance
    assert total > 0


def _marks(lines) -> dict[int, list]:
    out: dict[int, list] = {}
    for line in lines:
        assert line.mark is not None
        out.setdefault(line.mark, []).append(line)
    return out


def test_chevrons_exactly_on_turning_segments() -> None:
    design = _design("knot-6x4", sleeves=CHEVRONS)
    knot = build(design)
    cords = knot.render_inputs()
    w = design.style.cord_width
    for cord, curve, inp in zip(knot.trace.cords, knot.curves, cords, strict=True):
        bounds = np.asarray(curve.segment_bounds)
        mids = (bounds[:-1] + bounds[1:]) / 2
        turning = int(np.count_nonzero(cord.turns))
        lines = inp.sleeve_lines
        # plain-cord has no interior lines: every interior line is a chevron arm,
        # two to a V, one V on each half segment next to a turning site.
        marks = _marks(lines)
        assert len(lines) == 2 * 2 * turning and len(marks) == 2 * turning
        for arms in marks.values():
            assert {a.name for a in arms} == {"chevron-left-arm", "chevron-right-arm"}
            centre = arms[0].centre
            k = int(np.searchsorted(bounds, centre, side="right")) - 1
            # The half of segment k next to its site: k's own or k + 1's.
            site = k if centre < mids[k] else (k + 1) % len(cord.turns)
            turn = int(cord.turns[site])
            assert turn != 0
            p, t, n = (v[0] for v in curve_frame(curve.curve, np.array([centre])))
            apexes = [a.xy[np.argmin(np.abs((a.xy - p) @ n))] for a in arms]
            ends = [a.xy[np.argmax(np.abs((a.xy - p) @ n))] for a in arms]
            # One apex, on the centre line, pointing along the cord: ahead of the arms
            # for a left turn, behind them for a right one (the same V read backwards).
            assert np.allclose(apexes[0], apexes[1], atol=1e-12)
            assert abs(float((apexes[0] - p) @ n)) < 1e-9
            along = [float((apexes[0] - e) @ t) for e in ends]
            assert all(np.sign(v) == np.sign(turn) for v in along)
            # Symmetric about the cord, 0.64 cord widths across: proportional to w.
            across = sorted(float((e - p) @ n) for e in ends)
            assert across == pytest.approx([-0.32 * w, 0.32 * w], abs=1e-9)
            assert along[0] == pytest.approx(along[1], abs=1e-12)
            # Straight arms (a rigid glyph), however tight the turn.
            for a in arms:
                u = (a.xy[-1] - a.xy[0]) / np.linalg.norm(a.xy[-1] - a.xy[0])
                rel = a.xy - a.xy[0]
                assert np.abs(rel[:, 0] * u[1] - rel[:, 1] * u[0]).max() < 1e-9


@pytest.mark.parametrize(("name", "gap", "width"), [
    ("knot-6x4", 0.04, 0.3), ("border-2x20", 0.0, 0.36), ("pointed-4x4", 0.08, 0.3)])
def test_chevrons_near_gaps_are_dropped_whole_never_cut(name: str, gap: float,
                                                        width: float) -> None:
    # A chevron on every half segment: the ones next to crossings reach into the gaps
    # (cut line by line, each of these designs left slivers of arms in them).
    every = {"straight": "chevron-left", "left": "chevron-left", "right": "chevron-right"}
    design = _design(name, sleeves={**every, "interior_width": 0.02}, gap=gap,
                     cord_width=width)
    _, cords, _, strokes = _strokes(design)
    drawn = placed = 0
    for i, cord in enumerate(cords):
        arms = {float(np.round(np.hypot(*np.diff(a.xy, axis=0).T).sum(), 9))
                for a in cord.sleeve_lines}
        placed += len(cord.sleeve_lines)
        for run in strokes[i]:
            for line in run:
                length = float(np.hypot(*np.diff(np.asarray(line), axis=0).T).sum())
                # Every stroke is a whole arm: no sliver of a cut one.
                assert min(abs(length - a) for a in arms) < 1e-6
                drawn += 1
    assert drawn % 2 == 0  # both arms of a V or neither
    assert 0 < drawn < placed  # some V's fell in gaps and went whole


def test_sleeve_paths_follow_their_runs_in_the_groups() -> None:
    svg = render_design_svg(_design("knot-6x4", sleeves=CHEVRONS))
    groups = re.findall(r'<g class="cord".*?</g>', svg, flags=re.S)
    assert len(groups) == len(build(_design("knot-6x4")).trace.cords)
    sleeves = 0
    for group in groups:
        classes = re.findall(r'<path class="([a-z ]+)"', group)
        for n, c in enumerate(classes):
            if c == "sleeve":
                sleeves += 1
                assert classes[n - 1].startswith("band")  # right after its run's fill
        assert classes.count("sleeve") <= sum(c.startswith("band") for c in classes)
    assert sleeves > 0
    assert 'stroke-linecap="round"' in svg and 'fill="none"' in svg


def test_double_line_on_straights_and_determinism() -> None:
    design = _design("knot-6x4", sleeves={**CHEVRONS, "straight": "double-line"})
    svg = render_design_svg(design)
    assert svg == render_design_svg(design)
    assert svg != render_design_svg(_design("knot-6x4", sleeves=CHEVRONS))


def test_hand_drawn_sleeves_stay_in_the_band() -> None:
    design = _design("knot-6x4", sleeves=CHEVRONS, artifacts={"seed": 3}, depth={})
    _, cords, style, strokes = _strokes(design)
    assert render_design_svg(design) == render_design_svg(design)
    for i, cord in enumerate(cords):
        pts = np.array([p for run in strokes[i] for line in run for p in line])
        centre = np.vstack([cord.curve.xy, cord.curve.xy[:1]])
        assert _distance(pts, centre).max() < style.cord_width / 2


def test_style_schema_validates_sleeves() -> None:
    assert Style().sleeves is None
    st = Style(sleeves={})
    assert st.sleeves is not None and st.sleeves.left == "chevron-left"
    with pytest.raises(ValidationError):
        Style(sleeves={"left": "no-such-sleeve"})
    with pytest.raises(ValidationError):
        Style(sleeves={"interior_width": 0.2})
    with pytest.raises(ValidationError):
        Style(sleeves={"colour": "#000000"})
