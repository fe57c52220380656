"""The automatic eye: what a knotwork artist checks in a picture, measured on the scene.

Each check works on the polygons the SVG and the PNG both draw
(:func:`engine.render.scene.design_scene`), with shapely as an independent
geometry library, and returns the defects it found as short strings (empty: the
picture passes). The checks, per visible run (an outline polygon and the fill
polygon drawn on it):

* ``enclosed``: the fill lies inside its outline — no fill outside the outline,
  no outline standing off the fill;
* ``rim``: every point of the fill's boundary is at least ``RIM_SHARE`` of the
  outline width inside the outline's boundary, on the sides and across the cut
  ends alike (a closed outline of even weight);
* ``valid``: neither polygon crosses itself;
* ``sliver``: no polygon thinner than ``SLIVER_SHARE`` of its layer's width (a
  polygon's mean thickness is 2·area / perimeter);
* ``width``: the fill's two sides are the style's fill width apart, within
  ``WIDTH_TOLERANCE``, along the whole run and round pointed corners (plain styles;
  hand-drawn ones vary the width on purpose);
* ``gap``: outlines of different runs keep at least the style's gap between them
  (less ``GAP_TOLERANCE``), except where the runs join at a crossing's over-strand.

And per corridor — two parallel mirrors (breaks or the border) half a cell apart,
side by side, which a cord runs between — the check ``straight``: the centre
line runs parallel to the walls in the middle of the corridor (within
``STRAIGHT_OFFSET``), as a knotwork artist runs a cord along a wall.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Polygon

from engine.grid import MIRROR_H, MIRROR_V
from engine.knotwork import _render_style, _scene, build
from engine.render import run_polygons
from schemas.design import DesignGenotype

#: Share of the outline width the rim keeps everywhere.
RIM_SHARE = 0.5
#: A polygon thinner than this share of its layer's width is a sliver.
SLIVER_SHARE = 0.25
#: Relative tolerance of the fill width along a plain run.
WIDTH_TOLERANCE = 0.12
#: Largest area (cell units²) a polygon may fold over itself: about a square pixel
#: at 1024 px for a 12-cell picture; a fold of a few samples where a cut end meets
#: an edge is invisible, one that turns a band inside out is not.
FOLD_AREA = 2e-4
#: Absolute tolerance of the gap (cell units).
GAP_TOLERANCE = 0.01
#: Largest distance (cells) of a cord running along a corridor from the corridor's
#: middle: about a pixel at 1024 px for a 12-cell picture. A cord that snakes
#: between the walls' apexes is 0.25 − h off (0.04 at cord width 0.3); cords wider
#: than about 0.35 need a little curvature where a corner turns into a corridor,
#: which bends it by up to 0.01 at cord width 0.42.
STRAIGHT_OFFSET = 0.012


def picture_defects(design: DesignGenotype) -> list[str]:
    """The defects the eye sees in the design's picture."""
    style = _render_style(design)
    knot = build(design)
    scene = _scene(design, knot)
    ow, w, gap = style.outline_width, style.cord_width, style.gap
    defects: list[str] = []
    outlines: list[tuple[str, Polygon]] = []
    for group in scene.groups:
        items = [i for i in group.items if hasattr(i, "first_ring")]
        pairs = [(items[n], items[n + 1]) for n in range(0, len(items) - 1, 2)
                 if items[n].css_class.startswith("outline")
                 and items[n + 1].css_class.startswith("band")]
        for n, (o, f) in enumerate(pairs):
            where = f"{group.id} run {n}"
            outer = _polygon(scene, o)
            inner = _polygon(scene, f)
            for name, poly, layer_width in (("outline", outer, w + ow), ("fill", inner, w - ow)):
                if not poly.is_valid:
                    fold = _fold_area(poly)
                    if fold > FOLD_AREA:
                        defects.append(f"valid: {where} {name} folds over {fold:.5f}")
                    poly = poly.buffer(0)
                thickness = 2 * poly.area / max(poly.length, 1e-12)
                # A run at least as long as it is wide is thicker than a quarter width.
                if thickness < SLIVER_SHARE * layer_width / 2:
                    defects.append(f"sliver: {where} {name} is {thickness:.4f} thick")
            outer_v, inner_v = outer.buffer(0), inner.buffer(0)
            outside = inner_v.difference(outer_v).area
            if outside > 1e-5:
                defects.append(f"enclosed: {where} has {outside:.5f} of fill outside its outline")
            if ow > 0 and not o.evenodd:
                rim = _min_rim(scene, f, outer_v)
                if rim < RIM_SHARE * ow:
                    defects.append(f"rim: {where} keeps only {rim:.4f} of outline "
                                   f"(width {ow})")
            outlines.append((where, outer_v))
    # Hand-drawn noise moves a band's edges on purpose: by up to the width variation
    # and twice the line's jitter between two bands, typically; they must not touch.
    noise = (style.artifacts.amplitude + 2 * style.artifacts.jitter
             if style.artifacts is not None else 0.0)
    defects += _gap_defects(outlines, max(gap - noise, 0.0) if noise else gap,
                            touch=noise > 0)
    defects += _corridor_defects(knot)
    if style.artifacts is None and style.depth is None and w > ow:
        cords = knot.render_inputs()
        defects += _width_defects(run_polygons(cords, style), cords, w - ow)
    return defects


