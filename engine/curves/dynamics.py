"""Plane curves grown from a curvature function (docs/DESIGN.md §4, seed §2).

A standard segment is grown from the curvature polynomial, in the normalised
arc length ``t = s / L ∈ [0, 1]``::

    κ(t) = κ0 (1 − t) + κ1 t + t (1 − t) (a + b (t − ½))

so κ0 and κ1 are the curvatures at the two ends and ``a``, ``b`` shape the
inside. The heading is its exact polynomial integral, ``θ(t) = θ0 + L P(t)``
with ``P(t) = κ0 (t − t²/2) + κ1 t²/2 + a (t²/2 − t³/3) − b t² (1 − t)² / 4``,
and the position is ``x = ∫ cos θ ds``, ``y = ∫ sin θ ds`` by Gauss–Legendre
quadrature (to machine precision: θ is a quartic of modest size).

:func:`fit_segment` grows the segment joining two :class:`Pose` s (point,
heading, curvature): the heading change fixes ``a`` given ``L``, and a root
finder solves the two position conditions for ``(b, L)`` from ``L ≈ chord``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.optimize import fsolve

from engine.errors import GeometryError

__all__ = ["Pose", "Segment", "fit_segment", "gauss_legendre", "wrap_angle"]

_TWO_PI = 2.0 * math.pi


def wrap_angle(a: float) -> float:
    """``a`` wrapped into (−π, π]."""
    w = math.fmod(a + math.pi, _TWO_PI)
    if w <= 0.0:
        w += _TWO_PI
    return w - math.pi


@lru_cache(maxsize=8)
def gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss–Legendre nodes and weights on [0, 1] (cached, read-only)."""
    x, w = np.polynomial.legendre.leggauss(n)
    nodes, weights = (x + 1.0) / 2.0, w / 2.0
    nodes.setflags(write=False)
    weights.setflags(write=False)
    return nodes, weights


@dataclass(frozen=True)
class Pose:
    """A curve point: position, heading (radians from +x, anticlockwise), signed curvature."""

    x: float
    y: float
    heading: float
    kappa: float = 0.0

    @property
    def point(self) -> np.ndarray:
        return np.array([self.x, self.y])


@dataclass(frozen=True)
class Segment:
    """A curve grown from the curvature polynomial of the module docstring.

    Attributes:
        x0, y0, theta0: start point and heading.
        kappa0, kappa1: curvature at t = 0 and t = 1.
        a, b: interior shape coefficients.
        length: arc length L > 0.
    """

    x0: float
    y0: float
    theta0: float
    kappa0: float
    kappa1: float
    a: float
    b: float
    length: float

    # -- the curvature polynomial -------------------------------------------------
    def kappa(self, t: np.ndarray) -> np.ndarray:
        """κ at normalised arc length(s) t."""
        t = np.asarray(t, dtype=np.float64)
        return (
            self.kappa0 * (1.0 - t)
            + self.kappa1 * t
            + t * (1.0 - t) * (self.a + self.b * (t - 0.5))
        )

    def dkappa_dt(self, t: np.ndarray) -> np.ndarray:
        """dκ/dt (divide by L for dκ/ds)."""
        t = np.asarray(t, dtype=np.float64)
        # d/dt [t(1−t)(a + b(t − ½))] = (1 − 2t)(a + b(t − ½)) + b t (1 − t)
        return (
            self.kappa1
            - self.kappa0
            + (1.0 - 2.0 * t) * (self.a + self.b * (t - 0.5))
            + self.b * t * (1.0 - t)
        )

    def theta(self, t: np.ndarray) -> np.ndarray:
        """Heading at t: the exact integral of κ."""
        t = np.asarray(t, dtype=np.float64)
        p = (
            self.kappa0 * (t - 0.5 * t * t)
            + 0.5 * self.kappa1 * t * t
            + self.a * (0.5 * t * t - t**3 / 3.0)
            - 0.25 * self.b * (t * (1.0 - t)) ** 2
        )
        return self.theta0 + self.length * p

    # -- integrals -----------------------------------------------------------------
    def displacement(self, nodes: int = 40) -> np.ndarray:
        """End point minus start point, by Gauss–Legendre quadrature."""
        g, w = gauss_legendre(nodes)
        th = self.theta(g)
        return self.length * np.array([w @ np.cos(th), w @ np.sin(th)])

    @property
    def end(self) -> Pose:
        d = self.displacement()
        return Pose(
            float(self.x0 + d[0]), float(self.y0 + d[1]), float(self.theta(1.0)), self.kappa1
        )

    @property
    def start(self) -> Pose:
        return Pose(self.x0, self.y0, self.theta0, self.kappa0)

    @property
    def turn(self) -> float:
        """Total heading change θ(1) − θ0 (not wrapped)."""
        return float(self.theta(1.0) - self.theta0)

    def smoothness(self) -> float:
        """∫ (dκ/ds)² ds = (1/L) ∫₀¹ (dκ/dt)² dt, exact (a quartic integrand)."""
        g, w = gauss_legendre(4)
        return float(w @ self.dkappa_dt(g) ** 2) / self.length

    def bending_energy(self) -> float:
        """∫ κ² ds, exact (a sextic integrand)."""
        g, w = gauss_legendre(5)
        return float(w @ self.kappa(g) ** 2) * self.length

    def max_abs_kappa(self) -> float:
        """max |κ| over [0, 1], exactly: at the ends or where dκ/dt (a quadratic) vanishes."""
        # dκ/dt = c0 + c1 t + c2 t² — collect the coefficients by sampling three points.
        ts = np.array([0.0, 0.5, 1.0])
        c2, c1, c0 = np.polyfit(ts, self.dkappa_dt(ts), 2)
        cand = [0.0, 1.0]
        for r in np.roots([c2, c1, c0]) if abs(c2) + abs(c1) > 0 else []:
            if abs(r.imag) < 1e-12 and 0.0 < r.real < 1.0:
                cand.append(float(r.real))
        return float(np.max(np.abs(self.kappa(np.array(cand)))))

    # -- sampling ------------------------------------------------------------------
    def sample(self, m: int, nodes: int = 8) -> dict[str, np.ndarray]:
        """``m + 1`` samples at uniform arc length (t = j / m, both ends included).

        Positions are integrated subinterval by subinterval with ``nodes``-point
        Gauss–Legendre and summed, so every sample is accurate to rounding.

        Returns a dict with ``t``, ``s`` (m+1,), ``xy``, ``tangent`` (m+1, 2) and ``kappa``.
        """
        t = np.linspace(0.0, 1.0, m + 1)
        g, w = gauss_legendre(nodes)
        h = 1.0 / m
        tq = t[:-1, None] + h * g[None, :]
        th = self.theta(tq)
        dx = self.length * h * (np.cos(th) @ w)
        dy = self.length * h * (np.sin(th) @ w)
        xy = np.empty((m + 1, 2))
        xy[0] = (self.x0, self.y0)
        xy[1:, 0] = self.x0 + np.cumsum(dx)
        xy[1:, 1] = self.y0 + np.cumsum(dy)
        ths = self.theta(t)
        return {
            "t": t,
            "s": t * self.length,
            "xy": xy,
            "tangent": np.stack([np.cos(ths), np.sin(ths)], axis=1),
            "kappa": self.kappa(t),
        }


