"""Hand-drawn artifacts and depth cues: noise process, depth cue, clean gaps, determinism."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from pydantic import ValidationError
from scipy import stats
from scipy.spatial import cKDTree

from engine.knotwork import _render_style, build, render_design_svg
from engine.render import (
    ArtifactStyle,
    CordInput,
    DepthStyle,
    RenderStyle,
    arrivals,
    brownian_bridge,
    cord_noise,
    depth_cue,
    line_weight,
    local_clearances,
    noise_function,
    over_strands,
    profiles,
    render_png,
    render_svg,
    run_polygons,
    smootherstep,
)
from engine.render.noise import BEND, CLIP, loop_period
from engine.render.runs import fill_inset
from schemas.design import DesignGenotype
from schemas.style import Style
from tests.engine.render_support import cut_ends, pixels, tail
from tests.golden.scenes import (
    circle,
    crossing_lines_scene,
    figure_eight_scene,
    two_circles_scene,
)

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
ART = ArtifactStyle(amplitude=0.02, rate=3.0, loop_length=4.0, jitter=0.01, seed=7)
DEPTH = DepthStyle(reach=0.6, above_scale=1.1, below_scale=0.85, line_weight=0.5)


def _design(style: dict | None = None, name: str = "knot-6x4") -> DesignGenotype:
    doc = json.loads((EXAMPLES / f"{name}.json").read_text())
    if style is not None:
        doc["style"] = {**doc.get("style", {}), **style}
    return DesignGenotype.model_validate(doc)


ART_DOC = {"amplitude": 0.02, "rate": 3, "loop_length": 4, "jitter": 0.01, "seed": 1}
DEPTH_DOC = {"reach": 0.6, "above_scale": 1.1, "below_scale": 0.85, "line_weight": 0.5}


# --- the noise process ---------------------------------------------------------------------


@pytest.mark.parametrize("s1", [0.003, 0.2, 0.37, 1.0, 5.0])
def test_bridge_is_exactly_zero_at_both_ends(s1):
    rng = np.random.default_rng(3)
    t = np.concatenate([[0.0], np.sort(rng.uniform(0, s1, 9)), [s1]])
    b = brownian_bridge(rng, s1, t)
    assert b[0] == 0.0 and b[-1] == 0.0
    assert np.all(b[1:-1] != 0.0)


def test_bridge_has_the_brownian_bridge_variance():
    """Var B(t) = t (s1 − t) / s1: the scaling W_s of the seed."""
    s1, t = 2.0, np.array([0.0, 0.25, 0.5, 1.0, 1.5, 2.0])
    rng = np.random.default_rng(11)
    draws = np.array([brownian_bridge(rng, s1, t) for _ in range(6000)])
    expected = t * (s1 - t) / s1
    np.testing.assert_allclose(draws.var(axis=0), expected, rtol=0.08, atol=1e-12)
    np.testing.assert_allclose(draws.mean(axis=0), 0.0, atol=0.05)


@pytest.mark.parametrize("seed", range(6))
def test_noise_is_zero_at_every_arrival(seed):
    """Each walk's ends meet: the function (not only its knots) is 0 at every arrival."""
    f = noise_function(seed, 0.02, 3.0, 4.0)
    assert f.walks[0] == 0.0 and f.walks[-1] == 4.0
    at = np.isin(f.knots, f.walks)
    assert np.all(f.values[at] == 0.0)
    assert np.all(f(f.walks) == 0.0)
    assert np.any(f.values != 0.0)


@pytest.mark.parametrize("rate", [0.5, 3.0, 12.0])
def test_arrivals_are_exponential(rate):
    """Intervals between arrivals are Exp(rate): mean 1/rate, and a KS test passes."""
    walks = arrivals(np.random.default_rng(5), rate, 4000 / rate)
    gaps = np.diff(walks)[:-1]  # the last walk is cut at the end
    assert gaps.size > 3000
    assert abs(gaps.mean() * rate - 1) < 0.05
    assert stats.kstest(gaps, "expon", args=(0, 1 / rate)).pvalue > 1e-3


def test_zero_rate_is_one_walk():
    np.testing.assert_array_equal(arrivals(1, 0.0, 3.0), [0.0, 3.0])
    f = noise_function(1, 0.02, 0.0, 3.0)
    assert f(0.0) == 0.0 and abs(float(f(1.5))) > 0


