"""Arc-length resampling of any parametric curve or polyline into a :class:`SampledCurve`.

Every guide-curve builder ends here. A curve is given either as a function
``r(t, nu)`` returning the ``nu``-th derivative of its (M, 2) or (M, 3) points at
parameters ``t`` (:func:`resample_parametric`), or as dense points
(:func:`resample_points`, which first interpolates them with a cubic spline).

The arc length is that of the projection onto the page (x, y): it is what the
renderer, the crossing solver and the posing of forms measure. A third
coordinate is carried along as ``depth``. Arc length is integrated by
Gauss–Legendre quadrature on a fine parameter grid and inverted by Newton
steps, so the samples are equally spaced in arc length to rounding; tangents
and signed curvatures come from the analytic derivatives,
``κ = (x′y″ − y′x″) / |r′|³``.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from scipy.interpolate import CubicSpline

from engine.curves.dynamics import gauss_legendre
from engine.curves.sampled import SampledCurve
from engine.errors import GeometryError

__all__ = [
    "DEFAULT_SPACING",
    "MAX_CURVE_SAMPLES",
    "ParametricCurve",
    "dedupe",
    "distinct_points",
    "resample_parametric",
    "resample_points",
]

#: Largest arc-length spacing of guide-curve samples, cell units.
DEFAULT_SPACING = 0.02
#: Most samples one guide curve may have (about 4 000 cells at the default
#: spacing): a longer curve is refused rather than allowed to exhaust memory.
MAX_CURVE_SAMPLES = 200_000

#: ``r(t, nu)``: the nu-th derivative (nu = 0, 1, 2) of the curve at parameters t, (M, D).
ParametricCurve = Callable[[np.ndarray, int], np.ndarray]

_GX, _GW = gauss_legendre(8)


def _speed(fn: ParametricCurve, t: np.ndarray) -> np.ndarray:
    d = np.asarray(fn(t, 1), dtype=np.float64)
    return np.hypot(d[:, 0], d[:, 1])


def resample_parametric(
    fn: ParametricCurve,
    t0: float,
    t1: float,
    *,
    closed: bool,
    spacing: float = DEFAULT_SPACING,
    knots: int | None = None,
) -> SampledCurve:
    """Sample ``fn`` on ``[t0, t1]`` at equal arc-length spacing ≤ ``spacing``.

    Args:
        fn: the curve and its derivatives, see :data:`ParametricCurve`; for a closed
            curve ``fn(t0) = fn(t1)`` with matching derivatives.
        t0, t1: the parameter interval.
        closed: whether the curve is closed (the last sample is then not repeated).
        spacing: largest arc-length step between samples.
        knots: parameter sub-intervals of the quadrature (default: enough for
            eight Gauss nodes per output sample).

    Raises:
        GeometryError: on a non-positive spacing or a curve whose projection has
            zero length or stops (zero speed) somewhere.
    """
    if not spacing > 0.0:
        raise GeometryError(f"sample spacing must be positive, got {spacing}")
    if not t1 > t0:
        raise GeometryError("a curve needs a parameter interval of positive length")
    # A first pass fixes the total length, a second one the fine grid.
    coarse = np.linspace(t0, t1, 513)
    h = np.diff(coarse)
    q = (coarse[:-1, None] + h[:, None] * _GX).ravel()
    rough = float(np.sum(h * (_speed(fn, q).reshape(h.size, -1) @ _GW)))
    if not math.isfinite(rough) or rough <= 0.0:
        raise GeometryError("the curve has zero length on the page")
    n = max(2, math.ceil(rough / spacing * (1.0 + 1e-9)))
    if n > MAX_CURVE_SAMPLES:
        raise GeometryError(
            f"the curve is {rough:.0f} cells long: at most {MAX_CURVE_SAMPLES * spacing:.0f} "
            "cells of guide curve are drawn (reduce its scale, turns or extent)"
        )
    m = max(knots or 0, 512, 2 * n)
    grid = np.linspace(t0, t1, m + 1)
    h = np.diff(grid)
    sp = _speed(fn, (grid[:-1, None] + h[:, None] * _GX).ravel()).reshape(m, -1)
    cum = np.concatenate([[0.0], np.cumsum(h * (sp @ _GW))])
    length = float(cum[-1])
    n = max(2, math.ceil(length / spacing * (1.0 + 1e-12)))
    count = n if closed else n + 1
    s = np.arange(count) * (length / n)
    # Invert s(t): interpolate on the grid, then Newton steps on ∫ speed.
    k = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, m - 1)
    t = np.interp(s, cum, grid)
    for _ in range(3):
        a = grid[k]
        part = (t - a)[:, None] * _GX[None, :] + a[:, None]
        got = cum[k] + (t - a) * (_speed(fn, part.ravel()).reshape(count, -1) @ _GW)
        v = _speed(fn, t)
        if np.any(v <= 1e-12 * max(1.0, length)):
            raise GeometryError("the curve stops (zero speed on the page) and cannot be sampled")
        t = np.clip(t - (got - s) / v, grid[k], grid[k + 1])
    t[0] = t0
    if not closed:
        t[-1] = t1
    r = np.asarray(fn(t, 0), dtype=np.float64)
    d1 = np.asarray(fn(t, 1), dtype=np.float64)
    d2 = np.asarray(fn(t, 2), dtype=np.float64)
    v = np.hypot(d1[:, 0], d1[:, 1])
    if np.any(v <= 1e-12 * max(1.0, length)):
        raise GeometryError("the curve stops (zero speed on the page) and cannot be sampled")
    tangent = d1[:, :2] / v[:, None]
    kappa = (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / v**3
    depth = r[:, 2].copy() if r.shape[1] > 2 else None
    return SampledCurve(
        s=s,
        xy=np.ascontiguousarray(r[:, :2]),
        tangent=tangent,
        kappa=kappa,
        closed=closed,
        length=length,
        depth=depth,
    )


def dedupe(points: np.ndarray, closed: bool, tol: float = 1e-12) -> np.ndarray:
    """``points`` without consecutive repeats (and, when closed, without a repeated first point)."""
    p = np.asarray(points, dtype=np.float64)
    if p.shape[0] == 0:
        return p
    keep = np.ones(p.shape[0], dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(p, axis=0), axis=1) > tol
    p = p[keep]
    while closed and p.shape[0] > 1 and np.linalg.norm(p[-1] - p[0]) <= tol:
        p = p[:-1]
    return p


def distinct_points(points: np.ndarray, closed: bool, what: str = "a curve") -> np.ndarray:
    """:func:`dedupe` of ``points``, refused with fewer than two (three when closed) left.

    Raises:
        GeometryError: "``what`` needs at least … distinct points".
    """
    p = dedupe(points, closed)
    need = 3 if closed else 2
    if p.shape[0] < need:
        raise GeometryError(f"{what} needs at least {need} distinct points")
    return p


def resample_points(
    points: np.ndarray, *, closed: bool, spacing: float = DEFAULT_SPACING
) -> SampledCurve:
    """Resample dense points (M, 2) or (M, 3) through an interpolating cubic spline.

    The spline is parametrised by chord length (periodic when closed), so for
    points taken densely from a smooth curve the result is that curve with its
    tangent and curvature to high accuracy.

    Raises:
        GeometryError: with fewer than two distinct points (three when closed).
    """
    p = distinct_points(points, closed)
    if closed:
        p = np.vstack([p, p[:1]])
    u = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    if closed:
        bc = "periodic"
    else:
        bc = "not-a-knot" if p.shape[0] > 3 else "natural"
    if p.shape[0] == 2:
        d = p[1] - p[0]

        def line(t: np.ndarray, nu: int) -> np.ndarray:
            t = np.asarray(t, dtype=np.float64)[:, None] / u[-1]
            return [p[0] + t * d, np.broadcast_to(d / u[-1], (t.shape[0], d.size)),
                    np.zeros((t.shape[0], d.size))][nu]

        return resample_parametric(line, 0.0, float(u[-1]), closed=False, spacing=spacing)
    cs = CubicSpline(u, p, bc_type=bc)
    return resample_parametric(
        lambda t, nu: cs(t, nu), 0.0, float(u[-1]), closed=closed, spacing=spacing,
        knots=max(512, 4 * p.shape[0]),
    )