def _width_defects(per_cord, cords, width: float) -> list[str]:
    """Fills whose two sides are not ``width`` apart.

    Each side's points (away from the cut ends) are placed along the run's centre
    line (their nearest centre point, looked for near the same share of the run,
    so a pass of the run over itself does not capture them); each point's
    distance to the other side's points at about the same place along the centre
    (within a quarter width) is its width there. Pairing by centre position, not
    by share of each side, keeps the two sides of a tight loop facing each other
    although the outer side is far longer. A constant-width band gives ``width``
    from both sides; round a pointed corner only the outer point is farther (from
    the inner corner), so the width at a place is the smaller of the two sides'
    distances there (a run with two corners turning opposite ways has an outer
    point on each side), and both sides' smallest distances are held too (no
    pinch)."""
    defects = []
    for i, polygons in enumerate(per_cord):
        fills = [p for p in polygons if p.layer == "band" and p.state != "loop"]
        for n, poly in enumerate(fills):
            left, right = poly.parts[0], poly.parts[2][::-1]  # both from start to stop
            centre = _run_centre(cords[i].curve, poly.run.inner)
            if centre is None or len(left) < 2 or len(right) < 2:
                continue
            s_left, s_right = _along(left, centre), _along(right, centre)
            at_lr, d_lr = _facing_distances(left, s_left, right, s_right, width)
            at_rl, d_rl = _facing_distances(right, s_right, left, s_left, width)
            if d_lr.size == 0 or d_rl.size == 0:
                continue
            widest = max(_smaller_facing(at_lr, d_lr, at_rl, d_rl).max(),
                         _smaller_facing(at_rl, d_rl, at_lr, d_lr).max())
            narrowest = min(d_lr.min(), d_rl.min())
            if widest > (1 + WIDTH_TOLERANCE) * width or narrowest < (1 - WIDTH_TOLERANCE) * width:
                defects.append(f"width: cord-{i} run {n} fill is {narrowest:.4f}–{widest:.4f} "
                               f"wide, not {width:.4f}")
    return defects


def _run_centre(curve, span) -> tuple[np.ndarray, np.ndarray] | None:
    """(s, xy) of the centre line over a run's span, densely sampled."""
    a = min(span.left[0], span.right[0])
    b = max(span.left[1], span.right[1])
    if curve.closed and b < a:
        b += curve.length
    if b - a <= 1e-9:
        return None
    s = np.linspace(a, b, max(8, int((b - a) / 0.005)))
    sm = np.mod(s, curve.length) if curve.closed else s
    period = curve.length if curve.closed else None
    xy = np.stack([np.interp(sm, curve.s, curve.xy[:, k], period=period) for k in (0, 1)], axis=1)
    return s, xy