def _residual_segment(start: Pose, kappa1: float, turn: float, b: float, length: float) -> Segment:
    a = 6.0 * (turn / length - 0.5 * (start.kappa + kappa1))
    return Segment(start.x, start.y, start.heading, start.kappa, kappa1, a, b, length)


def fit_segment(
    start: Pose, end: Pose, *, turn: float | None = None, tol: float = 1e-10,
    evolve: bool = True,
) -> Segment:
    """Grow the segment that leaves ``start`` and arrives at ``end`` (point, heading, κ).

    Args:
        start, end: the two poses; their curvatures are the segment's end curvatures.
        turn: total heading change; by default ``end.heading − start.heading``
            wrapped into (−π, π] (pass it for turns of π or more).
        tol: largest accepted position residual.
        evolve: when every Newton start fails, search by CMA-ES
            (:func:`~.evolved_fit.evolve_segment`, the seed's evolutionary fit).

    Returns:
        The :class:`Segment`; its end point and heading match ``end`` to ``tol``.

    Raises:
        GeometryError: when no segment with positive length meets the conditions.
    """
    if turn is None:
        turn = wrap_angle(end.heading - start.heading)
    target = end.point - start.point
    chord = float(np.hypot(*target))
    if chord == 0.0:
        raise GeometryError("a standard segment needs distinct end points")
    scale = 1.0 / chord  # solve in units of the chord for conditioning

    def resid(v: np.ndarray) -> np.ndarray:
        b, length = float(v[0]), float(v[1]) * chord
        if length <= 0.0:
            return np.array([1e3, 1e3]) * (1.0 - v[1])
        seg = _residual_segment(start, end.kappa, turn, b, length)
        return (seg.displacement() - target) * scale

    best: tuple[float, np.ndarray] | None = None
    for l0 in (1.0, 1.1, 1.3, 1.02, 1.6, 2.0):
        for b0 in (0.0, 10.0, -10.0, 40.0, -40.0):
            sol, _, _ier, _ = fsolve(resid, np.array([b0, l0]), full_output=True, xtol=1e-14)
            r = float(np.max(np.abs(resid(sol)))) * chord
            if sol[1] > 0 and (best is None or r < best[0]):
                best = (r, sol)
            if best is not None and best[0] < tol * 1e-2:
                break
        if best is not None and best[0] < tol * 1e-2:
            break
    if (best is None or best[0] > tol) and evolve:
        from .evolved_fit import evolve_segment

        return evolve_segment(start, end, turn=turn, tol=tol)
    if best is None or best[0] > tol:
        raise GeometryError(
            f"no standard segment joins {start} to {end} (turn {turn:.4f}): "
            f"best residual {best[0] if best else float('nan'):.2e}"
        )
    b, lr = best[1]
    return _residual_segment(start, end.kappa, turn, float(b), float(lr) * chord)
