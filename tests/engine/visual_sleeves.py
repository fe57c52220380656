"""The automatic eye on sleeves: what a knotwork artist checks in the lines drawn
inside the bands, measured on the scene (the strokes the SVG and the PNG both draw)
with shapely, as :mod:`tests.engine.visual_quality` measures the bands.

Each visible run is its fill polygon and the sleeve strokes drawn on it. Strokes
meeting at an end point make a *mark* (a chevron: two arms meeting at its apex);
any other stroke is a *line* (a double line's strands; a lone arm reads as a
dash). The checks:

* ``inside``: every stroke, with its round cap, lies inside its run's fill;
* ``dash``: no line stroke shorter than ``DASH_SHARE`` of the cord width (stray
  dots, dashes);
* ``offset``: lines at the offsets the sleeves draw them (plain styles; away from
  pointed tips, where the lines follow the band's straight legs);
* ``broken``: a line runs on unbroken: no two lines' ends face each other
  across less than ``BREAK_SHARE`` of the cord width;
* ``through``: on a straight piece (a run turning less than ``STRAIGHT_TURN``)
  each line runs the piece's visible length, end to end: both its ends within
  ``END_SLACK`` (past the cap) of the fill's boundary;
* ``size``: every mark of the picture has arms of one length (plain styles);
* ``spacing``: the marks of a stretch (consecutive marks pointing the same way
  along a run, less than ``STRETCH_STEP`` apart) evenly spaced, within
  ``SPACING_TOLERANCE``. Marks beside a pointed tip are left out: the band turns
  a corner there, along straight legs that the rounded centre line measuring
  the marks does not follow.
"""

from __future__ import annotations

import itertools

import numpy as np
import shapely
from scipy.spatial import cKDTree
from shapely.geometry import Polygon

from engine.elements.builtins import builtin_sleeve
from engine.knotwork import _render_style, _scene, build
from engine.render import run_polygons
from engine.render.tips import TIP_REACH
from schemas.design import DesignGenotype

#: A line stroke shorter than this share of the cord width is a dot or a dash.
DASH_SHARE = 0.5
#: Two lines' ends facing each other closer than this share of the cord width: a
#: line broken.
BREAK_SHARE = 0.5
#: How far (cells, past the stroke's cap) a line may end from its fill's boundary
#: on a straight piece: the fill's cut end, one outline width inside the rim
#: (twice that in a hand-drawn style, whose cut ends' corners wander).
END_SLACK = 0.02
#: A run turning less than this (degrees) is a straight piece.
STRAIGHT_TURN = 20.0
#: Marks of one stretch are closer than this along the cord (cells).
STRETCH_STEP = 0.6
#: Relative spread of the spacing of the marks of a stretch, and of the marks' sizes.
SPACING_TOLERANCE = 0.1
SIZE_TOLERANCE = 0.02
#: Thinning and rounding of the scene's polylines (cells).
_SCENE_TOLERANCE = 1e-3


def sleeve_defects(design: DesignGenotype) -> list[str]:
    """The defects the eye sees in the sleeves of the design's picture."""
    style = _render_style(design)
    if style.sleeves is None:
        return []
    knot = build(design)
    scene = _scene(design, knot)
    cords = knot.render_inputs()
    per_cord = run_polygons(cords, style)
    w, cap = style.cord_width, style.sleeves.interior_width / 2
    plain = not style.hand_drawn
    offsets = _line_offsets(style) * w
    defects: list[str] = []
    arms: list[tuple[str, float]] = []
    for i, group in enumerate(scene.groups):
        polys = per_cord[i]
        curve = cords[i].curve
        n_poly = -1
        for item in group.items:
            if hasattr(item, "first_ring"):
                n_poly += 1
                continue
            poly = polys[n_poly]
            fill = _polygon(scene, group.items, n_poly)
            where = f"{group.id} run {n_poly // 2 if style.outline_width > 0 else n_poly}"
            frame = Frame(curve, poly.run, cords[i].tips.s)
            found = run_defects(where, item.lines, fill, frame, w, cap, offsets, plain)
            defects += found[0]
            arms += [(where, a) for a in found[1]]
    return defects + (size_defects(arms) if plain else [])


