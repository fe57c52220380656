"""Spline guide curves: B-splines and centripetal Catmull–Rom (Parks, chapter III).

Points are (x, y) or (x, y, z); z is depth (Parks draws his splines in a unit
cube). The arc length is measured on the page; z is carried as ``depth``.

* **B-spline** (approximating, Parks Figure 18(b)): the points are *control
  points* of a uniform B-spline of the given degree (``scipy.interpolate.BSpline``).
  Open curves use a clamped knot vector, so the curve starts at the first and
  ends at the last control point, tangent to the control polygon there; closed
  curves are periodic (uniform knots, control points wrapped). The curve lies in
  the convex hull of its control points; a cubic is C2, hence G2.
* **Catmull–Rom** (interpolating, Figure 18(a)): the centripetal variant
  (knots spaced by the square root of the chord length, so no cusps or
  self-intersections inside a span) in its Hermite form: the curve passes
  through every point and is C1 there. Open ends use phantom points reflected
  through the end points.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import BSpline, CubicHermiteSpline

from engine.curves.sampled import SampledCurve
from engine.errors import GeometryError
from engine.guides.resample import DEFAULT_SPACING, dedupe, distinct_points, resample_parametric

__all__ = ["bspline_curve", "catmull_rom_curve", "catmull_rom_spline", "uniform_bspline"]


def uniform_bspline(points: np.ndarray, degree: int = 3, closed: bool = False) -> BSpline:
    """The uniform B-spline with control ``points`` (n, D); domain [0, 1] open, [0, n] closed.

    Raises:
        GeometryError: with fewer than degree + 1 control points.
    """
    p = np.asarray(points, dtype=np.float64)
    n, k = p.shape[0], int(degree)
    if k < 1:
        raise GeometryError(f"degree must be at least 1, got {k}")
    if n < k + 1:
        raise GeometryError(f"points: a degree-{k} B-spline needs at least {k + 1} control points")
    if closed:
        c = np.vstack([p, p[:k]])
        t = np.arange(-k, n + k + 1, dtype=np.float64)
        return BSpline(t, c, k, extrapolate="periodic")
    inner = np.linspace(0.0, 1.0, n - k + 1)
    t = np.concatenate([np.zeros(k), inner, np.ones(k)])
    return BSpline(t, p, k)


def bspline_curve(
    points: np.ndarray, degree: int = 3, *, closed: bool = False, spacing: float = DEFAULT_SPACING
) -> SampledCurve:
    """The B-spline of control ``points``, resampled by arc length."""
    p = dedupe(points, closed)
    spl = uniform_bspline(p, degree, closed)
    derivs = [spl, spl.derivative(1), spl.derivative(2) if degree >= 2 else None]

    def fn(t: np.ndarray, nu: int) -> np.ndarray:
        if derivs[nu] is None:
            return np.zeros((np.size(t), p.shape[1]))
        return derivs[nu](t)

    t0, t1 = (0.0, float(p.shape[0])) if closed else (0.0, 1.0)
    return resample_parametric(fn, t0, t1, closed=closed, spacing=spacing,
                               knots=64 * p.shape[0])


def catmull_rom_spline(points: np.ndarray, closed: bool = False) -> CubicHermiteSpline:
    """The centripetal Catmull–Rom spline through ``points`` (n, D), Hermite form.

    The tangent at P_i is the Barry–Goldman one for knots t_i:
    ``(P_i − P_{i−1})/(t_i − t_{i−1}) − (P_{i+1} − P_{i−1})/(t_{i+1} − t_{i−1})
    + (P_{i+1} − P_i)/(t_{i+1} − t_i)``.

    Raises:
        GeometryError: with too few distinct points.
    """
    p = distinct_points(points, closed, "points: Catmull–Rom")
    if closed:
        ext = np.vstack([p[-1:], p, p[:2]])
    else:
        ext = np.vstack([2 * p[0] - p[1], p, 2 * p[-1] - p[-2]])
    dt = np.sqrt(np.linalg.norm(np.diff(ext, axis=0), axis=1))
    t = np.concatenate([[0.0], np.cumsum(dt)])
    prev, here, nxt = ext[:-2], ext[1:-1], ext[2:]
    tp, th, tn = t[:-2, None], t[1:-1, None], t[2:, None]
    m = (here - prev) / (th - tp) - (nxt - prev) / (tn - tp) + (nxt - here) / (tn - th)
    knots = t[1:-1] - t[1]
    return CubicHermiteSpline(knots, here, m)


def catmull_rom_curve(
    points: np.ndarray, *, closed: bool = False, spacing: float = DEFAULT_SPACING
) -> SampledCurve:
    """The centripetal Catmull–Rom curve through ``points``, resampled by arc length."""
    spl = catmull_rom_spline(points, closed)
    return resample_parametric(lambda t, nu: spl(t, nu), float(spl.x[0]), float(spl.x[-1]),
                               closed=closed, spacing=spacing, knots=64 * spl.x.size)