def _along(edge: np.ndarray, centre: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """Arc length of the centre point nearest each edge point, looked for within a
    third of the run around the point's share of its edge."""
    s, xy = centre
    share = _share(edge)
    k = len(s)
    out = np.empty(len(edge))
    for j, (p, t) in enumerate(zip(edge, share, strict=True)):
        lo = max(0, int((t - 1 / 3) * k))
        hi = min(k, int((t + 1 / 3) * k) + 1)
        d = np.hypot(*(xy[lo:hi] - p).T)
        out[j] = s[lo + int(np.argmin(d))]
    return out


def _facing_distances(side: np.ndarray, s_side: np.ndarray, other: np.ndarray,
                      s_other: np.ndarray, margin: float) -> tuple[np.ndarray, np.ndarray]:
    """Distance from each point of ``side`` (away from the run's ends) to the
    stretch of ``other`` beside the same place on the centre line.

    Returns:
        ``(place, distance)``: the points' places on the centre line, their distances.
    """
    s0, s1 = min(s_side[0], s_other[0]), max(s_side[-1], s_other[-1])
    keep = (s_side > s0 + margin) & (s_side < s1 - margin)
    at, out = [], []
    for p, s in zip(side[keep], s_side[keep], strict=True):
        window = np.flatnonzero(np.abs(s_other - s) <= margin / 4)
        if window.size == 0:
            continue
        lo, hi = max(0, window[0] - 1), min(len(other), window[-1] + 2)
        at.append(s)
        out.append(shapely.distance(shapely.LineString(other[lo:hi]), shapely.Point(p)))
    return np.array(at), np.array(out)


def _smaller_facing(at: np.ndarray, d: np.ndarray, other_at: np.ndarray,
                    other_d: np.ndarray) -> np.ndarray:
    """At each of one side's places, the smaller of its distance and the other
    side's distance at the same place (interpolated along the centre line)."""
    order = np.argsort(other_at, kind="stable")
    return np.minimum(d, np.interp(at, other_at[order], other_d[order]))


def _share(edge: np.ndarray) -> np.ndarray:
    along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(edge, axis=0), axis=1))])
    return along / max(along[-1], 1e-12)


def _corridors(kinds: np.ndarray) -> list[tuple[int, float, float, float, float]]:
    """Corridors between parallel mirrors half a cell apart, side by side.

    Returns:
        ``(axis, middle, lo, hi)`` rows: the corridor runs along ``axis`` (0: x,
        1: y) from ``lo`` to ``hi``, its middle line at ``middle`` on the other axis.
    """
    out = []
    for x, y in zip(*np.nonzero((kinds == MIRROR_V) | (kinds == MIRROR_H)), strict=True):
        kind = kinds[x, y]
        for dx in (-1, 1):
            # The next site along the wall direction (y for a 'v' mirror, x for 'h').
            bx, by = (x + dx, y + 1) if kind == MIRROR_V else (x + 1, y + dx)
            if not (0 <= bx < kinds.shape[0] and 0 <= by < kinds.shape[1]):
                continue
            if kinds[bx, by] != kind:
                continue
            if kind == MIRROR_V:  # walls x = x/2 and bx/2; overlap y ∈ [y/2, by/2]
                out.append((1, (x + bx) / 4, y / 2, by / 2))
            else:
                out.append((0, (y + by) / 4, x / 2, bx / 2))
    return out


