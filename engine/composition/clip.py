"""Clipping a line or a ring to an interval of its arc parameter σ.

What the pieces draw (:mod:`engine.composition.pieces`) and what the clash checks
measure (:mod:`engine.composition.clashes`) are cut the same way: the part of a
form's lines or outline whose σ lies between two values.
"""

from __future__ import annotations

import numpy as np

__all__ = ["clip_polyline", "clip_ring"]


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


def clip_ring(xy: np.ndarray, sig: np.ndarray, a: float, b: float) -> np.ndarray:
    """A closed ring clipped to ``a ≤ σ ≤ b`` (Sutherland–Hodgman in σ).

    Where the ring leaves the interval and comes back, the exit and re-entry
    points are joined by a straight chord (a flat cut across a body).
    """
    for c, sign in ((a, 1.0), (b, -1.0)):
        if len(xy) == 0:
            break
        f = sign * (sig - c)
        fj = np.roll(f, -1)
        ini, inj = f >= 0, fj >= 0
        cross = ini != inj
        den = np.where(cross, f - fj, 1.0)
        t = np.where(cross, f / den, 0.0)[:, None]
        p_int = xy + t * (np.roll(xy, -1, axis=0) - xy)
        pts = np.stack([xy, p_int], axis=1)
        sg = np.stack([sig, np.full_like(sig, c)], axis=1)
        keep = np.stack([ini, cross], axis=1)
        xy, sig = pts[keep], sg[keep]
    return xy