@pytest.mark.parametrize("seed", range(4))
def test_noise_loops_with_its_period_and_is_smooth_across_the_loop(seed):
    f = noise_function(seed, 0.02, 3.0, 4.0)
    s = np.linspace(-3.0, 9.0, 3001)
    for nu in (0, 1, 2):
        np.testing.assert_allclose(f(s + 4.0, nu), f(s, nu), atol=1e-12)
        # Periodic C2 spline: no jump at the loop boundary.
        np.testing.assert_allclose(f(4.0 - 1e-9, nu), f(1e-9, nu), atol=1e-6)


@pytest.mark.parametrize("seed", range(8))
def test_noise_is_bounded_and_gently_bent(seed):
    """f saturates at CLIP amplitudes; short walks cannot bend sharply (radius condition)."""
    amplitude = 0.02
    f = noise_function(seed, amplitude, 3.0, 4.0)
    s = np.linspace(0, 4, 8001)
    assert np.abs(f.values).max() <= CLIP * amplitude
    # |W''| of one bump is about 8·BEND; the spline's neighbours add at most a few times that.
    assert np.abs(f(s, 2)).max() < 4 * 8 * BEND


def test_noise_depends_on_seed_and_key_only():
    a, ja = cord_noise(ART, 0, 30.3, True)
    b, jb = cord_noise(ART, 0, 30.3, True)
    c, _ = cord_noise(ART, 1, 30.3, True)
    d, _ = cord_noise(ArtifactStyle(seed=8), 0, 30.3, True)
    s = np.linspace(0, 30.3, 999)
    assert np.array_equal(a(s), b(s)) and np.array_equal(ja(s), jb(s))
    assert not np.allclose(a(s), c(s)) and not np.allclose(a(s), d(s))
    assert not np.allclose(a(s), ja(s))


@pytest.mark.parametrize("length", [3.0, 7.9, 30.30286])
def test_closed_cords_loop_a_whole_number_of_times(length):
    period = loop_period(4.0, length, closed=True)
    turns = length / period
    assert abs(turns - round(turns)) < 1e-9 and round(turns) >= 1
    assert abs(period - 4.0) <= 2.0 or length < 4.0
    assert loop_period(4.0, length, closed=False) == 4.0
    f, _ = cord_noise(ART, 0, length, True)
    np.testing.assert_allclose(f(np.array([length])), f(np.array([0.0])), atol=1e-12)


def test_closed_band_closes_without_a_jump():
    """Width and jittered centre line of a closed cord are continuous across s = 0."""
    curve = circle((1.5, 1.5), 1.0)
    cord = CordInput(curve, np.array([]), np.array([], dtype=bool))
    (p,) = profiles([cord], RenderStyle(artifacts=ART))
    step = np.median(np.diff(curve.s))
    jumps = np.abs(np.diff(np.append(p.width, p.width[0])))
    assert jumps[-1] <= 3 * np.median(jumps) + 1e-6
    xy = p.cord.curve.xy
    gaps = np.linalg.norm(np.diff(np.vstack([xy, xy[:1]]), axis=0), axis=1)
    assert abs(gaps[-1] - step) < 0.1 * step
    moved = np.linalg.norm(xy - curve.xy, axis=1)
    assert 0 < moved.max() <= CLIP * ART.jitter + 1e-9


# --- depth cue -----------------------------------------------------------------------------


def test_smootherstep_is_c2():
    x = np.array([0.0, 0.5, 1.0])
    np.testing.assert_allclose(smootherstep(x), [0.0, 0.5, 1.0])
    h = 1e-4
    for at in (0.0, 1.0):
        d1 = (smootherstep(at + h) - smootherstep(at - h)) / (2 * h)
        d2 = (smootherstep(at + h) - 2 * smootherstep(at) + smootherstep(at - h)) / h**2
        assert abs(d1) < 1e-6 and abs(d2) < 1e-2


def _depth_line():
    s = np.linspace(0, 6, 60001)
    crossings = np.array([1.0, 1.0 + np.sqrt(0.5), 4.0])
    above = np.array([True, False, False])
    return s, crossings, above


def test_depth_cue_is_one_far_and_the_scale_at_crossings():
    s, crossings, above = _depth_line()
    depth = DepthStyle(reach=0.6, above_scale=1.1, below_scale=0.85, line_weight=0.5)
    d = depth_cue(s, crossings, above, 6.0, False, depth)
    far = np.min(np.abs(s[:, None] - crossings[None, :]), axis=1) >= depth.reach
    np.testing.assert_array_equal(d[far], 1.0)
    at = depth_cue(crossings, crossings, above, 6.0, False, depth)
    np.testing.assert_allclose(at, [1.1, 0.85, 0.85], atol=1e-12)
    lw = line_weight(crossings, crossings, above, 6.0, False, depth)
    np.testing.assert_allclose(lw, [1.5, 1.0, 1.0], atol=1e-12)
    assert d.min() >= 0.85 - 1e-12 and d.max() <= 1.1 + 1e-12


