"""Assemble a traced cord into a smooth guide curve from standard segments (seed §2).

Every step of a cord is one standard segment (:mod:`engine.curves.segments`)
between the anchors of its two sites: a rotation by a multiple of 90° and a
translation of a cached canonical segment. The assembly is vectorised over all
steps of all cords: anchor classes, segment keys, sample gathering and the
rigid motions are numpy array operations; only the few distinct segment types
are fitted (once per style, cached).

Samples: each segment contributes its canonical samples without its end point
(the next segment's start), so a closed curve does not repeat its first sample.
Grid cords are G2 everywhere, so their ``kinks`` are empty; the pointed style
reports its tips in :attr:`CordCurve.tips` for the renderer to sharpen.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

import engine.defaults as D
from engine.curves.anchors import anchor_classes, blocked_tips, cyclic_neighbours
from engine.curves.dynamics import Segment
from engine.curves.sampled import SampledCurve
from engine.curves.segments import (
    TIP,
    SegmentStyle,
    canonical_samples,
    canonical_segment,
)
from engine.curves.tips import Tips, tip_point
from engine.errors import GeometryError
from engine.grid import Grid
from engine.tracer import Cord, Trace

__all__ = ["CordCurve", "cord_curve", "cord_curves", "cord_segments"]

# Rotation (cos, sin) taking chain code 1 to chain code 1 + 2r.
_ROT = np.array([(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)])
_N_CLS = 7
_N_TURN = 9  # turns −4..4


@dataclass(frozen=True, eq=False)
class CordCurve:
    """The smooth guide curve of one cord.

    Attributes:
        curve: the sampled curve (closed for grid cords), spacing ≤ the requested one.
        site_s: (n,) arc length of the anchor of each site visit ``sites[k]``.
        segment_bounds: (n + 1,) arc lengths where the standard segments start
            and end: ``site_s`` followed by the total length.
        tips: the pointed tips (pointed style only), see :class:`engine.curves.tips.Tips`.
    """

    curve: SampledCurve
    site_s: np.ndarray
    segment_bounds: np.ndarray
    tips: Tips


def _rotate(v: np.ndarray, c: float, s: float) -> np.ndarray:
    """(m, 2) vectors rotated by the angle with cosine c and sine s."""
    return np.stack([c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1]], axis=1)


def _classify(
    cords: list[Cord], style: SegmentStyle, grid: Grid | None = None
) -> tuple[np.ndarray, ...]:
    """Concatenated per-step arrays of ``cords`` and the segment key of every step.

    Returns:
        ``(sizes, starts, sites, chain, ukeys, inv, cls, turns, prv)``.
    """
    sizes = np.array([c.length for c in cords], dtype=np.int64)
    sites = np.concatenate([c.sites for c in cords]).astype(np.float64) * 0.5
    chain = np.concatenate([c.chain for c in cords]).astype(np.int64)
    turns = np.concatenate([c.turns for c in cords]).astype(np.int64)
    crossing = np.concatenate([c.crossing for c in cords]).astype(bool)
    if np.any(chain % 2 == 0):
        raise GeometryError("standard segments are defined for diagonal grid steps only")
    if np.any(crossing & (turns != 0)) or np.any(~crossing & (np.abs(turns) != 2)):
        raise GeometryError("a grid cord goes straight through crossings and turns ±90° at mirrors")
    prv, nxt, starts = cyclic_neighbours(sizes)
    pointed = style.corner == "pointed"
    sites2 = np.concatenate([c.sites for c in cords]).astype(np.int64)
    no_tip = blocked_tips(grid, sites2, chain, prv) if pointed and grid is not None else None
    cls = anchor_classes(turns, crossing, prv, nxt, pointed, no_tip,
                         style.wall_end_curvature is not None)
    # Segment type of every step: (turn, class) at both of its sites.
    key = (((turns + 4) * _N_CLS + cls) * _N_TURN + turns[nxt] + 4) * _N_CLS + cls[nxt]
    ukeys, inv = np.unique(key, return_inverse=True)
    return sizes, starts, sites, chain, ukeys, inv, cls, turns, prv


def _decode(k: int) -> tuple[int, int, int, int]:
    rest, c1 = divmod(k, _N_CLS)
    rest, t1 = divmod(rest, _N_TURN)
    t0, c0 = divmod(rest, _N_CLS)
    return t0 - 4, c0, t1 - 4, c1


def _assemble(
    cords: list[Cord], style: SegmentStyle, spacing: float, grid: Grid | None
) -> list[CordCurve]:
    if not spacing > 0.0:
        raise GeometryError(f"sample spacing must be positive, got {spacing}")
    if not cords:
        return []
    sizes, starts, sites, chain, ukeys, inv, cls, turns, prv = _classify(cords, style, grid)
    tables = [canonical_samples(*_decode(k), style, float(spacing)) for k in ukeys.tolist()]
    m_u = np.array([t.m for t in tables], dtype=np.int64)
    len_u = np.array([t.segment.length for t in tables])
    base_u = np.concatenate([[0], np.cumsum(m_u + 1)[:-1]])
    tab_s = np.concatenate([t.s for t in tables])
    tab_xy = np.concatenate([t.xy for t in tables])
    tab_t = np.concatenate([t.tangent for t in tables])
    tab_k = np.concatenate([t.kappa for t in tables])

    # Arc length at each segment start, summed within each cord (not globally, so
    # that long traces keep full precision and every cord starts at exactly 0).
    seg_len = len_u[inv]
    seg_s0 = np.empty_like(seg_len)
    cord_len = np.empty(len(cords))
    for c, (i0, m) in enumerate(zip(starts.tolist(), sizes.tolist(), strict=True)):
        cum = np.cumsum(seg_len[i0 : i0 + m])
        seg_s0[i0] = 0.0
        seg_s0[i0 + 1 : i0 + m] = cum[:-1]
        cord_len[c] = cum[-1]

    # Gather the samples of every segment.
    count = m_u[inv]
    total = int(count.sum())
    seg_first = np.concatenate([[0], np.cumsum(count)[:-1]])
    seg_of = np.repeat(np.arange(count.shape[0]), count)
    # The canonical tables in the four rotations (tiny), so that each sample is
    # one gather: table row = rotation * rows + canonical row.
    rows = tab_s.shape[0]
    rot_xy = np.concatenate([_rotate(tab_xy, c, sn) for c, sn in _ROT])
    rot_t = np.concatenate([_rotate(tab_t, c, sn) for c, sn in _ROT])
    seg_row = base_u[inv] - seg_first + ((chain - 1) // 2 % 4) * rows
    ti = np.arange(total, dtype=np.int64) + seg_row[seg_of]
    xy = rot_xy[ti]
    xy += sites[seg_of]
    tangent = rot_t[ti]
    ti -= ((chain - 1) // 2 % 4)[seg_of] * rows
    kappa = tab_k[ti]
    s = tab_s[ti] + seg_s0[seg_of]

    # Per cord views.
    sample_start = seg_first[starts]
    sample_stop = np.append(sample_start[1:], total)
    # Pointed tips: the mirror's normal towards the cord is sign(turn) times the
    # left normal of the mirror line's direction, the bisector of the turn.
    is_tip = cls == TIP
    psi = chain[prv] * (math.pi / 4) + turns * (math.pi / 8)
    normal = np.sign(turns)[:, None] * np.stack([-np.sin(psi), np.cos(psi)], axis=1)
    points = tip_point(sites, normal, style.gap)

    out = []
    for c, cord in enumerate(cords):
        a, b = int(sample_start[c]), int(sample_stop[c])
        i0, i1 = int(starts[c]), int(starts[c] + sizes[c])
        curve = SampledCurve(
            s=s[a:b],
            xy=xy[a:b],
            tangent=tangent[a:b],
            kappa=kappa[a:b],
            closed=bool(cord.closed),
            length=float(cord_len[c]),
        )
        site_s = seg_s0[i0:i1]
        here = np.flatnonzero(is_tip[i0:i1])
        tips = Tips(site_s[here], points[i0 + here], normal[i0 + here])
        out.append(CordCurve(curve, site_s, np.append(site_s, cord_len[c]), tips))
    return out


def cord_curve(
    cord: Cord,
    *,
    grid: Grid | None = None,
    cord_width: float = D.CORD_WIDTH,
    outline_width: float = D.OUTLINE_WIDTH,
    gap: float = D.GAP,
    corner: str = D.CORNER,
    spacing: float = 0.02,
    tip_length: float = 0.12,
) -> CordCurve:
    """The smooth G2 guide curve of one traced cord.

    Args:
        cord: a closed grid cord from :func:`engine.tracer.trace`.
        grid: the traced grid. Only the pointed style uses it: a bounce facing a
            perpendicular break across its cell stays rounded (a tip would break
            the clearance). :func:`cord_curves` always passes it.
        cord_width, outline_width, gap: the band style, in cell units; the
            apexes keep ``h = (cord_width + outline_width + gap)/2`` from mirrors.
        corner: ``"rounded"`` or ``"pointed"`` (sharp tips at isolated bounces).
        spacing: largest arc-length spacing of the samples.
        tip_length: how far a pointed tip stands out beyond the rounded outline.

    Raises:
        GeometryError: if the style makes the curvature or clearance constraints impossible.
    """
    if not cord.closed:
        raise GeometryError("standard segments assemble closed grid cords only")
    style = SegmentStyle(cord_width, outline_width, gap, corner, tip_length)
    return _assemble([cord], style, spacing, grid)[0]


def cord_curves(
    trace: Trace,
    *,
    cord_width: float = D.CORD_WIDTH,
    outline_width: float = D.OUTLINE_WIDTH,
    gap: float = D.GAP,
    corner: str = D.CORNER,
    spacing: float = 0.02,
    tip_length: float = 0.12,
) -> list[CordCurve]:
    """The guide curves of every cord of ``trace``, in cord order (see :func:`cord_curve`)."""
    if any(not c.closed for c in trace.cords):
        raise GeometryError("standard segments assemble closed grid cords only")
    style = SegmentStyle(cord_width, outline_width, gap, corner, tip_length)
    return _assemble(list(trace.cords), style, spacing, trace.grid)


def cord_segments(
    cord: Cord,
    *,
    grid: Grid | None = None,
    cord_width: float = D.CORD_WIDTH,
    outline_width: float = D.OUTLINE_WIDTH,
    gap: float = D.GAP,
    corner: str = D.CORNER,
    tip_length: float = 0.12,
) -> list[Segment]:
    """The standard segments of ``cord`` placed in the plane, one per step.

    Segment k runs from the anchor of ``sites[k]`` to that of ``sites[k + 1]``;
    these are the exact curves that :func:`cord_curve` samples.
    """
    style = SegmentStyle(cord_width, outline_width, gap, corner, tip_length)
    _, _, sites, chain, ukeys, inv, *_ = _classify([cord], style, grid)
    canon = [canonical_segment(*_decode(k), style) for k in ukeys.tolist()]
    out = []
    for k, u in enumerate(inv.tolist()):
        seg = canon[u]
        r = ((int(chain[k]) - 1) // 2) % 4
        c, s = _ROT[r]
        out.append(
            replace(
                seg,
                x0=float(c * seg.x0 - s * seg.y0 + sites[k, 0]),
                y0=float(s * seg.x0 + c * seg.y0 + sites[k, 1]),
                theta0=seg.theta0 + r * math.pi / 2,
            )
        )
    return out
