"""Freehand polylines smoothed into G2 guide curves.

The points are fitted by a cubic smoothing spline (``scipy.interpolate.splprep``,
periodic when closed, parametrised by chord length). ``smoothing`` ∈ [0, 1]
sets how far the curve may leave the points: the spline's residual budget is
``Σ |c(u_i) − p_i|² ≤ n (smoothing · h̄)²`` with h̄ the mean distance between
consecutive points, so 0 interpolates every point and 1 lets the curve miss the
points by about one point spacing (RMS). Fewer than four points lower the
degree (a line through two, a parabola through three).
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import splev, splprep

from engine.curves.sampled import SampledCurve
from engine.errors import GeometryError
from engine.guides.resample import DEFAULT_SPACING, distinct_points, resample_parametric

__all__ = ["smooth_polyline"]


def smooth_polyline(
    points: np.ndarray,
    smoothing: float = 0.25,
    *,
    closed: bool = False,
    spacing: float = DEFAULT_SPACING,
) -> SampledCurve:
    """The smoothing spline of freehand ``points`` (n, 2) or (n, 3), resampled by arc length.

    Raises:
        GeometryError: with too few distinct points or a smoothing outside [0, 1].
    """
    if not 0.0 <= smoothing <= 1.0:
        raise GeometryError(f"smoothing must lie in [0, 1], got {smoothing}")
    p = distinct_points(points, closed, "points: a polyline")
    n = p.shape[0]
    if closed:
        p = np.vstack([p, p[:1]])
    chord = np.linalg.norm(np.diff(p, axis=0), axis=1)
    u = np.concatenate([[0.0], np.cumsum(chord)])
    k = min(3, n - 1)
    budget = n * (smoothing * float(np.mean(chord))) ** 2
    tck, _ = splprep(list(p.T), u=u, k=k, s=budget, per=int(closed), quiet=2)

    def fn(t: np.ndarray, nu: int) -> np.ndarray:
        if nu > k:
            return np.zeros((np.size(t), p.shape[1]))
        return np.stack(splev(t, tck, der=nu), axis=1)

    return resample_parametric(fn, 0.0, float(u[-1]), closed=closed, spacing=spacing,
                               knots=max(512, 32 * n))