def _corridor_defects(knot) -> list[str]:
    """Centre lines that snake along a corridor instead of running straight."""
    corridors = _corridors(knot.trace.grid.site_kinds())
    if not corridors:
        return []
    defects = []
    for i, c in enumerate(knot.curves):
        xy, kappa = c.curve.xy, c.curve.kappa
        for axis, middle, lo, hi in corridors:
            across = 1 - axis
            inside = ((xy[:, axis] > lo + 0.01) & (xy[:, axis] < hi - 0.01)
                      & (np.abs(xy[:, across] - middle) < 0.25))
            if not inside.any():
                continue
            off = float(np.max(np.abs(xy[inside, across] - middle)))
            bend = float(np.max(np.abs(kappa[inside])))
            if off > STRAIGHT_OFFSET:
                where = f"{'xy'[axis]} {lo:g}–{hi:g}, {'yx'[axis]} = {middle:g}"
                defects.append(f"straight: cord-{i} snakes along the corridor at {where} "
                               f"(off its middle by {off:.4f}, |κ| up to {bend:.3f})")
    return defects


def _overlaps(outlines: list[tuple[str, Polygon]]) -> list[tuple[str, str, float]]:
    """Pairs of outlines of different runs that overlap, with the overlap's area."""
    tree = shapely.STRtree([p for _, p in outlines])
    out = []
    for a, (where, poly) in enumerate(outlines):
        for b in tree.query(poly, predicate="intersects"):
            if b > a:
                out.append((where, outlines[b][0], poly.intersection(outlines[b][1]).area))
    return out


def _polygon(scene, item) -> Polygon:
    rings = [scene.ring(k) for k in range(item.first_ring, item.first_ring + item.ring_count)]
    rings = [r for r in rings if len(r) >= 3] or [np.zeros((3, 2))]  # a ring of < 3: empty
    if len(rings) == 1:
        return Polygon(rings[0])
    # An annulus: the larger ring is the shell.
    rings.sort(key=lambda r: -abs(Polygon(r).area))
    return Polygon(rings[0], rings[1:])


def _fold_area(poly: Polygon) -> float:
    """Area of the pieces of a self-crossing polygon besides its largest: what the
    fold adds or takes away from the shape a painter fills."""
    parts = shapely.get_parts(shapely.make_valid(poly))
    areas = sorted((p.area for p in parts if p.geom_type == "Polygon"), reverse=True)
    return float(sum(areas[1:]))


def _min_rim(scene, fill, outer: Polygon) -> float:
    """Smallest distance from the fill's boundary to the outline's boundary."""
    boundary = outer.boundary
    best = np.inf
    for k in range(fill.first_ring, fill.first_ring + fill.ring_count):
        ring = scene.ring(k)
        pts = _densified(ring, 0.01)
        d = shapely.distance(boundary, shapely.points(pts))
        best = min(best, float(np.min(d)))
    return best


def _densified(ring: np.ndarray, step: float) -> np.ndarray:
    closed = np.vstack([ring, ring[:1]])
    seg = np.diff(closed, axis=0)
    n = np.maximum(1, np.ceil(np.linalg.norm(seg, axis=1) / step).astype(int))
    parts = [closed[i] + np.linspace(0, 1, n[i], endpoint=False)[:, None] * seg[i]
             for i in range(len(seg))]
    return np.concatenate(parts)


def _gap_defects(outlines: list[tuple[str, Polygon]], gap: float,
                 touch: bool = False) -> list[str]:
    """Outlines of different runs closer than the gap (touching ones join over a
    crossing's over-strand, where a run below ends beside the run above); with
    ``touch``, runs that overlap although the gap allowed is 0."""
    if gap <= 0 and not touch:
        return []
    if gap <= 0:
        return [f"gap: {a} and {b} overlap by {area:.5f}"
                for a, b, area in _overlaps(outlines) if area > 1e-5]
    tree = shapely.STRtree([p for _, p in outlines])
    defects = []
    for a, (where, poly) in enumerate(outlines):
        for b in tree.query(poly, predicate="dwithin", distance=gap - GAP_TOLERANCE):
            if b <= a:
                continue
            other = outlines[b][1]
            d = poly.distance(other)
            if d < gap - GAP_TOLERANCE:
                overlap = poly.intersection(other).area
                defects.append(f"gap: {where} and {outlines[b][0]} are {d:.4f} apart "
                               f"(overlap {overlap:.5f}), less than the gap {gap}")
    return defects
