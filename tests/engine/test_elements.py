"""Design elements: lines, sleeves, forms, posing and rendering (SVG import: test_svg_import)."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from pydantic import ValidationError

from engine.adapters.from_schemas import form_from_dict
from engine.curves.assemble import cord_curves
from engine.curves.sampled import SampledCurve
from engine.elements import (
    ElementError,
    builtin_form,
    builtin_forms,
    builtin_sleeve,
    builtin_sleeves,
    fit_sleeve,
    form_to_dict,
    pose,
    render_form_svg,
    render_sleeved_cord,
    segment_turns,
    sleeve_lines,
)
from engine.elements.form import ornament_rows
from engine.elements.frame import curve_frame
from engine.elements.lines import Line, line_from_dict, line_to_dict
from engine.elements.pose import outline_loops
from engine.elements.render import s_curve, straight_curve
from engine.errors import CelticError, GeometryError
from engine.grid import Grid
from engine.tracer import trace
from schemas.form import FormGenotype
from schemas.sleeve import SleeveGenotype


def circle(radius: float, n: int = 2000) -> SampledCurve:
    s = np.linspace(0.0, 2 * np.pi * radius, n, endpoint=False)
    th = s / radius
    xy = radius * np.column_stack([np.cos(th), np.sin(th)])
    t = np.column_stack([-np.sin(th), np.cos(th)])
    return SampledCurve(s, xy, t, np.full(n, 1 / radius), True, 2 * np.pi * radius)


def nearest_on(curve: SampledCurve, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Arc length and distance of the nearest point of a densely resampled curve."""
    sig = np.linspace(0.0, curve.length, 40001)
    xy, _, _ = curve_frame(curve, sig)
    d = np.linalg.norm(pts[:, None, :] - xy[None], axis=2)
    k = np.argmin(d, axis=1)
    return sig[k], d[np.arange(len(pts)), k]


# ------------------------------------------------------------------ lines


def test_line_interpolates_without_overshoot():
    line = Line(np.array([0.0, 1.0, 2.0, 3.0]), np.array([0.0, 0.0, 1.0, 1.0]))
    s = np.linspace(0, 3, 301)
    d = line(s)
    assert np.allclose(line(line.s), line.d)
    assert d.min() >= -1e-12 and d.max() <= 1 + 1e-12  # PCHIP: shape preserving
    assert np.isnan(line(3.5))
    pts = line.points(0.01)
    assert np.all(np.diff(pts[:, 0]) > 0)
    assert np.max(np.hypot(*np.diff(pts, axis=0).T)) < 0.0101


def test_line_validation_and_json():
    with pytest.raises(CelticError):
        Line(np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 2.0]))  # not increasing
    closed = Line(np.array([0.0, 1.0, 0.0, -1.0]), np.array([1.0, 0.0, -1.0, 0.0]), closed=True)
    loop = closed.points(0.01)
    assert np.allclose(np.hypot(loop[:, 0], loop[:, 1]), 1.0, atol=0.08)
    doc = line_to_dict(closed)
    assert doc["closed"] is True
    again = line_from_dict(json.loads(json.dumps(doc)))
    assert np.allclose(again.points(0.05), closed.points(0.05))


def _turn_at(xy: np.ndarray, k: int, h: float = 0.05, closed: bool = False) -> float:
    """The turn (degrees) at point k of a polyline, seen from the points h either side."""
    if closed:  # point k to the middle
        xy = np.roll(np.vstack([xy, xy[:1]])[:-1], len(xy) // 2 - k, axis=0)
        xy, k = np.vstack([xy, xy[:1]]), len(xy) // 2
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])

    def at(a: float) -> np.ndarray:
        return np.array([np.interp(a, arc, xy[:, 0]), np.interp(a, arc, xy[:, 1])])

    u, v = xy[k] - at(arc[k] - h), at(arc[k] + h) - xy[k]
    return float(np.degrees(abs(np.arctan2(u[0] * v[1] - u[1] * v[0], u @ v))))


