"""Standard curve segments and the smooth guide curves of grid cords."""

from __future__ import annotations

import math
from collections import defaultdict

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from engine.chain import CHAIN_VECTORS
from engine.curves import (
    CROSS,
    Pose,
    SegmentStyle,
    canonical_segment,
    cord_curve,
    cord_curves,
    cord_segments,
    corner_curvatures,
    fit_segment,
    wrap_angle,
)
from engine.curves.segments import anchor_pose
from engine.errors import GeometryError
from engine.grid import Grid
from engine.tracer import trace
from tests.strategies import examples, grids

W, OW, GAP = 0.36, 0.04, 0.08
H = (W + OW + GAP) / 2
KMAX = 2 / W


# -- helpers ---------------------------------------------------------------------------


def clearance(grid: Grid, xy: np.ndarray) -> np.ndarray:
    """Distance of every point to the border lines and to every break's mirror segment."""
    p, q = grid.width, grid.height
    d = np.min(np.stack([xy[:, 0], p - xy[:, 0], xy[:, 1], q - xy[:, 1]]), axis=0)
    for (x, y), kind in grid.breaks.items():
        cx, cy = x / 2, y / 2
        if kind == "h":
            u = np.clip(xy[:, 0], cx - 0.5, cx + 0.5)
            dd = np.hypot(xy[:, 0] - u, xy[:, 1] - cy)
        else:
            u = np.clip(xy[:, 1], cy - 0.5, cy + 0.5)
            dd = np.hypot(xy[:, 0] - cx, xy[:, 1] - u)
        d = np.minimum(d, dd)
    return d


def angle_jump(a: float, b: float) -> float:
    return abs(wrap_angle(a - b))


def joint_jumps(segs, skip_heading: set[int] = frozenset()) -> tuple[float, float, float]:
    """Max jumps (position, heading, curvature) between segment k's end and k+1's start."""
    dp = dth = dk = 0.0
    n = len(segs)
    for k in range(n):
        e, s = segs[k].end, segs[(k + 1) % n].start
        dp = max(dp, math.hypot(e.x - s.x, e.y - s.y))
        if (k + 1) % n not in skip_heading:
            dth = max(dth, angle_jump(e.heading, s.heading))
            dk = max(dk, abs(e.kappa - s.kappa))
    return dp, dth, dk


def sample_at(cc, s: float) -> int:
    i = int(np.searchsorted(cc.curve.s, s))
    assert cc.curve.s[i] == pytest.approx(s, abs=1e-12)
    return i


# -- the fitter ------------------------------------------------------------------------


@pytest.mark.parametrize("turn0", range(-3, 4))
@pytest.mark.parametrize("turn1", range(-3, 4))
def test_fit_segment_meets_end_conditions(turn0: int, turn1: int) -> None:
    """Every pair of anchor kinds, incl. the ±45° / ±135° turns of irregular grids."""
    style = SegmentStyle()
    phi = math.pi / 4
    for c0 in [CROSS] if turn0 == 0 else [1, 2, 3]:
        for c1 in [CROSS] if turn1 == 0 else [1, 2, 3]:
            start = anchor_pose(np.zeros(2), phi - turn0 * phi, turn0, c0, style)
            end = anchor_pose(np.array([0.5, 0.5]), phi, turn1, c1, style)
            seg = fit_segment(start, end)
            got = seg.end
            assert math.hypot(got.x - end.x, got.y - end.y) < 1e-9
            assert angle_jump(got.heading, end.heading) < 1e-12
            assert seg.kappa(0.0) == pytest.approx(start.kappa, abs=1e-12)
            assert seg.kappa(1.0) == pytest.approx(end.kappa, abs=1e-12)
            assert seg.length > 0


@pytest.mark.parametrize("turn_deg", [-135, -90, -45, 0, 45, 90, 135])
@pytest.mark.parametrize("kappa0", [0.0, 2.0, -1.5])
def test_fit_segment_arbitrary_poses(turn_deg: float, kappa0: float) -> None:
    turn = math.radians(turn_deg)
    chord_dir = 0.3 + turn / 2
    end = Pose(0.2 + 0.8 * math.cos(chord_dir), 0.1 + 0.8 * math.sin(chord_dir), 0.3 + turn, 1.0)
    start = Pose(0.2, 0.1, 0.3, kappa0)
    seg = fit_segment(start, end)
    got = seg.end
    assert math.hypot(got.x - end.x, got.y - end.y) < 1e-9
    assert angle_jump(got.heading, end.heading) < 1e-12
    # the sampled positions agree with the quadrature end point
    smp = seg.sample(64)
    assert np.allclose(smp["xy"][-1], [got.x, got.y], atol=1e-12)
    assert np.allclose(np.diff(smp["s"]), seg.length / 64)


