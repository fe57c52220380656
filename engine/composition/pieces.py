"""Pieces of a composition's strands and their geometry (seed §3, the two-pass rule).

Every strand is split halfway (in arc length σ) between its crossings; each
piece holds one crossing and takes its state. A piece's geometry:

* **outline** — the region it covers: for a band, the band between σ = a and
  σ = b (:func:`engine.render.inflate` and :meth:`Band.slice`); for a form, its
  exterior outline (the exterior lines chained into a loop, each point keeping
  its σ) clipped to ``a ≤ σ ≤ b`` — straight chords close the cut ends;
* **halo** — the outline grown by ``gap`` (plus half an outline stroke)
  sideways, cut flat across the centre line (along its normals, where the
  outline's own cut chords lie), so it never eats into the strand's own
  neighbouring pieces;
* **lines** — its line art: a band's two edges, a form's lines, clipped to
  ``[a, b]``.

A posed form's head (:func:`.ends.head_piece`) that holds no crossing is a piece of its
own, ``free``, after the last crossing's piece (the last piece: pieces of a strand stay
in order, and piece k < its crossings still holds crossing k), so the head can lie over
what it overlaps while the body it comes from is under it.

Adjacent pieces overlap by ``overlap`` in σ (no seams between their fills).
A piece's halo is cut at the interval *without* that overlap, so the
anti-aliased end of a halo always lies under its own piece's fill; a band's
fill reaches ``overlap`` further than its ink rim, so the rim's end lies under
it too. So a band's or form's fill is not crossed by pale (halo) or dark (rim)
hairlines where its pieces abut.

All of this is plain geometry in cell units, y up; :mod:`.render` draws it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from engine.curves.sampled import SampledCurve
from engine.elements.frame import curve_frame
from engine.elements.pose import outline_loops
from engine.render.inflate import Band, inflate

from .ends import head_piece
from .ring_clip import clip_ring
from .strands import Strand

if TYPE_CHECKING:  # the composition is built before its pieces (build checks outlines too)
    from .build import Composition

__all__ = [
    "PIECE_OVERLAP",
    "Line",
    "PieceGeometry",
    "clip_polyline",
    "half_width",
    "normal_slab",
    "piece_intervals",
    "strand_halo",
    "strand_halos",
    "strand_pieces",
]

#: Arc length by which adjacent filled pieces of one strand overlap (no seams).
PIECE_OVERLAP = 0.01


@dataclass(frozen=True, eq=False)
class Line:
    """A stroked line: points (m, 2), exterior or interior, closed or open."""

    xy: np.ndarray
    exterior: bool
    closed: bool = False
    name: str | None = None
    #: which line of its strand it is part of (a band's edge 0 / 1, a form's line index)
    key: int = 0

    @property
    def pupil(self) -> bool:
        return self.closed and bool(self.name) and str(self.name).startswith("pupil")


@dataclass(frozen=True, eq=False)
class PieceGeometry:
    """A piece of strand ``strand`` around its crossing ``crossing`` (−1: none).

    Attributes:
        a, b: σ interval (unrolled on a closed strand).
        state: ``"above"``, ``"below"`` or ``"free"`` (a strand that crosses nothing, or
            a head that holds no crossing).
        outline: the covered region (shapely polygon, possibly empty).
        fill: for a band, the inner fill region (the outline minus the rim); the
            outline itself for a form.
        halo: the outline grown by the gap sideways.
        lines: the line art.
    """

    strand: int
    crossing: int
    a: float
    b: float
    state: str
    outline: BaseGeometry
    fill: BaseGeometry
    halo: BaseGeometry
    lines: tuple[Line, ...]


def piece_intervals(length: float, closed: bool, crossing_s: np.ndarray,
                    overlap: float = 0.0) -> list[tuple[float, float]]:
    """σ intervals of the pieces: one per crossing, cut halfway between crossings.

    Interior boundaries are widened by ``overlap`` on both sides. A strand
    without crossings is one piece. On a closed strand the first piece starts
    before 0 (unrolled).
    """
    k = crossing_s.size
    if k == 0:
        return [(0.0, float(length))]
    if closed:
        nxt = np.append(crossing_s[1:], crossing_s[0] + length)
        mids = 0.5 * (crossing_s + nxt)  # after each crossing
        starts = np.append(mids[-1] - length, mids[:-1])
        return [(float(s) - overlap, float(e) + overlap) for s, e in zip(starts, mids, strict=True)]
    mids = 0.5 * (crossing_s[1:] + crossing_s[:-1])
    starts = np.concatenate([[0.0], mids - overlap])
    stops = np.concatenate([mids + overlap, [length]])
    return [(float(s), float(e)) for s, e in zip(starts, stops, strict=True)]


def clip_polyline(xy: np.ndarray, sig: np.ndarray, a: float, b: float,
                  closed: bool = False) -> list[tuple[np.ndarray, bool]]:
    """The parts of a polyline whose σ lies in ``[a, b]``, ends interpolated.

    Returns:
        ``(points, closed)`` per part; a closed line wholly inside stays closed.
    """
    inside = (sig >= a) & (sig <= b)
    if inside.all():
        return [(xy, closed)]
    if closed:
        xy, sig = np.vstack([xy, xy[:1]]), np.append(sig, sig[0])
    s0, s1 = sig[:-1], sig[1:]
    ds = s1 - s0
    flat = np.abs(ds) < 1e-15
    safe = np.where(flat, 1.0, ds)
    ta, tb = (a - s0) / safe, (b - s0) / safe
    lo = np.where(ds > 0, ta, tb)
    hi = np.where(ds > 0, tb, ta)
    in_flat = (s0 >= a) & (s0 <= b)
    lo = np.where(flat, np.where(in_flat, 0.0, 1.0), lo)
    hi = np.where(flat, np.where(in_flat, 1.0, 0.0), hi)
    t0, t1 = np.clip(lo, 0.0, 1.0), np.clip(hi, 0.0, 1.0)
    valid = t1 > t0
    idx = np.flatnonzero(valid)
    if idx.size == 0:
        return []
    # Runs of consecutive valid segments joined end to start.
    join = (np.diff(idx) == 1) & (t1[idx[:-1]] >= 1.0) & (t0[idx[1:]] <= 0.0)
    breaks = np.flatnonzero(~join)
    run_starts = np.concatenate([[0], breaks + 1])
    run_stops = np.concatenate([breaks, [idx.size - 1]])
    seg = np.diff(xy, axis=0)
    parts = []
    for rs, re in zip(run_starts.tolist(), run_stops.tolist(), strict=True):
        i, j = int(idx[rs]), int(idx[re])
        pts = np.vstack([xy[i] + t0[i] * seg[i], xy[i + 1: j + 1], xy[j] + t1[j] * seg[j]])
        parts.append(pts)
    if closed and len(parts) > 1 and idx[0] == 0 and idx[-1] == len(seg) - 1 \
            and t0[0] <= 0.0 and t1[-1] >= 1.0:
        parts[0] = np.vstack([parts[-1], parts[0][1:]])
        parts.pop()
    return [(p, False) for p in parts if len(p) >= 2]


def _polygon(ring: np.ndarray) -> BaseGeometry:
    if len(ring) < 3:
        return Polygon()
    poly = Polygon(ring)
    return poly if poly.is_valid else shapely.make_valid(poly).buffer(0)


def _band_ring(band: Band, a: float, b: float) -> BaseGeometry:
    left, right = band.slice(a, b)
    return _polygon(np.vstack([left, right[::-1]]))


def _band_annulus(band: Band) -> BaseGeometry:
    left, right = band.slice(0.0, band.length)
    outer, inner = _polygon(left), _polygon(right)
    if outer.area < inner.area:
        outer, inner = inner, outer
    return outer.difference(inner)


@dataclass(frozen=True)
class _Widths:
    outline: float
    gap: float


def _band_widths(strand: Strand, w: _Widths) -> tuple[float | np.ndarray, float | np.ndarray]:
    """A band's width and outline width: the style's, or per sample when drawn by hand."""
    if strand.widths is None:
        return strand.width, w.outline
    return strand.widths, (w.outline if strand.outlines is None else strand.outlines)


def _halo_band(strand: Strand, w: _Widths) -> Band:
    """The band a band strand's halos are cut from: its outline grown by the gap."""
    ws, ow = _band_widths(strand, w)
    return inflate(strand.curve, ws + ow + 2 * w.gap)