def test_a_line_keeps_its_corners_and_is_smooth_between_them():
    s, d = np.array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0]), np.array([0.0, 0.5, 0.8, 0.0, 0.4, 0.5])
    sharp, round_ = Line(s, d, corners=(3,)), Line(s, d)
    pts = sharp.points(0.01)
    k = int(np.flatnonzero(pts[:, 0] == 3.0)[0])
    assert pts[k, 1] == 0.0 and _turn_at(pts, k) > 60.0  # the V at s = 3 is kept
    rounded = round_.points(0.01)
    k = int(np.flatnonzero(rounded[:, 0] == 3.0)[0])
    assert _turn_at(rounded, k) < 15.0  # without the corner, PCHIP rounds it
    # either side of the corner, the line is the PCHIP of that run of samples alone
    from scipy.interpolate import PchipInterpolator

    left, right = np.linspace(0, 3, 50), np.linspace(3, 5, 50)
    assert np.allclose(sharp(left), PchipInterpolator(s[:4], d[:4])(left))
    assert np.allclose(sharp(right), PchipInterpolator(s[3:], d[3:])(right))
    assert np.isnan(sharp(5.5))
    again = line_from_dict(json.loads(json.dumps(line_to_dict(sharp))))
    assert again.corners == (3,) and np.allclose(again.points(0.05), sharp.points(0.05))
    assert "corners" not in line_to_dict(round_)
    for bad in [(0,), (5,), (3, 2), (2, 2)]:
        with pytest.raises(GeometryError, match="corners"):
            Line(s, d, corners=bad)


def test_a_closed_line_keeps_its_corners():
    # a D: a round belly from (0, -1) to (0, 1), and the straight back closing it
    th = np.linspace(-np.pi / 2, np.pi / 2, 9)
    s, d = np.cos(th), np.sin(th)
    s[0] = s[-1] = 0.0
    loop = Line(s, d, closed=True, corners=(0, len(s) - 1))
    pts = loop.points(0.01)
    for corner in ([0.0, -1.0], [0.0, 1.0]):
        k = int(np.argmin(np.linalg.norm(pts - corner, axis=1)))
        assert np.allclose(pts[k], corner) and _turn_at(pts, k, closed=True) > 60.0
    back = pts[np.abs(pts[:, 0]) < 1e-9]
    assert back.shape[0] > 50  # the back is the straight segment s = 0
    belly = pts[pts[:, 0] > 0.05]
    assert np.allclose(np.hypot(*belly.T), 1.0, atol=5e-3)
    assert max(_turn_at(pts, k, 0.02, closed=True) for k in range(len(pts))
               if np.linalg.norm(pts[k] - [0, 1]) > 0.05
               and np.linalg.norm(pts[k] - [0, -1]) > 0.05) < 2.5  # smooth elsewhere


# ------------------------------------------------------------------ schemas


def base_form(**over):
    doc = {
        "name": "t",
        "symmetry": {"length": 4.0},
        "lines": [{"s": [0, 4], "d": [0.2, 0.2], "exterior": True}],
        "segments": [{"start": 0, "end": 1, "kind": "rigid"},
                     {"start": 1, "end": 4, "kind": "stretch"}],
        "pivots": [{"s": 1.0, "min_angle": -30, "max_angle": 30}],
    }
    doc.update(over)
    return doc


@pytest.mark.parametrize(
    ("change", "needle"),
    [
        ({"segments": [{"start": 0, "end": 1, "kind": "rigid"},
                       {"start": 1.5, "end": 4, "kind": "stretch"}]}, "gap"),
        ({"segments": [{"start": 0, "end": 2, "kind": "rigid"},
                       {"start": 1, "end": 4, "kind": "stretch"}]}, "overlap"),
        ({"segments": [{"start": 0, "end": 3, "kind": "rigid"}]}, "length"),
        ({"lines": [{"s": [0, 5], "d": [0, 0], "exterior": True}]}, r"lines\[0\]"),
        ({"lines": [{"s": [0, 1], "d": [0], "exterior": True}]}, "at least 2"),
        ({"pivots": [{"s": 1, "min_angle": 10, "max_angle": -10}]}, "min_angle"),
        ({"pivots": [{"s": 9, "min_angle": 0, "max_angle": 0}]}, "beyond"),
    ],
)
def test_form_schema_refuses(change, needle):
    FormGenotype.model_validate(base_form())
    with pytest.raises(ValidationError, match=needle):
        FormGenotype.model_validate(base_form(**change))
    with pytest.raises(ElementError):
        form_from_dict(base_form(**change))