def test_straight_and_arc_are_exact() -> None:
    seg = canonical_segment(0, CROSS, 0, CROSS, SegmentStyle())
    assert seg.a == seg.b == seg.kappa0 == seg.kappa1 == 0
    assert seg.end.x == pytest.approx(0.5, abs=1e-15) and seg.end.y == pytest.approx(0.5)
    # corner between two chain apexes: a quarter of the circle of radius ½ − h
    k_chain = corner_curvatures(W, H)[2]
    arc = canonical_segment(2, 3, 2, 3, SegmentStyle())
    assert abs(arc.a) < 1e-9 and abs(arc.b) < 1e-7
    assert arc.length == pytest.approx(math.pi / 2 / k_chain, rel=1e-10)


# -- curvature choice ---------------------------------------------------------------------


def test_default_curvatures() -> None:
    k_single, k_end, k_chain = corner_curvatures(W, H)
    assert k_chain == pytest.approx(1 / (0.5 - H))
    assert 0 < k_single < k_end < k_chain <= KMAX
    assert k_single == pytest.approx(1.8842, abs=1e-3)
    assert k_end == pytest.approx(3.1288, abs=1e-3)
    # they are minima of the smoothness
    style = SegmentStyle()
    base = canonical_segment(0, CROSS, 2, 1, style).smoothness()
    for dk in (-1e-2, 1e-2):
        seg = fit_segment(Pose(0, 0, math.pi / 4), Pose(0.5 - H, 0.5, math.pi / 2, k_single + dk))
        assert seg.smoothness() > base


@pytest.mark.parametrize(
    "kwargs",
    [
        {"cord_width": 0.6},  # corner radius ½ − h below w/2
        {"cord_width": 0.36, "gap": 0.5},  # h ≥ ½
        {"cord_width": 0.36, "gap": -0.5},  # clearance below w/2
        {"corner": "square"},
        {"spacing": 0.0},
    ],
)
def test_impossible_styles_raise(kwargs) -> None:
    t = trace(Grid(2, 2))
    with pytest.raises(GeometryError):
        cord_curves(t, **kwargs)


# -- assembled curves --------------------------------------------------------------------


def check_cord_curves(grid: Grid, corner: str) -> dict[str, float]:
    t = trace(grid)
    curves = cord_curves(t, corner=corner)
    assert len(curves) == len(t.cords)
    figures = {"dp": 0.0, "dth": 0.0, "dk": 0.0, "radius": np.inf, "clear": np.inf}
    visits = defaultdict(list)
    for cord, cc in zip(t.cords, curves, strict=True):
        c = cc.curve
        n = cord.length
        assert c.closed and len(cc.site_s) == n and len(cc.segment_bounds) == n + 1
        assert cc.segment_bounds[0] == 0 and cc.segment_bounds[-1] == pytest.approx(c.length)
        assert np.all(np.diff(cc.segment_bounds) > 0)
        # sampling: increasing s, spacing ≤ 0.02; G2 everywhere, so no kinks
        ds = np.diff(c.s)
        assert c.kinks == ()
        assert np.all(ds > 0)
        assert np.all(ds <= 0.02 + 1e-12)
        assert c.length - c.s[-1] <= 0.02 + 1e-12
        assert np.allclose(np.hypot(*c.tangent.T), 1)
        # G2 at every joint, pointed style included (its points are the renderer's)
        segs = cord_segments(cord, corner=corner, grid=grid)
        tips = _tip_visits(grid, cord) if corner == "pointed" else set()
        assert np.allclose(cc.tips.s, cc.site_s[sorted(tips)])
        dp, dth, dk = joint_jumps(segs, skip_heading=set())
        figures["dp"] = max(figures["dp"], dp)
        figures["dth"] = max(figures["dth"], dth)
        figures["dk"] = max(figures["dk"], dk)
        # the samples lie on the exact segments
        for k, seg in enumerate(segs):
            i = sample_at(cc, cc.site_s[k])
            assert np.allclose(c.xy[i], [seg.x0, seg.y0], atol=1e-12)
            assert c.kappa[i] == pytest.approx(seg.kappa0, abs=1e-12)
        # crossings: through the site, along the diagonal, straight
        for k in np.flatnonzero(cord.crossing):
            i = sample_at(cc, cc.site_s[k])
            assert np.allclose(c.xy[i], cord.sites[k] / 2, atol=1e-12)
            d = CHAIN_VECTORS[cord.chain[k]] / math.sqrt(2)
            assert np.allclose(c.tangent[i], d, atol=1e-12)
            assert c.kappa[i] == 0
            visits[tuple(cord.sites[k])].append(c.tangent[i])
        figures["radius"] = min(figures["radius"], 1 / max(np.abs(c.kappa).max(), 1e-300))
        figures["clear"] = min(figures["clear"], clearance(grid, c.xy).min())
    for tangents in visits.values():
        assert len(tangents) == 2
        assert abs(float(np.dot(*tangents))) < 1e-12  # strands cross at 90°
    assert figures["dp"] < 1e-9 and figures["dth"] < 1e-9 and figures["dk"] < 1e-6
    assert figures["radius"] >= W / 2 * (1 - 1e-9)
    assert figures["clear"] >= W / 2 - 1e-12
    return figures