def test_depth_cue_is_c1():
    """Finite differences: the slope changes by O(h) between neighbouring samples."""
    s, crossings, above = _depth_line()
    h = s[1] - s[0]
    for fn in (depth_cue, line_weight):
        d = fn(s, crossings, above, 6.0, False, DEPTH)
        slope = np.diff(d) / h
        assert np.abs(np.diff(slope)).max() < 50 * h  # |d''| ≲ 15·0.25/reach²: no jump in d'
        assert np.abs(slope).max() < 2.0


def test_depth_cue_wraps_on_closed_cords():
    s = np.linspace(0, 5, 5001)
    d = depth_cue(s, np.array([0.1]), np.array([True]), 5.0, True, DEPTH)
    assert d[-1] == pytest.approx(d[0], abs=1e-3)
    assert depth_cue(np.array([4.9]), np.array([0.1]), np.array([True]), 5.0, True, DEPTH)[0] > 1


# --- schema and mapping --------------------------------------------------------------------


def test_style_schema_defaults_off_and_ranges():
    st = Style()
    assert st.artifacts is None and st.depth is None
    st = Style.model_validate({"artifacts": {}, "depth": {}})
    assert st.artifacts.amplitude > 0 and st.depth.above_scale > 1 > st.depth.below_scale
    for bad in (
        {"artifacts": {"amplitude": 0.2}},
        {"artifacts": {"rate": 21}},
        {"artifacts": {"loop_length": 0.1}},
        {"artifacts": {"jitter": 0.06}},
        {"artifacts": {"seed": -1}},
        {"artifacts": {"colour": 1}},
        {"depth": {"reach": 1.5}},
        {"depth": {"above_scale": 1.6}},
        {"depth": {"below_scale": 0.4}},
        {"depth": {"line_weight": 2}},
    ):
        with pytest.raises(ValidationError):
            Style.model_validate(bad)


def test_render_style_maps_artifacts_and_depth():
    assert _render_style(_design()).artifacts is None
    assert _render_style(_design()).depth is None
    rs = _render_style(_design({"artifacts": ART_DOC, "depth": DEPTH_DOC}))
    assert rs.artifacts == ArtifactStyle(0.02, 3.0, 4.0, 0.01, 1)
    assert rs.depth == DepthStyle(0.6, 1.1, 0.85, 0.5)


@pytest.mark.parametrize(
    "bad", [{"amplitude": -1}, {"rate": -1}, {"loop_length": 0}, {"seed": -2}, {"seed": 1.5}]
)
def test_artifact_style_rejects_bad_values(bad):
    # Checked once, by the document's schema (the engine's ArtifactStyle is made from it).
    with pytest.raises(ValidationError):
        Style.model_validate({"artifacts": bad})


def test_engine_artifact_and_depth_defaults_are_the_documents():
    from engine.render import SleeveStyle
    from schemas.style import Artifacts, Depth, Sleeves

    assert ArtifactStyle(**Artifacts().model_dump()) == ArtifactStyle()
    assert DepthStyle(**Depth().model_dump()) == DepthStyle()
    assert SleeveStyle(**Sleeves().model_dump()) == SleeveStyle()


# --- determinism and defaults --------------------------------------------------------------


def test_defaults_render_exactly_as_without_the_fields():
    plain = render_design_svg(_design())
    assert render_design_svg(_design({"artifacts": None, "depth": None})) == plain
    assert render_design_svg(_design({"artifacts": ART_DOC})) != plain
    assert render_design_svg(_design({"depth": DEPTH_DOC})) != plain


def test_same_seed_same_bytes_other_seed_other_bytes():
    one = render_design_svg(_design({"artifacts": ART_DOC, "depth": DEPTH_DOC}))
    again = render_design_svg(_design({"artifacts": ART_DOC, "depth": DEPTH_DOC}))
    other = render_design_svg(_design({"artifacts": {**ART_DOC, "seed": 2}, "depth": DEPTH_DOC}))
    assert one == again
    assert one != other
    assert render_png(one, 300) == render_png(again, 300)
    assert render_png(one, 300) != render_png(other, 300)