def test_sleeve_schema_refuses_lines_outside():
    with pytest.raises(ValidationError, match="0, 1"):
        SleeveGenotype.model_validate(
            {"name": "x", "lines": [{"s": [0, 1.5], "d": [0, 0], "exterior": True}]})
    with pytest.raises(ValidationError, match="at most 2"):
        SleeveGenotype.model_validate(
            {"name": "x", "lines": [{"s": [0, 1], "d": [0, 3], "exterior": True}]})


# ------------------------------------------------------------------ built-ins


def test_builtins_present_and_valid():
    sleeves, forms = builtin_sleeves(), builtin_forms()
    assert {"plain-cord", "chevron-left", "chevron-right", "double-line"} <= set(sleeves)
    assert {"serpent", "bird"} <= set(forms)
    for g in sleeves.values():
        SleeveGenotype.model_validate(g)
    for g in forms.values():
        FormGenotype.model_validate(g)
        again = FormGenotype.model_validate(form_to_dict(form_from_dict(g)))
        assert again.model_dump(exclude_none=True) == g
    plain = builtin_sleeve("plain-cord")
    assert sorted(float(ln.d[0]) for ln in plain.lines) == [-0.5, 0.5]
    assert all(ln.exterior for ln in plain.lines)
    double = builtin_sleeve("double-line")
    assert sorted(float(ln.d[0]) for ln in double.lines if not ln.exterior) == [-0.3, 0.3]
    with pytest.raises(ElementError):
        builtin_form("unicorn")


def test_chevrons_point_along_the_cord_and_mirror_each_other():
    for name, sign in (("chevron-left", 1), ("chevron-right", -1)):
        inner = [ln for ln in builtin_sleeve(name).lines if not ln.exterior]
        assert len(inner) == 2
        apex = [(ln.s[np.argmin(np.abs(ln.d))], ln.d[np.argmin(np.abs(ln.d))]) for ln in inner]
        ends = [(ln.s[np.argmax(np.abs(ln.d))], ln.d[np.argmax(np.abs(ln.d))]) for ln in inner]
        # One point on the centre line, the arms' ends either side of it, behind it
        # (left: the V points forward, +s; right: backward).
        assert apex[0] == apex[1] and apex[0][1] == 0.0
        assert sorted(d for _, d in ends) == [-0.32, 0.32]
        assert all(np.sign(apex[0][0] - s) == sign for s, _ in ends)
        # Clear of the portion's ends, where the gaps at crossings are.
        assert all(0.25 <= s <= 0.75 for ln in inner for s in ln.s)
    # Read backwards (s → 1 − s, d → −d) a left chevron is the right one.
    backwards = sorted((tuple(np.round(1 - ln.s[::-1], 9)), tuple(-ln.d[::-1]))
                       for ln in builtin_sleeve("chevron-left").lines if not ln.exterior)
    right = sorted((tuple(np.round(ln.s, 9)), tuple(ln.d))
                   for ln in builtin_sleeve("chevron-right").lines if not ln.exterior)
    assert backwards == right


@pytest.mark.parametrize("name", ["serpent", "bird"])
def test_builtin_forms_have_closed_outline_head_and_eye(name):
    form = builtin_form(name)
    posed = pose(form, straight_curve(form.length))
    loops = outline_loops(posed.lines)
    assert len(loops) == 1  # the exterior lines chain into one closed outline
    eye = [ln for ln in form.lines if ln.name == "eye"]
    assert eye and eye[0].closed and not eye[0].exterior
    head = form.segment("head")
    assert head.kind == "rigid" and head.end == form.length
    assert head.start <= eye[0].s.min() and eye[0].s.max() <= head.end
    assert any(g.kind == "stretch" for g in form.segments)