def _tip_visits(grid: Grid, cord) -> set[int]:
    """Mirror visits between two crossings facing no mirror across their cell (the
    tips): neither a perpendicular break nor a parallel break or border."""
    n = cord.length
    out = set()
    for k in range(n):
        if cord.crossing[k] or not (cord.crossing[k - 1] and cord.crossing[(k + 1) % n]):
            continue
        d_in, d_out = CHAIN_VECTORS[cord.chain[k - 1]], CHAIN_VECTORS[cord.chain[k]]
        x, y = cord.sites[k] + d_out - d_in
        on_border = x in (0, 2 * grid.width) or y in (0, 2 * grid.height)
        if (int(x), int(y)) in grid.breaks or on_border:
            continue
        out.add(k)
    return out


@pytest.mark.parametrize(
    ("p", "q", "breaks"),
    [
        (1, 1, []),
        (2, 1, []),
        (2, 3, []),
        (3, 3, []),
        (6, 4, [(3, 2), (6, 3), (9, 4)]),
        (4, 3, [(3, 2, "v"), (4, 3, "h"), (5, 4)]),
    ],
)
@pytest.mark.parametrize("corner", ["rounded", "pointed"])
def test_known_grids(p: int, q: int, breaks: list, corner: str) -> None:
    check_cord_curves(Grid.with_breaks(p, q, breaks), corner)


@settings(max_examples=examples(0.6), suppress_health_check=[HealthCheck.too_slow])
@given(grid=grids(max_size=4), corner=st.sampled_from(["rounded", "pointed"]))
def test_random_break_layouts(grid: Grid, corner: str) -> None:
    check_cord_curves(grid, corner)


@pytest.mark.parametrize("corner", ["rounded", "pointed"])
def test_a_cord_in_a_corridor_runs_straight_along_its_middle(corner: str) -> None:
    # Two parallel walls half a cell apart (the central ones of defect 18): the cord
    # between them bounces +, −, + at consecutive sites. Curve sweetening runs it
    # straight down the corridor's middle, a quarter cell from both walls.
    grid = Grid.with_breaks(8, 6, [(8, 5), (8, 7), (7, 6, "v")])
    t = trace(grid)
    check_cord_curves(grid, corner)
    middles = 0
    for cc in cord_curves(t, corner=corner):
        c = cc.curve
        inside = (np.abs(c.xy[:, 0] - 3.75) < 0.2) & (c.xy[:, 1] > 2.5) & (c.xy[:, 1] < 3.5)
        if inside.any():
            middles += 1
            assert np.allclose(c.xy[inside, 0], 3.75, atol=1e-9)
            assert np.allclose(c.kappa[inside], 0.0, atol=1e-9)
            assert np.allclose(np.abs(c.tangent[inside, 1]), 1.0, atol=1e-9)
    assert middles == 1


def test_free_loop_is_a_circle() -> None:
    (cc,) = cord_curves(trace(Grid(1, 1)))
    r = np.hypot(*(cc.curve.xy - 0.5).T)
    assert np.allclose(r, 0.5 - H, atol=1e-9)
    assert np.allclose(cc.curve.kappa, 1 / (0.5 - H))
    assert cc.curve.length == pytest.approx(2 * math.pi * (0.5 - H), rel=1e-9)


def test_pointed_tip_geometry() -> None:
    grid = Grid(3, 2)  # the bottom site (3, 0) is an isolated bounce
    t = trace(grid)
    ccs = cord_curves(t, corner="pointed")
    style = SegmentStyle(corner="pointed")
    found = 0
    for cc in ccs:
        c = cc.curve
        for s, point, normal in zip(cc.tips.s, cc.tips.point, cc.tips.normal, strict=True):
            i = sample_at(cc, s)
            x, y = c.xy[i]
            # the apex keeps h + tip_length from its mirror, heading along it
            dist = min(y, grid.height - y, x, grid.width - x)
            assert dist == pytest.approx(style.h_tip, abs=1e-12)
            assert abs(float(c.tangent[i] @ normal)) < 1e-12
            # the normal is perpendicular to the mirror and points at the apex;
            # the outline's point is gap/2 from the mirror line, on the same axis
            assert np.isclose(abs(normal).max(), 1.0)
            to_apex = c.xy[i] - point
            assert float(to_apex @ normal) == pytest.approx(style.h_tip - style.gap / 2)
            assert abs(float(to_apex[0] * normal[1] - to_apex[1] * normal[0])) < 1e-12
            found += 1
    assert found > 0


