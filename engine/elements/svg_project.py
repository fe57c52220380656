"""A drawn line as distance functions along a drawn skeleton (the geometry of an import).

:func:`project` measures every point of a line against the skeleton polyline —
arc length along it and signed distance from it, left positive — which turns
the drawing into ``(s, d)`` samples; :func:`monotone_pieces` splits an open line
where its arc length turns back, so each piece is a function d(s); the
resamplers bring a line to about :data:`LINE_SAMPLES` samples.

**Corners travel with the samples.** Every point carries the angle its drawn
line turns by there (:mod:`.svg_path`; 0 along a smooth curve). A corner is
never resampled away: the resamplers keep every corner sample exactly and
spread the other samples over the runs between corners, and a sample dropped
for standing on its neighbour hands its turn on to it. A line without corners
is resampled evenly along its chord length, as it always was.
"""

from __future__ import annotations

from itertools import pairwise

import numpy as np

from schemas.sleeve import MAX_LINE_POINTS

from .svg_path import CORNER_ANGLE

__all__ = [
    "LINE_SAMPLES",
    "MAX_CORNERS",
    "Samples",
    "monotone_pieces",
    "project",
    "resample_closed",
    "resample_open",
]

#: Samples kept per imported line (more where its corners need them).
LINE_SAMPLES = 96
#: Most corners kept per line (the sharpest), so a zigzag of thousands of teeth still
#: fits the line's sample limit.
MAX_CORNERS = MAX_LINE_POINTS // 2

#: ``(s, d, corners)`` of a line: lists of floats and the indices of its corner samples.
Samples = tuple[list[float], list[float], list[int]]