def test_serpent_tail_tapers_to_a_point_and_has_jaws():
    form = builtin_form("serpent")
    back, belly = (next(ln for ln in form.lines if ln.name == n)
                   for n in ("outline-back", "outline-belly"))
    assert back(0.0) == pytest.approx(0.0) and belly(0.0) == pytest.approx(0.0)
    width = back(np.linspace(0, 3, 31)) - belly(np.linspace(0, 3, 31))
    assert np.all(np.diff(width) > 0)  # widening from the tip of the tail
    jaws = [ln for ln in form.lines if ln.name in ("upper-jaw", "lower-jaw")]
    assert len(jaws) == 2 and all(j.exterior for j in jaws)
    assert np.allclose(jaws[0].s[0], jaws[1].s[0]) and np.allclose(jaws[0].d[0], jaws[1].d[0])


# ------------------------------------------------------------------ sleeves


def test_fit_sleeve_on_a_straight_curve():
    curve = straight_curve(4.0)
    lines = fit_sleeve(builtin_sleeve("double-line"), curve, 1.0, 3.0, 0.4)
    for fl, d in zip(lines, (0.5, -0.5, 0.3, -0.3), strict=True):
        assert np.allclose(fl.xy[:, 1], d * 0.4)
        assert fl.xy[0, 0] == pytest.approx(1.0) and fl.xy[-1, 0] == pytest.approx(3.0)


def test_fit_sleeve_on_a_circle_keeps_offsets():
    curve = circle(2.0)
    for fl in fit_sleeve(builtin_sleeve("chevron-left"), curve, 1.0, 2.0, 0.36):
        if fl.exterior:
            r = np.hypot(fl.xy[:, 0], fl.xy[:, 1])
            assert np.allclose(r, 2.0 - fl.ends[0] * 0.36, atol=1e-6)


def test_chevron_marks_are_rigid_on_a_tight_turn():
    curve = circle(0.3)  # tighter than any knotwork turn
    w = 0.36
    fitted = fit_sleeve(builtin_sleeve("chevron-left"), curve, 0.2, 0.5, w)
    arms = [fl for fl in fitted if not fl.exterior]
    assert len({fl.mark for fl in arms}) == 1 and all(fl.ends is None for fl in arms)
    assert arms[0].centre == pytest.approx(0.35)
    p, t, n = (v[0] for v in curve_frame(curve, np.array([0.35])))
    for fl in arms:
        rel = fl.xy - fl.xy[0]
        u = rel[-1] / np.linalg.norm(rel[-1])
        assert np.abs(rel[:, 0] * u[1] - rel[:, 1] * u[0]).max() < 1e-12  # straight
    lengths = [np.linalg.norm(fl.xy[-1] - fl.xy[0]) for fl in arms]
    assert lengths[0] == pytest.approx(lengths[1], rel=1e-12)  # symmetric, not fanned
    assert lengths[0] == pytest.approx(np.hypot(0.44 * 0.3, 0.32 * w), rel=1e-9)
    tip = arms[0].xy[-1]
    assert np.allclose(tip, arms[1].xy[-1]) and (tip - p) @ n == pytest.approx(0.0, abs=1e-12)
    assert (tip - p) @ t == pytest.approx(0.22 * 0.3)


def test_sleeve_mapping_errors():
    t = trace(Grid(2, 2))
    cc = cord_curves(t)[0]
    with pytest.raises(ElementError, match="left"):
        sleeve_lines(cc, t.cords[0], {"straight": "plain-cord", "right": "chevron-right"})
    with pytest.raises(ElementError, match="nope"):
        sleeve_lines(cc, t.cords[0], {"straight": "nope", "left": "a", "right": "b"})


def _turning(poly: np.ndarray, closed: bool) -> np.ndarray:
    p = np.vstack([poly, poly[:2]]) if closed else poly
    v = np.diff(p, axis=0)
    a = np.arctan2(v[:, 1], v[:, 0])
    return np.abs((np.diff(a) + np.pi) % (2 * np.pi) - np.pi)