def _band_pieces(si: int, strand: Strand, intervals, states, crossings,
                 w: _Widths, cores=None, fills=None) -> list[PieceGeometry]:
    curve = strand.curve
    ws, ow = _band_widths(strand, w)
    outer = inflate(curve, ws + ow)
    inner = inflate(curve, np.maximum(ws - ow, 1e-3))
    edges = inflate(curve, ws)
    halo = _halo_band(strand, w)
    out = []
    for (a, b), (ha, hb), (fa, fb), state, k in zip(intervals, cores or intervals,
                                                    fills or intervals, states, crossings,
                                                    strict=True):
        if state == "free" and curve.closed:
            o, f, h = _band_annulus(outer), _band_annulus(inner), _band_annulus(halo)
            left, right = edges.slice(0.0, curve.length)
            lines = (Line(left, True, True, key=0), Line(right, True, True, key=1))
        else:
            # Halo ⊂ ink ⊂ fill in σ: each cut end lies under the next layer or the
            # neighbour's same colour, never where two anti-aliased edges coincide.
            o, f, h = _band_ring(outer, a, b), _band_ring(inner, fa, fb), _band_ring(halo, ha, hb)
            left, right = edges.slice(a, b)
            lines = (Line(left, True, key=0), Line(right, True, key=1))
        out.append(PieceGeometry(si, k, a, b, state, o, f, h, lines))
    return out


