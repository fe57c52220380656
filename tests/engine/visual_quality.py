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
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Polygon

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
    defects += _gap_defects(outlines, gap)
    if style.artifacts is None and style.depth is None and w > ow:
        defects += _width_defects(run_polygons(knot.render_inputs(), style), w - ow)
    return defects


def _width_defects(per_cord, width: float) -> list[str]:
    """Fills whose two sides are not ``width`` apart: from each side's points (away
    from the cut ends) to the facing stretch of the other side (within 0.3 of
    the run, so a side seen across a tight loop's hole does not count), the nearest
    distance. A constant-width band gives ``width`` from both sides; round a pointed
    corner only the outer point is farther (from the inner corner), so the side with
    the smaller largest distance is held to the width, and both sides' smallest
    distances too (no pinch)."""
    defects = []
    for i, polygons in enumerate(per_cord):
        fills = [p for p in polygons if p.layer == "band" and p.state != "loop"]
        for n, poly in enumerate(fills):
            left, right = poly.parts[0], poly.parts[2][::-1]  # both from start to stop
            d_lr = _facing_distances(left, right, width)
            d_rl = _facing_distances(right, left, width)
            if d_lr.size == 0 or d_rl.size == 0:
                continue
            widest = min(d_lr.max(), d_rl.max())
            narrowest = min(d_lr.min(), d_rl.min())
            if widest > (1 + WIDTH_TOLERANCE) * width or narrowest < (1 - WIDTH_TOLERANCE) * width:
                defects.append(f"width: cord-{i} run {n} fill is {narrowest:.4f}–{widest:.4f} "
                               f"wide, not {width:.4f}")
    return defects


def _facing_distances(side: np.ndarray, other: np.ndarray, margin: float) -> np.ndarray:
    """Distance from each point of ``side`` (away from its ends) to the stretch of
    ``other`` at about the same share of the run's length."""
    if len(side) < 2 or len(other) < 2:
        return np.zeros(0)
    t_side = _share(side)
    t_other = _share(other)
    along = t_side * _length(side)
    keep = (along > margin) & (along < _length(side) - margin)
    out = []
    for p, t in zip(side[keep], t_side[keep], strict=True):
        window = np.flatnonzero(np.abs(t_other - t) <= 0.3)
        if window.size < 2:
            continue
        lo, hi = window[0], window[-1] + 1
        out.append(shapely.distance(shapely.LineString(other[lo:hi]), shapely.Point(p)))
    return np.array(out)


def _share(edge: np.ndarray) -> np.ndarray:
    along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(edge, axis=0), axis=1))])
    return along / max(along[-1], 1e-12)


def _length(edge: np.ndarray) -> float:
    return float(np.sum(np.linalg.norm(np.diff(edge, axis=0), axis=1)))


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


def _gap_defects(outlines: list[tuple[str, Polygon]], gap: float) -> list[str]:
    """Outlines of different runs closer than the gap (touching ones join over a
    crossing's over-strand, where a run below ends beside the run above)."""
    if gap <= 0:
        return []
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