@pytest.mark.parametrize("grid", [Grid(3, 2), Grid.with_breaks(4, 3, [(4, 3)])])
def test_sleeves_join_with_g1_edges(grid):
    t = trace(grid)
    width = 0.36
    for cc, cord in zip(cord_curves(t), t.cords, strict=True):
        turns = segment_turns(cc, cord)
        assert turns == segment_turns(cc)  # the curvature agrees with the particle
        assert {"left", "right", "straight"} & set(turns)
        lines = sleeve_lines(cc, cord, None, width, spacing=0.01)
        edges = [ln for ln in lines if ln.exterior]
        # Both edges run through every segment and close on themselves.
        assert len(edges) == 2 and all(e.closed for e in edges)
        for e in edges:
            gaps = np.hypot(*np.diff(np.vstack([e.xy, e.xy[:1]]), axis=0).T)
            assert gaps.max() < 0.03  # continuous, including across every boundary
            assert _turning(e.xy, True).max() < np.radians(6)  # G1: no corner anywhere
            # every point keeps w/2 from the guide curve at its own arc length
            at, _, _ = curve_frame(cc.curve, e.sigma)
            assert np.allclose(np.linalg.norm(e.xy - at, axis=1), width / 2, atol=1e-9)
            # the boundaries are covered: samples on both sides of each boundary
            for b in cc.segment_bounds[1:-1]:
                assert np.min(np.abs(e.sigma - b)) < 1e-9
        chevrons = [ln for ln in lines if not ln.exterior]
        assert len(chevrons) == 2 * sum(tr != "straight" for tr in turns)


def test_sleeve_mapping_is_configurable():
    t = trace(Grid(3, 2))
    cc, cord = cord_curves(t)[0], t.cords[0]
    all_double = {"straight": "double-line", "left": "double-line", "right": "double-line"}
    lines = sleeve_lines(cc, cord, all_double, 0.36)
    assert len(lines) == 4 and all(ln.closed for ln in lines)  # inner lines join too
    svg = render_sleeved_cord(cord_curves(t), t.cords)
    ET.fromstring(svg)


# ------------------------------------------------------------------ posing


def _unrepeated(posed, form):
    """(posed line, form line) for every line not in an ornament row, in form order."""
    rows = {i for row in ornament_rows(form) for i in row.lines}
    mine = [ln for i, ln in enumerate(form.lines) if i not in rows]
    names = [ln.name for ln in mine]
    got = [pl for pl in posed.lines if pl.name in names]
    assert [pl.name for pl in got] == names
    return list(zip(got, mine, strict=True))


def test_pose_on_a_straight_guide_keeps_rigid_parts_undistorted():
    form = builtin_form("serpent")
    curve = straight_curve(13.0)
    posed = pose(form, curve, 0.5, 12.5)
    head = form.segment("head")
    # rigid segments keep their length, the stretch takes the rest
    sig = posed.sigma(form.bounds)
    lens = np.diff(sig)
    for g, ln in zip(form.segments, lens, strict=True):
        if g.kind == "rigid":
            assert ln == pytest.approx(g.length)
    assert sig[0] == pytest.approx(0.5) and sig[-1] == pytest.approx(12.5)
    assert sum(ln for g, ln in zip(form.segments, lens, strict=True)
               if g.kind == "stretch") == pytest.approx(12.0 - form.rigid_length)
    # the head is a translated copy of the genotype: all mutual distances unchanged
    for pl, line in _unrepeated(posed, form):
        if line.s.min() >= head.start:
            ref = np.column_stack([pl.s, pl.d])
            assert np.allclose(pl.xy - pl.xy[0], ref - ref[0], atol=1e-9)


def test_pose_stretch_is_shared_in_proportion():
    form = builtin_form("bird")
    posed = pose(form, straight_curve(10.0))
    lens = np.diff(posed.sigma(form.bounds))
    stretch = [(g.length, ln) for g, ln in zip(form.segments, lens, strict=True)
               if g.kind == "stretch"]
    assert len(stretch) == 2
    factors = [ln / g for g, ln in stretch]
    assert factors[0] == pytest.approx(factors[1])
    assert factors[0] == pytest.approx((10.0 - form.rigid_length) / form.stretch_length)