@dataclass(frozen=True, eq=False)
class _Rings:
    """A posed form's exterior loops ``(xy, σ)``, the σ of all their points, its half-width."""

    loops: list[tuple[np.ndarray, np.ndarray]]
    sigma: np.ndarray
    half: float


def _form_rings(strand: Strand) -> _Rings:
    assert strand.posed is not None
    loops = outline_loops(strand.posed.lines)
    sigma = np.concatenate([s for _, s in loops]) if loops else np.zeros(0)
    return _Rings(loops, sigma, half_width(strand))


def _clipped_outline(rings: _Rings, a: float, b: float) -> BaseGeometry:
    """The region of the exterior loops between σ = a and σ = b (straight chords at the cuts)."""
    polys = [_polygon(clip_ring(xy, sg, a, b)) for xy, sg in rings.loops]
    return shapely.union_all(polys) if polys else Polygon()


def _form_halo(curve: SampledCurve, rings: _Rings, ha: float, hb: float,
               w: _Widths) -> BaseGeometry | None:
    """A form's halo over the core ``[ha, hb]``; None where nothing grows (the halo is the
    outline itself)."""
    grow = w.gap + w.outline / 2
    reach = 2.0 * grow + 0.05
    near = (rings.sigma >= ha - reach) & (rings.sigma <= hb + reach)
    if not (grow > 0 and near.any()):
        return None
    # Grown from the outline a little beyond the core [ha, hb], then cut flat
    # there along the centre line's normals — the lines the outline's own cut
    # chords lie on (each point of a posed line is c(σ) + d·N(σ)). Not by the
    # σ of a grown point's nearest outline point: where the outline widens or
    # narrows (a head, a tail, a hand-drawn wavering edge) the outline's normal
    # leans and the halo's cut would lean with it, leaving a wedge of halo
    # across the neighbouring piece's fill: a pale seam.
    wide = shapely.union_all([_polygon(clip_ring(xy, sg, ha - reach, hb + reach))
                              for xy, sg in rings.loops]).buffer(grow, quad_segs=8)
    slab = normal_slab(curve, ha, hb, rings.half + grow + 0.05)
    return _areal(wide.intersection(slab))


def _form_pieces(si: int, strand: Strand, intervals, states, crossings,
                 w: _Widths, cores=None) -> list[PieceGeometry]:
    posed = strand.posed
    assert posed is not None
    rings = _form_rings(strand)
    out = []
    for (a, b), (ha, hb), state, k in zip(intervals, cores or intervals, states, crossings,
                                          strict=True):
        outline = _clipped_outline(rings, a, b)
        halo = _form_halo(strand.curve, rings, ha, hb, w)
        lines = []
        for key, ln in enumerate(posed.lines):
            for xy, closed in clip_polyline(ln.xy, ln.sigma, a, b, ln.closed):
                lines.append(Line(xy, ln.exterior, closed, ln.name, key))
        out.append(PieceGeometry(si, k, a, b, state, outline, outline,
                                 outline if halo is None else halo, tuple(lines)))
    return out