def project(skel: np.ndarray, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Arc length along and signed distance from the polyline ``skel`` (left positive).

    Points beyond the ends are projected on the end segments' extensions. Every
    point is measured against every segment (the caller bounds points × segments),
    in chunks of about a million pairs, with squared distances and in-place
    arithmetic: (points, segments) arrays only, no (points, segments, 2) ones.
    """
    a = skel[:-1]
    ab = skel[1:] - a
    seg_len = np.hypot(ab[:, 0], ab[:, 1])
    keep = seg_len > 1e-12
    a, ab, seg_len = a[keep], ab[keep], seg_len[keep]
    cum = np.concatenate([[0.0], np.cumsum(seg_len)])
    abx, aby, len2 = ab[:, 0], ab[:, 1], seg_len**2
    s_out = np.empty(pts.shape[0])
    d_out = np.empty(pts.shape[0])
    chunk = max(1, 1_000_000 // a.shape[0])
    for i in range(0, pts.shape[0], chunk):
        p = pts[i:i + chunk]
        apx = p[:, 0, None] - a[None, :, 0]
        apy = p[:, 1, None] - a[None, :, 1]
        t = (apx * abx + apy * aby) / len2
        # clamp to the segment, except the first segment's start and the last one's end
        np.maximum(t[:, 1:], 0.0, out=t[:, 1:])
        np.minimum(t[:, :-1], 1.0, out=t[:, :-1])
        dx = apx - t * abx
        dy = apy - t * aby
        dx *= dx
        dy *= dy
        dx += dy  # squared distance to each segment
        k = np.argmin(dx, axis=1)
        r = np.arange(p.shape[0])
        s_out[i:i + chunk] = cum[k] + t[r, k] * seg_len[k]
        cross = abx[k] * apy[r, k] - aby[k] * apx[r, k]
        d_out[i:i + chunk] = np.sign(cross) * np.sqrt(dx[r, k])
    return s_out, d_out


def _merge(keep: np.ndarray, turn: np.ndarray) -> np.ndarray:
    """The turns of the kept samples, each dropped sample's turn handed to the kept
    sample before it (the one it stood on)."""
    group = np.cumsum(keep) - 1
    out = np.zeros(int(keep.sum()))
    np.maximum.at(out, group, turn)
    return out


def monotone_pieces(s: np.ndarray, d: np.ndarray, turn: np.ndarray
                    ) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """An open line's ``(s, d, turn)`` split where s turns back, each piece in increasing
    s; a piece's ends are no corners (the piece ends there)."""
    keep = np.concatenate([[True], np.abs(np.diff(s)) > 1e-9])
    s, d, turn = s[keep], d[keep], _merge(keep, turn)
    if s.shape[0] < 2:
        return []
    sign = np.sign(np.diff(s))
    cuts = [0, *(np.flatnonzero(sign[1:] != sign[:-1]) + 1).tolist(), s.shape[0] - 1]
    out = []
    for a, b in pairwise(cuts):
        ps, pd, pt = s[a:b + 1], d[a:b + 1], turn[a:b + 1].copy()
        if ps[0] > ps[-1]:
            ps, pd, pt = ps[::-1], pd[::-1], pt[::-1]
        pt[0] = pt[-1] = 0.0
        out.append((ps, pd, pt))
    return out


def _corner_indices(turn: np.ndarray, candidates: np.ndarray) -> np.ndarray:
    """The corners among ``candidates`` (sorted indices), the sharpest ``MAX_CORNERS``."""
    idx = candidates[turn[candidates] > CORNER_ANGLE]
    if idx.shape[0] > MAX_CORNERS:
        idx = np.sort(idx[np.argsort(-turn[idx], kind="stable")[:MAX_CORNERS]])
    return idx


def _runs(pts: np.ndarray, cuts: list[int], samples: int) -> tuple[np.ndarray, list[int]]:
    """``pts`` (n, 2) resampled run by run between the sample indices ``cuts`` (kept
    exactly), about ``samples`` points in all spread by chord length; a run with no more
    points than its share keeps its own. Returns the points and the cuts' new indices."""
    chord = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
    total = chord[-1]
    out = [pts[:1]]
    at = [0]
    for a, b in pairwise(cuts):
        share = (chord[b] - chord[a]) / total if total > 0.0 else 0.0
        m = max(1, round((samples - 1) * share))
        if b - a <= m:
            run = pts[a + 1:b + 1]
        else:
            t = np.linspace(chord[a], chord[b], m + 1)[1:]
            run = np.column_stack([np.interp(t, chord[a:b + 1], pts[a:b + 1, 0]),
                                   np.interp(t, chord[a:b + 1], pts[a:b + 1, 1])])
            run[-1] = pts[b]
        out.append(run)
        at.append(at[-1] + run.shape[0])
    return np.vstack(out), at


def resample_open(s: np.ndarray, d: np.ndarray, turn: np.ndarray) -> Samples:
    """An open piece (increasing s) brought to about ``LINE_SAMPLES`` samples, corners kept."""
    corners = _corner_indices(turn, np.arange(1, s.shape[0] - 1))
    if s.shape[0] <= LINE_SAMPLES:
        return s.tolist(), d.tolist(), corners.tolist()
    if corners.size == 0:
        chord = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(s), np.diff(d)))])
        t = np.linspace(0.0, chord[-1], LINE_SAMPLES)
        s2 = np.interp(t, chord, s)
        d2 = np.interp(t, chord, d)
        keep = np.concatenate([[True], np.diff(s2) > 1e-9])
        return s2[keep].tolist(), d2[keep].tolist(), []
    cuts = [0, *corners.tolist(), s.shape[0] - 1]
    pts, at = _runs(np.column_stack([s, d]), cuts, LINE_SAMPLES)
    flag = np.zeros(pts.shape[0])
    flag[at[1:-1]] = 1.0 + CORNER_ANGLE
    keep = np.concatenate([[True], np.diff(pts[:, 0]) > 1e-9])
    flag = _merge(keep, flag)
    pts = pts[keep]
    flag[0] = flag[-1] = 0.0
    return pts[:, 0].tolist(), pts[:, 1].tolist(), np.flatnonzero(flag).tolist()


def resample_closed(s: np.ndarray, d: np.ndarray, turn: np.ndarray) -> Samples:
    """A loop (its first point not repeated) resampled evenly by chord length to at most
    ``LINE_SAMPLES`` points (at least 8); with corners, run by run between them, each
    corner kept exactly."""
    loop = np.column_stack([s, d])
    keep = np.any(loop != np.roll(loop, 1, axis=0), axis=1)  # repeated points, cyclically
    keep[0] = True
    if not keep.all():
        s, d, turn = s[keep], d[keep], _merge(keep, turn)
    corners = _corner_indices(turn, np.arange(s.shape[0]))
    n = min(LINE_SAMPLES, max(8, s.shape[0]))
    if corners.size == 0:
        loop = np.vstack([np.column_stack([s, d]), [[s[0], d[0]]]])
        chord = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(loop, axis=0).T))])
        t = np.linspace(0.0, chord[-1], n, endpoint=False)
        return (np.interp(t, chord, loop[:, 0]).tolist(), np.interp(t, chord, loop[:, 1]).tolist(),
                [])
    # From the first corner round to it again, so every run ends at a corner.
    k = int(corners[0])
    loop = np.roll(np.column_stack([s, d]), -k, axis=0)
    loop = np.vstack([loop, loop[:1]])
    cuts = [*(corners - k).tolist(), s.shape[0]]
    pts, at = _runs(loop, cuts, max(n, len(cuts)) + 1)
    return pts[:-1, 0].tolist(), pts[:-1, 1].tolist(), at[:-1]
