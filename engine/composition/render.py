"""A composition as SVG (canonical) and PNG: filled, or pen-plotter line art.

**filled** (default) — the seed's two-pass rule by painter's order: every piece
(see :mod:`.pieces`) *below* at its crossing, and every piece of a strand that
crosses nothing, is drawn first; then every piece *above*, each preceded by
its halo in the background colour, which clears a gap ``gap`` wide around it
over whatever was drawn below. A band piece is its outline band in ``ink``
under its fill band in the strand's colour; a form piece is a fill inside its
exterior outline, its interior lines, then its exterior lines.

**lines** — strokes only (``<path fill="none">``; no fills, no clip paths, no
background), ready for a pen plotter (vpype reads it): every line of a strand
is cut where it lies inside the halo of the piece that passes over it at any
of its below crossings — "a below line is occluded from where it meets an
above exterior line until the next exterior line" — computed as line–polygon
differences (shapely). Cut lines of one source line are merged again.

One document: a ``viewBox`` on the union of the pieces' outlines plus
``margin``, cell units, y flipped at output; written in
:data:`engine.svg_writer.COMPOSITION` (fixed decimals), lines and regions thinned
by Douglas–Peucker (:mod:`engine.render.thin`), so the same genotype gives the
same bytes.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import shapely
from shapely.geometry import LineString, MultiLineString, Polygon
from shapely.geometry.base import BaseGeometry

from engine.adapters import from_schemas
from engine.errors import CelticError
from engine.render import render_png
from engine.render.style import ArtifactStyle, DepthStyle
from engine.render.thin import simplify_line, simplify_region
from engine.svg_writer import COMPOSITION, DECIMALS, document, empty_tag, end_tag, start_tag
from schemas.composition import CompositionGenotype

from .build import Composition, build_composition
from .hand import hand_drawn
from .order import PaintOrder, over_pieces, paint_order
from .pieces import PIECE_OVERLAP, Line, PieceGeometry, half_width, strand_halos, strand_pieces

__all__ = [
    "DECIMALS",
    "PX_PER_CELL",
    "cut_lines",
    "plotter_strokes",
    "render_composition_png",
    "render_composition_svg",
]

#: Pixel size of one cell (the ``width`` / ``height`` attributes).
PX_PER_CELL = 48

def _line_d(xy: np.ndarray, closed: bool) -> str:
    return COMPOSITION.d(simplify_line(xy, closed), closed)


def _region_d(geom: BaseGeometry) -> str:
    """The ``d`` of a (multi)polygon: every ring closed (draw with evenodd)."""
    rings = []
    for poly in getattr(geom, "geoms", [geom]):
        if poly.is_empty or not isinstance(poly, Polygon):
            continue
        poly = simplify_region(poly)
        if poly.is_empty or not isinstance(poly, Polygon):
            continue
        for ring in (poly.exterior, *poly.interiors):
            rings.append(COMPOSITION.d(np.asarray(ring.coords)[:-1], closed=True))
    return " ".join(rings)


def _bounds(pieces: Sequence[Sequence[PieceGeometry]], margin: float) -> tuple[float, ...]:
    boxes = [p.outline.bounds for row in pieces for p in row if not p.outline.is_empty]
    for row in pieces:
        for p in row:
            for ln in p.lines:
                lo, hi = ln.xy.min(axis=0), ln.xy.max(axis=0)
                boxes.append((lo[0], lo[1], hi[0], hi[1]))
    if not boxes:
        raise CelticError("the composition draws nothing")
    b = np.array(boxes)
    x0, y0 = b[:, 0].min() - margin, b[:, 1].min() - margin
    x1, y1 = b[:, 2].max() + margin, b[:, 3].max() + margin
    return float(x0), float(-y1), float(x1 - x0), float(y1 - y0)


def _piece_paths(comp: Composition, piece: PieceGeometry) -> list[str]:
    st = comp.genotype.style
    strand = comp.strands[piece.strand]
    tag = {"data-element": str(strand.element), "data-strand": str(piece.strand)}
    out = []
    if strand.kind == "band":
        d_out, d_fill = _region_d(piece.outline), _region_d(piece.fill)
        if d_out:
            out.append(empty_tag("path", {"class": f"band outline {piece.state}", **tag,
                                          "fill": st.ink, "fill-rule": "evenodd", "d": d_out}))
        if d_fill:
            out.append(empty_tag("path", {"class": f"band fill {piece.state}", **tag,
                                          "fill": strand.colour, "fill-rule": "evenodd",
                                          "d": d_fill}))
        return out
    d_fill = _region_d(piece.fill)
    if d_fill:
        out.append(empty_tag("path", {"class": f"form fill {piece.state}", **tag,
                                      "fill": strand.colour, "fill-rule": "evenodd",
                                      "d": d_fill}))
    stroked = {"fill": "none", "stroke": st.ink, "stroke-linecap": "round",
               "stroke-linejoin": "round"}
    for ln in piece.lines:
        if ln.exterior:
            continue
        if ln.pupil:
            out.append(empty_tag("path", {"class": "form pupil", **tag, "fill": st.ink,
                                          "d": _line_d(ln.xy, True)}))
        else:
            out.append(empty_tag("path", {
                "class": "form interior", **tag, **stroked,
                "stroke-width": COMPOSITION.number(st.interior_width),
                "d": _line_d(ln.xy, ln.closed)}))
    for ln in piece.lines:
        if ln.exterior:
            out.append(empty_tag("path", {
                "class": "form exterior", **tag, **stroked,
                "stroke-width": COMPOSITION.number(st.outline_width),
                "d": _line_d(ln.xy, ln.closed)}))
    return out


def _filled(comp: Composition, pieces: Sequence[Sequence[PieceGeometry]]) -> str:
    st = comp.genotype.style
    view = _bounds(pieces, st.margin)
    order = paint_order(comp, pieces)
    covers = {e.over for e in order.edges}
    out = COMPOSITION.root(view, PX_PER_CELL)
    out.append(COMPOSITION.background(view, st.background))
    out.append(start_tag("g", {"class": "pass below"}))
    below = True
    for pid in order.order:
        p = pieces[pid[0]][pid[1]]
        haloed = p.state == "above" or pid in covers
        if haloed and below:
            out.append(end_tag("g"))
            out.append(start_tag("g", {"class": "pass above"}))
            below = False
        if haloed:
            d = _region_d(p.halo)
            if d:
                out.append(empty_tag("path", {"class": "halo", "fill": st.background,
                                              "fill-rule": "evenodd", "d": d}))
        out.extend(_piece_paths(comp, p))
    if below:
        out.append(end_tag("g"))
        out.append(start_tag("g", {"class": "pass above"}))
    out.append(end_tag("g"))
    out.append(end_tag("svg"))
    return document(out)


def _mask_interval(comp: Composition, pieces: Sequence[Sequence[PieceGeometry]],
                   over: tuple[int, int], reach: float) -> tuple[float, float]:
    """σ interval of the over-strand that hides a strand passing under it at ``over``.

    The over-piece's own interval, widened by ``reach`` (how far the under-strand
    extends) where the over-piece is short, but never within ``reach`` of the
    over-strand's neighbouring crossings (where other strands may pass over it);
    not widened when the strand passes under itself.
    """
    oj, ok = over
    piece = pieces[oj][ok]
    cs = comp.crossing_s(oj)
    curve = comp.strands[oj].curve
    length = curve.length
    if ok > 0:
        prev = cs[ok - 1]
    else:
        prev = cs[-1] - length if curve.closed else -np.inf
    if ok < cs.size - 1:
        nxt = cs[ok + 1]
    else:
        nxt = cs[0] + length if curve.closed else np.inf
    if piece.a > cs[ok]:  # an unrolled first piece of a closed strand
        prev, nxt = prev + length, nxt + length
    lo = min(piece.a, max(piece.a - reach, prev + reach))
    hi = max(piece.b, min(piece.b + reach, nxt - reach))
    if not curve.closed:
        lo, hi = max(lo, 0.0), min(hi, length)
    return float(lo), float(hi)


def cut_lines(comp: Composition, pieces: Sequence[Sequence[PieceGeometry]], *,
              outline_width: float, gap: float, order: PaintOrder | None = None,
              ) -> list[list[tuple[int, Line, BaseGeometry]]]:
    """Per strand: every line of every piece and what is left of it once hidden parts are cut.

    A strand's lines are cut by the halo of the over-strand at each of its below
    crossings (over the over-piece's interval, widened where it is short: see
    :func:`_mask_interval`), except a piece's lines by its own halo (a strand
    passing over itself) and the lines of a piece the paint order puts over
    that over-piece. A piece under others where outlines overlap without a
    crossing (:mod:`.order`) is cut by their halos too, consecutive
    over-pieces of one strand taken as one stretch so no sliver is left
    between them.

    Returns:
        Per strand, ``(piece index, line, visible)`` with ``line`` the piece's
        part of a source line and ``visible`` a (multi)line string.
    """
    over = over_pieces(comp)
    if order is None:
        order = paint_order(comp, pieces)
    makers: dict[int, Callable[[float, float], BaseGeometry]] = {}
    made: dict[tuple[int, float, float], BaseGeometry] = {}

    def halo(j: int, a: float, b: float) -> BaseGeometry:
        """Strand ``j``'s halo over ``[a, b]``: each strand's band inflated (or outline
        chained) once, each interval's halo made once, however many lines it cuts."""
        if (j, a, b) not in made:
            if j not in makers:
                makers[j] = strand_halos(comp.strands[j], outline_width=outline_width, gap=gap)
            made[(j, a, b)] = makers[j](a, b)
        return made[(j, a, b)]

    out = []
    for si, row in enumerate(pieces):
        reach = half_width(comp.strands[si]) + outline_width + gap
        masks = []
        for (s, _), (oj, ok) in over.items():
            if s != si:
                continue
            # A strand passing under itself: its own neighbouring pieces lie beyond
            # the over-piece's ends, so the mask must not reach past them.
            lo, hi = _mask_interval(comp, pieces, (oj, ok), 0.0 if oj == si else reach)
            masks.append(((oj, ok), halo(oj, lo, hi)))
        kept = []
        for pi, piece in enumerate(row):
            me = (si, pi)
            cut = [m for owner, m in masks
                   if owner != me and not order.is_over(me, owner) and not m.is_empty]
            cut.extend(_overlap_masks(pieces, order, me, halo))
            mask = shapely.union_all(cut) if cut else None
            for ln in piece.lines:
                xy = np.vstack([ln.xy, ln.xy[:1]]) if ln.closed else ln.xy
                if len(xy) < 2:
                    continue
                geom: BaseGeometry = LineString(xy)
                if mask is not None and geom.intersects(mask):
                    geom = geom.difference(mask)
                kept.append((pi, ln, geom))
        out.append(kept)
    return out