def test_noise_key_chooses_the_noise():
    cords, bounds = two_circles_scene()
    style = RenderStyle(artifacts=ART)
    keyed = [
        CordInput(c.curve, c.crossing_s, c.above, c.tips, noise_key=i)
        for i, c in enumerate(cords)
    ]
    assert render_svg(keyed, style, bounds) == render_svg(cords, style, bounds)
    swapped = [
        CordInput(c.curve, c.crossing_s, c.above, c.tips, noise_key=1 - i)
        for i, c in enumerate(cords)
    ]
    assert render_svg(swapped, style, bounds) != render_svg(cords, style, bounds)


# --- gaps stay clean -----------------------------------------------------------------------


def _knot_scene(name: str):
    def scene():
        design = _design(None, name)
        return build(design).render_inputs(), (0, 0, design.grid.width, design.grid.height)

    return scene


SCENES = {
    "straight": crossing_lines_scene,
    "two-circles": two_circles_scene,
    "figure-eight": figure_eight_scene,
    "knot-6x4": _knot_scene("knot-6x4"),
    "pointed-4x4": _knot_scene("pointed-4x4"),
}
STYLES = {
    "artifacts": RenderStyle(artifacts=ART),
    "depth": RenderStyle(depth=DEPTH),
    "both": RenderStyle(artifacts=ART, depth=DEPTH),
    "strong": RenderStyle(
        artifacts=ArtifactStyle(amplitude=0.06, rate=2.0, loop_length=3.0, jitter=0.03, seed=4),
        depth=DepthStyle(reach=0.7, above_scale=1.3, below_scale=0.7, line_weight=1.0),
    ),
}


def _rings(poly) -> list[np.ndarray]:
    """The closed boundary rings of a run polygon (two for an annulus)."""
    rings = list(poly.parts) if poly.state == "loop" else [np.vstack(poly.parts)]
    return [np.vstack([r, r[:1]]) for r in rings]


# Distances below are to the nearest *sample* of a line, which overestimates the distance
# to the line itself by at most δ²/(8d) for samples δ apart at distance d: for the
# outline (δ = 0.005, d ≥ gap ≈ 0.05) under 7e-5, for the strand (δ = 0.001 along it,
# d ≈ h ≈ 0.2) under 1e-6, both far inside the tolerances (1e-3, 2e-3). Denser samples
# (0.002 and 2.5e-4) moved no asserted figure by more than 2e-6 and took 4× as long.


def _densify(ring: np.ndarray, step: float = 0.005) -> np.ndarray:
    """Points at most ``step`` apart along the polyline ``ring`` (its vertices included)."""
    seg = np.diff(ring, axis=0)
    n = np.maximum(1, np.ceil(np.linalg.norm(seg, axis=1) / step).astype(int))
    owner = np.repeat(np.arange(len(seg)), n)
    f = (np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n) + 1) / np.repeat(n, n)
    return np.vstack([ring[:1], ring[owner] + f[:, None] * seg[owner]])


def _strand(curve, s_o: float, reach: float) -> tuple[np.ndarray, cKDTree]:
    """The over-line within ``reach`` of ``s_o``, densely sampled, and its k-d tree."""
    line = curve.point_at(np.linspace(s_o - reach, s_o + reach, int(reach * 2000) + 1))
    return line, cKDTree(line)


