"""Guide curves grown from curvature (and torsion) samples (docs/DESIGN.md §4, seed §2).

Curvature samples ``κ_i`` lie at equal arc-length spacing over the length L
(``s_i = i L / (n − 1)`` on an open curve, ``s_i = i L / n`` on a closed one,
whose samples are periodic). They are interpolated by a cubic spline in s, so
κ is C2 and the curve G2 (C3 in fact) everywhere.

* **Plane curve.** ``θ(s) = θ0 + ∫₀ˢ κ`` exactly (the spline's antiderivative),
  ``x = x0 + ∫ cos θ``, ``y = y0 + ∫ sin θ`` by 8-point Gauss–Legendre on every
  output interval (error far below rounding at the sample spacing).
* **Space curve.** With torsion samples (interpolated the same way) the
  Frenet–Serret equations ``X′ = T, T′ = κN, N′ = −κT + τB, B′ = −τN`` are
  integrated by ``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-10) from the
  frame ``T0 = (cos h, sin h, 0)``, ``N0 = (−sin h, cos h, 0)``, ``B0 = (0, 0, 1)``;
  κ must then be positive. The result is projected onto the page with its z
  kept as ``depth``.

A closed curve must close by itself (end point and heading within 1e-3 of the
start, relative to L); the remaining tiny gap is spread linearly along s.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline, PPoly, make_interp_spline

from engine.curves.dynamics import gauss_legendre
from engine.curves.sampled import SampledCurve
from engine.errors import GeometryError
from engine.guides.resample import DEFAULT_SPACING, resample_points

__all__ = [
    "FrenetCurve",
    "frenet_serret",
    "plane_from_curvature",
    "sample_function",
    "space_from_curvature",
]

_CLOSE_TOL = 1e-3
_GX, _GW = gauss_legendre(8)


def sample_function(values: Sequence[float], length: float, closed: bool) -> PPoly:
    """The C2 cubic spline in s through samples at equal spacing over ``[0, length]``.

    One sample gives a constant, two a linear function, three a parabola.
    """
    v = np.asarray(values, dtype=np.float64).reshape(-1)
    if v.size == 0:
        raise GeometryError("at least one sample is needed")
    if not length > 0.0:
        raise GeometryError(f"length must be positive, got {length}")
    if v.size == 1 or (closed and v.size == 2 and v[0] == v[1]):
        return PPoly(np.array([[v[0]]]), np.array([0.0, length]))
    if closed:
        s = np.arange(v.size + 1) * (length / v.size)
        return CubicSpline(s, np.append(v, v[0]), bc_type="periodic")
    s = np.linspace(0.0, length, v.size)
    return PPoly.from_spline(make_interp_spline(s, v, k=min(3, v.size - 1)))


def plane_from_curvature(
    kappa: Sequence[float],
    length: float,
    *,
    start: Sequence[float] = (0.0, 0.0),
    heading: float = 0.0,
    closed: bool = False,
    spacing: float = DEFAULT_SPACING,
) -> SampledCurve:
    """The plane curve of signed curvature samples ``kappa`` over ``length``.

    Args:
        heading: initial heading in radians from +x, anticlockwise.

    Raises:
        GeometryError: when a closed curve does not close.
    """
    k = sample_function(kappa, length, closed)
    theta = k.antiderivative()
    m = max(2, math.ceil(length / spacing * (1.0 + 1e-12)))
    s = np.arange(m + 1) * (length / m)
    h = length / m
    q = s[:-1, None] + h * _GX[None, :]
    th = heading + theta(q) - theta(0.0)
    xy = np.empty((m + 1, 2))
    xy[0] = start
    xy[1:, 0] = start[0] + np.cumsum(h * (np.cos(th) @ _GW))
    xy[1:, 1] = start[1] + np.cumsum(h * (np.sin(th) @ _GW))
    ths = heading + theta(s) - theta(0.0)
    kap = k(s)
    if closed:
        _check_closed(xy[-1] - xy[0], ths[-1] - ths[0], length)
        xy -= (s / length)[:, None] * (xy[-1] - xy[0])[None, :]
        s, xy, ths, kap = s[:-1], xy[:-1], ths[:-1], kap[:-1]
    return SampledCurve(
        s=s,
        xy=xy,
        tangent=np.stack([np.cos(ths), np.sin(ths)], axis=1),
        kappa=np.asarray(kap, dtype=np.float64),
        closed=closed,
        length=float(length),
    )


def _check_closed(gap: np.ndarray, turn: float, length: float) -> None:
    miss = float(np.linalg.norm(gap))
    turn_miss = abs(math.remainder(float(turn), 2.0 * math.pi))
    if miss > _CLOSE_TOL * length or turn_miss > _CLOSE_TOL * 2.0 * math.pi:
        raise GeometryError(
            f"closed: the curvature samples do not close the curve (the end misses the start "
            f"by {miss:.4g} cell units and {math.degrees(turn_miss):.3g}°); adjust kappa or length"
        )


@dataclass(frozen=True, eq=False)
class FrenetCurve:
    """A space curve and its Frenet frame at arc lengths ``s`` (M,): X, T, N, B (M, 3)."""

    s: np.ndarray
    X: np.ndarray
    T: np.ndarray
    N: np.ndarray
    B: np.ndarray


def frenet_serret(
    kappa: Sequence[float],
    torsion: Sequence[float],
    length: float,
    *,
    start: Sequence[float] = (0.0, 0.0, 0.0),
    heading: float = 0.0,
    closed: bool = False,
    points: int | None = None,
    rtol: float = 1e-10,
) -> FrenetCurve:
    """Integrate the Frenet–Serret equations for curvature and torsion samples.

    Args:
        kappa, torsion: samples at equal arc-length spacing (their counts may differ).
        start: X(0), two or three coordinates.
        heading: angle of T(0) in the page, radians.
        points: output samples (default one per 0.005 of arc length, at least 257).

    Raises:
        GeometryError: when κ is not positive everywhere.
    """
    k = sample_function(kappa, length, closed)
    tau = sample_function(torsion, length, closed)
    probe = np.linspace(0.0, length, 8 * (len(kappa) + 64))
    if np.min(k(probe)) <= 0.0:
        raise GeometryError("kappa: a space curve needs curvature > 0 everywhere (with torsion)")
    c, sn = math.cos(heading), math.sin(heading)
    x0 = np.zeros(3)
    x0[: len(start)] = start
    y0 = np.concatenate([x0, [c, sn, 0.0], [-sn, c, 0.0], [0.0, 0.0, 1.0]])

    def rhs(s: float, y: np.ndarray) -> np.ndarray:
        kk, tt = float(k(s)), float(tau(s))
        t, n, b = y[3:6], y[6:9], y[9:12]
        return np.concatenate([t, kk * n, -kk * t + tt * b, -tt * n])

    m = points or max(257, math.ceil(length / 0.005) + 1)
    s = np.linspace(0.0, length, m)
    sol = solve_ivp(rhs, (0.0, length), y0, method="DOP853", t_eval=s, rtol=rtol,
                    atol=rtol * 1e-2)
    if not sol.success:  # pragma: no cover - DOP853 on a smooth field
        raise GeometryError(f"the Frenet–Serret integration failed: {sol.message}")
    y = sol.y.T
    return FrenetCurve(s=s, X=y[:, 0:3], T=y[:, 3:6], N=y[:, 6:9], B=y[:, 9:12])


def space_from_curvature(
    kappa: Sequence[float],
    torsion: Sequence[float],
    length: float,
    *,
    start: Sequence[float] = (0.0, 0.0),
    heading: float = 0.0,
    closed: bool = False,
    spacing: float = DEFAULT_SPACING,
) -> SampledCurve:
    """The page projection of the Frenet–Serret space curve, z kept as ``depth``.

    Raises:
        GeometryError: when κ is not positive, a closed curve does not close, or
            the curve runs straight into the page somewhere (its projection stops).
    """
    fc = frenet_serret(kappa, torsion, length, start=start, heading=heading, closed=closed)
    pts = fc.X
    if closed:
        turn = math.acos(float(np.clip(fc.T[-1] @ fc.T[0], -1.0, 1.0)))
        _check_closed(pts[-1] - pts[0], turn, length)
        pts = pts - (fc.s / length)[:, None] * (pts[-1] - pts[0])[None, :]
        pts = pts[:-1]
    return resample_points(pts, closed=closed, spacing=spacing)