def _overlap_masks(pieces: Sequence[Sequence[PieceGeometry]], order: PaintOrder,
                   me: tuple[int, int], halo: Callable[[int, float, float], BaseGeometry]
                   ) -> list[BaseGeometry]:
    """Halos of the pieces over ``me`` by an overlap edge, one per stretch of a strand."""
    by_strand: dict[int, list[int]] = {}
    for e in order.edges:
        if e.under == me and e.reason != "crossing":
            by_strand.setdefault(e.over[0], []).append(e.over[1])
    out = []
    for j in sorted(by_strand):
        ks = sorted(set(by_strand[j]))
        runs = [[ks[0]]]
        for k in ks[1:]:
            if k == runs[-1][-1] + 1:
                runs[-1].append(k)
            else:
                runs.append([k])
        for run in runs:
            mask = halo(j, pieces[j][run[0]].a, pieces[j][run[-1]].b)
            if not mask.is_empty:
                out.append(mask)
    return out


def _strings(geom: BaseGeometry) -> list[np.ndarray]:
    if geom.is_empty:
        return []
    if geom.geom_type == "LineString":
        return [np.asarray(geom.coords)]
    return [a for g in getattr(geom, "geoms", []) for a in _strings(g)]


def plotter_strokes(comp: Composition, pieces: Sequence[Sequence[PieceGeometry]]
                    ) -> list[tuple[int, Line, np.ndarray]]:
    """The pen strokes of the line art: ``(strand, source line, points)`` in drawing order.

    The visible parts of each source line (:func:`cut_lines`) merged end to end;
    a stroke shorter than it is wide — what a halo leaves of a line's end, a
    pen-down dot on a plotter — is dropped.
    """
    st = comp.genotype.style
    out = []
    cuts = cut_lines(comp, pieces, outline_width=st.outline_width, gap=st.gap)
    for si, kept in enumerate(cuts):
        by_key: dict[int, tuple[Line, list[np.ndarray]]] = {}
        for _, ln, geom in kept:
            by_key.setdefault(ln.key, (ln, []))[1].extend(_strings(geom))
        for key in sorted(by_key):
            ln, parts = by_key[key]
            if not parts:
                continue
            merged = shapely.line_merge(MultiLineString(parts)) if len(parts) > 1 \
                else LineString(parts[0])
            width = st.outline_width if ln.exterior else st.interior_width
            for arr in _strings(merged):
                if len(arr) == 3 and np.allclose(arr[0], arr[-1]):
                    arr = arr[:2]  # there and back along one segment: the segment
                if float(np.hypot(*np.diff(arr, axis=0).T).sum()) >= width:
                    out.append((si, ln, arr))
    return out