def _beside(tree: cKDTree, n: int, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distances of ``pts`` to the sampled strand, and whether their foot is inside it."""
    d, foot = tree.query(pts)
    return d, (foot > 0) & (foot < n - 1)


@pytest.mark.parametrize("style", sorted(STYLES))
@pytest.mark.parametrize("scene", sorted(SCENES))
def test_no_polygon_point_enters_the_gap(scene, style):
    """Near every cut the under-cord keeps its local clearance from the over-strand (the
    moved line, within the stretch whose width sets the clearance), its cut ends lie on
    the gap boundary, and it is at least ``gap`` clear of the over-cord's outline."""
    cords, _ = SCENES[scene]()
    rs = STYLES[style]
    prof = profiles(cords, rs)
    moved = [p.cord for p in prof]
    overs = over_strands(moved, rs.cord_width)
    local = local_clearances(prof, overs, rs)
    per_cord = run_polygons(cords, rs)
    outline = [
        np.vstack([_densify(r) for p in polys if p.layer == "outline" for r in _rings(p)])
        for polys in per_cord
    ]
    reach = rs.cut_half_length + 0.05  # the stretch local_clearances measures
    checked = 0
    for cut in cut_ends(per_cord):
        if cut.over is None:
            continue
        i, (j, s_o) = cut.cord, cut.over
        _, tree = _strand(moved[j].curve, s_o, reach)
        n = tree.n
        near = np.vstack([tail(xy, 0.3) for xy in (*cut.edges, cut.end)])
        k = next(k for k, o in enumerate(overs[i]) if o == cut.over)  # the cut's crossing
        h = local[i][k]
        assert h >= rs.cut_half_length - 0.05
        d, inside = _beside(tree, n, near)
        assert d[inside].min() >= h - 1e-3
        d_end, inside_end = _beside(tree, n, cut.end)
        if cut.layer == "outline":
            assert d_end[inside_end].min() >= h - 1e-3
            assert abs(np.median(d_end[inside_end]) - h) < 1e-3
        else:  # about one (widest) outline width beyond the outline: a closed end
            ow = fill_inset(rs, prof)
            assert d_end[inside_end].min() >= h + ow / 2
            assert np.median(d_end[inside_end]) <= h + ow + 0.02
        # Clear of the over-cord's outline beside the gap by at least the gap.
        ring = outline[j]
        ring = ring[np.linalg.norm(ring - moved[j].curve.point_at(s_o), axis=1) < 2 * reach]
        dist, foot = _beside(tree, n, ring)
        ring = ring[foot & (dist < h - rs.gap / 2)]
        ring_d, _ = cKDTree(ring).query(near)
        assert ring_d.min() >= rs.gap - 2e-3
        checked += 1
    assert checked


def test_gap_pixels_are_background_with_artifacts():
    """Rasterised: in the clear gap only vellum, for the straight crossing with both cues."""
    cords, bounds = crossing_lines_scene()
    rs = STYLES["strong"]
    px, m = 200, rs.margin
    image = pixels(render_png(render_svg(cords, rs, bounds), round((bounds[2] + 2 * m) * px)))
    rows, cols = np.mgrid[0 : image.shape[0], 0 : image.shape[1]]
    xy = np.stack([-m + (cols + 0.5) / px, bounds[3] + m - (rows + 0.5) / px], -1).reshape(-1, 2)
    colours = image.reshape(-1, 3)
    prof = profiles(cords, rs)
    over = prof[1]
    line = over.cord.curve.point_at(np.linspace(1.0, 3.0, 4001))
    local = local_clearances(prof, over_strands([p.cord for p in prof], rs.cord_width), rs)
    h = local[0][0]
    half = float(over.outer_width()[np.abs(over.cord.curve.s - 2.0) < 0.4].max()) / 2
    near = np.linalg.norm(xy - np.array([2.0, 2.0]), axis=1) < 0.5
    d, _ = cKDTree(line).query(xy[near])
    under = np.abs(xy[near][:, 1] - 2.0) < 0.1  # across the under-cord's band
    one = 1.5 / px
    gap = (d > half + one) & (d < h - one) & under
    assert gap.sum() > 50
    assert np.abs(colours[near][gap] - np.array([0xF4, 0xEC, 0xD8])).max() <= 2


def _edge_curvature(style: RenderStyle) -> float:
    """Largest curvature of the band edges of knot-6x4 (cut-end corners left out)."""
    cords, _ = _knot_scene("knot-6x4")()
    top = 0.0
    for polys in run_polygons(cords, style):
        for poly in polys:
            parts = poly.parts if poly.state == "loop" else (poly.parts[0], poly.parts[2])
            for part in parts:
                if poly.state != "loop":
                    part = part[3:-3]
                seg = np.diff(part, axis=0)
                seg = seg[np.linalg.norm(seg, axis=1) > 1e-6]
                heading = np.arctan2(seg[:, 1], seg[:, 0])
                turn = np.abs(np.angle(np.exp(1j * np.diff(heading))))
                length = np.linalg.norm(seg, axis=1)
                top = max(top, float(np.max(turn / ((length[1:] + length[:-1]) / 2))))
    return top


@pytest.fixture(scope="module")
def plain_curvature() -> float:
    """The plain picture's tightest bend, the reference of every hand-drawn style."""
    return _edge_curvature(RenderStyle())


@pytest.mark.parametrize("style", ["artifacts", "both", "strong"])
def test_hand_drawn_edges_stay_smooth(style, plain_curvature):
    """The radius condition holds on the noisy edges: no edge bends much tighter than
    the plain picture's tightest (the inner edge of a corner), none folds."""
    assert _edge_curvature(STYLES[style]) < 1.5 * plain_curvature