def normal_slab(curve: SampledCurve, a: float, b: float, r: float) -> BaseGeometry:
    """The points within ``r`` of the centre line on its normals at σ ∈ [a, b].

    The union of the quadrilaterals between consecutive normals, on the inside of
    a turn reaching no further than its centre of curvature; so its ends are the
    straight normals at σ = a and σ = b: the lines a posed form's outline is cut
    along (where the guide turns tighter than the form is wide, its outline folds
    and no cut is clean). At an end of an
    open curve it runs on ``r`` beyond it (nothing to cut from there: a head's snout,
    a tail's point keep their halo all round).
    """
    cs = curve.s
    tol = 1e-9 * max(1.0, curve.length)
    a, b = max(a, float(cs[0])), min(b, float(cs[-1]))
    if not b > a:
        return Polygon()
    sig = np.concatenate([[a], cs[(cs > a) & (cs < b)], [b]])
    xy, t, n = curve_frame(curve, sig)
    kap = np.interp(sig, cs, curve.kappa)
    if not curve.closed and a <= cs[0] + tol:
        xy, n, kap = np.vstack([xy[:1] - r * t[:1], xy]), np.vstack([n[:1], n]), \
            np.append(kap[:1], kap)
    if not curve.closed and b >= cs[-1] - tol:
        xy, n, kap = np.vstack([xy, xy[-1:] + r * t[-1:]]), np.vstack([n, n[-1:]]), \
            np.append(kap, kap[-1:])
    # On the inside of a turn no further than its centre of curvature: beyond it the
    # normals cross (the slab would fold over onto the curve's other σ).
    with np.errstate(divide="ignore"):
        room = np.where(np.abs(kap) > 1e-12, 1.0 / np.abs(kap), np.inf)
    reach_l = np.where(kap > 0, np.minimum(r, room), r)[:, None]
    reach_r = np.where(kap < 0, np.minimum(r, room), r)[:, None]
    left, right = xy + reach_l * n, xy - reach_r * n
    # Each side separately (centre line to one offset), so a quadrilateral that still
    # folds is on one side only (made valid).
    quads = np.concatenate([
        np.stack([xy[:-1], xy[1:], left[1:], left[:-1], xy[:-1]], axis=1),
        np.stack([xy[:-1], right[:-1], right[1:], xy[1:], xy[:-1]], axis=1),
    ])
    polys = shapely.make_valid(shapely.polygons(quads))
    return shapely.union_all(polys)


def _areal(geom: BaseGeometry) -> BaseGeometry:
    """The polygons of ``geom`` (an intersection may leave lines and points where it touches)."""
    if geom.geom_type in ("Polygon", "MultiPolygon"):
        return geom
    parts = [g for g in getattr(geom, "geoms", []) if g.geom_type in ("Polygon", "MultiPolygon")]
    return shapely.union_all(parts) if parts else Polygon()


def half_width(strand: Strand) -> float:
    """How far the strand reaches from its centre line (a band's w/2, a form's max |d|)."""
    if strand.posed is None:
        return (strand.width if strand.widths is None else float(strand.widths.max())) / 2
    return float(max(np.abs(ln.d).max() for ln in strand.posed.lines))


def strand_halos(strand: Strand, *, outline_width: float, gap: float
                 ) -> Callable[[float, float], BaseGeometry]:
    """``halo(a, b)``: the halo of ``strand`` over any σ interval ``[a, b]`` (cut flat at
    both ends). The band is inflated, or the form's outline chained, once for all intervals."""
    w = _Widths(outline_width, gap)
    if strand.kind == "band":
        band = _halo_band(strand, w)
        return lambda a, b: _band_ring(band, a, b)
    rings = _form_rings(strand)

    def halo(a: float, b: float) -> BaseGeometry:
        grown = _form_halo(strand.curve, rings, a, b, w)
        return _clipped_outline(rings, a, b) if grown is None else grown

    return halo


def strand_halo(strand: Strand, a: float, b: float, *, outline_width: float,
                gap: float) -> BaseGeometry:
    """The halo of ``strand`` over any σ interval ``[a, b]`` (cut flat at both ends)."""
    return strand_halos(strand, outline_width=outline_width, gap=gap)(a, b)


def strand_pieces(comp: Composition, *, outline_width: float, gap: float,
                  overlap: float = 0.0) -> list[list[PieceGeometry]]:
    """The pieces of every strand, in order along it."""
    w = _Widths(outline_width, gap)
    out = []
    for si, strand in enumerate(comp.strands):
        cs = comp.crossing_s(si)
        intervals = piece_intervals(strand.curve.length, strand.curve.closed, cs, overlap)
        cores = piece_intervals(strand.curve.length, strand.curve.closed, cs)
        fills = piece_intervals(strand.curve.length, strand.curve.closed, cs, 2 * overlap)
        if cs.size:
            states: Sequence[str] = ["above" if v else "below" for v in comp.states(si)]
            crossings: Sequence[int] = list(range(cs.size))
        else:
            states, crossings = ["free"], [-1]
        if strand.kind == "band":
            out.append(_band_pieces(si, strand, intervals, states, crossings, w, cores, fills))
        else:
            h = head_piece(strand, cs)
            if h is not None:
                # The head is a piece of its own, crossing nothing: its order is its own
                # where it overlaps what it does not cross (.order).
                intervals = [*intervals[:-1], (intervals[-1][0], h + overlap), (h - overlap,
                                                                               intervals[-1][1])]
                cores = [*cores[:-1], (cores[-1][0], h), (h, cores[-1][1])]
                states, crossings = [*states, "free"], [*crossings, -1]
            out.append(_form_pieces(si, strand, intervals, states, crossings, w, cores))
    return out