@pytest.mark.parametrize("curve", [s_curve(12.0, bend=1.4), circle(3.0)])
def test_pose_on_a_curved_guide_preserves_arc_length_and_distance(curve):
    form = builtin_form("serpent")
    posed = pose(form, curve, 0.3, 11.3)
    head = form.segment("head")
    s_head = posed.sigma(head.start)
    for pl, line in _unrepeated(posed, form):
        if line.s.min() < head.start:
            continue
        # arc positions along the symmetry are unchanged within the head ...
        assert np.allclose(pl.sigma - s_head, pl.s - head.start, atol=1e-12)
        # ... and so are the distances from it, measured on the curve
        sig, dist = nearest_on(curve, pl.xy)
        assert np.allclose(dist, np.abs(pl.d), atol=2e-3)
        assert np.allclose(sig - s_head, pl.s - head.start, atol=2e-3)


def test_pose_refuses_a_short_portion():
    form = builtin_form("serpent")
    with pytest.raises(GeometryError, match="rigid"):
        pose(form, straight_curve(20.0), 0.0, form.rigid_length * 0.9)
    with pytest.raises(GeometryError, match="outside"):
        pose(form, straight_curve(5.0), 1.0, 6.0)
    with pytest.raises(GeometryError, match="empty"):
        pose(form, straight_curve(5.0), 3.0, 2.0)


def test_pose_wraps_on_a_closed_curve():
    c = circle(2.0)
    posed = pose(builtin_form("bird"), c, c.length - 1.0, c.length + 7.0)
    for pl in posed.lines:
        r = np.hypot(pl.xy[:, 0], pl.xy[:, 1])
        assert np.allclose(r, 2.0 - pl.d, atol=1e-5)  # N points to the centre (left)


# ------------------------------------------------------------------ ornament rows


def _scales(posed):
    """σ of every scale's point (its d = 0 end) and every scale arm's drawn length."""
    arms = [pl for pl in posed.lines if pl.name and pl.name.startswith("scale-")]
    tips = np.unique(np.round([pl.sigma[np.argmin(np.abs(pl.d))] for pl in arms], 9))
    length = np.array([np.hypot(*np.diff(pl.xy, axis=0).T).sum() for pl in arms])
    return tips, length


def test_serpent_has_one_row_of_scales_and_the_bird_none():
    serpent = builtin_form("serpent")
    (row,) = ornament_rows(serpent)
    assert serpent.segments[row.segment].name == "body"
    assert len(row.motifs) == 8 and row.period == pytest.approx(0.34)
    assert {serpent.lines[i].name for i in row.lines} == {
        f"scale-{k}{x}" for k in range(4, 12) for x in "ab"}
    assert ornament_rows(builtin_form("bird")) == ()


@pytest.mark.parametrize("make", [straight_curve, lambda n: s_curve(n, bend=1.4)],
                         ids=["straight", "s-curve"])
@pytest.mark.parametrize("scale", [1.0, 0.55])
def test_scales_repeat_at_their_spacing_on_long_bodies(make, scale):
    form = builtin_form("serpent")
    period = scale * ornament_rows(form)[0].period
    counts = []
    for k in (1.0, 3.0):
        length = k * scale * form.length
        tips, arms = _scales(pose(form, make(length), scale=scale))
        # Every scale, tail to neck and across both joins, 0.34 apart (within 2 %):
        # not stretched k times.
        gaps = np.diff(tips)
        assert np.abs(gaps / period - 1.0).max() < 0.02, (k, gaps.min(), gaps.max())
        # From the tail's first scale to the neck's last one, as on the genotype.
        assert tips[0] == pytest.approx(1.67 * scale)
        assert tips[-1] == pytest.approx(length - (8.0 - 6.09) * scale)
        # Every scale keeps its drawn size: the arms are as long as on the nominal body
        # (to the few per cent a bend adds to the outer arm).
        nominal = scale * np.hypot(0.17, 0.1265)
        assert arms.max() < 1.06 * nominal and np.median(arms) > 0.95 * nominal
        counts.append(tips.size)
    assert counts[0] == 14
    # Three times the serpent: the longer body carries as many more as fit at the spacing.
    added = 2 * form.length * scale / period
    assert abs(counts[1] - counts[0] - added) <= 1.0


