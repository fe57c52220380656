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
from engine.knotwork import SLEEVE_PERIOD, _render_style, build, render_design_svg
from engine.render import laid_lines, over_strands, run_polygons, sleeve_strokes
from engine.render.tips import TIP_REACH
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


def _runs(cords, style):
    per_cord = run_polygons(cords, style)
    return [list({id(p.run): p.run for p in polys}.values()) for polys in per_cord]


def _strokes(design: DesignGenotype):
    knot = build(design)
    cords = knot.render_inputs()
    style = _render_style(design)
    return knot, cords, style, sleeve_strokes(cords, style, _runs(cords, style))


def _visible(runs) -> list[tuple[float, float]]:
    """Each run's visible span: where both edges of its fill are drawn."""
    return [(max(r.inner.left[0], r.inner.right[0]), min(r.inner.left[1], r.inner.right[1]))
            for r in runs]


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
        # Within w/2 of the centre line, except beside a pointed tip, where the band
        # itself reaches farther out along its straight legs (and the lines with it:
        # tests/engine/test_visual_quality.py holds them inside the drawn fill).
        gap = np.abs(own[:, None] - cord.tips.s[None, :])
        gap = np.minimum(gap, cord.curve.length - gap)
        away = np.all(gap > TIP_REACH, axis=1)
        assert _distance(pts[away], centre).max(initial=0.0) < w / 2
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


def _turning_portions(cord, curve) -> list[tuple[float, float, int]]:
    """``(σ0, σ1, turn)`` of every stretch of a cord round consecutive sites turning
    the same way: from the middle of the segment before the first to the middle of
    the segment after the last (the half segments next to the turning sites)."""
    bounds = np.asarray(curve.segment_bounds)
    mids = (bounds[:-1] + bounds[1:]) / 2
    turns = np.sign(np.asarray(cord.turns))
    n, length = turns.size, curve.curve.length
    # Sites where a stretch starts: turning, and the site before turns otherwise.
    starts = [k for k in range(n) if turns[k] and turns[k - 1] != turns[k]]
    out = []
    for k in starts:
        last = k
        while turns[(last + 1) % n] == turns[k] and (last + 1) % n != k:
            last += 1
        a = mids[k - 1] - (length if k == 0 else 0.0)
        b = mids[last % n] + (last // n) * length
        out.append((float(a), float(b), int(turns[k])))
    return out


@pytest.mark.parametrize("name", ["knot-6x4", "border-2x20"])
def test_chevrons_evenly_spaced_and_equal_on_the_visible_turns(name: str) -> None:
    # Issue 10, item 4: chevrons were one to a half segment and as long as it, so a
    # loop round a break and the border had big and small ones, unevenly spaced.
    # Now each stretch of the cord turning one way, less its gaps, holds a whole
    # number of equal units (about SLEEVE_PERIOD), one V of one size to a unit.
    design = _design(name, sleeves=CHEVRONS)
    knot = build(design)
    cords = knot.render_inputs()
    style = _render_style(design)
    w, period = design.style.cord_width, SLEEVE_PERIOD
    for cord, curve, inp, runs in zip(knot.trace.cords, knot.curves, cords,
                                      _runs(cords, style), strict=True):
        length = curve.curve.length
        lines = laid_lines(inp, runs)
        # plain-cord has no interior lines: every interior line is a chevron arm.
        marks = _marks(lines)
        assert len(lines) == 2 * len(marks)
        centres = np.array(sorted(arms[0].centre % length for arms in marks.values()))
        expected = []
        for a, b, _ in _turning_portions(cord, curve):
            for v0, v1 in _visible(runs):
                for shift in (-length, 0.0, length):
                    lo, hi = max(a, v0 + shift), min(b, v1 + shift)
                    if hi - lo > 1e-9:
                        m = max(1, round((hi - lo) / period))
                        expected += [(lo + (j + 0.5) * (hi - lo) / m) % length
                                     for j in range(m)]
        assert centres == pytest.approx(np.sort(expected), abs=1e-9)
        for arms in marks.values():
            assert {a.name for a in arms} == {"chevron-left-arm", "chevron-right-arm"}
            centre = arms[0].centre
            turn = next(t for a, b, t in _turning_portions(cord, curve)
                        if a - 1e-9 <= centre % length <= b + 1e-9
                        or a - 1e-9 <= centre % length + length <= b + 1e-9)
            p, t, n = (v[0] for v in curve_frame(curve.curve, np.array([centre])))
            apexes = [a.xy[np.argmin(np.abs((a.xy - p) @ n))] for a in arms]
            ends = [a.xy[np.argmax(np.abs((a.xy - p) @ n))] for a in arms]
            # One apex, on the centre line, pointing along the cord: ahead of the arms
            # for a left turn, behind them for a right one (the same V read backwards).
            assert np.allclose(apexes[0], apexes[1], atol=1e-12)
            assert abs(float((apexes[0] - p) @ n)) < 1e-9
            along = [float((apexes[0] - e) @ t) for e in ends]
            assert all(np.sign(v) == np.sign(turn) for v in along)
            # Every V the same size: 0.64 cord widths across, 0.44 of a period along.
            across = sorted(float((e - p) @ n) for e in ends)
            assert across == pytest.approx([-0.32 * w, 0.32 * w], abs=1e-9)
            assert np.abs(along) == pytest.approx([0.44 * period] * 2, abs=1e-9)
            # Straight arms (a rigid glyph), however tight the turn.
            for a in arms:
                u = (a.xy[-1] - a.xy[0]) / np.linalg.norm(a.xy[-1] - a.xy[0])
                rel = a.xy - a.xy[0]
                assert np.abs(rel[:, 0] * u[1] - rel[:, 1] * u[0]).max() < 1e-9


@pytest.mark.parametrize(("name", "gap", "width"), [
    ("knot-6x4", 0.04, 0.3), ("border-2x20", 0.0, 0.36), ("pointed-4x4", 0.08, 0.3)])
def test_chevrons_near_gaps_are_dropped_whole_never_cut(name: str, gap: float,
                                                        width: float) -> None:
    # Chevrons on the straights too, next to the crossings: laid out over the visible
    # spans, but a V beside a gap on a bend can still reach in (cut line by line,
    # each of these designs left slivers of arms in the gaps).
    every = {"straight": "chevron-left", "left": "chevron-left", "right": "chevron-right"}
    design = _design(name, sleeves={**every, "interior_width": 0.02}, gap=gap,
                     cord_width=width)
    _, cords, style, strokes = _strokes(design)
    drawn = placed = 0
    for i, (cord, runs) in enumerate(zip(cords, _runs(cords, style), strict=True)):
        laid = laid_lines(cord, runs)
        arms = {float(np.round(np.hypot(*np.diff(a.xy, axis=0).T).sum(), 9)) for a in laid}
        placed += len(laid)
        for run in strokes[i]:
            for line in run:
                length = float(np.hypot(*np.diff(np.asarray(line), axis=0).T).sum())
                # Every stroke is a whole arm: no sliver of a cut one.
                assert min(abs(length - a) for a in arms) < 1e-6
                drawn += 1
    assert drawn % 2 == 0  # both arms of a V or neither
    # Laid out over the visible spans, nearly every V is drawn; the few beside a
    # gap on a bend, where the gap reaches in farther, went whole.
    assert 0.8 * placed < drawn <= placed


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
