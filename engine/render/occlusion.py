"""Occlusion cuts: where an under-cord's edges stop short of the over-cord.

For every below crossing the over-strand is found (:func:`over_strands`, one
k-d tree query for all crossings), then each offset curve of the under-cord is
cut where it comes within the clearance of the over-cord's centre line
(:func:`occlusion_cuts`): in closed form where both strands are straight over
the whole reach, by a batched search elsewhere. The cuts feed the pieces and
runs of :mod:`engine.render.pieces` and :mod:`engine.render.runs`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.spatial import cKDTree

from .inflate import Band
from .lookup import CurveIndex, index_curves, ranges
from .pieces import EDGE_SIDES, CordInput, symmetric_cuts
from .tips import TIP_REACH

__all__ = ["below_crossings", "occlusion_cuts", "over_strands", "refined_cuts"]

#: Samples of the over-cord per cord width where the cuts are searched. The
#: distance to a chord of length ℓ is off by at most ℓ²·κ/8, and the search only
#: compares distances with the clearance (≥ w/2): at w/16 and κ ≤ 2/w that is
#: below w/1000 — a thirtieth of a pixel at 1024 px on 12 cells — where w/64 cost
#: four times the points for nothing visible.
OVER_LINE_SAMPLES = 16


def over_strands(
    cords: Sequence[CordInput], width: float, index: Sequence[CurveIndex] | None = None
) -> list[list[tuple[int, float] | None]]:
    """The over-strand of every below crossing: ``(cord index, arc length)`` of it.

    The over-strand of a below crossing is the above crossing (of any cord,
    itself included) nearest to it, within ``width / 2``.

    Args:
        cords: all cords of the picture.
        width: the cord width w.
        index: :func:`engine.render.lookup.index_curves` of the cords' curves,
            if already built.

    Returns:
        Per cord, per crossing: the over-strand, or None for an above crossing
        and for a below crossing without one.
    """
    out: list[list[tuple[int, float] | None]] = [[None] * c.crossing_s.size for c in cords]
    if index is None:
        index = index_curves([c.curve for c in cords])
    over_cord = [np.full(int(np.sum(c.above)), j) for j, c in enumerate(cords)]
    over_s = [c.crossing_s[c.above] for c in cords]
    if not any(o.size for o in over_cord):
        return out
    pts = np.vstack([index[j].point_at(s).reshape(-1, 2) for j, s in enumerate(over_s)])
    cord_of, s_of = np.concatenate(over_cord), np.concatenate(over_s)
    tree = cKDTree(pts)
    for i, cord in enumerate(cords):
        below = np.flatnonzero(~cord.above)
        if below.size == 0:
            continue
        dist, idx = tree.query(index[i].point_at(cord.crossing_s[below]).reshape(-1, 2))
        near = dist <= width / 2
        row = out[i]
        for k, j, s in zip(
            below[near].tolist(), cord_of[idx[near]].tolist(), s_of[idx[near]].tolist(),
            strict=True,
        ):
            row[k] = (j, s)
    return out


def occlusion_cuts(
    cords: Sequence[CordInput],
    bands: Sequence[Band],
    clearance: float,
    width: float,
    overs: list[list[tuple[int, float] | None]] | None = None,
    index: Sequence[CurveIndex] | None = None,
    local: Sequence[np.ndarray] | None = None,
) -> list[np.ndarray]:
    """Cuts where each under-cord's edges come within ``clearance`` of the over-cord.

    The over-strand of a below crossing is found by :func:`over_strands`;
    where there is none the symmetric cut is kept.

    Where both strands are straight (κ = 0 on their samples) over the whole
    reach of the cut, the distance to the over-cord along each edge is linear
    in arc length and the cut has a closed form (:func:`_straight_cuts`, all
    such crossings at once); elsewhere each edge's distance to a dense
    sampling of the over-cord is searched (:func:`_searched_cuts`, all at once).

    Args:
        cords: all cords of the picture.
        bands: their inflated bands, same order (any half-width up to about
            ``width / 2``: each band's own edges are cut).
        clearance: distance from the over-cord's centre line at which an
            under-cord's edge may show again: ``RenderStyle.cut_half_length``.
        width: the cord width w.
        overs: the result of :func:`over_strands`, if already known.
        index: :func:`engine.render.lookup.index_curves` of the cords' curves,
            if already built.
        local: per cord, (m,) the clearance at each of its crossings, in place
            of ``clearance`` (hand-drawn widths: half the over-cord's local
            outline width plus the gap). The bands' edges then vary in width,
            so the closed form for straight strands is not used.

    Returns:
        Per cord, the (m, 2, 2) offsets of :func:`symmetric_cuts`.
    """
    cuts = _symmetric(cords, clearance, local)
    if index is None:
        index = index_curves([c.curve for c in cords])
    if overs is None:
        overs = over_strands(cords, width, index)
    rows = _known_overs(cords, overs)
    if not rows:
        return cuts
    ii, ks, js = (np.array([r[n] for r in rows], dtype=np.int64) for n in range(3))
    s_o = np.array([r[3] for r in rows])
    if local is None:
        found = _straight_cuts(ii, ks, js, s_o, cords, bands, index, clearance, width)
        done = ~np.isnan(found[:, 0, 0])
        for n in np.flatnonzero(done).tolist():
            cuts[ii[n]][ks[n]] = found[n]
        rest = np.flatnonzero(~done)
        row_clearance: float | np.ndarray = clearance
    else:
        rest = np.arange(ii.size)
        row_clearance = np.array([local[r[0]][r[1]] for r in rows], dtype=np.float64)
    if rest.size:
        found = _searched_cuts(
            ii[rest], ks[rest], js[rest], s_o[rest], cords, bands, index, row_clearance, width
        )
        for n, i, k in zip(range(rest.size), ii[rest].tolist(), ks[rest].tolist(), strict=True):
            row = found[n]
            cuts[i][k] = np.where(np.isnan(row), cuts[i][k], row)
    return cuts


def _symmetric(cords: Sequence[CordInput], clearance: float,
               local: Sequence[np.ndarray] | None) -> list[np.ndarray]:
    """Per cord, the symmetric cuts every crossing starts from: at ``clearance``, or at
    each crossing's ``local`` clearance."""
    if local is None:
        return [symmetric_cuts(c, clearance) for c in cords]
    return [
        np.repeat(np.repeat(np.asarray(c, dtype=np.float64)[:, None, None], 2, 1), 2, 2)
        for c in local
    ]


def _known_overs(cords: Sequence[CordInput], overs: list[list[tuple[int, float] | None]]
                 ) -> list[tuple[int, int, int, float]]:
    """``(cord, crossing, over-cord, its arc length)`` of every below crossing whose
    over-strand is known."""
    return [
        (i, k, o[0], o[1])
        for i, cord in enumerate(cords)
        for k, o in enumerate(overs[i])
        if o is not None and not cord.above[k]
    ]


def _reaches(clearance: float, width: float) -> tuple[float, float]:
    # Longest cut looked for along the under-strand: a 90° crossing needs
    # ``clearance``; shallower ones need more (first try a short window, cheaper).
    return 1.5 * clearance + width / 2, 2 * (clearance + width)


def _by_cord(cord_of: np.ndarray, fn, *arrays: np.ndarray, shape: tuple = ()) -> np.ndarray:
    """``fn(cord, *arrays[at])`` for each cord's rows ``at``, gathered back in row order."""
    out = None
    for c in np.unique(cord_of).tolist():
        at = cord_of == c
        value = np.asarray(fn(c, *(a[at] for a in arrays)))
        if out is None:
            out = np.empty((cord_of.size, *value.shape[1:]), dtype=value.dtype)
        out[at] = value
    return out if out is not None else np.empty((0, *shape))


def _straight_cuts(
    ii: np.ndarray,
    ks: np.ndarray,
    js: np.ndarray,
    s_o: np.ndarray,
    cords: Sequence[CordInput],
    bands: Sequence[Band],
    index: Sequence[CurveIndex],
    clearance: float,
    width: float,
) -> np.ndarray:
    """Closed-form cuts at the below crossings ``(ii, ks)`` where both strands are straight.

    On a straight over-cord (unit tangent T_o through o) the signed distance of
    an edge point x is D(x) = T_o × (x − o); on a straight edge, x(u) = e + (u −
    s_c)·T_u, so D is ``b + a·(u − s_c)`` with a = T_o × T_u, b = D(e): the edge
    reaches ``clearance`` at (clearance ± sign(a)·b)/|a| before and after s_c,
    what the search finds up to its sampling error (≈1e-5). Straight means
    κ = 0 on every sample the search would look at: the under-strand within
    the cut (and off any sharpened tip), the over-strand within the reach of
    the over-line's samples.

    Returns:
        (n, 2, 2) cut offsets, NaN where a crossing is not straight.
    """
    reach = _reaches(clearance, width)[0]
    span = reach + width
    s_c = np.array([cords[i].crossing_s[k] for i, k in zip(ii.tolist(), ks.tolist(), strict=True)])
    out = np.full((ii.size, 2, 2), np.nan)
    ok = _by_cord(js, lambda j, s: index[j].straight(s - span, s + span), s_o)
    ok &= _by_cord(ii, lambda i, s: _off_tips(cords[i], s, reach), s_c)
    n = np.flatnonzero(ok)
    if n.size == 0:
        return out
    o = _by_cord(js[n], lambda j, s: index[j].point_at(s).reshape(-1, 2), s_o[n])
    t_o = _by_cord(js[n], lambda j, s: index[j].tangent_at(s), s_o[n])
    t_u = _by_cord(ii[n], lambda i, s: index[i].tangent_at(s), s_c[n])
    a = t_o[:, 0] * t_u[:, 1] - t_o[:, 1] * t_u[:, 0]
    sign, slope = np.sign(a), np.abs(a)
    good = slope > 0.5
    result = np.empty((n.size, 2, 2))
    for side, name in enumerate(EDGE_SIDES):
        e = _by_cord(ii[n], lambda i, s, name=name: bands[i].points_at(name, s), s_c[n])
        b = t_o[:, 0] * (e[:, 1] - o[:, 1]) - t_o[:, 1] * (e[:, 0] - o[:, 0])
        with np.errstate(divide="ignore", invalid="ignore"):
            result[:, side, 0] = (clearance + sign * b) / slope
            result[:, side, 1] = (clearance - sign * b) / slope
        good &= np.abs(b) < clearance - 0.02
    good &= np.all(result < reach - 0.05, axis=(1, 2))
    # The under-strand is straight from the crossing to the farthest cut end.
    far = np.where(good, np.max(result, axis=(1, 2)), 0.0) + 0.02
    good &= _by_cord(ii[n], lambda i, s, f: index[i].straight(s - f, s + f), s_c[n], far)
    out[n[good]] = result[good]
    return out


def _off_tips(cord: CordInput, s_c: np.ndarray, reach: float) -> np.ndarray:
    """Whether each arc length is clear of the cord's sharpened tips (edges unmodified)."""
    tips = cord.tips.s
    if not len(tips):
        return np.ones(s_c.shape, dtype=bool)
    gap = np.abs(s_c[:, None] - tips[None, :])
    if cord.curve.closed:
        length = cord.curve.length
        gap = np.minimum(gap % length, length - gap % length)
    return np.all(gap > reach + TIP_REACH + 0.05, axis=1)


def _searched_cuts(
    ii: np.ndarray,
    ks: np.ndarray,
    js: np.ndarray,
    s_o: np.ndarray,
    cords: Sequence[CordInput],
    bands: Sequence[Band],
    index: Sequence[CurveIndex],
    clearance: float | np.ndarray,
    width: float,
) -> np.ndarray:
    """The cuts at the below crossings ``(ii, ks)``, searched along each edge (any strands).

    Per crossing, each edge's samples within the reach are measured against a
    dense sampling of the over-cord around ``s_o`` and the cut put where the
    distance first reaches ``clearance`` walking away from the crossing
    (:func:`_first_clear_many`); what is not found within the first reach is looked
    for within the second. All crossings are measured in one k-d tree, each
    crossing's points lifted to its own height (a third coordinate, so the
    distances within a crossing are exactly the planar ones).

    ``clearance`` is one value for all crossings or one per crossing (n,).

    Returns:
        (n, 2, 2) cut offsets, NaN where none was found (the symmetric cut stays).
    """
    s_c = np.array([cords[i].crossing_s[k] for i, k in zip(ii.tolist(), ks.tolist(), strict=True)])
    out = np.full((ii.size, 2, 2), np.nan)
    per_row = np.ndim(clearance) > 0
    widest = float(np.max(clearance)) if per_row else float(clearance)
    spacing = width / 64  # distance error ≤ spacing²/(8·clearance)
    todo = np.arange(ii.size)
    for reach in _reaches(widest, width):
        if todo.size == 0:
            break
        span = reach + width
        n_line = int(np.ceil(2 * span / spacing)) + 1
        t = np.linspace(s_o[todo] - span, s_o[todo] + span, n_line, axis=1)
        line = _by_cord(js[todo], lambda j, tt: index[j].point_at(tt), t)  # (m, n_line, 2)
        lift = 16.0 * (2 * span + widest + 1.0)  # farther than any two points of a crossing
        c_todo = np.asarray(clearance)[todo] if per_row else clearance
        height = lift * np.arange(todo.size, dtype=np.float64)
        tree = cKDTree(
            np.concatenate([line.reshape(-1, 2), np.repeat(height, n_line)[:, None]], axis=1),
            balanced_tree=False,  # faster to build; the nearest distances are the same
            compact_nodes=False,
        )
        for side, name in enumerate(EDGE_SIDES):
            u, xy, owner = _windows(ii[todo], s_c[todo], reach, bands, name)
            d, _ = tree.query(np.concatenate([xy, height[owner][:, None]], axis=1))
            for direction in (0, 1):
                missing = np.isnan(out[todo, side, direction])
                found = _first_clear_many(
                    u, d, owner, s_c[todo], c_todo, before=direction == 0, rows=todo.size
                )
                fill = missing & ~np.isnan(found)
                out[todo[fill], side, direction] = found[fill]
        todo = todo[np.any(np.isnan(out[todo]), axis=(1, 2))]
    return out


def _windows(
    ii: np.ndarray, s_c: np.ndarray, reach: float, bands: Sequence[Band], side: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every row's points of edge ``side`` with ``s_c - reach <= u <= s_c + reach``, concatenated.

    Returns:
        ``(u, xy, owner)``: arc lengths, points and the row each belongs to.
    """
    us, xys, owners = [], [], []
    for i in np.unique(ii).tolist():
        rows = np.flatnonzero(ii == i)
        band = bands[i]
        u, xy = band._periodic(side)
        a, b = s_c[rows] - reach, s_c[rows] + reach
        shift = np.floor(a / band.length) * band.length if band.closed else np.zeros_like(a)
        lo = np.searchsorted(u, a - shift, side="left")
        hi = np.searchsorted(u, b - shift, side="right")
        count = np.maximum(hi - lo, 0)
        at = ranges(lo, count)
        owner = np.repeat(rows, count)
        us.append(u[at] + np.repeat(shift, count))
        xys.append(xy[at])
        owners.append(owner)
    u, xy, owner = np.concatenate(us), np.concatenate(xys), np.concatenate(owners)
    order = np.argsort(owner, kind="stable")  # rows in order, each in arc-length order
    return u[order], xy[order], owner[order]


def _first_clear_many(
    u: np.ndarray,
    d: np.ndarray,
    owner: np.ndarray,
    s_c: np.ndarray,
    clearance: float | np.ndarray,
    before: bool,
    rows: int,
) -> np.ndarray:
    """Per row, the offset from ``s_c`` to where ``d`` first reaches ``clearance``.

    Each row's samples (grouped by ``owner``, ``u`` ascending) are walked away
    from ``s_c``, backwards when ``before``, and the crossing of ``clearance``
    interpolated between two samples; NaN where a row has fewer than two
    samples on that side, starts clear, or never gets clear.
    ``clearance`` is one value or one per row.
    """
    c = np.broadcast_to(np.asarray(clearance, dtype=np.float64), (rows,))
    side = u <= s_c[owner] if before else u >= s_c[owner]
    idx = np.flatnonzero(side)
    if before:  # walking away from s_c: each row's samples reversed
        idx = idx[np.lexsort((-u[idx], owner[idx]))]
    uu, dd, oo = u[idx], d[idx], owner[idx]
    out = np.full(rows, np.nan)
    if idx.size == 0:
        return out
    count = np.bincount(oo, minlength=rows)
    start = np.cumsum(count) - count
    position = np.arange(idx.size) - start[oo]
    clear = dd >= c[oo]
    first_clear = np.full(rows, np.iinfo(np.int64).max)
    np.minimum.at(first_clear, oo[clear], position[clear])
    has = (count >= 2) & (first_clear < count)
    has[has] &= dd[start[has]] < c[has]
    r = np.flatnonzero(has)
    q = start[r] + first_clear[r]
    f = (c[r] - dd[q - 1]) / (dd[q] - dd[q - 1])
    out[r] = np.abs(uu[q - 1] + f * (uu[q] - uu[q - 1]) - s_c[r])
    return out


def below_crossings(
    cords: Sequence[CordInput], overs: list[list[tuple[int, float] | None]]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Every below crossing with an over-strand, as arrays: ``(cord i, crossing k,
    over cord j, arc length on the over cord, arc length on the under cord)``."""
    rows = [(i, k) for i, cord in enumerate(cords) for k, o in enumerate(overs[i])
            if o is not None and not cord.above[k]]
    if not rows:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty, empty, np.zeros(0), np.zeros(0)
    ii = np.array([r[0] for r in rows])
    kk = np.array([r[1] for r in rows])
    js = np.array([overs[i][k][0] for i, k in rows])  # type: ignore[index]
    s_o = np.array([overs[i][k][1] for i, k in rows], dtype=np.float64)  # type: ignore[index]
    s_c = np.array([cords[i].crossing_s[k] for i, k in rows], dtype=np.float64)
    return ii, kk, js, s_o, s_c


#: Samples per side of a refined cut's bracket (see :func:`refined_cuts`).
_REFINE_SAMPLES = 33


def refined_cuts(
    predicted: list[np.ndarray],
    cords: Sequence[CordInput],
    bands: Sequence[Band],
    index: Sequence[CurveIndex],
    overs: list[list[tuple[int, float] | None]],
    clearance: float | Sequence[np.ndarray],
    width: float,
    bracket: float,
) -> list[np.ndarray]:
    """Cuts found near ``predicted`` ones: per edge and direction, where the edge's
    distance to the over-cord crosses ``clearance`` closest to the prediction, within
    ``bracket`` of it along the edge; the prediction stays where it does not cross.

    Used for a fill inside an outline band: predicted from the outline's cuts by the
    closed form of straight strands, then put on the fill's own gap boundary, so bends
    leave a rim of even width across the end — and where two cords run nearly parallel
    (beside a break) the distance crosses far away and the prediction keeps the fill's
    end beside the outline's, not a cell off.

    ``clearance``: one value, or per cord (m,) one per crossing.
    """
    out = [p.copy() for p in predicted]
    ii, kk, js, s_o, s_c = below_crossings(cords, overs)
    if ii.size == 0:
        return out
    if isinstance(clearance, int | float):
        c = np.full(ii.size, float(clearance))
    else:
        c = np.array([clearance[i][k] for i, k in zip(ii.tolist(), kk.tolist(), strict=True)],
                     dtype=np.float64)
    pred = np.stack([predicted[i][k] for i, k in zip(ii.tolist(), kk.tolist(), strict=True)])
    # Between straight strands (off any tip) the prediction is the exact cut: only
    # crossings on a bend are searched (on a big plain grid, almost none).
    reach = float(pred.max()) + bracket + width
    straight = _by_cord(js, lambda j, s: index[j].straight(s - reach, s + reach), s_o)
    straight &= _by_cord(ii, lambda i, s: index[i].straight(s - reach, s + reach), s_c)
    straight &= _by_cord(ii, lambda i, s: _off_tips(cords[i], s, reach), s_c)
    bent = np.flatnonzero(~straight)
    if bent.size == 0:
        return out
    ii, kk, js, s_o, s_c, c, pred = (a[bent] for a in (ii, kk, js, s_o, s_c, c, pred))
    found_at: list[tuple[int, int, np.ndarray, np.ndarray]] = []
    # The over-cord densely around each crossing (as the search samples it), each
    # crossing lifted to its own height in one k-d tree.
    span = float(pred.max()) + bracket + float(c.max()) + width
    spacing = width / OVER_LINE_SAMPLES
    n_line = int(np.ceil(2 * span / spacing)) + 1
    t = np.linspace(s_o - span, s_o + span, n_line, axis=1)
    line = _by_cord(js, lambda j, tt: index[j].point_at(tt), t)
    lift = 16.0 * (2 * span + float(c.max()) + 1.0)
    height = lift * np.arange(ii.size, dtype=np.float64)
    tree = cKDTree(np.concatenate([line.reshape(-1, 2), np.repeat(height, n_line)[:, None]], 1),
                   balanced_tree=False, compact_nodes=False)
    f = np.linspace(-1.0, 1.0, 2 * _REFINE_SAMPLES + 1)
    for side, name in enumerate(EDGE_SIDES):
        for direction, sign in ((0, -1.0), (1, 1.0)):
            offset = pred[:, side, direction][:, None] + bracket * f[None, :]  # (n, S)
            offset = np.maximum(offset, 0.0)
            u = s_c[:, None] + sign * offset
            xy = _by_cord(ii, lambda i, uu, name=name: _edge_points(bands[i], name, uu), u)
            d, _ = tree.query(np.concatenate(
                [xy.reshape(-1, 2), np.repeat(height, f.size)[:, None]], axis=1))
            g = d.reshape(ii.size, f.size) - c[:, None]
            change = np.signbit(g[:, :-1]) != np.signbit(g[:, 1:])
            # The crossing nearest the prediction (the middle of the bracket).
            mid = _REFINE_SAMPLES - 0.5
            rank = np.where(change, np.abs(np.arange(f.size - 1) - mid), np.inf)
            best = np.argmin(rank, axis=1)
            found = np.isfinite(rank[np.arange(ii.size), best])
            r = np.flatnonzero(found)
            b = best[r]
            g0, g1 = g[r, b], g[r, b + 1]
            frac = g0 / (g0 - g1)
            value = offset[r, b] + frac * (offset[r, b + 1] - offset[r, b])
            found_at.append((side, direction, r, value))
    for side, direction, r, value in found_at:
        for i in np.unique(ii[r]).tolist():
            mine = ii[r] == i
            out[i][kk[r][mine], side, direction] = value[mine]
    return out


def _edge_points(band: Band, side: str, u: np.ndarray) -> np.ndarray:
    """Points of an edge at arc lengths ``u`` of any shape, wrapped on a closed band."""
    flat = u.ravel()
    flat = np.mod(flat, band.length) if band.closed else np.clip(flat, 0.0, band.length)
    return band.points_at(side, flat).reshape(*u.shape, 2)