def test_repeated_scales_stay_inside_the_bands():
    form = builtin_form("serpent")
    posed = pose(form, s_curve(24.0, bend=1.4))
    band = next(pl for pl in posed.lines if pl.name == "band-back")
    for pl in posed.lines:
        if pl.name and pl.name.startswith("scale-"):
            reach = np.interp(pl.sigma, band.sigma, band.d)
            assert np.all(np.abs(pl.d) <= reach + 1e-4)


def test_a_compressed_body_has_fewer_scales_at_the_same_spacing():
    form = builtin_form("serpent")
    posed = pose(form, straight_curve(0.8 * form.length))
    tips, _ = _scales(posed)
    body = posed.sigma(np.array([2.78, 5.495]))
    inside = tips[(tips > body[0]) & (tips < body[1])]
    assert 3 <= inside.size < 8
    assert np.abs(np.diff(inside) / 0.34 - 1.0).max() < 0.1


def test_an_uneven_row_is_stretched_as_before():
    doc = builtin_forms()["serpent"]
    for ln in doc["lines"]:
        if ln["name"] in ("scale-7a", "scale-7b"):
            ln["s"] = [v + 0.06 for v in ln["s"]]  # one scale out of step
    form = form_from_dict(doc)
    assert ornament_rows(form) == ()
    posed = pose(form, straight_curve(3 * form.length))
    assert sum(1 for pl in posed.lines if pl.name.startswith("scale-")) == 28


def test_a_row_of_chevrons_keeps_its_corners_when_repeated():
    # Five alike V-shaped marks evenly spaced along a stretch body are a row; repeated on
    # a body twice as long, every copy keeps its apex sharp.
    lines = [{"s": [0.0, 10.0], "d": [1.0, 1.0], "exterior": True},
             {"s": [0.0, 10.0], "d": [-1.0, -1.0], "exterior": True}]
    for c in (3.0, 4.0, 5.0, 6.0, 7.0):
        lines.append({"s": [c - 0.3, c, c + 0.3], "d": [-0.4, 0.4, -0.4], "corners": [1]})
    form = form_from_dict({"name": "row", "symmetry": {"length": 10.0}, "lines": lines,
                           "segments": [{"start": 0, "end": 2, "kind": "rigid"},
                                        {"start": 2, "end": 8, "kind": "stretch"},
                                        {"start": 8, "end": 10, "kind": "rigid"}]})
    assert len(ornament_rows(form)) == 1
    posed = pose(form, straight_curve(16.0))
    marks = [pl for pl in posed.lines if not pl.exterior]
    assert len(marks) > 5
    for pl in marks:
        k = int(np.argmax(pl.xy[:, 1]))
        assert pl.xy[k, 1] == pytest.approx(0.4)
        assert _turn_at(pl.xy, k) == pytest.approx(180 - 2 * np.degrees(np.arctan(0.3 / 0.8)),
                                                   abs=0.5)


# ------------------------------------------------------------------ render


@pytest.mark.parametrize("name", ["serpent", "bird"])
def test_render_form_svg(name):
    svg = render_form_svg(builtin_form(name))
    root = ET.fromstring(svg)
    paths = root.findall(".//{http://www.w3.org/2000/svg}path")
    kinds = [p.get("class") for p in paths]
    assert kinds.count("fill") == 1 and "exterior" in kinds and "interior" in kinds
    assert svg == render_form_svg(builtin_form(name))  # byte-deterministic
    ext = [float(p.get("stroke-width")) for p in paths if p.get("class") == "exterior"]
    inn = [float(p.get("stroke-width")) for p in paths if p.get("class") == "interior"
           and p.get("stroke-width")]
    assert min(ext) > max(inn)
    import cairosvg

    png = cairosvg.svg2png(bytestring=svg.encode(), output_width=200)
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert render_form_svg(builtin_form(name), "straight") != svg