def size_defects(arms: list[tuple[str, float]]) -> list[str]:
    """Marks of unequal size: ``(where, arm length)`` of every mark arm of a picture."""
    if not arms:
        return []
    lengths = np.array([a for _, a in arms])
    if lengths.max() <= (1 + SIZE_TOLERANCE) * lengths.min():
        return []
    small = arms[int(np.argmin(lengths))][0]
    return [f"size: mark arms {lengths.min():.4f}–{lengths.max():.4f} long "
            f"(shortest in {small})"]


def _line_offsets(style) -> np.ndarray:
    """|d| of the interior lines running through the sleeves in use, in cord widths."""
    names = {style.sleeves.straight, style.sleeves.left, style.sleeves.right}
    out = set()
    for name in names:
        for line in builtin_sleeve(name).lines:
            through = not line.closed and line.s[0] <= 1e-9 and line.s[-1] >= 1 - 1e-9
            if through and not line.exterior:
                out.add(round(abs(float(line.d[0])), 9))
    return np.array(sorted(out))


class Frame:
    """A run's centre line in document coordinates: arc length and offset of points."""

    def __init__(self, curve, run, tips: np.ndarray) -> None:
        lo = max(run.inner.left[0], run.inner.right[0])
        hi = min(run.inner.left[1], run.inner.right[1])
        if run.loop:
            lo, hi = 0.0, float(curve.length)
        s = np.arange(lo, hi, 0.002)
        self.s = s
        self.xy = curve.point_at(s) * np.array([1.0, -1.0])
        self.tree = cKDTree(self.xy)
        t = np.gradient(self.xy, axis=0)
        self.tangent = t / np.linalg.norm(t, axis=1, keepdims=True)
        theta = np.unwrap(np.arctan2(self.tangent[:, 1], self.tangent[:, 0]))
        self.turning = float(np.degrees(theta.max() - theta.min())) if s.size else 0.0
        # The pointed tips near this run, as arc lengths along it.
        length = float(curve.length)
        self.tips = np.array([t + k * length for t in np.asarray(tips).tolist()
                              for k in (-1, 0, 1, 2)
                              if lo - TIP_REACH <= t + k * length <= hi + TIP_REACH])

    def near_tip(self, s: np.ndarray) -> np.ndarray:
        """Whether each arc length is within a tip's reach."""
        if not self.tips.size:
            return np.zeros(s.shape, dtype=bool)
        return np.abs(s[:, None] - self.tips[None]).min(axis=1) < TIP_REACH

    def locate(self, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Arc length along the run and signed offset from its centre of each point."""
        _, k = self.tree.query(pts)
        rel = pts - self.xy[k]
        t = self.tangent[k]
        return self.s[k], t[:, 0] * rel[:, 1] - t[:, 1] * rel[:, 0]


def run_defects(where, strokes, fill, frame, w, cap, offsets, plain):
    """The defects of one run's strokes, and the arm lengths of its marks."""
    defects: list[str] = []
    boundary = fill.boundary
    strokes = [np.asarray(s) for s in strokes]
    marks, in_marks = _marks(strokes)
    lines = []
    for n, stroke in enumerate(strokes):
        pts = _densified(stroke, 0.005)
        inside = shapely.contains_xy(fill, pts[:, 0], pts[:, 1])
        room = shapely.distance(boundary, shapely.points(pts))
        if not inside.all() or room.min() < cap - _SCENE_TOLERANCE:
            defects.append(f"inside: {where} has a sleeve stroke "
                           f"{'outside its fill' if not inside.all() else 'on its rim'} "
                           f"({room.min() - cap:+.4f} past the cap)")
        if n not in in_marks:
            lines.append((stroke, *frame.locate(pts)))
    for stroke, s, d in lines:
        length = _length(np.asarray(stroke))
        if length < DASH_SHARE * w:
            defects.append(f"dash: {where} has a line stroke {length:.4f} long")
        away = ~frame.near_tip(s)
        if plain and offsets.size and away.any():
            off = float(np.median(np.abs(d[away])))
            if np.abs(offsets - off).min() > 0.05 * w:
                defects.append(f"offset: {where} has a line {off:.4f} from the centre, "
                               f"not at any of {np.round(offsets, 4).tolist()}")
    # A line interrupted: two lines' ends facing each other across a small space.
    ends = [(stroke[e], _outward(stroke, e)) for stroke, _, _ in lines for e in (0, -1)]
    for (p, u), (q, v) in itertools.combinations(ends, 2):
        space = float(np.hypot(*(q - p)))
        if 0 < space < BREAK_SHARE * w and float(u @ v) < -0.8 and float((q - p) @ u) > 0:
            defects.append(f"broken: {where} has a line broken for {space:.4f}")
    if frame.turning < STRAIGHT_TURN and lines:
        for stroke, _, _ in lines:
            ends = shapely.points(np.asarray(stroke)[[0, -1]])
            far = float(np.max(shapely.distance(boundary, ends))) - cap
            if far > (END_SLACK if plain else 2 * END_SLACK):
                defects.append(f"through: {where} is straight but a line ends {far:.4f} "
                               f"short of its fill")
    arms = [a for m in marks for a in m[2]]
    if marks:
        # A mark's place: the middle of its apex and its arms' ends (a V drawn rigid
        # round a point of the cord has that point there, however the cord bends).
        apex, far = np.array([m[0] for m in marks]), np.array([m[1] for m in marks])
        s_mark, _ = frame.locate((apex + far) / 2)
        s_apex, _ = frame.locate(apex)
        away = ~frame.near_tip(s_mark)
        s_mark, s_apex = s_mark[away], s_apex[away]
        ahead = np.sign(s_apex - s_mark)
        order = np.argsort(s_mark)
        s_mark, ahead = s_mark[order], ahead[order]
        stretch = [0]
        for n in range(1, len(order) + 1):
            if (n < len(order) and ahead[n] == ahead[stretch[-1]]
                    and s_mark[n] - s_mark[n - 1] < STRETCH_STEP):
                stretch.append(n)
                continue
            steps = np.diff(s_mark[stretch])
            if steps.size > 1 and steps.max() > (1 + SPACING_TOLERANCE) * steps.min():
                defects.append(f"spacing: {where} has marks {steps.min():.4f}–"
                               f"{steps.max():.4f} apart in one stretch")
            stretch = [n]
    return defects, arms


def _outward(stroke: np.ndarray, end: int) -> np.ndarray:
    """The unit direction in which the stroke leaves through its end ``end`` (0 or −1)."""
    inner = stroke[1] if end == 0 else stroke[-2]
    v = stroke[end] - inner
    return v / max(float(np.hypot(*v)), 1e-12)


def _marks(
    strokes: list[np.ndarray],
) -> tuple[list[tuple[np.ndarray, np.ndarray, list[float]]], set[int]]:
    """Strokes sharing an end point, grouped as marks: (apex, mean of the far ends, arm
    lengths) of each; and the strokes in a mark."""
    ends = [(n, e, stroke[e]) for n, stroke in enumerate(strokes) for e in (0, -1)]
    groups: list[list[tuple[int, int]]] = []
    used: set[int] = set()
    for a, (n, e, p) in enumerate(ends):
        if n in used:
            continue
        mates = [(m, f) for m, f, q in ends[a + 1:]
                 if m != n and m not in used and np.hypot(*(q - p)) < _SCENE_TOLERANCE]
        if mates:
            groups.append([(n, e), *mates])
            used.update({n, *(m for m, _ in mates)})
    out = []
    for g in groups:
        apex = strokes[g[0][0]][g[0][1]]
        far = np.mean([strokes[n][-1 if e == 0 else 0] for n, e in g], axis=0)
        out.append((apex, far, [_length(strokes[n]) for n, _ in g]))
    return out, used


def _polygon(scene, items, n_poly: int) -> Polygon:
    fills = [i for i in items if hasattr(i, "first_ring")]
    item = fills[n_poly]
    rings = [scene.ring(k) for k in range(item.first_ring, item.first_ring + item.ring_count)]
    rings.sort(key=lambda r: -abs(Polygon(r).area))
    return Polygon(rings[0], rings[1:])


def _densified(line: np.ndarray, step: float) -> np.ndarray:
    seg = np.diff(line, axis=0)
    n = np.maximum(1, np.ceil(np.linalg.norm(seg, axis=1) / step).astype(int))
    parts = [line[i] + np.linspace(0, 1, n[i], endpoint=False)[:, None] * seg[i]
             for i in range(len(seg))]
    return np.concatenate([*parts, line[-1:]])


def _length(line: np.ndarray) -> float:
    return float(np.sum(np.linalg.norm(np.diff(line, axis=0), axis=1)))