def test_deterministic_and_cached() -> None:
    grid = Grid.with_breaks(5, 4, [(3, 2), (6, 3, "h"), (4, 5)])
    t = trace(grid)
    first = cord_curves(t, corner="pointed")
    before = canonical_segment.cache_info()
    k_before = corner_curvatures.cache_info()
    second = cord_curves(t, corner="pointed")
    after = canonical_segment.cache_info()
    assert after.misses == before.misses  # nothing refitted
    assert corner_curvatures.cache_info().misses == k_before.misses
    for a, b in zip(first, second, strict=True):
        for name in ("s", "xy", "tangent", "kappa"):
            assert np.array_equal(getattr(a.curve, name), getattr(b.curve, name))
        assert np.array_equal(a.site_s, b.site_s) and a.curve.kinks == b.curve.kinks
    single = cord_curve(t.cords[0], corner="pointed", grid=grid)
    assert np.array_equal(single.curve.xy, first[0].curve.xy)


def test_every_site_visit_of_a_large_grid_gets_an_anchor() -> None:
    # Speed is measured in bench/; here only that a large grid assembles whole.
    t = trace(Grid(60, 60))
    ccs = cord_curves(t)
    assert sum(cc.site_s.shape[0] for cc in ccs) == 4 * 60 * 60
    assert all(np.all(np.diff(cc.site_s) > 0) for cc in ccs)


@pytest.mark.parametrize("corner", ["rounded", "pointed"])
def test_samples_are_consistent(corner: str) -> None:
    """Finite differences of the samples agree with their tangents and curvatures."""
    grid = Grid.with_breaks(6, 4, [(3, 2), (6, 3), (9, 4), (4, 5, "v")])
    for cc in cord_curves(trace(grid), corner=corner):
        c = cc.curve
        xy = np.vstack([c.xy, c.xy[:1]])
        tan = np.vstack([c.tangent, c.tangent[:1]])
        kap = np.append(c.kappa, c.kappa[0])
        s = np.append(c.s, c.length)
        ds = np.diff(s)
        ok = ds > 0
        chord = np.diff(xy, axis=0)[ok] / ds[ok, None]
        mid = (tan[1:] + tan[:-1])[ok] / 2
        assert np.abs(chord - mid).max() < 3e-3  # O((κ ds)²)
        th = np.unwrap(np.arctan2(tan[:, 1], tan[:, 0]))
        dth = np.diff(th)[ok] / ds[ok]
        assert np.abs(dth - (kap[1:] + kap[:-1])[ok] / 2).max() < 5e-2  # O(ds² κ'')


def test_the_evolutionary_fit_reaches_poses_the_newton_starts_miss():
    # Found by a random search: every Newton start fails here, CMA-ES succeeds.
    from engine.curves.dynamics import Pose
    from engine.curves.evolved_fit import evolve_segment
    from engine.curves.fit import fit_segment
    from engine.errors import GeometryError

    a = Pose(0, 0, 2.4386193298129744, -1.6447834294960537)
    b = Pose(-0.750890588329433, -0.4233384859848448, 0.5411271754406379, 0.324543013039607)
    with pytest.raises(GeometryError):
        fit_segment(a, b, evolve=False)
    seg = fit_segment(a, b)
    end = seg.end
    assert math.hypot(end.x - b.x, end.y - b.y) < 1e-9
    assert abs(math.remainder(end.heading - b.heading, 2 * math.pi)) < 1e-9
    assert seg.kappa(np.array([1.0]))[0] == pytest.approx(b.kappa)
    # deterministic, and the global numpy state is left as it was
    np.random.seed(5)  # noqa: NPY002
    before = np.random.get_state()[1].copy()  # noqa: NPY002
    again = evolve_segment(a, b, turn=math.remainder(b.heading - a.heading, 2 * math.pi))
    assert again == seg
    assert np.array_equal(np.random.get_state()[1], before)  # noqa: NPY002


def test_the_evolutionary_fit_agrees_with_newton_on_a_standard_segment():
    from engine.curves.dynamics import Pose
    from engine.curves.evolved_fit import evolve_segment
    from engine.curves.fit import fit_segment

    a, b = Pose(0, 0, math.pi / 4, 0.0), Pose(0.25, 0.75, 3 * math.pi / 4, 2.5)
    newton = fit_segment(a, b, evolve=False)
    cma = evolve_segment(a, b, turn=newton.turn)
    assert cma.length == pytest.approx(newton.length, abs=1e-9)
    assert cma.b == pytest.approx(newton.b, abs=1e-6)
