"""Per-curve lookups shared by the renderer's batch paths (no geometry of its own).

:class:`CurveIndex` caches what every crossing of a cord would otherwise
rebuild: the closed curve's interpolation grid (``SampledCurve.point_at``
appends the first sample on every call, O(N) per call on long cords) and a
prefix count of its *bent* samples (|κ| > 0 or beside a kink), which answers
"is the curve straight on this arc-length window?" for many windows at once.
That test decides where the renderer may use the closed forms of a straight
over-cord (:func:`engine.render.occlusion.occlusion_cuts`,
:func:`engine.render.runs.run_polygons`) instead of the general search.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from engine.curves.sampled import SampledCurve

__all__ = ["CurveIndex", "index_curves", "ranges"]


class CurveIndex:
    """Cached interpolation and straightness windows of one :class:`SampledCurve`."""

    def __init__(self, curve: SampledCurve) -> None:
        self.curve = curve
        s, xy, length = curve.s, curve.xy, float(curve.length)
        self.length = length
        self.closed = curve.closed
        if curve.closed:
            self._grid = np.append(s, length)
            self._gx = np.append(xy[:, 0], xy[0, 0])
            self._gy = np.append(xy[:, 1], xy[0, 1])
        else:
            self._grid, self._gx, self._gy = s, xy[:, 0], xy[:, 1]
        bent = curve.kappa != 0
        for k in curve.kinks:  # a kink's two samples and their neighbours
            for i in range(k - 2, k + 3):
                if curve.closed or 0 <= i < len(s):
                    bent[i % len(s)] = True
        if curve.closed:
            # Unrolled over [-length, 2·length] so a window wrapped into
            # [0, length) has its bracketing samples on both sides.
            self._s = np.concatenate([s - length, s, s + length, [2 * length + s[0]]])
            bent = np.concatenate([bent, bent, bent, bent[:1]])
        else:
            self._s = s
        self._bent = np.concatenate([[0], np.cumsum(bent)])

    def point_at(self, s: np.ndarray | float) -> np.ndarray:
        """Exactly ``SampledCurve.point_at`` (same arithmetic), without rebuilding its grid."""
        s = np.asarray(s, dtype=np.float64)
        if self.closed:
            s = np.mod(s, self.length)
        return np.stack(
            [np.interp(s, self._grid, self._gx), np.interp(s, self._grid, self._gy)], axis=-1
        )

    def tangent_at(self, s: np.ndarray) -> np.ndarray:
        """The unit tangent of the sample at or before each arc length (for straight stretches)."""
        s = np.asarray(s, dtype=np.float64)
        if self.closed:
            s = np.mod(s, self.length)
        i = np.clip(np.searchsorted(self.curve.s, s, side="right") - 1, 0, len(self.curve.s) - 1)
        return self.curve.tangent[i]

    def straight(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Per window ``[a, b]``: True where every sample bracketing it has κ = 0 (no kink).

        The samples bracketing a window are those inside it and the nearest
        one beyond each end, so the whole polyline over the window is straight.
        A window longer than a closed curve, or reaching past an open curve's
        end, is not straight.
        """
        a = np.asarray(a, dtype=np.float64)
        b = np.asarray(b, dtype=np.float64)
        if self.closed:
            turns = np.floor(a / self.length) * self.length
            a, b = a - turns, b - turns
            ok = (b - a) < self.length
        else:
            ok = (a >= 0) & (b <= self.length)
        lo = np.clip(np.searchsorted(self._s, a, side="right") - 1, 0, len(self._s) - 1)
        hi = np.clip(np.searchsorted(self._s, b, side="left"), 0, len(self._s) - 1)
        return ok & (self._bent[hi + 1] - self._bent[lo] == 0)


def index_curves(curves: Sequence[SampledCurve]) -> list[CurveIndex]:
    return [CurveIndex(c) for c in curves]


def ranges(start: np.ndarray, count: np.ndarray) -> np.ndarray:
    """Concatenated ``arange(start[i], start[i] + count[i])`` (counts ≥ 0)."""
    count = np.asarray(count, dtype=np.int64)
    total = int(count.sum())
    if total == 0:
        return np.zeros(0, dtype=np.int64)
    ends = np.cumsum(count)
    offsets = np.repeat(ends - count, count)
    return np.repeat(np.asarray(start, dtype=np.int64), count) + (np.arange(total) - offsets)