def _lines(comp: Composition, pieces: Sequence[Sequence[PieceGeometry]]) -> str:
    st = comp.genotype.style
    view = _bounds(pieces, st.margin)
    out = COMPOSITION.root(view, PX_PER_CELL)
    out.append(start_tag("g", {"class": "lines", "fill": "none", "stroke": st.ink,
                               "stroke-linecap": "round", "stroke-linejoin": "round"}))
    for si, ln, arr in plotter_strokes(comp, pieces):
        strand = comp.strands[si]
        width = st.outline_width if ln.exterior else st.interior_width
        cls = "exterior" if ln.exterior else "interior"
        closed = len(arr) > 3 and np.allclose(arr[0], arr[-1])
        d = _line_d(arr[:-1] if closed else arr, closed)
        out.append(empty_tag("path", {"class": f"{strand.kind} {cls}",
                                      "data-element": str(strand.element),
                                      "data-strand": str(si),
                                      "stroke-width": COMPOSITION.number(width), "d": d}))
    out.append(end_tag("g"))
    out.append(end_tag("svg"))
    return document(out)


def render_composition_svg(genotype: Mapping[str, Any] | CompositionGenotype | Composition,
                           *, artifacts: ArtifactStyle | None = None,
                           depth: DepthStyle | None = None) -> str:
    """The canonical phenotype of a composition: one SVG document.

    ``artifacts`` / ``depth``: hand-drawn noise and depth cue on every strand
    (:mod:`.hand`); by default what the composition style asks for, if anything.

    Raises:
        CompositionConflict: when the crossings have no alternating solution.
        CelticError: on an element that cannot be built or an unresolved reference.
    """
    comp = genotype if isinstance(genotype, Composition) else build_composition(genotype)
    st = comp.genotype.style
    if artifacts is None and depth is None:
        artifacts = from_schemas.artifact_style(st.artifacts)
        depth = from_schemas.depth_style(st.depth)
    comp = hand_drawn(comp, outline_width=st.outline_width, gap=st.gap, artifacts=artifacts,
                      depth=depth)
    if st.output == "lines":
        return _lines(comp, strand_pieces(comp, outline_width=st.outline_width, gap=st.gap))
    pieces = strand_pieces(comp, outline_width=st.outline_width, gap=st.gap,
                           overlap=PIECE_OVERLAP)
    return _filled(comp, pieces)


def render_composition_png(genotype: Mapping[str, Any] | CompositionGenotype | Composition,
                           size: int, *, artifacts: ArtifactStyle | None = None,
                           depth: DepthStyle | None = None) -> bytes:
    """The composition as a PNG ``size`` pixels on its longer side (line art on its
    background colour)."""
    comp = genotype if isinstance(genotype, Composition) else build_composition(genotype)
    svg = render_composition_svg(comp, artifacts=artifacts, depth=depth)
    st = comp.genotype.style
    # Line art draws no background of its own (a plotter's paper is the page).
    return render_png(svg, size, background=None if st.output == "filled" else st.background)
